// JSON output of the core: every file and attribute the core writes as JSON is built as an
// nlohmann::ordered_json (keys in the order they are set) and written through json_text, so that
// strings are always escaped the same way and text that is not valid UTF-8 (an instruction read
// from a damaged file) is written with U+FFFD in place of the bad bytes instead of throwing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace densereward {

using Json = nlohmann::ordered_json;

// `indent` < 0: one line; otherwise pretty-printed with that many spaces per level.
inline std::string json_text(const Json& j, int indent = -1) {
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

}  // namespace densereward
