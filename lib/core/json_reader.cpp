#include "core/json_reader.h"

#include <cmath>
#include <set>
#include <sstream>
#include <vector>

#include "core/atomic_file.h"

namespace tempo {

const nlohmann::json JsonReader::kEmptyObject = nlohmann::json::object();

namespace {
std::string Num(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}
}  // namespace

std::string Range::Describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) return std::string("in ") + (open_low ? "(" : "[") + Num(lo) + ", " + Num(hi) + "]";
  if (has_lo) return (open_low ? "> " : ">= ") + Num(lo);
  if (has_hi) return "<= " + Num(hi);
  return "finite";
}

std::string Excerpt(const nlohmann::json& value) {
  // Invalid UTF-8 (a binary file's bytes in a string) is replaced, not thrown.
  std::string s = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

JsonReader::JsonReader(const nlohmann::json& object, std::string file, std::string path)
    : object_(object), file_(std::move(file)), path_(std::move(path)) {
  if (!object_.is_object())
    throw ConfigError(file_, path_.empty() ? "/" : path_, "expected an object, got " + Excerpt(object_));
}

nlohmann::json JsonReader::Parse(const std::string& text, const std::string& file) {
  // Refused while parsing: a key given twice in one object (nlohmann would keep the last silently), and
  // nesting deeper than any config or trials file has (dumping or comparing 100,000 levels overflows the
  // stack).
  constexpr int kMaxDepth = 100;
  std::vector<std::set<std::string>> keys;  // of each object being parsed
  const auto check = [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if ((event == Event::object_start || event == Event::array_start) && depth >= kMaxDepth)
      throw ConfigError(file, "",
                        "malformed JSON: nested deeper than " + std::to_string(kMaxDepth) + " levels");
    if (event == Event::object_start) keys.emplace_back();
    if (event == Event::object_end) keys.pop_back();
    if (event == Event::key && !keys.back().insert(parsed.get<std::string>()).second)
      throw ConfigError(
          file, "",
          "malformed JSON: the key '" + parsed.get<std::string>() + "' appears twice in one object");
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::exception& e) {
    // nlohmann's message starts with "[json.exception.parse_error.101] parse error at line 3, column 5: ..."
    // or, for a number beyond a double (1e400), "[json.exception.out_of_range.406] number overflow ...".
    std::string what = e.what();
    const auto pos = what.find("] ");
    throw ConfigError(file, "",
                      "malformed JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
  }
  if (!j.is_object()) throw ConfigError(file, "/", "expected a JSON object at the top, got " + Excerpt(j));
  return j;
}

nlohmann::json JsonReader::ParseFile(const std::string& file) {
  const std::string text = ReadTextFile(file);  // throws InputError with ExitCode::kBadConfig
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) throw ConfigError(file, "", "file is empty");
  return Parse(text, file);
}

std::string JsonReader::PathOf(const std::string& key) const { return path_ + "/" + key; }

void JsonReader::Fail(const std::string& key, const std::string& what) const {
  throw ConfigError(file_, PathOf(key), what);
}

bool JsonReader::Has(const char* key) const { return object_.contains(key); }

const nlohmann::json* JsonReader::Lookup(const char* key, Need need) {
  consumed_.insert(key);
  auto it = object_.find(key);
  if (it == object_.end()) {
    if (need == Need::kRequired) Fail(key, "required key is missing");
    return nullptr;
  }
  return &*it;
}

void JsonReader::Read(const char* key, double& out, Need need, Range range) {
  const nlohmann::json* v = Lookup(key, need);
  if (!v) return;
  if (!v->is_number()) Fail(key, "expected a number, got " + Excerpt(*v));
  const double x = v->get<double>();
  if (!std::isfinite(x) || !range.Contains(x))
    Fail(key, "expected a number " + range.Describe() + ", got " + Excerpt(*v));
  out = x;
}

void JsonReader::Read(const char* key, int& out, Need need, Range range) {
  const nlohmann::json* v = Lookup(key, need);
  if (!v) return;
  if (!v->is_number_integer()) Fail(key, "expected an integer, got " + Excerpt(*v));
  // An integer above the int64 range parses as uint64; get<long long> would wrap it to a negative value.
  const bool huge =
      v->is_number_unsigned() &&
      v->get<unsigned long long>() > static_cast<unsigned long long>(std::numeric_limits<int>::max());
  const long long x = huge ? std::numeric_limits<long long>::max() : v->get<long long>();
  if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max() ||
      !range.Contains(static_cast<double>(x)))
    Fail(key, "expected an integer " + range.Describe() + ", got " + Excerpt(*v));
  out = static_cast<int>(x);
}

void JsonReader::Read(const char* key, bool& out, Need need) {
  const nlohmann::json* v = Lookup(key, need);
  if (!v) return;
  if (!v->is_boolean()) Fail(key, "expected true or false, got " + Excerpt(*v));
  out = v->get<bool>();
}

void JsonReader::Read(const char* key, std::string& out, Need need) {
  const nlohmann::json* v = Lookup(key, need);
  if (!v) return;
  if (!v->is_string()) Fail(key, "expected a string, got " + Excerpt(*v));
  out = v->get<std::string>();
}

void JsonReader::ReadChoice(const char* key, std::string& out, Need need,
                            const std::vector<std::string>& allowed) {
  const nlohmann::json* v = Lookup(key, need);
  if (!v) return;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  if (!v->is_string()) Fail(key, "expected one of " + list + ", got " + Excerpt(*v));
  const std::string s = v->get<std::string>();
  for (const auto& a : allowed)
    if (a == s) {
      out = s;
      return;
    }
  Fail(key, "expected one of " + list + ", got " + Excerpt(*v));
}

void JsonReader::Read(const char* key, std::vector<double>& out, Need need, Range range, size_t min_size) {
  const nlohmann::json* v = Lookup(key, need);
  if (!v) return;
  if (!v->is_array()) Fail(key, "expected an array of numbers, got " + Excerpt(*v));
  if (v->size() < min_size)
    Fail(key, "expected at least " + std::to_string(min_size) + " numbers, got " + std::to_string(v->size()));
  std::vector<double> r;
  r.reserve(v->size());
  for (size_t i = 0; i < v->size(); ++i) {
    const auto& e = (*v)[i];
    const std::string where = std::string(key) + "/" + std::to_string(i);
    if (!e.is_number()) Fail(where, "expected a number, got " + Excerpt(e));
    const double x = e.get<double>();
    if (!std::isfinite(x) || !range.Contains(x))
      Fail(where, "expected a number " + range.Describe() + ", got " + Excerpt(e));
    r.push_back(x);
  }
  out = std::move(r);
}

JsonReader JsonReader::Object(const char* key, Need need) {
  const nlohmann::json* v = Lookup(key, need);
  if (!v) return JsonReader(kEmptyObject, file_, PathOf(key));
  if (!v->is_object()) Fail(key, "expected an object, got " + Excerpt(*v));
  return JsonReader(*v, file_, PathOf(key));
}

const nlohmann::json* JsonReader::Raw(const char* key, Need need) { return Lookup(key, need); }

void JsonReader::Finish() const {
  for (auto it = object_.begin(); it != object_.end(); ++it)
    if (!consumed_.count(it.key())) Fail(it.key(), "unknown key (misspelt, or not a field of this config)");
}

std::string JsonReader::FileOrInline(const char* key, const char* what,
                                     const std::function<void(const std::string&)>& from_file,
                                     const std::function<void(JsonReader)>& from_object) {
  const nlohmann::json* v = Raw(key, Need::kOptional);
  if (!v) return "";
  if (v->is_string()) {
    try {
      from_file(v->get<std::string>());
    } catch (const InputError& e) {
      // The error names the file; this says which config named it.
      throw InputError(
          e, " (named by " + (file_.empty() ? std::string("<input>") : file_) + ": " + PathOf(key) + ")");
    }
    return v->get<std::string>();
  }
  if (v->is_object()) {
    from_object(JsonReader(*v, file_, PathOf(key)));
    return "inline";
  }
  Fail(key, std::string("expected a ") + what + " file name or an inline object, got " + Excerpt(*v));
}

}  // namespace tempo
