// Limits on the JSON files gear reads (scenarios, sequences, configs, recipes, campaigns,
// baselines, the paper table). nlohmann parses, dumps and destroys values recursively, so
// a 200 KB file of '[' would overflow the stack: the nesting depth is checked on the text
// before parsing, and so are duplicate keys. Messages quote values through json_excerpt, which stays short however
// large the value (a 100 MB array is "a list of N values", not 100 MB of text).
#pragma once
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <initializer_list>
#include <optional>
#include <string>

namespace gear::harness {

inline constexpr int kMaxJsonDepth = 64;

// why the text is refused before its values are read, nullopt if it is not:
// "nesting deeper than 64 levels at byte B" when arrays/objects nest deeper than
// kMaxJsonDepth (brackets inside strings do not count), or "duplicate key 'K' (in
// 'PATH')" when an object names a key twice (nlohmann would keep the last silently).
// Text that is not valid JSON passes: the caller's parse reports it.
std::optional<std::string> json_input_error(const std::string& text);

// whether the text is a JSON object whose string `key` is `value` (how gear recognises a
// file it wrote before replacing it: a report's marker, an average's record); false for
// anything else, including text json_input_error refuses, never a throw
bool json_text_says(const std::string& text, const std::string& key, const std::string& value);

// at most about max_chars characters of the value, for error messages
std::string json_excerpt(const nlohmann::json& v, std::size_t max_chars = 80);

// the first key of object o that is not in keys (nullopt if none): strict loaders word the
// message themselves (file, key path)
inline std::optional<std::string> first_unknown_key(const nlohmann::json& o, std::initializer_list<const char*> keys) {
  for (auto it = o.begin(); it != o.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) return it.key();
  }
  return std::nullopt;
}

// The parse step of every strict loader: json_input_error's checks, then nlohmann's parse.
// Throws Error("SOURCE: not accepted: ...") or Error("SOURCE: not valid JSON: ...")
// (or "SOURCE: is a folder, not a JSON file").
template <class Error>
nlohmann::json parse_json_checked(const std::string& text, const std::string& source) {
  std::error_code ec;  // a folder reads as empty text: say what it is, not "unexpected end of input"
  if (text.empty() && std::filesystem::is_directory(source, ec)) {
    std::string what = source;
    what += ": is a folder, not a JSON file";
    throw Error(what);
  }
  if (const auto why = json_input_error(text)) throw Error(source + ": not accepted: " + *why);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": not valid JSON: " + e.what());
  }
}

}  // namespace gear::harness
