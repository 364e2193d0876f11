#include "radio/jammer.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace cosearch::radio {

int sweep_channel(int start, int step, std::int64_t hops, int channels) {
  const std::int64_t m = channels;
  const std::int64_t c = (start + step * (hops % m)) % m;
  return static_cast<int>(c < 0 ? c + m : c);
}

int random_hop_channel(int current, int channels, des::Rng& rng) {
  if (channels <= 1) return current;
  // Uniform over the other channels: draw from M-1 and skip the current one.
  const int c = static_cast<int>(rng.uniform_int(static_cast<std::uint64_t>(channels - 1)));
  return c >= current ? c + 1 : c;
}

double random_return_probability(std::int64_t hops, int channels) {
  if (channels <= 1 || hops == 0) return 1.0;
  // Two-state reduction of the uniform-other-channel chain: with q_k = P(on the start channel
  // after k hops), q_{k+1} = (1 - q_k) / (M - 1), q_0 = 1; its solution is
  // q_k = 1/M + (1 - 1/M) (-1/(M-1))^k.
  const double m = channels;
  return 1.0 / m + (1.0 - 1.0 / m) * std::pow(-1.0 / (m - 1.0), static_cast<double>(hops));
}

int random_channel_after(int current, int channels, std::int64_t hops, des::Rng& rng) {
  if (hops <= 0 || channels <= 1) return current;
  if (hops == 1) return random_hop_channel(current, channels, rng);
  // By symmetry every other channel is equally likely after k hops, so one Bernoulli draw for
  // "back where it started" and, if not, one uniform draw among the others is the exact law.
  if (rng.bernoulli(random_return_probability(hops, channels))) return current;
  return random_hop_channel(current, channels, rng);
}

ChannelUsage::ChannelUsage(int channels, std::size_t uav_count, int window_slots)
    : channels_{channels},
      uav_count_{uav_count},
      window_{std::max(1, window_slots)},
      counts_(static_cast<std::size_t>(channels), 0),
      ring_(static_cast<std::size_t>(window_) * uav_count, -1) {}

void ChannelUsage::add_slot(std::span<const int> uav_channels) {
  COSEARCH_ASSERT(uav_channels.size() == uav_count_, "one channel per UAV");
  int* row = ring_.data() + static_cast<std::size_t>(head_) * uav_count_;
  if (filled_ == window_) {
    for (std::size_t i = 0; i < uav_count_; ++i) {
      if (row[i] >= 0) --counts_[static_cast<std::size_t>(row[i])];
    }
  } else {
    ++filled_;
  }
  for (std::size_t i = 0; i < uav_count_; ++i) {
    row[i] = uav_channels[i];
    if (row[i] >= 0) ++counts_[static_cast<std::size_t>(row[i])];
  }
  head_ = (head_ + 1) % window_;
}

void ChannelUsage::clear() {
  std::fill(counts_.begin(), counts_.end(), 0);
  std::fill(ring_.begin(), ring_.end(), -1);
  filled_ = 0;
  head_ = 0;
}

int ChannelUsage::most_used(int rank, int fallback) const {
  // Selection by repeated arg-max over (count desc, channel asc): O(M (rank + 1)), no memory.
  int prev_count = -1, prev_channel = -1;
  int best = -1;
  for (int r = 0; r <= rank; ++r) {
    best = -1;
    int best_count = -1;
    for (int m = 0; m < channels_; ++m) {
      const int c = counts_[static_cast<std::size_t>(m)];
      // Only entries strictly after the previous pick in the (count desc, channel asc) order.
      const bool after = prev_count < 0 || c < prev_count || (c == prev_count && m > prev_channel);
      if (after && c > best_count) {
        best_count = c;
        best = m;
      }
    }
    if (best < 0) return fallback;
    prev_count = best_count;
    prev_channel = best;
  }
  return prev_count > 0 ? best : fallback;
}

JammerBank::JammerBank(des::Kernel& kernel, const RadioConfig& cfg, std::size_t uav_count,
                       const des::SeedTree& seeds)
    : kernel_{kernel},
      pattern_{cfg.jammer.pattern},
      channels_{cfg.channels},
      step_{cfg.jammer.direction == SweepDirection::kUp ? 1 : -1},
      dwell_{jammer_dwell(cfg)},
      offset_{jammer_hop_offset(cfg)},
      usage_{cfg.channels, uav_count, cfg.jammer.reactive_window_slots} {
  const auto n = static_cast<std::size_t>(std::max(0, cfg.jammer.count));
  start_.assign(n, 0);
  channel_.assign(n, 0);
  next_random_.assign(n, 0);
  next_hop_.assign(n, des::Time::max());
  hops_.assign(n, 0);
  suspended_.assign(n, 0);
  rng_.reserve(n);
  hoppers_.reserve(n);  // never grows: the clocks keep pointers into it
  clocks_.reserve(n);
  for (std::size_t j = 0; j < n; ++j) {
    rng_.push_back(seeds.stream("radio.jammer", j));
    hoppers_.push_back(Hopper{this, j});
    clocks_.push_back(std::make_unique<des::PeriodicClock>(
        kernel_, [](void* c, std::uint64_t tick) { static_cast<Hopper*>(c)->on_tick(tick); },
        &hoppers_.back(), fmt::format("radio.jammer/{}", j), kJammerHopPriority));
  }
}

JammerBank::~JammerBank() { stop(); }

void JammerBank::restart(des::Time epoch, std::span<const int> start_channels) {
  COSEARCH_ASSERT(start_channels.size() == channel_.size(), "one start channel per jammer");
  epoch_ = epoch;
  usage_.clear();
  const des::Time now = kernel_.now();
  for (std::size_t j = 0; j < channel_.size(); ++j) {
    start_[j] = start_channels[j];
    // First hop index k >= 1 with epoch + offset + k dwell >= now.
    std::int64_t k = 1;
    const des::Time first = epoch + offset_ + dwell_;
    if (first < now) k = 1 + (now - first + dwell_ - des::Time::from_ns(1)) / dwell_;
    hops_[j] = k - 1;
    channel_[j] = pattern_ == JammerPattern::kSweep
                      ? sweep_channel(start_[j], step_, hops_[j], channels_)
                      : start_[j];
    if (pattern_ == JammerPattern::kRandom) {
      next_random_[j] = random_hop_channel(channel_[j], channels_, rng_[j]);
    }
    next_hop_[j] = epoch + offset_ + dwell_ * k;
    suspended_[j] = 0;
    clocks_[j]->start(next_hop_[j], dwell_, static_cast<std::uint64_t>(k));
  }
}

void JammerBank::stop() {
  for (auto& c : clocks_) c->stop();
  std::fill(next_hop_.begin(), next_hop_.end(), des::Time::max());
  std::fill(suspended_.begin(), suspended_.end(), 0);
}

void JammerBank::suspend() {
  for (std::size_t j = 0; j < clocks_.size(); ++j) {
    if (next_hop_[j] == des::Time::max()) continue;  // stopped, not running
    clocks_[j]->stop();
    suspended_[j] = 1;
  }
}

void JammerBank::resume(des::Time t) {
  for (std::size_t j = 0; j < channel_.size(); ++j) {
    if (!suspended_[j]) continue;
    suspended_[j] = 0;
    // Jammer j's hop k falls at epoch + offset + k dwell, and next_hop_ is hop hops_ + 1.
    // Hops hops_ + 1 .. last (all at or before t) are due.
    std::int64_t due = 0;
    if (next_hop_[j] <= t) due = 1 + (t - next_hop_[j]) / dwell_;
    if (due > 0) {
      const std::int64_t last = hops_[j] + due;
      switch (pattern_) {
        case JammerPattern::kSweep:
          channel_[j] = sweep_channel(start_[j], step_, last, channels_);
          break;
        case JammerPattern::kRandom:
          // The first due hop goes to the channel drawn ahead; the other due - 1 in one draw.
          channel_[j] = random_channel_after(next_random_[j], channels_, due - 1, rng_[j]);
          next_random_[j] = random_hop_channel(channel_[j], channels_, rng_[j]);
          break;
        case JammerPattern::kReactive:
          channel_[j] = reactive_choice(j);
          break;
      }
      hops_[j] = last;
      next_hop_[j] = next_hop_[j] + dwell_ * due;
    }
    clocks_[j]->start(next_hop_[j], dwell_, static_cast<std::uint64_t>(hops_[j] + 1));
  }
}

int JammerBank::reactive_choice(std::size_t j) const {
  // Jammer j takes the j-th most used channel, so several reactive jammers cover the top ones.
  return usage_.most_used(static_cast<int>(j % static_cast<std::size_t>(channels_)), channel_[j]);
}

int JammerBank::channel_after_hop(std::size_t j, std::int64_t hop_index, int current) const {
  switch (pattern_) {
    case JammerPattern::kSweep:
      return sweep_channel(start_[j], step_, hop_index, channels_);
    case JammerPattern::kRandom:
      return hop_index == hops_[j] + 1 ? next_random_[j] : current;
    case JammerPattern::kReactive:
      return reactive_choice(j);
  }
  return current;
}

void JammerBank::hop(std::size_t j, std::uint64_t tick) {
  const des::Time t = kernel_.now();
  if (listener_ != nullptr) listener_(listener_ctx_, j, t);
  const auto k = static_cast<std::int64_t>(tick);
  channel_[j] = channel_after_hop(j, k, channel_[j]);
  if (pattern_ == JammerPattern::kRandom) {
    next_random_[j] = random_hop_channel(channel_[j], channels_, rng_[j]);
  }
  hops_[j] = k;
  next_hop_[j] = t + dwell_;
}

void JammerBank::predict_occupancy(des::Time t0, des::Time t1, std::span<double> share) const {
  const double len = static_cast<double>((t1 - t0).ns());
  for (std::size_t j = 0; j < channel_.size(); ++j) {
    des::Time from = t0;
    des::Time hop_at = next_hop_[j];
    int ch = channel_[j];
    std::int64_t k = hops_[j];
    while (from < t1) {
      const des::Time until = std::min(hop_at, t1);
      share[static_cast<std::size_t>(ch)] += static_cast<double>((until - from).ns()) / len;
      from = until;
      if (hop_at >= t1) break;
      ++k;
      ch = channel_after_hop(j, k, ch);
      hop_at = hop_at + dwell_;
    }
  }
}

}  // namespace cosearch::radio
