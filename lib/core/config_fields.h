// A config described once. A config's `Describe(Fields&, Config&)` names each of its keys with the struct
// field that holds it and what it may be (a range, a choice); from that one description come the strict
// reader (FieldReader over a JsonReader: absent keys keep their defaults, unknown keys are the reader's
// Finish()'s), the writer (FieldWriter: what outputs record as their provenance) and the list of keys with
// their ranges (FieldList) that a test holds against the JSON Schema. What a description cannot say (a check
// across keys, a key written only when set, an array of objects) stays in the config's reader and writer,
// beside it.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/json_reader.h"

namespace tempo {

// What one key may be: a number in a range, one of a few strings, anything of its type (neither).
struct FieldSpec {
  std::string path;                  // JSON pointer below the config's root, "/safety/output_margin"
  std::string type;                  // "number", "integer", "boolean", "string", "array"
  Range range;                       // numbers and arrays of numbers
  std::vector<std::string> choices;  // strings
};

class Fields {
 public:
  virtual ~Fields() = default;
  virtual void Number(const char* key, double& field, Range range) = 0;
  virtual void Integer(const char* key, int& field, Range range) = 0;
  // An integer beyond int's range (a seed), exact in a JSON number up to 2^53.
  virtual void Integer64(const char* key, int64_t& field, Range range) = 0;
  virtual void Boolean(const char* key, bool& field) = 0;
  virtual void Text(const char* key, std::string& field) = 0;
  virtual void Choice(const char* key, std::string& field, const std::vector<std::string>& choices) = 0;
  // An array of numbers of at least `min_size`, each in `range`; exactly three.
  virtual void Numbers(const char* key, std::vector<double>& field, Range range, size_t min_size) = 0;
  virtual void Triple(const char* key, std::array<double, 3>& field, Range range) = 0;
  virtual void Pair(const char* key, std::array<double, 2>& field, Range range) = 0;
  // A nested object, described by `describe` (a key left out keeps every default below it).
  virtual void Object(const char* key, const std::function<void(Fields&)>& describe) = 0;
  // A check across keys, made where the values were read: the reader fails at `key` with `what`.
  virtual void Require(bool ok, const char* key, const std::string& what) {
    (void)ok;
    (void)key;
    (void)what;
  }
};

// Reads every described key through `r`: a config's keys are optional (the default kept where one is absent);
// a file that must say everything (the robot file) reads them with Need::kRequired, nested objects too.
class FieldReader : public Fields {
 public:
  explicit FieldReader(JsonReader& r, Need need = Need::kOptional) : r_(r), need_(need) {}
  void Number(const char* key, double& f, Range range) override { r_.Read(key, f, need_, range); }
  void Integer(const char* key, int& f, Range range) override { r_.Read(key, f, need_, range); }
  void Integer64(const char* key, int64_t& f, Range range) override {
    double v = static_cast<double>(f);
    r_.Read(key, v, need_, range);
    if (v != std::floor(v)) r_.Fail(key, "expected an integer, got " + std::to_string(v));
    f = static_cast<int64_t>(v);
  }
  void Boolean(const char* key, bool& f) override { r_.Read(key, f, need_); }
  void Text(const char* key, std::string& f) override { r_.Read(key, f, need_); }
  void Choice(const char* key, std::string& f, const std::vector<std::string>& choices) override {
    r_.ReadChoice(key, f, need_, choices);
  }
  void Numbers(const char* key, std::vector<double>& f, Range range, size_t min_size) override {
    r_.Read(key, f, need_, range, min_size);
  }
  void Triple(const char* key, std::array<double, 3>& f, Range range) override {
    r_.Read(key, f, need_, range);
  }
  void Pair(const char* key, std::array<double, 2>& f, Range range) override {
    r_.Read(key, f, need_, range);
  }
  void Require(bool ok, const char* key, const std::string& what) override {
    if (!ok) r_.Fail(key, what);
  }
  void Object(const char* key, const std::function<void(Fields&)>& describe) override {
    JsonReader nested = r_.Object(key, need_);
    FieldReader reader(nested, need_);
    describe(reader);
    nested.Finish();
  }

 private:
  JsonReader& r_;
  Need need_;
};

// Writes every described key into `j`.
class FieldWriter : public Fields {
 public:
  explicit FieldWriter(nlohmann::json& j) : j_(j) {}
  void Number(const char* key, double& f, Range) override { j_[key] = f; }
  void Integer(const char* key, int& f, Range) override { j_[key] = f; }
  void Integer64(const char* key, int64_t& f, Range) override { j_[key] = f; }
  void Boolean(const char* key, bool& f) override { j_[key] = f; }
  void Text(const char* key, std::string& f) override { j_[key] = f; }
  void Choice(const char* key, std::string& f, const std::vector<std::string>&) override { j_[key] = f; }
  void Numbers(const char* key, std::vector<double>& f, Range, size_t) override { j_[key] = f; }
  void Triple(const char* key, std::array<double, 3>& f, Range) override { j_[key] = f; }
  void Pair(const char* key, std::array<double, 2>& f, Range) override { j_[key] = f; }
  void Object(const char* key, const std::function<void(Fields&)>& describe) override {
    nlohmann::json nested = nlohmann::json::object();
    FieldWriter writer(nested);
    describe(writer);
    j_[key] = nested;
  }

 private:
  nlohmann::json& j_;
};

// Lists every described key with what it may be.
class FieldList : public Fields {
 public:
  explicit FieldList(std::string prefix = "") : prefix_(std::move(prefix)) {}
  void Number(const char* key, double&, Range range) override { Add(key, "number", range); }
  void Integer(const char* key, int&, Range range) override { Add(key, "integer", range); }
  void Integer64(const char* key, int64_t&, Range range) override { Add(key, "integer", range); }
  void Boolean(const char* key, bool&) override { Add(key, "boolean", Range::Any()); }
  void Text(const char* key, std::string&) override { Add(key, "string", Range::Any()); }
  void Choice(const char* key, std::string&, const std::vector<std::string>& choices) override {
    Add(key, "string", Range::Any());
    specs_.back().choices = choices;
  }
  void Numbers(const char* key, std::vector<double>&, Range range, size_t) override {
    Add(key, "array", range);
  }
  void Triple(const char* key, std::array<double, 3>&, Range range) override { Add(key, "array", range); }
  void Pair(const char* key, std::array<double, 2>&, Range range) override { Add(key, "array", range); }
  void Object(const char* key, const std::function<void(Fields&)>& describe) override {
    FieldList nested(prefix_ + "/" + key);
    describe(nested);
    specs_.insert(specs_.end(), nested.specs_.begin(), nested.specs_.end());
  }
  const std::vector<FieldSpec>& specs() const { return specs_; }

 private:
  void Add(const char* key, const char* type, Range range) {
    specs_.push_back({prefix_ + "/" + key, type, range, {}});
  }
  std::string prefix_;
  std::vector<FieldSpec> specs_;
};

// A choice held as an enum: `names` spells each value as its JSON string. The field's value must be one of
// them (the default is).
template <class Enum>
void EnumChoice(Fields& f, const char* key, Enum& field,
                const std::vector<std::pair<const char*, Enum>>& names) {
  std::vector<std::string> choices;
  std::string text;
  for (const auto& [name, value] : names) {
    choices.emplace_back(name);
    if (value == field) text = name;
  }
  f.Choice(key, text, choices);
  for (const auto& [name, value] : names)
    if (text == name) field = value;
}

}  // namespace tempo
