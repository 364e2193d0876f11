#include "radio/channel_policy.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "core/assert.h"
#include "des/error.h"

namespace cosearch::radio {
namespace {

int fixed_channel(int uav, int uavs, int channels) {
  if (uavs <= channels) return uav * channels / uavs;
  return uav % channels;
}

int wrap(int c, int m) {
  const int r = c % m;
  return r < 0 ? r + m : r;
}

}  // namespace

// --- random, fixed, round-robin -------------------------------------------------------------

void RandomPolicy::choose(const SlotContext& ctx, std::span<int> out) {
  for (int i = 0; i < ctx.uav_count; ++i) {
    out[static_cast<std::size_t>(i)] =
        static_cast<int>(rng_.uniform_int(static_cast<std::uint64_t>(ctx.channel_count)));
  }
}

void FixedPolicy::choose(const SlotContext& ctx, std::span<int> out) {
  for (int i = 0; i < ctx.uav_count; ++i) {
    out[static_cast<std::size_t>(i)] = fixed_channel(i, ctx.uav_count, ctx.channel_count);
  }
}

void RoundRobinPolicy::choose(const SlotContext& ctx, std::span<int> out) {
  const auto m = static_cast<std::uint64_t>(ctx.channel_count);
  for (int i = 0; i < ctx.uav_count; ++i) {
    const auto base =
        static_cast<std::uint64_t>(fixed_channel(i, ctx.uav_count, ctx.channel_count));
    out[static_cast<std::size_t>(i)] = static_cast<int>((base + ctx.slot % m) % m);
  }
}

// --- sense and avoid ------------------------------------------------------------------------

SenseAvoidPolicy::SenseAvoidPolicy(des::Rng rng, int channel_count, double threshold_db,
                                   bool sticky)
    : rng_{rng}, threshold_db_{threshold_db}, sticky_{sticky} {
  clear_.reserve(static_cast<std::size_t>(channel_count));
}

void SenseAvoidPolicy::choose(const SlotContext& ctx, std::span<int> out) {
  const double limit = ctx.noise_dbm + threshold_db_;
  for (int i = 0; i < ctx.uav_count; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const std::span<const double> row = ctx.rssi(ui);
    const int prev = ctx.previous_channels[ui];
    if (sticky_ && prev >= 0 && row[static_cast<std::size_t>(prev)] <= limit) {
      out[ui] = prev;
      continue;
    }
    clear_.clear();
    for (int m = 0; m < ctx.channel_count; ++m) {
      if (row[static_cast<std::size_t>(m)] <= limit) clear_.push_back(m);
    }
    if (clear_.empty()) {
      out[ui] = static_cast<int>(rng_.uniform_int(static_cast<std::uint64_t>(ctx.channel_count)));
    } else {
      out[ui] = clear_[rng_.uniform_int(clear_.size())];
    }
  }
}

// --- sweep prediction -----------------------------------------------------------------------

SweepPredictPolicy::SweepPredictPolicy(int uav_count, int channel_count, double threshold_db)
    : m_{channel_count},
      threshold_db_{threshold_db},
      hot_(static_cast<std::size_t>(channel_count), 0),
      prev_hot_(static_cast<std::size_t>(channel_count), 0),
      risky_(static_cast<std::size_t>(channel_count), 0),
      taken_(static_cast<std::size_t>(channel_count), 0),
      shift_seen_(static_cast<std::size_t>(2 * channel_count + 1),
                  std::numeric_limits<int>::min() / 2) {
  (void)uav_count;
}

void SweepPredictPolicy::reset() {
  have_prev_ = false;
  slots_seen_ = 0;
  std::fill(prev_hot_.begin(), prev_hot_.end(), 0);
  std::fill(shift_seen_.begin(), shift_seen_.end(), std::numeric_limits<int>::min() / 2);
}

void SweepPredictPolicy::record_shifts() {
  // Each channel that turned hot is explained by the nearest channel hot in the slot before:
  // its displacement d is how far a jammer moved in one slot (+1 for the paper's sweep, 0 or 1
  // for longer dwells, up to 2-3 for dwells under a slot). A hot set that only stayed or shrank
  // shows d = 0. Ties record both signs.
  bool entered = false;
  for (int n = 0; n < m_; ++n) {
    if (!hot_[static_cast<std::size_t>(n)] || prev_hot_[static_cast<std::size_t>(n)]) continue;
    entered = true;
    int best = kMaxShift + 1;
    for (int p = 0; p < m_; ++p) {
      if (!prev_hot_[static_cast<std::size_t>(p)]) continue;
      const int d = wrap(n - p + m_ / 2, m_) - m_ / 2;  // in [-M/2, M/2)
      best = std::min(best, std::abs(d));
    }
    if (best > kMaxShift) continue;  // not a sweep step
    for (int p = 0; p < m_; ++p) {
      if (!prev_hot_[static_cast<std::size_t>(p)]) continue;
      const int d = wrap(n - p + m_ / 2, m_) - m_ / 2;
      if (std::abs(d) == best) shift_seen_[static_cast<std::size_t>(d + m_)] = slots_seen_;
    }
  }
  if (!entered) shift_seen_[static_cast<std::size_t>(m_)] = slots_seen_;
}

int SweepPredictPolicy::best_overlap_shift() const {
  // The shift that maps the previous hot set onto the current one best (ties to the smaller
  // |d|, then the positive one): exact for steady sweeps, whatever their speed.
  int best = 0, best_overlap = -1;
  for (int a = 0; a <= kMaxShift; ++a) {
    for (int d : {a, -a}) {
      int overlap = 0;
      for (int m = 0; m < m_; ++m) {
        overlap += (hot_[static_cast<std::size_t>(m)] &&
                    prev_hot_[static_cast<std::size_t>(wrap(m - d, m_))])
                       ? 1
                       : 0;
      }
      if (overlap > best_overlap) {
        best_overlap = overlap;
        best = d;
      }
      if (a == 0) break;
    }
  }
  return best;
}

void SweepPredictPolicy::predict(int only_shift) {
  std::fill(risky_.begin(), risky_.end(), 0);
  for (int d = -kMaxShift; d <= kMaxShift; ++d) {
    if (only_shift != kAllShifts && d != only_shift) continue;
    if (only_shift == kAllShifts &&
        shift_seen_[static_cast<std::size_t>(d + m_)] < slots_seen_ - kMemory)
      continue;
    for (int m = 0; m < m_; ++m) {
      if (hot_[static_cast<std::size_t>(m)]) risky_[static_cast<std::size_t>(wrap(m + d, m_))] = 1;
    }
  }
}

void SweepPredictPolicy::choose(const SlotContext& ctx, std::span<int> out) {
  COSEARCH_ASSERT(ctx.channel_count == m_, "policy built for another channel count");
  const int n = ctx.uav_count;
  const double limit = ctx.noise_dbm + threshold_db_;
  const auto M = static_cast<std::size_t>(m_);
  int hot_count = 0;
  for (std::size_t m = 0; m < M; ++m) {
    // The minimum over the UAVs' rows: a UAV's own transmission is not in its own row.
    double lowest = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i)
      lowest = std::min(lowest, ctx.rssi_dbm[static_cast<std::size_t>(i) * M + m]);
    hot_[m] = (n > 0 && lowest > limit) ? 1 : 0;
    hot_count += hot_[m];
  }
  bool prev_nonempty = false;
  for (char h : prev_hot_) prev_nonempty = prev_nonempty || h;
  int steady = 0;
  if (have_prev_ && hot_count > 0 && prev_nonempty) {
    record_shifts();
    steady = best_overlap_shift();
  }

  // Risky channels of the next slot: the hot set moved by every recently seen shift; without
  // history, the hot set and both its neighbours.
  int up = 0, down = 0;
  bool any_recent = false;
  for (int d = -kMaxShift; d <= kMaxShift; ++d) {
    if (shift_seen_[static_cast<std::size_t>(d + m_)] < slots_seen_ - kMemory) continue;
    any_recent = true;
    up += d > 0 ? 1 : 0;
    down += d < 0 ? 1 : 0;
  }
  if (any_recent) {
    predict(kAllShifts);
  } else {
    std::fill(risky_.begin(), risky_.end(), 0);
    for (int d = -1; d <= 1; ++d) {
      for (std::size_t m = 0; m < M; ++m) {
        if (hot_[m]) risky_[static_cast<std::size_t>(wrap(static_cast<int>(m) + d, m_))] = 1;
      }
    }
  }
  // Too few channels left: trust only the steady shift of the last two slots, then only the
  // hot set itself.
  auto risky_count = [&] {
    int c = 0;
    for (char r : risky_) c += r;
    return c;
  };
  if (m_ - risky_count() < n) predict(steady);
  if (m_ - risky_count() < n) std::copy(hot_.begin(), hot_.end(), risky_.begin());

  // Hops until a sweep reaches channel c (larger = safer for longer).
  const int dir = up > 0 && down == 0 ? 1 : (down > 0 && up == 0 ? -1 : 0);
  auto time_to_hit = [&](int c) {
    int best = m_;
    for (int h = 0; h < m_; ++h) {
      if (!hot_[static_cast<std::size_t>(h)]) continue;
      const int fwd = wrap(c - h, m_), back = wrap(h - c, m_);
      best = std::min(best, dir > 0 ? fwd : (dir < 0 ? back : std::min(fwd, back)));
    }
    return best;
  };

  std::fill(taken_.begin(), taken_.end(), 0);
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    out[ui] = kNoChannel;
    const int p = ctx.previous_channels[ui];
    if (p >= 0 && !risky_[static_cast<std::size_t>(p)] && !taken_[static_cast<std::size_t>(p)]) {
      out[ui] = p;
      taken_[static_cast<std::size_t>(p)] = 1;
    }
  }
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (out[ui] != kNoChannel) continue;
    int best = -1, best_score = std::numeric_limits<int>::min();
    for (int c = 0; c < m_; ++c) {
      const auto uc = static_cast<std::size_t>(c);
      if (taken_[uc] && n <= m_) continue;
      // Prefer free over taken, safe over risky, not-hot over hot, then the latest hit.
      const int score = (taken_[uc] ? -4 * m_ * 4 : 0) + (risky_[uc] ? -2 * m_ : 0) +
                        (hot_[uc] ? -m_ : 0) + time_to_hit(c);
      if (score > best_score) {
        best_score = score;
        best = c;
      }
    }
    out[ui] = best < 0 ? i % m_ : best;
    taken_[static_cast<std::size_t>(out[ui])] = 1;
  }
  std::copy(hot_.begin(), hot_.end(), prev_hot_.begin());
  have_prev_ = true;
  ++slots_seen_;
}

// --- genie ----------------------------------------------------------------------------------

GeniePolicy::GeniePolicy(int uav_count, int channel_count)
    : solver_(static_cast<std::size_t>(std::max(uav_count, channel_count)),
              static_cast<std::size_t>(std::max(uav_count, channel_count))),
      weight_(static_cast<std::size_t>(uav_count) * static_cast<std::size_t>(channel_count)),
      pick_(static_cast<std::size_t>(std::max(uav_count, channel_count))) {}

double GeniePolicy::channel_sum_rate(const SlotContext& ctx, std::span<const int> channels,
                                     int channel, int extra_uav) const {
  // True sum rate of the UAVs on `channel` (plus `extra_uav` if >= 0), jammed share rated 0:
  // sum_k (1 - share) B log2(1 + S_k / (sum_{n != k} S_n + B sigma^2)) (MODEL §4, Eq. 11, 16).
  const GenieView& g = *ctx.genie;
  const double free_share = std::max(0.0, 1.0 - g.jammed_share[static_cast<std::size_t>(channel)]);
  if (free_share <= 0.0) return 0.0;
  double total_w = 0.0;
  auto on = [&](int k) {
    return k == extra_uav || channels[static_cast<std::size_t>(k)] == channel;
  };
  for (int k = 0; k < ctx.uav_count; ++k) {
    if (on(k)) total_w += g.signal_w[static_cast<std::size_t>(k)];
  }
  double sum = 0.0;
  for (int k = 0; k < ctx.uav_count; ++k) {
    if (!on(k)) continue;
    const double s = g.signal_w[static_cast<std::size_t>(k)];
    sum += g.bandwidth_hz * std::log2(1.0 + s / (total_w - s + g.noise_w));
  }
  return free_share * sum;
}

void GeniePolicy::choose(const SlotContext& ctx, std::span<int> out) {
  COSEARCH_ASSERT(ctx.genie != nullptr, "the genie needs the true state");
  const GenieView& g = *ctx.genie;
  const auto n = static_cast<std::size_t>(ctx.uav_count);
  const auto m = static_cast<std::size_t>(ctx.channel_count);
  constexpr double kKeepBonus = 1e-9;  // prefer the previous channel among equal optima
  auto w = [&](std::size_t i, std::size_t c) {
    const double free_share = std::max(0.0, 1.0 - g.jammed_share[c]);
    const double bonus = ctx.previous_channels[i] == static_cast<int>(c) ? kKeepBonus : 0.0;
    return g.free_rate_bps[i] * (free_share + bonus);
  };
  if (n <= m) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < m; ++c) weight_[i * m + c] = w(i, c);
    }
    solver_.solve_max(weight_, n, m, out);
  } else {
    // More UAVs than channels: channels pick their best UAVs (rows = channels).
    for (std::size_t c = 0; c < m; ++c) {
      for (std::size_t i = 0; i < n; ++i) weight_[c * n + i] = w(i, c);
    }
    solver_.solve_max(weight_, m, n, pick_);
    std::fill(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n), kNoChannel);
    for (std::size_t c = 0; c < m; ++c)
      out[static_cast<std::size_t>(pick_[c])] = static_cast<int>(c);
  }
  // UAVs left without a channel or on a fully jammed one: share the channel that adds most.
  for (std::size_t i = 0; i < n; ++i) {
    const int cur = out[i];
    if (cur != kNoChannel && g.jammed_share[static_cast<std::size_t>(cur)] < 1.0) continue;
    out[i] = kNoChannel;
    int best = cur == kNoChannel ? 0 : cur;
    double best_gain = 0.0;
    for (std::size_t c = 0; c < m; ++c) {
      const int ci = static_cast<int>(c);
      const double gain =
          channel_sum_rate(ctx, out, ci, static_cast<int>(i)) - channel_sum_rate(ctx, out, ci, -1);
      if (gain > best_gain) {
        best_gain = gain;
        best = ci;
      }
    }
    out[i] = best;
  }
}

// --- external -------------------------------------------------------------------------------

void ExternalPolicy::set_channels(std::span<const int> channels) {
  COSEARCH_ASSERT(channels.size() == channels_.size(), "one channel per UAV");
  std::copy(channels.begin(), channels.end(), channels_.begin());
}

void ExternalPolicy::choose(const SlotContext& ctx, std::span<int> out) {
  (void)ctx;
  std::copy(channels_.begin(), channels_.end(), out.begin());
}

// --- factory --------------------------------------------------------------------------------

std::span<const std::string_view> channel_policy_names() {
  static constexpr std::array<std::string_view, 7> kNames = {
      "genie",        "random", "fixed", "round-robin", "sense-avoid", "sense-avoid-sticky",
      "sweep-predict"};
  return kNames;
}

std::unique_ptr<ChannelPolicy> make_channel_policy(std::string_view name,
                                                   const PolicyOptions& opt) {
  if (name == "genie") return std::make_unique<GeniePolicy>(opt.uav_count, opt.channel_count);
  if (name == "random") return std::make_unique<RandomPolicy>(opt.rng);
  if (name == "fixed") return std::make_unique<FixedPolicy>();
  if (name == "round-robin") return std::make_unique<RoundRobinPolicy>();
  if (name == "sense-avoid" || name == "sense-avoid-sticky") {
    return std::make_unique<SenseAvoidPolicy>(opt.rng, opt.channel_count, opt.jam_threshold_db,
                                              name == "sense-avoid-sticky");
  }
  if (name == "sweep-predict") {
    return std::make_unique<SweepPredictPolicy>(opt.uav_count, opt.channel_count,
                                                opt.jam_threshold_db);
  }
  std::string all;
  for (std::string_view n : channel_policy_names()) {
    if (!all.empty()) all.push_back('|');
    all.append(n);
  }
  throw InputError("", "policy", std::string(name), "unknown channel policy; expected " + all);
}

}  // namespace cosearch::radio
