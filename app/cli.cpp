// app/cli.cpp — command-line parsing shared by the subcommands, and the layered config loader.
#include "cli.hpp"

#include <cstdio>

namespace hc::app {

Args::Args(int argc, char** argv, int first, const std::vector<OptionSpec>& specs) {
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      help_ = true;
      continue;
    }
    if (a.size() > 2 && a.rfind("--", 0) == 0) {
      std::string name = a, inline_value;
      bool has_inline = false;
      auto eq = a.find('=');
      if (eq != std::string::npos) {
        name = a.substr(0, eq);
        inline_value = a.substr(eq + 1);
        has_inline = true;
      }
      const OptionSpec* spec = nullptr;
      for (const auto& s : specs) {
        if (name == s.name) spec = &s;
      }
      if (!spec) {
        error_ = "unknown option '" + name + "' (see --help)";
        return;
      }
      if (!spec->takes_value) {
        values_[name].push_back("1");
        continue;
      }
      std::string v;
      if (has_inline) {
        v = inline_value;
      } else if (i + 1 < argc) {
        v = argv[++i];
      } else {
        error_ = "option '" + name + "' needs a value";
        return;
      }
      if (!spec->repeatable && values_.count(name)) {
        error_ = "option '" + name + "' given twice";
        return;
      }
      values_[name].push_back(v);
    } else {
      positional_.push_back(a);
    }
  }
}

std::string Args::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() || it->second.empty() ? fallback : it->second.back();
}

const std::vector<std::string>& Args::all(const std::string& name) const {
  static const std::vector<std::string> empty;
  auto it = values_.find(name);
  return it == values_.end() ? empty : it->second;
}

bool load_layered_config(const std::string& board_dir, const std::string& site_file,
                         const std::vector<std::string>& sets, Config& cfg, std::string& err) {
  if (!board_dir.empty() && !cfg.load_file(board_dir + "/board.conf", err)) return false;
  if (!site_file.empty()) {
    if (!cfg.load_file(site_file, err)) return false;
  } else if (!board_dir.empty()) {
    // The board's default site file; a --set board.site_conf=... (even empty) decides it too.
    std::string site = cfg.get_str("board.site_conf");
    for (const auto& a : sets) {
      if (a.rfind("board.site_conf=", 0) == 0) site = a.substr(16);
    }
    if (!site.empty() && !cfg.load_file(site[0] == '/' ? site : board_dir + "/" + site, err)) return false;
  }
  for (const auto& s : sets) {
    if (!cfg.set_assignment(s, "--set", err)) return false;
  }
  return cfg.validate(err);
}

int usage_error(const char* cmd, const std::string& message) {
  std::fprintf(stderr, "headcount %s: %s\n", cmd, message.c_str());
  return 2;
}

}  // namespace hc::app
