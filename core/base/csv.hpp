#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace navcal::core {

/// How a CSV text ends.
enum class CsvTail {
  kWhole,        ///< the last line counts even without a line end
  kDropUnended,  ///< a last line without its line end was cut by a kill and is dropped
};

/// A CSV file read whole: header names and rows of trimmed string fields. The one CSV reader of
/// navcal, with one policy: CRLF line ends, a UTF-8 byte-order mark and spaces around fields are
/// accepted; blank lines are skipped. Every error is an InputError naming the file and the
/// 1-based line.
class CsvTable {
 public:
  /// Reads `path`; throws InputError if it is missing, empty, binary or ragged.
  static CsvTable Read(const std::string& path, CsvTail tail = CsvTail::kWhole);
  /// Parses CSV text; `source` names it in messages.
  static CsvTable Parse(const std::string& text, const std::string& source, CsvTail tail = CsvTail::kWhole);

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
  /// A finite number in [min, max]; throws InputError "FILE:LINE: column 'name': 1e+308 is out of
  /// range [min, max]" beyond it.
  double Number(std::size_t row, std::size_t column, double min, double max) const;
  /// A whole number in [min, max] (frame indices, pixel counts); |min|, |max| <= 2^53.
  std::int64_t Integer(std::size_t row, std::size_t column, std::int64_t min, std::int64_t max) const;

 private:
  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::size_t> lines_;
};

/// Parses a finite double from the whole of `text` (no trailing garbage, no NaN or inf).
std::optional<double> ParseFiniteDouble(const std::string& text);

/// The text without a leading UTF-8 byte-order mark (the one BOM policy of every text reader).
std::string_view StripBom(std::string_view text);

/// Reads a whole file; throws InputError "PATH: cannot open file".
std::string ReadTextFile(const std::string& path);

/// Quotes a CSV field when it needs it.
std::string CsvEscape(const std::string& field);

}  // namespace navcal::core
