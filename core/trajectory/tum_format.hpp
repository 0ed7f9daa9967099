#pragma once

#include <string>

#include "core/trajectory/pose_track.hpp"

namespace navcal::core {

/// The comment navcal writes into a TUM file whose orientations are placeholders: TUM has no way
/// to say "no heading", so the identity quaternions it must carry are marked as such.
inline constexpr const char* kTumNoHeadingComment = "# navcal: no heading (identity quaternions are placeholders)";

/// Parses TUM text `t x y z qx qy qz qw` (seconds, metres; whitespace separated; '#' comments;
/// CRLF and a UTF-8 byte-order mark accepted). Throws InputError naming `source` and the line.
PoseTrack ParseTum(const std::string& text, const std::string& source);
/// TUM text, 9 decimals; a track without orientation gets kTumNoHeadingComment.
std::string FormatTum(const PoseTrack& track);

}  // namespace navcal::core
