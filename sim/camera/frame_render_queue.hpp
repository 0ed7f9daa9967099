#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "sim/camera/camera.hpp"

namespace navcal::sim {

/// Renders a camera's frames on worker threads while the caller goes on (physics, detection,
/// recording), and hands them back in the order they were asked for. A frame's image depends on
/// the camera, its key and its poses only (SimulatedCamera::Render), so the frames are the same
/// bit for bit whatever the number of threads.
class FrameRenderQueue {
 public:
  /// `camera` is only read, and must outlive the queue. `threads` >= 1 worker threads.
  FrameRenderQueue(const SimulatedCamera& camera, int threads);
  ~FrameRenderQueue();
  FrameRenderQueue(const FrameRenderQueue&) = delete;
  FrameRenderQueue& operator=(const FrameRenderQueue&) = delete;

  /// Queues the frame with noise key `frame_key` whose exposure starts at `t_start_s`.
  /// `pose_at` is called on a worker thread: it must own what it reads (capture by value).
  void Submit(std::int64_t frame_key, double t_start_s, PoseAt pose_at);
  /// The oldest frame submitted and not yet taken, once it is rendered. Rethrows what its
  /// rendering threw. Precondition: pending() > 0.
  cv::Mat Take();
  /// Frames submitted and not yet taken.
  std::size_t pending() const;

  /// Worker threads to use by default: the machine's cores (at least 1, at most 8).
  static int DefaultThreads();

 private:
  struct Job {
    std::int64_t key = 0;
    double t_start_s = 0.0;
    PoseAt pose_at;
    cv::Mat image;
    std::exception_ptr error;
    bool started = false;
    bool done = false;
  };
  void Work();

  const SimulatedCamera& camera_;
  mutable std::mutex mutex_;
  std::condition_variable work_, finished_;
  std::deque<std::shared_ptr<Job>> jobs_;  ///< in submission order; the front is taken next
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace navcal::sim
