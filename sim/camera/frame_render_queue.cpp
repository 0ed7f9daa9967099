#include "sim/camera/frame_render_queue.hpp"

#include <algorithm>
#include <stdexcept>

namespace navcal::sim {

FrameRenderQueue::FrameRenderQueue(const SimulatedCamera& camera, int threads) : camera_(camera) {
  if (threads < 1) throw std::invalid_argument("FrameRenderQueue: threads must be >= 1");
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { Work(); });
}

FrameRenderQueue::~FrameRenderQueue() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  work_.notify_all();
  for (auto& t : threads_) t.join();
}

int FrameRenderQueue::DefaultThreads() {
  return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
}

void FrameRenderQueue::Submit(std::int64_t frame_key, double t_start_s, PoseAt pose_at) {
  auto job = std::make_shared<Job>();
  job->key = frame_key;
  job->t_start_s = t_start_s;
  job->pose_at = std::move(pose_at);
  {
    std::lock_guard lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  work_.notify_one();
}

cv::Mat FrameRenderQueue::Take() {
  std::unique_lock lock(mutex_);
  if (jobs_.empty()) throw std::logic_error("FrameRenderQueue::Take: nothing submitted");
  const std::shared_ptr<Job> job = jobs_.front();
  finished_.wait(lock, [&job] { return job->done; });
  jobs_.pop_front();
  if (job->error) std::rethrow_exception(job->error);
  return job->image;
}

std::size_t FrameRenderQueue::pending() const {
  std::lock_guard lock(mutex_);
  return jobs_.size();
}

void FrameRenderQueue::Work() {
  RenderBuffers buffers;  // this thread's own
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock lock(mutex_);
      work_.wait(lock, [this, &job] {
        if (stopping_) return true;  // frames not started are dropped
        const auto next = std::find_if(jobs_.begin(), jobs_.end(), [](const auto& j) { return !j->started; });
        if (next != jobs_.end()) job = *next;
        return job || stopping_;
      });
      if (stopping_) return;
      job->started = true;
    }
    try {
      job->image = camera_.Render(job->key, job->t_start_s, job->pose_at, buffers);
    } catch (...) {
      job->error = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      job->done = true;
    }
    finished_.notify_all();
  }
}

}  // namespace navcal::sim
