// JSON input limits (harness/json_limits.h).
#include "harness/json_limits.h"

#include <set>
#include <vector>

namespace gear::harness {

namespace {

// the first key an object repeats, with the dotted path of that object
std::optional<std::string> duplicate_key(const std::string& text) {
  using nlohmann::json;
  struct Level {
    bool object;
    std::set<std::string> keys;
    std::string path;  // "a.b[]" style
  };
  std::vector<Level> open;
  std::string key;  // the last key read: names the value that follows it
  std::optional<std::string> found;
  json::parser_callback_t cb = [&](int, json::parse_event_t ev, json& parsed) {
    if (found) return false;
    switch (ev) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: {
        std::string path;
        if (!open.empty())
          path = open.back().object ? (open.back().path.empty() ? key : open.back().path + "." + key)
                                    : open.back().path + "[]";
        open.push_back({ev == json::parse_event_t::object_start, {}, path});
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!open.empty()) open.pop_back();
        break;
      case json::parse_event_t::key:
        key = parsed.get<std::string>();
        if (!open.empty() && !open.back().keys.insert(key).second) {
          found = "duplicate key '" + key + "'";
          if (!open.back().path.empty()) *found += " (in '" + open.back().path + "')";
        }
        break;
      default: break;
    }
    // keep nothing: only the keys matter here, the caller parses the values
    return ev == json::parse_event_t::key || ev == json::parse_event_t::object_start ||
           ev == json::parse_event_t::array_start;
  };
  // the value is not wanted (the callback keeps nothing); GCC warns on a (void) cast of a
  // warn_unused_result result, not on a named unused one
  [[maybe_unused]] const json ignored = json::parse(text, cb, /*allow_exceptions=*/false);
  return found;
}

}  // namespace

std::optional<std::string> json_input_error(const std::string& text) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        return "nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels at byte " + std::to_string(i);
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return duplicate_key(text);  // recursion is safe now: depth ≤ kMaxJsonDepth
}

std::string json_excerpt(const nlohmann::json& v, std::size_t max_chars) {
  // a large container is described, not dumped (its dump could be any size)
  if (v.is_array() && v.size() > 16) return "a list of " + std::to_string(v.size()) + " values";
  if (v.is_object() && v.size() > 16) return "an object of " + std::to_string(v.size()) + " keys";
  std::string s = v.dump();
  if (s.size() > max_chars) s = s.substr(0, max_chars) + "...";
  return s;
}

bool json_text_says(const std::string& text, const std::string& key, const std::string& value) {
  // (nesting checked first: 200 KB of '[' would overflow the parser's stack)
  if (json_input_error(text)) return false;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains(key) && j[key] == value;
}

}  // namespace gear::harness
