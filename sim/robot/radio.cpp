#include "sim/robot/radio.hpp"

#include <algorithm>
#include <cmath>

namespace navcal::sim {

RadioLink::RadioLink(const RadioConfig& config, std::uint64_t master_seed)
    : config_(config),
      loss_(master_seed, "radio.loss"),
      corrupt_(master_seed, "radio.corrupt"),
      jitter_(master_seed, "radio.jitter") {}

void RadioLink::Send(const std::string& line, double host_time_s) {
  ++stats_.sent;
  const double byte_s = 10.0 / config_.baud;
  const double bytes = static_cast<double>(line.size() + 2);  // CR LF
  const double backlog_bytes = std::max(0.0, link_free_s_ - host_time_s) / byte_s;
  if (backlog_bytes + bytes > config_.buffer_bytes) {
    ++stats_.overflowed;
    return;
  }
  link_free_s_ = std::max(link_free_s_, host_time_s) + bytes * byte_s;
  // Draw every random number for every line, so that one source never shifts another's sequence.
  const bool lost = loss_.Bernoulli(config_.loss_probability);
  const bool corrupt = corrupt_.Bernoulli(config_.corrupt_probability);
  const double where = corrupt_.Uniform();
  const double replacement = corrupt_.Uniform();
  const double delay = config_.latency_s + std::abs(jitter_.Normal(0.0, config_.jitter_s));
  if (lost) {
    ++stats_.lost;
    return;
  }
  core::ReceivedLine received;
  received.text = line;
  if (corrupt && !line.empty()) {
    const auto index = std::min(line.size() - 1, static_cast<std::size_t>(where * static_cast<double>(line.size())));
    // One of the other 94 printable characters (0x20..0x7E without the original).
    int c = 0x20 + static_cast<int>(replacement * 94.0);
    if (c >= static_cast<unsigned char>(line[index])) ++c;
    received.text[index] = static_cast<char>(std::min(c, 0x7E));
    if (received.text != line) ++stats_.corrupted;
  }
  last_arrival_s_ = std::max(last_arrival_s_, link_free_s_ + delay);
  received.host_time_s = last_arrival_s_;
  ++stats_.delivered;
  in_flight_.push_back(std::move(received));
}

std::vector<core::ReceivedLine> RadioLink::TakeArrived(double host_time_s) {
  std::vector<core::ReceivedLine> out;
  while (!in_flight_.empty() && in_flight_.front().host_time_s <= host_time_s) {
    out.push_back(std::move(in_flight_.front()));
    in_flight_.pop_front();
  }
  return out;
}

}  // namespace navcal::sim
