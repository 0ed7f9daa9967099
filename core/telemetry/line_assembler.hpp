#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace navcal::core {

/// One line cut from a byte stream, without its line end.
struct AssembledLine {
  std::string text;        ///< the line; for an oversized line only its first max_length + 1 bytes
  bool oversized = false;  ///< the line was longer than the assembler's bound and was discarded
};

/// Cuts a byte stream (serial port, datagram, file) into lines at '\n', dropping one trailing '\r'.
/// Memory stays bounded: a line longer than `max_length` bytes is discarded up to its line end and
/// reported once as oversized, with a text of max_length + 1 bytes that never ends in CR or LF (so
/// that a line parser refuses it for its length, too). Empty lines are skipped. Never throws except
/// std::bad_alloc.
class LineAssembler {
 public:
  /// `max_length`: the longest accepted line without its line end, bytes (typically 200).
  explicit LineAssembler(std::size_t max_length);

  /// Appends bytes and the lines they complete to `out`.
  void Feed(std::string_view bytes, std::vector<AssembledLine>& out);
  /// The pending unterminated line (end of file, end of datagram), if any; resets the assembler.
  std::optional<AssembledLine> Finish();
  /// Forgets a pending partial line (e.g. after the device was lost).
  void Reset();

  std::size_t max_length() const { return max_length_; }

 private:
  std::optional<AssembledLine> Take();

  std::size_t max_length_;
  std::string pending_;
  bool overflowed_ = false;
};

}  // namespace navcal::core
