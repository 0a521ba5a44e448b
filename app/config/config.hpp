// app/config/config.hpp — the layered key=value configuration: board.conf, site file, --set.
#pragma once
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace hc::app {

enum class KeyType : std::uint8_t { integer, real, boolean, string, choice, vec3 };

// One configuration key. A `*` segment matches an instance name ([A-Za-z0-9_-], 1..23 chars),
// e.g. "line.*.p0_mm" covers "line.entrance.p0_mm". default_value == nullptr marks a key that
// must be given (for patterned keys: whenever the instance exists).
struct KeyDesc {
  const char* key;
  KeyType type;
  const char* default_value;
  double min;           // integer/real/vec3 components: inclusive range
  double max;
  const char* choices;  // choice: "a|b|c"; string: nullptr or max length as text, e.g. "63";
                        // real: nullptr, or "0" when 0 (an "off" value) is allowed below min
  const char* help;     // one line for docs/config.md and `config show`
};

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

// Where a value came from, for error messages: "board/host-sim/board.conf:12", "--set", "default".
struct Origin {
  std::string file;
  int line = 0;
  std::string str() const { return line > 0 ? file + ":" + std::to_string(line) : file; }
};

// Allocates freely: configuration time only. All values are validated as they are set, so the
// getters cannot fail for a key in the schema (asking for an unknown key is a bug: it aborts).
class Config {
 public:
  Config();  // the full schema from config/schema.cpp
  explicit Config(std::span<const KeyDesc> schema);

  // Overlays a file. On error returns false and sets err to "FILE:LINE: message".
  bool load_file(const std::string& path, std::string& err);
  bool load_text(const std::string& text, const std::string& origin_file, std::string& err);
  // "key=value" from the command line.
  bool set_assignment(const std::string& assignment, const std::string& origin, std::string& err);
  bool set(const std::string& key, const std::string& value, const Origin& origin, std::string& err);
  // Required keys present, per-instance keys complete. Call after all overlays.
  bool validate(std::string& err) const;

  std::int64_t get_int(const std::string& key) const;
  double get_real(const std::string& key) const;
  bool get_bool(const std::string& key) const;
  const std::string& get_str(const std::string& key) const;
  Vec3 get_vec3(const std::string& key) const;
  bool has(const std::string& key) const;  // set explicitly or has a default
  // Where a key's value came from ("FILE:LINE", "--set", or "default"), for cross-key errors.
  std::string origin_of(const std::string& key) const;
  // Instance names used under a pattern prefix, e.g. instances("line") -> {"entrance", "gallery"},
  // in the order they first appeared.
  std::vector<std::string> instances(const std::string& prefix) const;
  // Every key that has a value, sorted, as "key = value  # origin".
  std::string dump() const;
  // Serialises explicitly-set values as a site file that load_file() reads back.
  std::string to_file_text() const;
  std::span<const KeyDesc> schema() const { return schema_; }
  const KeyDesc* find_desc(const std::string& key) const;

 private:
  struct Entry {
    std::string value;
    Origin origin;
  };
  bool check_value(const KeyDesc& d, const std::string& key, const std::string& value, std::string& why) const;
  const std::string& raw(const std::string& key) const;

  std::span<const KeyDesc> schema_;
  std::map<std::string, Entry> values_;
  std::vector<std::string> instance_order_;  // "prefix.name" in first-seen order
};

// The whole schema: the concatenation of every module's table (config/schema.cpp).
std::span<const KeyDesc> full_schema();

// Parses "x,y,z" (spaces allowed). Returns false on anything else.
bool parse_vec3(const std::string& text, Vec3& out);

}  // namespace hc::app
