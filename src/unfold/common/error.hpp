#pragma once
// The one exception type of the library. Its message is what the CLI prints after
// "unfold: error: ", so it reads "FILE: what is wrong" whenever a file is involved.
#include <stdexcept>
#include <string>

namespace unfold {

/// Thrown for every bad input or failed stage. what() is one line, no trailing period.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  /// "CONTEXT: message", the context usually being a file path.
  Error(const std::string& context, const std::string& message)
      : std::runtime_error(context.empty() ? message : context + ": " + message) {}
};

}  // namespace unfold
