#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace navcal::core {

/// A CSV file read whole: header names and rows of trimmed string fields.
/// Accepts CRLF line ends, a UTF-8 byte-order mark and spaces around fields; blank lines are
/// skipped. Every error is an InputError naming the file and the 1-based line.
class CsvTable {
 public:
  /// Reads `path`; throws InputError if it is missing, empty, binary or ragged.
  static CsvTable Read(const std::string& path);
  /// Parses CSV text; `source` names it in messages.
  static CsvTable Parse(const std::string& text, const std::string& source);

  const std::vector<std::string>& header() const { return header_; }
  std::size_t rows() const { return rows_.size(); }
  const std::string& source() const { return source_; }

  /// Index of a column, or nullopt.
  std::optional<std::size_t> FindColumn(const std::string& name) const;
  /// Index of a column; throws InputError "FILE: missing column 'name'".
  std::size_t RequireColumn(const std::string& name) const;

  const std::string& Field(std::size_t row, std::size_t column) const { return rows_[row][column]; }
  const std::vector<std::string>& Row(std::size_t row) const { return rows_[row]; }
  /// The 1-based line number of a data row in the file (for messages).
  std::size_t LineOf(std::size_t row) const { return lines_[row]; }
  /// A finite number; throws InputError "FILE:LINE: column 'name': 'abc' is not a finite number".
  double Number(std::size_t row, std::size_t column) const;

 private:
  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::size_t> lines_;
};

/// Parses a finite double from the whole of `text` (no trailing garbage, no NaN or inf).
std::optional<double> ParseFiniteDouble(const std::string& text);

/// Quotes a CSV field when it needs it.
std::string CsvEscape(const std::string& field);

}  // namespace navcal::core
