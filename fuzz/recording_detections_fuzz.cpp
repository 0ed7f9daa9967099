// Fuzz target: a recording's detections.csv and track_events.csv (core/io/recording.hpp
// ParseRecordingDetections, core/io/track_csv.hpp ParseTrackEvents) over a fixed frames.csv of
// 20 frames at 25 Hz. The input is the detections text, a line "%%", then the events text. Accepted
// markers (and a two-LED marker's other LED) and events are finite, in range and at their frame's
// time, and the exact writer's text of them reads back to the same numbers.
#include <cmath>
#include <optional>

#include "core/base/input_limits.hpp"
#include "core/io/recording.hpp"
#include "core/io/track_csv.hpp"
#include "fuzz/fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  constexpr int kFrames = 20;
  std::vector<core::FrameTiming> frames(kFrames);
  for (int k = 0; k < kFrames; ++k) frames[k] = {k, 0.04 * k + 0.005, 0.008, std::nullopt};
  const std::string text = fuzz::Text(data, size);
  const std::size_t split = text.find("\n%%\n");
  const std::string detections = split == std::string::npos ? text : text.substr(0, split + 1);
  const std::string events =
      split == std::string::npos ? std::string(core::kTrackEventsCsvHeader) + "\n" : text.substr(split + 4);
  fuzz::ParseOrRefuse([&] {
    const auto tracked =
        core::ParseRecordingDetections(frames, detections, "detections.csv", events, "track_events.csv");
    fuzz::Check(tracked.size() == frames.size(), "one TrackedFrame a frame");
    std::string rows = std::string(core::kTrackCsvHeader) + "\n",
                written = std::string(core::kTrackEventsCsvHeader) + "\n";
    std::vector<double> px;
    std::vector<std::optional<double>> other_px;
    std::vector<double> event_t;
    for (std::size_t k = 0; k < tracked.size(); ++k) {
      const auto& f = tracked[k];
      fuzz::Check(f.frame == static_cast<std::int64_t>(k), "frames in frames.csv's order");
      fuzz::Check(std::abs(f.t_s - frames[k].t_s) <= 1e-6, "t_s is the frame's");
      for (const auto& m : f.tracked.markers) {
        fuzz::CheckFinite(m.led.px, "px", core::InputLimits::kPixel);
        fuzz::CheckFinite(m.led.py, "py", core::InputLimits::kPixel);
        if (m.heading_rad) fuzz::CheckFinite(*m.heading_rad, "heading_rad", 7.0);
        if (m.other_led) {
          fuzz::CheckFinite(m.other_led->px, "other_px", core::InputLimits::kPixel);
          fuzz::CheckFinite(m.other_led->py, "other_py", core::InputLimits::kPixel);
        }
        rows += core::FormatTrackRow(core::MakeTrackRow(f.frame, f.t_s, m), core::TrackCsvPrecision::kExact);
        px.push_back(m.led.px);
        other_px.push_back(m.other_led ? std::optional<double>(m.other_led->px) : std::nullopt);
      }
      for (const auto& e : f.tracked.events) {
        fuzz::Check(e.frame == f.frame, "an event at its frame");
        fuzz::CheckFinite(e.px, "event px", core::InputLimits::kPixel);
        fuzz::CheckFinite(e.py, "event py", core::InputLimits::kPixel);
        written += core::FormatTrackEvent(e);
        event_t.push_back(e.t_s);
      }
    }
    const auto again = core::ParseTrackCsv(rows, "written.csv");
    fuzz::Check(again.size() == px.size(), "detections write/read round trip");
    for (std::size_t i = 0; i < again.size(); ++i) {
      fuzz::Check(again[i].px == px[i], "px read back exactly");
      fuzz::Check(again[i].other_px == other_px[i], "other_px read back exactly");
    }
    const auto events_again = core::ParseTrackEvents(written, "written_events.csv");
    fuzz::Check(events_again.size() == event_t.size(), "events write/read round trip");
    for (std::size_t i = 0; i < events_again.size(); ++i)
      fuzz::Check(events_again[i].t_s == event_t[i], "event t_s read back exactly");
  });
  return 0;
}
