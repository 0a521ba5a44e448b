// app/config/config.cpp — parsing, validation and typed access for the layered configuration.
#include "config/config.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace hc::app {
namespace {

std::string trim(const std::string& s) {
  std::size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  std::size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool valid_instance_name(const std::string& s) {
  if (s.empty() || s.size() > 23) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// Does `key` match `pattern`? On a match through a `*`, instance gets "prefix.name".
bool match_key(const std::string& pattern, const std::string& key, std::string* instance) {
  if (pattern.find('*') == std::string::npos) return pattern == key;
  auto ps = split(pattern, '.');
  auto ks = split(key, '.');
  if (ps.size() != ks.size()) return false;
  std::string inst;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps[i] == "*") {
      if (!valid_instance_name(ks[i])) return false;
      inst = inst.empty() ? "" : inst;
      std::string prefix;
      for (std::size_t j = 0; j < i; ++j) prefix += ks[j] + ".";
      inst = prefix + ks[i];
    } else if (ps[i] != ks[i]) {
      return false;
    }
  }
  if (instance) *instance = inst;
  return true;
}

bool parse_int(const std::string& s, long long& out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  int base = (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) ? 16 : 10;
  out = std::strtoll(s.c_str(), &end, base);
  return errno == 0 && end && *end == '\0';
}

bool parse_real(const std::string& s, double& out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return errno == 0 && end && *end == '\0' && std::isfinite(out);
}

bool parse_bool(const std::string& s, bool& out) {
  if (s == "true" || s == "1" || s == "yes" || s == "on") return out = true, true;
  if (s == "false" || s == "0" || s == "no" || s == "off") return out = false, true;
  return false;
}

std::string fmt_num(double v) {
  char buf[64];
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%g", v);
  }
  return buf;
}

std::string expected_form(const KeyDesc& d) {
  switch (d.type) {
    case KeyType::integer: return "an integer " + fmt_num(d.min) + ".." + fmt_num(d.max);
    case KeyType::real:
      return (d.choices ? std::string("0 or ") : std::string()) + "a number " + fmt_num(d.min) + ".." + fmt_num(d.max);
    case KeyType::boolean: return "true or false";
    case KeyType::string:
      return d.choices ? std::string("text of at most ") + d.choices + " characters" : "text";
    case KeyType::choice: {
      std::string c = d.choices ? d.choices : "";
      std::replace(c.begin(), c.end(), '|', ',');
      return "one of {" + c + "}";
    }
    case KeyType::vec3:
      return "three numbers x,y,z each " + fmt_num(d.min) + ".." + fmt_num(d.max);
  }
  return "?";
}

std::string unquote(const std::string& v) {
  if (v.size() >= 2 && v.front() == '"' && v.back() == '"') return v.substr(1, v.size() - 2);
  return v;
}

}  // namespace

bool parse_vec3(const std::string& text, Vec3& out) {
  auto parts = split(text, ',');
  if (parts.size() != 3) return false;
  double v[3];
  for (int i = 0; i < 3; ++i) {
    if (!parse_real(trim(parts[static_cast<std::size_t>(i)]), v[i])) return false;
  }
  out = {v[0], v[1], v[2]};
  return true;
}

Config::Config() : Config(full_schema()) {}
Config::Config(std::span<const KeyDesc> schema) : schema_(schema) {}

const KeyDesc* Config::find_desc(const std::string& key) const {
  for (const auto& d : schema_) {
    if (match_key(d.key, key, nullptr)) return &d;
  }
  return nullptr;
}

bool Config::check_value(const KeyDesc& d, const std::string& key, const std::string& value,
                         std::string& why) const {
  bool ok = true;
  switch (d.type) {
    case KeyType::integer: {
      long long v = 0;
      ok = parse_int(value, v) && static_cast<double>(v) >= d.min && static_cast<double>(v) <= d.max;
      break;
    }
    case KeyType::real: {
      double v = 0;
      ok = parse_real(value, v) && ((v >= d.min && v <= d.max) || (d.choices && v == 0));
      break;
    }
    case KeyType::boolean: {
      bool b = false;
      ok = parse_bool(value, b);
      break;
    }
    case KeyType::string:
      ok = !d.choices || value.size() <= static_cast<std::size_t>(std::atoi(d.choices));
      ok = ok && value.find('\n') == std::string::npos;
      break;
    case KeyType::choice: {
      auto cs = split(d.choices ? d.choices : "", '|');
      ok = std::find(cs.begin(), cs.end(), value) != cs.end();
      break;
    }
    case KeyType::vec3: {
      Vec3 v;
      ok = parse_vec3(value, v) && v.x >= d.min && v.x <= d.max && v.y >= d.min && v.y <= d.max &&
           v.z >= d.min && v.z <= d.max;
      break;
    }
  }
  if (!ok) why = "key '" + key + "': expected " + expected_form(d) + ", got '" + value + "'";
  return ok;
}

bool Config::set(const std::string& key, const std::string& value_in, const Origin& origin, std::string& err) {
  const std::string where = origin.str() + ": ";
  const KeyDesc* d = nullptr;
  std::string inst;
  for (const auto& cand : schema_) {
    if (match_key(cand.key, key, &inst)) {
      d = &cand;
      break;
    }
  }
  if (!d) {
    err = where + "unknown key '" + key + "' (see docs/config.md for the keys)";
    return false;
  }
  std::string value = unquote(trim(value_in));
  std::string why;
  if (!check_value(*d, key, value, why)) {
    err = where + why;
    return false;
  }
  if (!inst.empty() && std::find(instance_order_.begin(), instance_order_.end(), inst) == instance_order_.end()) {
    instance_order_.push_back(inst);
  }
  values_[key] = Entry{value, origin};
  return true;
}

bool Config::set_assignment(const std::string& assignment, const std::string& origin, std::string& err) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || trim(assignment.substr(0, eq)).empty()) {
    err = origin + ": malformed '" + assignment + "' (expected key=value)";
    return false;
  }
  return set(trim(assignment.substr(0, eq)), assignment.substr(eq + 1), Origin{origin, 0}, err);
}

bool Config::load_text(const std::string& text, const std::string& origin_file, std::string& err) {
  std::istringstream in(text);
  std::string line;
  std::string section;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::string t = trim(line);
    if (t.empty() || t[0] == '#' || t[0] == ';') continue;
    if (t.front() == '[') {
      if (t.back() != ']' || t.size() < 3) {
        err = origin_file + ":" + std::to_string(n) + ": malformed section header '" + t + "' (expected [name])";
        return false;
      }
      section = trim(t.substr(1, t.size() - 2));
      continue;
    }
    auto eq = t.find('=');
    if (eq == std::string::npos || trim(t.substr(0, eq)).empty()) {
      err = origin_file + ":" + std::to_string(n) + ": malformed line '" + t + "' (expected key = value)";
      return false;
    }
    std::string key = trim(t.substr(0, eq));
    std::string value = trim(t.substr(eq + 1));
    // A trailing comment after an unquoted value: "key = 5   # note".
    if (value.empty() || value.front() != '"') {
      auto hash = value.find(" #");
      if (hash != std::string::npos) value = trim(value.substr(0, hash));
    }
    if (!section.empty()) key = section + "." + key;
    if (!set(key, value, Origin{origin_file, n}, err)) return false;
  }
  return true;
}

bool Config::load_file(const std::string& path, std::string& err) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    err = path + ": cannot open configuration file";
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  std::string text = ss.str();
  if (text.find('\0') != std::string::npos) {
    err = path + ":1: not a text file (NUL byte)";
    return false;
  }
  return load_text(text, path, err);
}

bool Config::validate(std::string& err) const {
  for (const auto& d : schema_) {
    if (d.default_value) continue;
    std::string pat = d.key;
    auto star = pat.find('*');
    if (star == std::string::npos) {
      if (!values_.count(pat)) {
        err = "configuration: required key '" + pat + "' is not set (" + d.help + ")";
        return false;
      }
      continue;
    }
    std::string prefix = pat.substr(0, star);  // "line."
    for (const auto& inst : instance_order_) {
      if (inst.rfind(prefix, 0) != 0 || inst.find('.', prefix.size()) != std::string::npos) continue;
      std::string key = inst + pat.substr(star + 1);
      if (!values_.count(key)) {
        const Entry* any = nullptr;
        for (const auto& [k, e] : values_) {
          if (k.rfind(inst + ".", 0) == 0) {
            any = &e;
            break;
          }
        }
        err = (any ? any->origin.str() : std::string("configuration")) + ": '" + inst + "' needs key '" + key +
              "' (" + d.help + ")";
        return false;
      }
    }
  }
  return true;
}

std::string Config::origin_of(const std::string& key) const {
  auto it = values_.find(key);
  return it != values_.end() ? it->second.origin.str() : std::string("default");
}

const std::string& Config::raw(const std::string& key) const {
  auto it = values_.find(key);
  if (it != values_.end()) return it->second.value;
  const KeyDesc* d = find_desc(key);
  if (!d || !d->default_value) {
    std::fprintf(stderr, "headcount: bug: configuration key '%s' read but %s\n", key.c_str(),
                 d ? "has no value" : "is not in the schema");
    std::abort();
  }
  static thread_local std::string def;
  def = d->default_value;
  return def;
}

std::int64_t Config::get_int(const std::string& key) const {
  long long v = 0;
  parse_int(raw(key), v);
  return v;
}
double Config::get_real(const std::string& key) const {
  double v = 0;
  parse_real(raw(key), v);
  return v;
}
bool Config::get_bool(const std::string& key) const {
  bool b = false;
  parse_bool(raw(key), b);
  return b;
}
const std::string& Config::get_str(const std::string& key) const { return raw(key); }
Vec3 Config::get_vec3(const std::string& key) const {
  Vec3 v;
  parse_vec3(raw(key), v);
  return v;
}

bool Config::has(const std::string& key) const {
  if (values_.count(key)) return true;
  const KeyDesc* d = find_desc(key);
  return d && d->default_value;
}

std::vector<std::string> Config::instances(const std::string& prefix) const {
  std::vector<std::string> out;
  const std::string p = prefix + ".";
  for (const auto& inst : instance_order_) {
    if (inst.rfind(p, 0) == 0 && inst.find('.', p.size()) == std::string::npos) out.push_back(inst.substr(p.size()));
  }
  return out;
}

std::string Config::dump() const {
  std::map<std::string, std::string> lines;
  for (const auto& d : schema_) {
    if (std::string(d.key).find('*') == std::string::npos && d.default_value && !values_.count(d.key)) {
      lines[d.key] = std::string(d.key) + " = " + d.default_value + "  # default";
    }
  }
  for (const auto& [k, e] : values_) lines[k] = k + " = " + e.value + "  # " + e.origin.str();
  std::string out;
  for (const auto& [k, l] : lines) out += l + "\n";
  return out;
}

std::string Config::to_file_text() const {
  std::string out = "# written by headcount (config save)\n";
  for (const auto& [k, e] : values_) {
    // Quoted when reading it back unquoted would change it: a comment, spaces at either end, quotes.
    const bool needs_quotes = e.value.empty() || e.value.find('#') != std::string::npos || trim(e.value) != e.value ||
                              e.value.front() == '"';
    out += k + " = " + (needs_quotes ? "\"" + e.value + "\"" : e.value) + "\n";
  }
  return out;
}

}  // namespace hc::app
