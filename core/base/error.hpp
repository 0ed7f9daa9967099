#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace navcal::core {

/// The text with every byte that a terminal would act on or garble shown as "\xHH": control
/// bytes, DEL and bytes that are not part of valid UTF-8. Printable ASCII and valid UTF-8 pass
/// unchanged, so the function is idempotent (a message wrapped twice is escaped once).
inline std::string PrintableText(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  const auto escape = [&out](unsigned char c) {
    char hex[5];
    std::snprintf(hex, sizeof hex, "\\x%02X", c);
    out += hex;
  };
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
      ++i;
      continue;
    }
    // A UTF-8 sequence: a lead byte C2..F4 and 1..3 continuation bytes 80..BF.
    const std::size_t length = c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
    bool valid = length > 0 && i + length <= text.size();
    for (std::size_t k = 1; valid && k < length; ++k) valid = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    if (valid) {
      out.append(text.substr(i, length));
      i += length;
    } else {
      escape(c);
      ++i;
    }
  }
  return out;
}

/// Bad input from a user (a file, a field, a value): caught at the command boundary, printed as
/// one line, exit code 2. The message names the file, line or field and what is wrong; bytes a
/// terminal would act on are escaped (PrintableText), so a binary file cannot garble it.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(PrintableText(message)) {}
};

}  // namespace navcal::core
