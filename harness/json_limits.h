// Limits on the JSON files gear reads (scenarios, sequences, configs, recipes, campaigns,
// baselines, the paper table). nlohmann parses, dumps and destroys values recursively, so
// a 200 KB file of '[' would overflow the stack: the nesting depth is checked on the text
// before parsing. Messages quote values through json_excerpt, which stays short however
// large the value (a 100 MB array is "a list of N values", not 100 MB of text).
#pragma once
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace gear::harness {

inline constexpr int kMaxJsonDepth = 64;

// "nesting deeper than 64 at byte B" when the text's arrays/objects nest deeper than
// kMaxJsonDepth (brackets inside strings do not count); nullopt otherwise
std::optional<std::string> json_depth_error(const std::string& text);

// at most about max_chars characters of the value, for error messages
std::string json_excerpt(const nlohmann::json& v, std::size_t max_chars = 80);

}  // namespace gear::harness
