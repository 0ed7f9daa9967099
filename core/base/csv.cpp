#include "core/base/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/base/error.hpp"

namespace navcal::core {
namespace {

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

// Splits one line on commas, honouring double quotes ("a,b" and "" inside quotes).
std::vector<std::string> SplitLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string current;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        current += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        current += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(Trim(current));
      current.clear();
    } else {
      current += c;
    }
  }
  fields.push_back(Trim(current));
  return fields;
}

bool LooksBinary(std::string_view text) {
  std::size_t bad = 0;
  for (unsigned char c : text) {
    if (c == 0) return true;
    if (c < 0x20 && c != '\n' && c != '\r' && c != '\t') ++bad;
  }
  return bad > 0;
}

// A limit as a message shows it, exactly up to 10 digits: "1000000", "2147483647", "1e+12", "0.5".
std::string FormatNumber(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

}  // namespace

std::optional<double> ParseFiniteDouble(const std::string& text) {
  const std::string t = Trim(text);
  if (t.empty()) return std::nullopt;
  double value = 0.0;
  const char* first = t.data();
  if (*first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, t.data() + t.size(), value);
  if (ec != std::errc() || ptr != t.data() + t.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string CsvEscape(const std::string& field) {
  if (field.find_first_of(",\"\n") == std::string::npos) return field;
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string_view StripBom(std::string_view text) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  return text;
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

CsvTable CsvTable::Read(const std::string& path, CsvTail tail) { return Parse(ReadTextFile(path), path, tail); }

CsvTable CsvTable::Parse(const std::string& raw, const std::string& source, CsvTail tail) {
  CsvTable table;
  table.source_ = source;
  std::string_view text = StripBom(raw);
  if (tail == CsvTail::kDropUnended) text = text.substr(0, text.rfind('\n') + 1);  // npos + 1 == 0
  if (LooksBinary(text)) throw InputError(source + ": not a CSV text file (binary data)");
  std::istringstream in{std::string(text)};
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (Trim(line).empty()) continue;
    auto fields = SplitLine(line);
    if (table.header_.empty()) {
      for (const auto& name : fields) {
        if (name.empty())
          throw InputError(source + ":" + std::to_string(line_number) + ": empty column name in header");
      }
      table.header_ = std::move(fields);
      continue;
    }
    if (fields.size() != table.header_.size()) {
      throw InputError(source + ":" + std::to_string(line_number) + ": " + std::to_string(fields.size()) +
                       " fields, the header has " + std::to_string(table.header_.size()));
    }
    table.rows_.push_back(std::move(fields));
    table.lines_.push_back(line_number);
  }
  if (table.header_.empty()) throw InputError(source + ": empty file (no header)");
  return table;
}

std::optional<std::size_t> CsvTable::FindColumn(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return i;
  }
  return std::nullopt;
}

std::size_t CsvTable::RequireColumn(const std::string& name) const {
  if (auto index = FindColumn(name)) return *index;
  throw InputError(source_ + ": missing column '" + name + "'");
}

double CsvTable::Number(std::size_t row, std::size_t column) const {
  if (auto value = ParseFiniteDouble(rows_[row][column])) return *value;
  throw InputError(source_ + ":" + std::to_string(lines_[row]) + ": column '" + header_[column] + "': '" +
                   rows_[row][column] + "' is not a finite number");
}

double CsvTable::Number(std::size_t row, std::size_t column, double min, double max) const {
  const double value = Number(row, column);
  if (value < min || value > max) {
    throw InputError(source_ + ":" + std::to_string(lines_[row]) + ": column '" + header_[column] + "': " +
                     rows_[row][column] + " is out of range [" + FormatNumber(min) + ", " + FormatNumber(max) + "]");
  }
  return value;
}

std::int64_t CsvTable::Integer(std::size_t row, std::size_t column, std::int64_t min, std::int64_t max) const {
  const double value = Number(row, column, static_cast<double>(min), static_cast<double>(max));
  if (value != std::floor(value)) {
    throw InputError(source_ + ":" + std::to_string(lines_[row]) + ": column '" + header_[column] +
                     "': " + rows_[row][column] + " is not a whole number");
  }
  return static_cast<std::int64_t>(value);
}

}  // namespace navcal::core
