#pragma once
// JSON documents as text, whatever bytes their strings hold.
#include <nlohmann/json.hpp>
#include <string>

namespace unfold {

/// j serialized (indent < 0: one line, else pretty-printed with that many spaces). Strings that
/// are not valid UTF-8 (Linux file names are bytes) get U+FFFD for each bad byte instead of
/// nlohmann's type_error 316, which turned a report on such a file into an internal error.
inline std::string json_text(const nlohmann::json& j, int indent = -1) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace unfold
