// drivers/common/ini_lines.hpp — the `key = value` line reader shared by calib.ini and scenario files.
#pragma once
#include <sstream>
#include <string>

namespace hc::drivers {

inline std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

// Calls fn(key, value, why) for each `key = value` line of text ('#' starts a comment, blank
// lines are skipped, key and value trimmed). fn returns false with `why` set to stop; a line
// without '=' stops too. On a stop err = "ORIGIN:LINE: why" and the result is false.
template <typename Fn>
bool for_each_ini_line(const std::string& text, const std::string& origin, std::string& err, Fn&& fn) {
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    line = trim(line);
    if (line.empty()) continue;
    const std::size_t eq = line.find('=');
    std::string why;
    if (eq == std::string::npos) {
      why = "expected key = value";
    } else if (fn(trim(line.substr(0, eq)), trim(line.substr(eq + 1)), why)) {
      continue;
    }
    err = origin + ":" + std::to_string(lineno) + ": " + why;
    return false;
  }
  return true;
}

}  // namespace hc::drivers
