#include <gtest/gtest.h>

#include "core/json_reader.h"

namespace tempo {
namespace {

struct Example {
  double speed = 1.0;
  int count = 3;
  std::string mode = "fast";
  std::array<double, 3> gains{1, 2, 3};
};

Example ReadExample(const std::string& text) {
  const nlohmann::json j = JsonReader::Parse(text, "example.json");
  JsonReader r(j, "example.json");
  Example e;
  r.Read("speed", e.speed, Need::kRequired, Range::Positive());
  r.Read("count", e.count, Need::kOptional, Range::Closed(1, 10));
  r.ReadChoice("mode", e.mode, Need::kOptional, {"fast", "slow"});
  {
    JsonReader inner = r.Object("inner", Need::kOptional);
    inner.Read("gains", e.gains, Need::kOptional, Range::NonNegative());
    inner.Finish();
  }
  r.Finish();
  return e;
}

std::string ErrorOf(const std::string& text) {
  try {
    ReadExample(text);
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.code(), ExitCode::kBadConfig);
    return e.what();
  }
  return "";
}

TEST(JsonReader, KeepsDefaultsForAbsentOptionalKeys) {
  const Example e = ReadExample(R"({"speed": 2.5})");
  EXPECT_EQ(e.speed, 2.5);
  EXPECT_EQ(e.count, 3);
  EXPECT_EQ(e.mode, "fast");
  EXPECT_EQ(e.gains[2], 3.0);
}

TEST(JsonReader, ReadsNestedValues) {
  const Example e = ReadExample(R"({"speed": 1, "count": 7, "mode": "slow", "inner": {"gains": [4, 5, 6]}})");
  EXPECT_EQ(e.count, 7);
  EXPECT_EQ(e.mode, "slow");
  EXPECT_EQ(e.gains[0], 4.0);
}

TEST(JsonReader, RejectsAnUnknownKeyWithItsPath) {
  EXPECT_EQ(ErrorOf(R"({"speed": 1, "inner": {"gain": [1, 2, 3]}})"),
            "example.json: /inner/gain: unknown key (misspelt, or not a field of this config)");
}

TEST(JsonReader, RejectsAMissingRequiredKey) {
  EXPECT_EQ(ErrorOf(R"({"count": 2})"), "example.json: /speed: required key is missing");
}

TEST(JsonReader, RejectsAWrongTypeNamingTheValue) {
  EXPECT_EQ(ErrorOf(R"({"speed": "quick"})"), "example.json: /speed: expected a number, got \"quick\"");
  EXPECT_EQ(ErrorOf(R"({"speed": 1, "count": 2.5})"), "example.json: /count: expected an integer, got 2.5");
}

TEST(JsonReader, RejectsValuesOutOfRange) {
  EXPECT_EQ(ErrorOf(R"({"speed": 0})"), "example.json: /speed: expected a number > 0, got 0");
  EXPECT_EQ(ErrorOf(R"({"speed": 1, "count": 11})"),
            "example.json: /count: expected an integer in [1, 10], got 11");
  EXPECT_EQ(ErrorOf(R"({"speed": 1, "inner": {"gains": [1, -2, 3]}})"),
            "example.json: /inner/gains/1: expected a number >= 0, got -2");
}

TEST(JsonReader, RejectsAnArrayOfTheWrongLength) {
  EXPECT_NE(ErrorOf(R"({"speed": 1, "inner": {"gains": [1, 2]}})").find("expected at least 3 numbers, got 2"),
            std::string::npos);
}

TEST(JsonReader, RejectsAChoiceOutsideTheList) {
  EXPECT_EQ(ErrorOf(R"({"speed": 1, "mode": "medium"})"),
            "example.json: /mode: expected one of fast, slow, got \"medium\"");
}

TEST(JsonReader, ReportsMalformedJsonWithItsPosition) {
  const std::string e = ErrorOf(R"({"speed": 1,)");
  EXPECT_NE(e.find("example.json: malformed JSON"), std::string::npos) << e;
  EXPECT_NE(e.find("line 1"), std::string::npos) << e;
}

// Found by fuzz/fuzz_config.cpp: nlohmann throws out_of_range, not parse_error, for a number beyond a double.
TEST(JsonReader, RejectsANumberBeyondADoubleAsMalformed) {
  const std::string e = ErrorOf(R"({"speed": 1e3333})");
  EXPECT_NE(e.find("example.json: malformed JSON: number overflow parsing '1e3333'"), std::string::npos) << e;
}

TEST(JsonReader, RejectsAnIntegerBeyondInt64InsteadOfWrappingIt) {
  const nlohmann::json j = JsonReader::Parse(R"({"n": 18446744073709551615})", "example.json");
  JsonReader r(j, "example.json");
  int n = 0;
  try {
    r.Read("n", n, Need::kRequired);
    FAIL() << "accepted as " << n;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/n: expected an integer"), std::string::npos) << e.what();
  }
}

// nlohmann keeps the last of two equal keys; a config that sets a value twice is more likely an edit gone
// wrong than a choice.
TEST(JsonReader, RejectsAKeyGivenTwiceInOneObject) {
  EXPECT_NE(ErrorOf(R"({"speed": 1, "inner": {"gains": [1, 1, 1], "gains": [2, 2, 2]}})")
                .find("example.json: malformed JSON: the key 'gains' appears twice in one object"),
            std::string::npos);
  // The same key in two objects is fine.
  EXPECT_EQ(ErrorOf(R"({"speed": 1, "inner": {"gains": [1, 1, 1]}, "count": 2})"), "");
}

// 100,000 nested arrays parse, but dumping the value for an error message overflowed the stack (found by a
// review: tempo-record --config ended with a segfault).
TEST(JsonReader, RejectsNestingDeeperThanAHundredLevels) {
  const std::string deep = R"({"speed": )" + std::string(100000, '[') + std::string(100000, ']') + "}";
  EXPECT_NE(ErrorOf(deep).find("example.json: malformed JSON: nested deeper than 100 levels"),
            std::string::npos);
  const std::string fine =
      R"({"speed": 1, "inner": {"gains": )" + std::string(50, '[') + std::string(50, ']') + "}}";
  EXPECT_NE(ErrorOf(fine).find("/inner/gains"), std::string::npos)
      << "read as a value, not refused when parsed";
}

TEST(JsonReader, RejectsANonObjectRoot) {
  EXPECT_NE(ErrorOf("[1, 2]").find("expected a JSON object at the top"), std::string::npos);
}

}  // namespace
}  // namespace tempo
