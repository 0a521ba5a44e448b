// app/commands/cmd_keys.cpp — `headcount keys [--markdown]`: every configuration key with type, range, default and meaning.
#include <cstdio>
#include <string>

#include "cli.hpp"
#include "commands/commands.hpp"
#include "config/config.hpp"

namespace hc::app {
namespace {

std::string num(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

std::string form(const KeyDesc& d) {
  switch (d.type) {
    case KeyType::integer: return "integer " + num(d.min) + ".." + num(d.max);
    case KeyType::real: return (d.choices ? std::string("0 or number ") : std::string("number ")) + num(d.min) + ".." + num(d.max);
    case KeyType::boolean: return "true/false";
    case KeyType::string: return d.choices ? std::string("text, ≤ ") + d.choices + " chars" : "text";
    case KeyType::choice: {
      std::string c = d.choices ? d.choices : "";
      for (auto& ch : c) if (ch == '|') ch = ',';
      return "one of " + c;
    }
    case KeyType::vec3: return "x,y,z each " + num(d.min) + ".." + num(d.max);
  }
  return "?";
}

}  // namespace

int cmd_keys(int argc, char** argv) {
  Args args(argc, argv, 1, {{"--markdown", false, false}});
  if (args.help()) {
    std::puts("usage: headcount keys [--markdown]\n\nLists every configuration key: type and range, default, meaning.\n"
              "--markdown prints the table docs/config.md is generated from.");
    return 0;
  }
  if (!args.ok()) return usage_error("keys", args.error());
  const bool md = args.has("--markdown");
  if (md) std::puts("| key | type / range | default | meaning |\n|---|---|---|---|");
  for (const auto& d : full_schema()) {
    const std::string def = d.default_value ? (*d.default_value ? d.default_value : "(empty)") : "(required)";
    if (md) {
      std::string f = form(d), h = d.help;
      for (auto* s : {&f, &h}) {
        std::string esc;
        for (char c : *s) esc += c == '|' ? std::string("\\|") : std::string(1, c);
        *s = esc;
      }
      std::printf("| `%s` | %s | `%s` | %s |\n", d.key, f.c_str(), def.c_str(), h.c_str());
    } else {
      std::printf("%-34s %-28s default %-14s %s\n", d.key, form(d).c_str(), def.c_str(), d.help);
    }
  }
  return 0;
}

}  // namespace hc::app
