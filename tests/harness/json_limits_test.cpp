// Tests of harness/json_limits.cpp: the depth bound on raw text (brackets in strings do not
// count), short excerpts of any value, and json_text_says recognising gear's own files.
#include "harness/json_limits.h"

#include <gtest/gtest.h>

#include <string>

namespace gear::harness {
namespace {

TEST(JsonLimits, DepthIsBoundedBeforeParsing) {
  EXPECT_FALSE(json_input_error(std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']')));
  const auto deep = json_input_error(std::string(100000, '['));
  ASSERT_TRUE(deep);
  EXPECT_NE(deep->find("nesting deeper than 64 levels at byte 64"), std::string::npos) << *deep;
  EXPECT_TRUE(json_input_error("{\"a\": " + std::string(65, '{')));
  // brackets inside strings, escaped quotes included, are text
  EXPECT_FALSE(json_input_error("{\"k\": \"" + std::string(1000, '[') + "\\\"" + std::string(1000, '{') + "\"}"));
  EXPECT_FALSE(json_input_error(R"({"a": [1, 2, {"b": "]]]"}]})"));
}

// nlohmann keeps the last of two equal keys; gear refuses them, naming key and object
TEST(JsonLimits, DuplicateKeysAreRefused) {
  EXPECT_EQ(json_input_error(R"({"a": 1, "b": {"c": [1, 2]}})"), std::nullopt);
  EXPECT_EQ(json_input_error(R"({"episodes": 5, "episodes": 6})").value_or(""), "duplicate key 'episodes'");
  EXPECT_EQ(json_input_error(R"({"physics": {"scale": {"mass": 1, "mass": 2}}})").value_or(""),
            "duplicate key 'mass' (in 'physics.scale')");
  EXPECT_EQ(json_input_error(R"({"stages": [{"name": "a"}, {"name": "b", "name": "c"}]})").value_or(""),
            "duplicate key 'name' (in 'stages[]')");
  // the same key in sibling objects is fine
  EXPECT_EQ(json_input_error(R"([{"k": 1}, {"k": 2}])"), std::nullopt);
  // invalid JSON is left to the caller's parse
  EXPECT_EQ(json_input_error(R"({"a": )"), std::nullopt);
}

TEST(JsonLimits, ExcerptsStayShort) {
  nlohmann::json big = nlohmann::json::array();
  for (int i = 0; i < 1000000; ++i) big.push_back(i);
  EXPECT_EQ(json_excerpt(big), "a list of 1000000 values");
  nlohmann::json obj;
  for (int i = 0; i < 20; ++i) obj[std::string("k").append(std::to_string(i))] = i;
  EXPECT_EQ(json_excerpt(obj), "an object of 20 keys");
  const std::string s = json_excerpt(std::string(500, 'x'));
  EXPECT_EQ(s.size(), 83u);
  EXPECT_EQ(s.substr(80), "...");
  EXPECT_EQ(json_excerpt(3.5), "3.5");
}

TEST(JsonLimits, TextSaysOnlyWhatAnObjectsStringKeySays) {
  EXPECT_TRUE(json_text_says(R"({"format": "gear-results", "n": 1})", "format", "gear-results"));
  EXPECT_FALSE(json_text_says(R"({"format": "gear-render"})", "format", "gear-results"));
  EXPECT_FALSE(json_text_says(R"({"format": ["gear-results"]})", "format", "gear-results"));
  EXPECT_FALSE(json_text_says(R"({"other": "gear-results"})", "format", "gear-results"));
  EXPECT_FALSE(json_text_says(R"(["format", "gear-results"])", "format", "gear-results"));
  EXPECT_FALSE(json_text_says(R"({"format": "gear-results")", "format", "gear-results"));  // cut off
  EXPECT_FALSE(json_text_says(R"({"format": "x", "format": "gear-results"})", "format", "gear-results"));
  EXPECT_FALSE(json_text_says(std::string(200000, '['), "format", "gear-results"));  // no stack overflow
}

}  // namespace
}  // namespace gear::harness

namespace gear::harness {
namespace {

// a folder given where a JSON file belongs reads as empty text: the message says it is a folder
TEST(JsonLimits, AFolderIsNamedAsSuch) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  try {
    parse_json_checked<std::runtime_error>("", dir);
    ADD_FAILURE() << "parsed a folder";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": is a folder, not a JSON file");
  }
  EXPECT_THROW(parse_json_checked<std::runtime_error>("", dir + "/no-such-file.json"), std::runtime_error);
}

}  // namespace
}  // namespace gear::harness
