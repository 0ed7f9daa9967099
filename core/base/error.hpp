#pragma once

#include <stdexcept>
#include <string>

namespace navcal::core {

/// Bad input from a user (a file, a field, a value): caught at the command boundary, printed as
/// one line, exit code 2. The message names the file, line or field and what is wrong.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace navcal::core
