#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "core/base/error.hpp"

namespace navcal::core {

/// Calls `on_data` with the 1-based line number and the numbers of every non-blank, non-comment
/// line of whitespace-separated text (CRLF and a UTF-8 byte-order mark accepted), and `on_comment`
/// with every '#' line (trailing spaces trimmed). A field that is not a finite number throws
/// InputError "SOURCE:LINE: 'x' is not a finite number"; binary data throws too.
void ForEachDataLine(const std::string& text, const std::string& source,
                     const std::function<void(const std::string&)>& on_comment,
                     const std::function<void(std::size_t, const std::vector<double>&)>& on_data);

}  // namespace navcal::core
