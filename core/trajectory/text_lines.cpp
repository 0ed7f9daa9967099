#include "core/trajectory/text_lines.hpp"

#include <sstream>

#include "core/base/csv.hpp"

namespace navcal::core {

void ForEachDataLine(const std::string& text, const std::string& source,
                     const std::function<void(const std::string&)>& on_comment,
                     const std::function<void(std::size_t, const std::vector<double>&)>& on_data) {
  if (text.find('\0') != std::string::npos) throw InputError(source + ": not a text file (binary data)");
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  std::vector<double> values;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    const auto last = line.find_last_not_of(" \t\r");
    line.erase(last == std::string::npos ? 0 : last + 1);
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    if (line[first] == '#') {
      on_comment(line.substr(first));
      continue;
    }
    std::istringstream fields(line);
    std::string token;
    values.clear();
    while (fields >> token) {
      const auto d = ParseFiniteDouble(token);
      if (!d) throw InputError(source + ":" + std::to_string(number) + ": '" + token + "' is not a finite number");
      values.push_back(*d);
    }
    on_data(number, values);
  }
}

}  // namespace navcal::core
