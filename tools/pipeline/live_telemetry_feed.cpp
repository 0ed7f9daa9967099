#include "tools/pipeline/live_telemetry_feed.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "tools/io/telemetry_sources.hpp"

namespace navcal::tools {

double Microseconds(double t_s) { return std::round(t_s * 1e6) / 1e6; }

namespace {

/// A telemetry.log: either on the recording's clock (frames from frames.csv: lines come out when
/// the frame time passes their recorded host time), or on the host clock (--realtime, camera):
/// lines come out on a schedule that starts with the first frame and are stamped with it.
class FileFeed final : public TelemetryFeed {
 public:
  FileFeed(const std::string& uri, bool host_clock) : host_clock_(host_clock) {
    source_ = OpenTelemetrySource(uri, TelemetrySourceConfig{});  // full speed: we pace it
    Fetch();
  }
  void Start(double first_frame_t_s, std::optional<double> recorded_first_frame_t_s) override {
    if (!host_clock_) return;
    host0_ = first_frame_t_s;
    recorded0_ = recorded_first_frame_t_s ? *recorded_first_frame_t_s : (next_ ? next_->host_time_s : 0.0);
  }
  void Poll(double now_s, std::vector<core::ReceivedLine>& out) override {
    while (next_) {
      const double t = host_clock_ ? host0_ + (next_->host_time_s - recorded0_) : next_->host_time_s;
      if (t > now_s) break;
      next_->host_time_s = Microseconds(t);
      out.push_back(std::move(*next_));
      Fetch();
    }
  }
  void Rest(std::vector<core::ReceivedLine>& out) override { Poll(std::numeric_limits<double>::infinity(), out); }
  bool live() const override { return false; }

 private:
  void Fetch() {
    next_.reset();
    while (!source_->finished()) {
      if ((next_ = source_->Next(std::chrono::milliseconds(0)))) return;
    }
  }
  std::unique_ptr<core::TelemetrySource> source_;
  std::optional<core::ReceivedLine> next_;
  bool host_clock_;
  double host0_ = 0.0;
  double recorded0_ = 0.0;
};

/// A serial port or UDP socket read on its own thread; lines wait in a queue for the loop.
class LinkFeed final : public TelemetryFeed {
 public:
  explicit LinkFeed(const std::string& uri) {
    TelemetrySourceConfig config;
    config.host_clock = [] { return SteadyClockSeconds(); };
    source_ = OpenTelemetrySource(uri, config);
    reader_ = std::thread([this] { Read(); });
  }
  ~LinkFeed() override {
    quit_ = true;
    if (reader_.joinable()) reader_.join();
  }
  LinkFeed(const LinkFeed&) = delete;
  LinkFeed& operator=(const LinkFeed&) = delete;

  void Poll(double /*now_s*/, std::vector<core::ReceivedLine>& out) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!error_.empty()) throw std::runtime_error("telemetry " + source_->Describe() + ": " + error_);
    for (auto& line : queue_) {
      line.host_time_s = Microseconds(line.host_time_s);
      out.push_back(std::move(line));
    }
    queue_.clear();
  }
  bool live() const override { return true; }

 private:
  void Read() {
    try {
      while (!quit_) {
        auto line = source_->Next(std::chrono::milliseconds(100));
        if (!line) continue;
        const std::lock_guard<std::mutex> lock(mutex_);
        queue_.push_back(std::move(*line));
      }
    } catch (const std::exception& e) {
      const std::lock_guard<std::mutex> lock(mutex_);
      error_ = e.what();
    }
  }
  std::unique_ptr<core::TelemetrySource> source_;
  std::thread reader_;
  std::atomic<bool> quit_{false};
  std::mutex mutex_;
  std::deque<core::ReceivedLine> queue_;
  std::string error_;
};

}  // namespace

std::unique_ptr<TelemetryFeed> OpenTelemetryFeed(const std::string& uri, bool is_file, bool host_clock) {
  if (is_file) return std::make_unique<FileFeed>(uri, host_clock);
  return std::make_unique<LinkFeed>(uri);
}

namespace {

// Several feeds as one (one link per robot): each poll's lines of every feed, in arrival order.
class MergedFeed : public TelemetryFeed {
 public:
  explicit MergedFeed(std::vector<std::unique_ptr<TelemetryFeed>> feeds) : feeds_(std::move(feeds)) {}
  void Poll(double now_s, std::vector<core::ReceivedLine>& out) override {
    const std::size_t first = out.size();
    for (auto& f : feeds_) f->Poll(now_s, out);
    Order(out, first);
  }
  void Start(double first_frame_t_s, std::optional<double> recorded_first_frame_t_s) override {
    for (auto& f : feeds_) f->Start(first_frame_t_s, recorded_first_frame_t_s);
  }
  void Rest(std::vector<core::ReceivedLine>& out) override {
    const std::size_t first = out.size();
    for (auto& f : feeds_) f->Rest(out);
    Order(out, first);
  }
  bool live() const override {
    return std::any_of(feeds_.begin(), feeds_.end(), [](const auto& f) { return f->live(); });
  }

 private:
  static void Order(std::vector<core::ReceivedLine>& out, std::size_t first) {
    std::stable_sort(
        out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
        [](const core::ReceivedLine& a, const core::ReceivedLine& b) { return a.host_time_s < b.host_time_s; });
  }
  std::vector<std::unique_ptr<TelemetryFeed>> feeds_;
};

}  // namespace

std::unique_ptr<TelemetryFeed> MergeTelemetryFeeds(std::vector<std::unique_ptr<TelemetryFeed>> feeds) {
  if (feeds.size() == 1) return std::move(feeds.front());
  return std::make_unique<MergedFeed>(std::move(feeds));
}

}  // namespace navcal::tools
