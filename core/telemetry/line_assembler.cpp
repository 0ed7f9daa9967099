#include "core/telemetry/line_assembler.hpp"

namespace navcal::core {

LineAssembler::LineAssembler(std::size_t max_length) : max_length_(max_length) {
  // One byte beyond the bound marks an oversized line; one more leaves room for a trailing CR.
  pending_.reserve(max_length_ + 2);
}

void LineAssembler::Feed(std::string_view bytes, std::vector<AssembledLine>& out) {
  while (!bytes.empty()) {
    const std::size_t end = bytes.find('\n');
    const std::string_view chunk = bytes.substr(0, end);
    if (!overflowed_) {
      // Keep at most max_length + 2 bytes: the line, a CR, and one byte that proves an overflow.
      const std::size_t room = max_length_ + 2 - pending_.size();
      if (chunk.size() > room) {
        pending_.append(chunk.substr(0, room));
        overflowed_ = true;
      } else {
        pending_.append(chunk);
      }
    }
    if (end == std::string_view::npos) return;
    if (auto line = Take()) out.push_back(std::move(*line));
    bytes.remove_prefix(end + 1);
  }
}

std::optional<AssembledLine> LineAssembler::Finish() { return Take(); }

void LineAssembler::Reset() {
  pending_.clear();
  overflowed_ = false;
}

std::optional<AssembledLine> LineAssembler::Take() {
  AssembledLine line;
  line.text.swap(pending_);
  bool oversized = overflowed_;
  Reset();
  if (!oversized && !line.text.empty() && line.text.back() == '\r') line.text.pop_back();
  if (!oversized && line.text.size() > max_length_) oversized = true;
  if (oversized) {
    line.text.resize(max_length_ + 1);
    char& last = line.text.back();
    if (last == '\r' || last == '\n') last = '?';
    line.oversized = true;
  }
  pending_.reserve(max_length_ + 2);
  if (line.text.empty()) return std::nullopt;
  return line;
}

}  // namespace navcal::core
