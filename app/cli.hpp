// app/cli.hpp — command-line parsing shared by the subcommands, and the layered config loader.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "config/config.hpp"

namespace hc::app {

struct OptionSpec {
  const char* name;   // "--board"
  bool takes_value;
  bool repeatable;
};

// Parses argv[first..] against specs. Positional arguments are kept in order.
// Fails (ok() == false, error() says why) on unknown options or a missing value.
class Args {
 public:
  Args(int argc, char** argv, int first, const std::vector<OptionSpec>& specs);
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string get(const std::string& name, const std::string& fallback = "") const;
  const std::vector<std::string>& all(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }
  bool help() const { return help_; }

 private:
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positional_;
  std::string error_;
  bool help_ = false;
};

// board DIR/board.conf, then the site file (or, without one, the board's board.site_conf), then
// each --set key=value; then validate.
bool load_layered_config(const std::string& board_dir, const std::string& site_file,
                         const std::vector<std::string>& sets, Config& cfg, std::string& err);

// Prints "headcount CMD: MESSAGE" to stderr and returns the exit code for a usage error (2).
int usage_error(const char* cmd, const std::string& message);

}  // namespace hc::app
