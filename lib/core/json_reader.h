// Strict loading of JSON configs into plain structs (STYLE.md, habit 6).
//
// A JsonReader walks one JSON object. Each Read call names a key; absent optional keys keep the struct's
// default, absent required keys, wrong types and values out of range throw ConfigError naming the file, the
// JSON path (RFC 6901 pointer, e.g. /friction/coulomb_Nm/2) and the value found. Finish() throws on any key
// that no Read call consumed, so a misspelt key is an error, not a silent default.
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"

namespace tempo {

enum class Need { kOptional, kRequired };

// Inclusive bounds on a number; `open_low` excludes the lower bound (e.g. strictly positive values).
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool open_low = false;
  static Range Any() { return {}; }
  static Range Positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
  static Range NonNegative() { return {0.0, std::numeric_limits<double>::infinity(), false}; }
  static Range Closed(double lo, double hi) { return {lo, hi, false}; }
  bool Contains(double v) const { return (open_low ? v > lo : v >= lo) && v <= hi; }
  std::string Describe() const;
};

class JsonReader {
 public:
  // `file` names the source in errors; `path` is this object's JSON pointer ("" for the root).
  JsonReader(const nlohmann::json& object, std::string file, std::string path = "");

  // Parses `text` and returns the root; throws ConfigError on malformed JSON or a non-object root.
  static nlohmann::json Parse(const std::string& text, const std::string& file);
  // Reads and parses a file; throws ConfigError when it is missing, a directory or malformed.
  static nlohmann::json ParseFile(const std::string& file);

  bool Has(const char* key) const;
  void Read(const char* key, double& out, Need need, Range range = Range::Any());
  void Read(const char* key, int& out, Need need, Range range = Range::Any());
  void Read(const char* key, bool& out, Need need);
  void Read(const char* key, std::string& out, Need need);
  // A string that must be one of `allowed`.
  void ReadChoice(const char* key, std::string& out, Need need, const std::vector<std::string>& allowed);
  void Read(const char* key, std::vector<double>& out, Need need, Range range = Range::Any(),
            size_t min_size = 0);
  template <size_t N>
  void Read(const char* key, std::array<double, N>& out, Need need, Range range = Range::Any()) {
    std::vector<double> v(out.begin(), out.end());
    if (!Has(key) && need == Need::kOptional) {
      consumed_.insert(key);
      return;
    }
    Read(key, v, need, range, N);
    if (v.size() != N)
      Fail(key, "expected an array of " + std::to_string(N) + " numbers, got " + std::to_string(v.size()));
    for (size_t i = 0; i < N; ++i) out[i] = v[i];
  }

  // A key that names a config file or holds the same config inline (e.g. "sim": "configs/sim.json" or
  // "sim": {...}). Calls `from_file(name)` for a string and `from_object(reader)` for an object, and returns
  // the name, "inline", or "" when the optional key is absent. Anything else is an error naming `what`.
  std::string FileOrInline(const char* key, const char* what,
                           const std::function<void(const std::string&)>& from_file,
                           const std::function<void(JsonReader)>& from_object);

  // A nested object; absent optional objects read as an empty object so that defaults stay.
  JsonReader Object(const char* key, Need need);
  // The raw JSON value of a key (for arrays of objects); marks it consumed.
  const nlohmann::json* Raw(const char* key, Need need);

  // Throws ConfigError on the first key that no Read consumed.
  void Finish() const;

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;
  std::string PathOf(const std::string& key) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  const nlohmann::json* Lookup(const char* key, Need need);

  const nlohmann::json& object_;
  std::string file_;
  std::string path_;
  std::set<std::string> consumed_;
  static const nlohmann::json kEmptyObject;
};

// Short text of a JSON value for error messages (truncated).
std::string Excerpt(const nlohmann::json& value);

}  // namespace tempo
