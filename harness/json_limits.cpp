// JSON input limits (harness/json_limits.h).
#include "harness/json_limits.h"

namespace gear::harness {

std::optional<std::string> json_depth_error(const std::string& text) {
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
  return std::nullopt;
}

std::string json_excerpt(const nlohmann::json& v, std::size_t max_chars) {
  // a large container is described, not dumped (its dump could be any size)
  if (v.is_array() && v.size() > 16) return "a list of " + std::to_string(v.size()) + " values";
  if (v.is_object() && v.size() > 16) return "an object of " + std::to_string(v.size()) + " keys";
  std::string s = v.dump();
  if (s.size() > max_chars) s = s.substr(0, max_chars) + "...";
  return s;
}

}  // namespace gear::harness
