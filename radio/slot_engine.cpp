#include "radio/slot_engine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/assert.h"
#include "radio/channel_model.h"
#include "radio/units.h"

namespace cosearch::radio {
namespace {

constexpr double kMinDistanceM = 1.0;  // guards the log of a zero distance

double dist(Point a, Point b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }

std::vector<Point> resolve_positions(const RadioConfig& cfg, const JammerLayout& layout,
                                     const des::SeedTree& seeds) {
  if (!layout.positions_m.empty()) return layout.positions_m;
  des::Rng rng = seeds.stream("radio.jammer_positions");
  return jammer_positions(cfg, rng);
}

std::vector<int> resolve_starts(const RadioConfig& cfg, const JammerLayout& layout,
                                const des::SeedTree& seeds) {
  if (!layout.start_channels.empty()) return layout.start_channels;
  des::Rng rng = seeds.stream("radio.jammer_phases");
  return jammer_start_channels(cfg, rng);
}

}  // namespace

SlotEngine::SlotEngine(des::Kernel& kernel, const RadioConfig& cfg, std::size_t uav_count,
                       const des::SeedTree& seeds, const JammerLayout& layout)
    : kernel_{kernel},
      cfg_{cfg},
      n_{uav_count},
      m_{cfg.channels},
      mu_{static_cast<std::size_t>(cfg.channels)},
      slot_len_{radio::slot_length(cfg)},
      slot_s_{slot_len_.seconds()},
      bandwidth_hz_{cfg.bandwidth_hz},
      tx_w_{dbm_to_w(cfg.tx_power_dbm)},
      jammer_w_{dbm_to_w(cfg.jammer.power_dbm)},
      noise_w_{noise_power_w(cfg.noise_psd_dbm_per_mhz, cfg.bandwidth_hz)},
      noise_dbm_{w_to_dbm(noise_w_)},
      a2g_{air_to_ground_params(cfg)},
      gcs_{gcs_position(cfg)},
      seeds_{seeds},
      fading_rng_{seeds.stream("radio.fading")},
      jammers_{kernel, cfg, uav_count, seeds},
      jammer_pos_{resolve_positions(cfg, layout, seeds)},
      jammer_start_{resolve_starts(cfg, layout, seeds)} {
  COSEARCH_ASSERT(jammer_pos_.size() == jammers_.count(), "one position per jammer");
  COSEARCH_ASSERT(jammer_start_.size() == jammers_.count(), "one start channel per jammer");
  const std::size_t j = jammers_.count();
  start_type_ = kernel_.register_handler<SlotStart>(
      +[](void* c, const SlotStart& e) { static_cast<SlotEngine*>(c)->on_slot_start(e); }, this,
      "radio.slot_start");
  end_type_ = kernel_.register_handler<SlotEnd>(
      +[](void* c, const SlotEnd& e) { static_cast<SlotEngine*>(c)->on_slot_end(e); }, this,
      "radio.slot_end");
  jammers_.set_hop_listener(
      +[](void* c, std::size_t, des::Time t) { static_cast<SlotEngine*>(c)->on_hop(t); }, this);

  uav_pos_.assign(n_, UavPosition{gcs_.x_m, gcs_.y_m, 100.0});
  signal_w_.assign(n_, 0.0);
  free_rate_bps_.assign(n_, 0.0);
  free_sinr_db_.assign(n_, 0.0);
  alone_rssi_dbm_.assign(n_, 0.0);
  jam_gcs_w_.assign(j, 0.0);
  for (std::size_t k = 0; k < j; ++k) {
    // MODEL §4, jammer -> GCS: P_J 10^(-FSPL(d_JG)/10), times the per-slot fading.
    const double d = std::max(kMinDistanceM, dist(jammer_pos_[k], gcs_));
    jam_gcs_w_[k] = jammer_w_ * loss_db_to_gain(ground_link_loss_db(d, cfg_.carrier_hz));
  }
  jam_uav_w_.assign(j * n_, 0.0);
  aa_w_.assign(n_ * n_, 0.0);
  channels_.assign(n_, kNoChannel);
  prev_channels_.assign(n_, kNoChannel);
  next_channels_.assign(n_, kNoChannel);
  uav_on_.assign(mu_, 0);
  rate_acc_.assign(n_, 0.0);
  jammed_.assign(n_, 0);
  jam_now_w_.assign(mu_, 0.0);
  jam_avg_w_.assign(mu_, 0.0);
  jam_avg_uav_w_.assign(n_ * mu_, 0.0);
  touched_flag_.assign(mu_, 0);
  touched_.reserve(mu_);
  fade_.assign(j * mu_, 1.0);
  fade_stamp_.assign(j * mu_, 0);
  // Sub-intervals per slot: at most (slot / dwell + 1) hops per jammer, plus one.
  const auto hops_per_slot = static_cast<std::size_t>(std::ceil(1.0 / cfg_.jammer.dwell_slots)) + 1;
  subs_.reserve(j * hops_per_slot + 1);
  sub_sinr_db_.reserve((j * hops_per_slot + 1) * n_);
  rssi_dbm_.assign(n_ * mu_, noise_dbm_);
  uav_results_.assign(n_, UavSlotResult{});
  genie_share_.assign(mu_, 0.0);
  genie_view_ = GenieView{.jammed_share = genie_share_,
                          .free_rate_bps = free_rate_bps_,
                          .signal_w = signal_w_,
                          .noise_w = noise_w_,
                          .bandwidth_hz = bandwidth_hz_};
  window_uavs_.assign(n_, UavWindowResult{});
  slot_result_.uavs = uav_results_;
  slot_result_.rssi_dbm = rssi_dbm_;
  slot_result_.length = slot_len_;
  window_result_.uavs = window_uavs_;
}

void SlotEngine::set_uav_positions(std::span<const UavPosition> positions) {
  COSEARCH_ASSERT(positions.size() == n_, "one position per UAV");
  std::copy(positions.begin(), positions.end(), uav_pos_.begin());
  for (std::size_t i = 0; i < n_; ++i) {
    const UavPosition& p = uav_pos_[i];
    COSEARCH_ASSERT(p.altitude_m > 0.0, "UAV altitude must be > 0");
    // MODEL §4: G_i = 10^(-g_i/10), g_i the mean air-to-ground loss to the GCS.
    const double r = dist(Point{p.x_m, p.y_m}, gcs_);
    const double g_db =
        air_to_ground_loss_db(r, p.altitude_m, cfg_.carrier_hz, a2g_, cfg_.loss_average);
    signal_w_[i] = tx_w_ * loss_db_to_gain(g_db);
    // The common case of a slot, a UAV alone on a free channel, precomputed with the very same
    // expressions the slot would evaluate (bit-identical results, no log per slot).
    free_rate_bps_[i] = shannon_rate_bps(signal_w_[i] / noise_w_, bandwidth_hz_);
    free_sinr_db_[i] = linear_to_db(signal_w_[i] / noise_w_);
    alone_rssi_dbm_[i] = w_to_dbm(noise_w_ + signal_w_[i]);
    for (std::size_t k = 0; k < jammers_.count(); ++k) {
      const double rj = dist(Point{p.x_m, p.y_m}, jammer_pos_[k]);
      jam_uav_w_[k * n_ + i] =
          jammer_w_ * loss_db_to_gain(air_to_ground_loss_db(rj, p.altitude_m, cfg_.carrier_hz, a2g_,
                                                            cfg_.loss_average));
    }
  }
  for (std::size_t i = 0; i < n_; ++i) {
    for (std::size_t k = 0; k < n_; ++k) {
      if (i == k) continue;
      const UavPosition& a = uav_pos_[i];
      const UavPosition& b = uav_pos_[k];
      const double d =
          std::max(kMinDistanceM,
                   std::sqrt((a.x_m - b.x_m) * (a.x_m - b.x_m) + (a.y_m - b.y_m) * (a.y_m - b.y_m) +
                             (a.altitude_m - b.altitude_m) * (a.altitude_m - b.altitude_m)));
      aa_w_[i * n_ + k] = tx_w_ * loss_db_to_gain(air_to_air_loss_db(d, cfg_.carrier_hz));
    }
  }
}

void SlotEngine::set_slot_observer(SlotObserver fn, void* ctx) {
  observers_.clear();
  if (fn != nullptr) observers_.push_back(Observer{fn, ctx});
}

std::size_t SlotEngine::add_slot_observer(SlotObserver fn, void* ctx) {
  observers_.push_back(Observer{fn, ctx});
  return observers_.size() - 1;
}

void SlotEngine::remove_slot_observer(std::size_t handle) {
  if (handle < observers_.size()) observers_[handle].fn = nullptr;
}

void SlotEngine::start_jammers(des::Time epoch, std::span<const int> start_channels) {
  COSEARCH_ASSERT(!in_slot_, "restart the jammers between slots");
  jammers_.restart(epoch,
                   start_channels.empty() ? std::span<const int>(jammer_start_) : start_channels);
  // Fast-forward: nothing hops as an event until a slot needs the channels.
  if (cfg_.jammer.fast_forward) jammers_.suspend();
}

void SlotEngine::reset_observations() {
  std::fill(channels_.begin(), channels_.end(), kNoChannel);
  std::fill(prev_channels_.begin(), prev_channels_.end(), kNoChannel);
  std::fill(rssi_dbm_.begin(), rssi_dbm_.end(), noise_dbm_);
  if (policy_ != nullptr) policy_->reset();
}

void SlotEngine::begin_run(des::Time start, std::uint64_t count, bool stop_at_end) {
  COSEARCH_ASSERT(!in_slot_ && !run_active_, "a slot run is already under way");
  COSEARCH_ASSERT(count > 0, "a run needs at least one slot");
  run_active_ = true;
  stop_at_end_ = stop_at_end;
  kernel_.schedule_at(start, start_type_, SlotStart{count}, kSlotStartPriority);
}

void SlotEngine::schedule_window(des::Time start, WindowCallback done, void* ctx) {
  window_done_ = done;
  window_ctx_ = ctx;
  window_open_ = true;
  sensing_pending_ = cfg_.sensing_slot;
  window_slots_left_ = cfg_.upload_slots;
  window_result_.start = start;
  window_result_.slots = cfg_.upload_slots;
  begin_run(start, static_cast<std::uint64_t>(window_slots(cfg_)), false);
}

void SlotEngine::schedule_slots(des::Time start, std::uint64_t count) {
  begin_run(start, count, false);
}

const WindowResult& SlotEngine::run_window(des::Time start) {
  schedule_window(start, nullptr, nullptr);
  stop_at_end_ = true;
  kernel_.run();
  return window_result_;
}

void SlotEngine::run_slots(des::Time start, std::uint64_t count) {
  begin_run(start, count, true);
  kernel_.run();
}

const SlotResult& SlotEngine::step_slot() {
  begin_run(kernel_.now(), 1, true);
  kernel_.run();
  return slot_result_;
}

const SlotResult& SlotEngine::step_idle_slot() {
  idle_ = true;
  begin_run(kernel_.now(), 1, true);
  kernel_.run();
  idle_ = false;
  return slot_result_;
}

void SlotEngine::on_slot_start(const SlotStart& e) {
  const des::Time now = kernel_.now();
  // Before in_slot_: the hops due at `now` belong before the slot (as the priorities order
  // them when they run as events), so they open no sub-interval.
  if (cfg_.jammer.fast_forward) jammers_.resume(now);
  in_slot_ = true;
  slot_start_ = sub_start_ = now;
  subs_.clear();
  sub_sinr_db_.clear();
  std::copy(channels_.begin(), channels_.end(), prev_channels_.begin());
  listening_ = idle_ || sensing_pending_;
  sensing_pending_ = false;
  if (listening_ || policy_ == nullptr) {
    COSEARCH_ASSERT(listening_, "SlotEngine needs a policy (set_policy)");
    std::fill(next_channels_.begin(), next_channels_.end(), kNoChannel);
  } else {
    SlotContext ctx{.slot = slot_counter_,
                    .uav_count = static_cast<int>(n_),
                    .channel_count = m_,
                    .previous_channels = prev_channels_,
                    .rssi_dbm = rssi_dbm_,
                    .noise_dbm = noise_dbm_,
                    .genie = nullptr};
    if (policy_->wants_genie()) {
      std::fill(genie_share_.begin(), genie_share_.end(), 0.0);
      jammers_.predict_occupancy(now, now + slot_len_, genie_share_);
      ctx.genie = &genie_view_;
    }
    policy_->choose(ctx, next_channels_);
  }
  std::copy(next_channels_.begin(), next_channels_.end(), channels_.begin());
  for (std::size_t i = 0; i < n_; ++i) {
    const int c = channels_[i];
    COSEARCH_ASSERT(c == kNoChannel || (c >= 0 && c < m_), "policy chose an invalid channel");
    if (c < 0) continue;
    const auto uc = static_cast<std::size_t>(c);
    ++uav_on_[uc];
    if (!touched_flag_[uc]) {
      touched_flag_[uc] = 1;
      touched_.push_back(c);
    }
  }
  std::fill(rate_acc_.begin(), rate_acc_.end(), 0.0);
  std::fill(jammed_.begin(), jammed_.end(), 0);
  if (window_open_ && !listening_ && window_slots_left_ == cfg_.upload_slots) {
    // MODEL §3: R_max,i(t) = N_c x interference-free rate x slot length, at the window's start.
    for (std::size_t i = 0; i < n_; ++i) {
      window_uavs_[i] = UavWindowResult{
          .data_bits = 0.0,
          .r_max_bits = static_cast<double>(cfg_.upload_slots) * free_rate_bps_[i] * slot_s_,
          .mu = false};
    }
  }
  kernel_.schedule_at(now + slot_len_, end_type_, SlotEnd{e.remaining}, kSlotEndPriority);
}

double SlotEngine::fading(std::size_t j, int channel) {
  // MODEL §4: small-scale power fading f ~ Exp(1), one draw per jammer, channel and slot.
  if (!cfg_.jammer.fading) return 1.0;
  const std::size_t idx = j * mu_ + static_cast<std::size_t>(channel);
  if (fade_stamp_[idx] != slot_counter_ + 1) {
    fade_stamp_[idx] = slot_counter_ + 1;
    fade_[idx] = fading_rng_.exponential(1.0);
  }
  return fade_[idx];
}

void SlotEngine::on_hop(des::Time t) {
  if (in_slot_) close_sub_interval(t);
}

void SlotEngine::close_sub_interval(des::Time t) {
  if (t <= sub_start_) return;
  const des::Time len = t - sub_start_;
  const double share = des::ratio(len, slot_len_);
  const std::size_t nj = jammers_.count();
  for (std::size_t j = 0; j < nj; ++j) {
    const int c = jammers_.channel(j);
    const auto uc = static_cast<std::size_t>(c);
    jam_now_w_[uc] += jam_gcs_w_[j] * fading(j, c);
    if (!touched_flag_[uc]) {
      touched_flag_[uc] = 1;
      touched_.push_back(c);
    }
  }
  // MODEL §4, Eq. 11: gamma_i = P_u G_i / (sum_{n != i on m} P_u G_n + sum_j P_J H_j,m + B sigma^2).
  for (std::size_t i = 0; i < n_; ++i) {
    const int c = channels_[i];
    if (c < 0) {
      sub_sinr_db_.push_back(-std::numeric_limits<double>::infinity());
      continue;
    }
    const auto uc = static_cast<std::size_t>(c);
    if (uav_on_[uc] == 1 && jam_now_w_[uc] == 0.0) {  // alone, unjammed: SINR = S_i / (B sigma^2)
      rate_acc_[i] += share * free_rate_bps_[i];
      sub_sinr_db_.push_back(free_sinr_db_[i]);
      continue;
    }
    double interference = noise_w_ + jam_now_w_[uc];
    if (uav_on_[uc] > 1) {
      for (std::size_t k = 0; k < n_; ++k) {
        if (k != i && channels_[k] == c) interference += signal_w_[k];
      }
    }
    const double sinr = signal_w_[i] / interference;
    rate_acc_[i] += share * shannon_rate_bps(sinr, bandwidth_hz_);
    if (jam_now_w_[uc] > 0.0) jammed_[i] = 1;
    sub_sinr_db_.push_back(linear_to_db(sinr));
  }
  // RSSI bookkeeping: time-average the jamming power (W) over the slot.
  for (std::size_t j = 0; j < nj; ++j) {
    const auto uc = static_cast<std::size_t>(jammers_.channel(j));
    if (jam_now_w_[uc] != 0.0) {
      jam_avg_w_[uc] += share * jam_now_w_[uc];
      jam_now_w_[uc] = 0.0;
    }
    if (cfg_.rssi_model == RssiModel::kUav) {
      for (std::size_t i = 0; i < n_; ++i)
        jam_avg_uav_w_[i * mu_ + uc] += share * jam_uav_w_[j * n_ + i];
    }
  }
  subs_.push_back(SubInterval{sub_start_, len});
  sub_start_ = t;
}

void SlotEngine::compute_rssi() {
  // MODEL §4, Eq. 38: RSSI_i,m = 10 lg(sum_{n != i on m} P_u G_n + sum_{j on m} P_J H_j,m + B
  // sigma^2) + 30. Untouched channels hold only noise; each touched one needs one log per distinct
  // value.
  std::fill(rssi_dbm_.begin(), rssi_dbm_.end(), noise_dbm_);
  if (cfg_.rssi_model == RssiModel::kGcs) {
    for (int c : touched_) {
      const auto uc = static_cast<std::size_t>(c);
      const double base = noise_w_ + jam_avg_w_[uc];
      double uav_sum = 0.0;
      std::size_t last_on = 0;
      if (uav_on_[uc] > 0) {
        for (std::size_t k = 0; k < n_; ++k) {
          if (channels_[k] == c) {
            uav_sum += signal_w_[k];
            last_on = k;
          }
        }
      }
      const bool alone = uav_on_[uc] == 1 && jam_avg_w_[uc] == 0.0;
      const double common_dbm = alone ? alone_rssi_dbm_[last_on] : w_to_dbm(base + uav_sum);
      for (std::size_t i = 0; i < n_; ++i) {
        double dbm = common_dbm;
        if (channels_[i] == c) {
          // The UAV's own signal is not part of what it observes.
          double others = 0.0;
          for (std::size_t k = 0; k < n_; ++k) {
            if (k != i && channels_[k] == c) others += signal_w_[k];
          }
          const double v = base + others;
          dbm = v == noise_w_ ? noise_dbm_ : w_to_dbm(v);
        }
        rssi_dbm_[i * mu_ + uc] = dbm;
      }
    }
  } else {
    for (int c : touched_) {
      const auto uc = static_cast<std::size_t>(c);
      for (std::size_t i = 0; i < n_; ++i) {
        double v = noise_w_ + jam_avg_uav_w_[i * mu_ + uc];
        for (std::size_t k = 0; k < n_; ++k) {
          if (k != i && channels_[k] == c) v += aa_w_[i * n_ + k];
        }
        rssi_dbm_[i * mu_ + uc] = v == noise_w_ ? noise_dbm_ : w_to_dbm(v);
      }
    }
  }
}

void SlotEngine::on_slot_end(const SlotEnd& e) {
  const des::Time now = kernel_.now();
  close_sub_interval(now);
  in_slot_ = false;
  const bool single = subs_.size() == 1;
  for (std::size_t i = 0; i < n_; ++i) {
    const int c = channels_[i];
    UavSlotResult& r = uav_results_[i];
    r.channel = c;
    r.rate_bps = rate_acc_[i];
    if (c < 0) {
      r.sinr_db = -std::numeric_limits<double>::infinity();
      r.jammed = r.collided = r.switched = false;
      continue;
    }
    // Piecewise slots: the SINR whose Shannon rate is the mean rate, 2^(R/B) - 1.
    r.sinr_db = single ? sub_sinr_db_[i]
                       : linear_to_db(std::expm1(r.rate_bps / bandwidth_hz_ * std::numbers::ln2));
    r.jammed = jammed_[i] != 0;
    r.collided = uav_on_[static_cast<std::size_t>(c)] > 1;
    r.switched = prev_channels_[i] >= 0 && prev_channels_[i] != c;
  }
  compute_rssi();
  if (cfg_.jammer.pattern == JammerPattern::kReactive) jammers_.record_slot(channels_);
  if (window_open_ && !listening_) {
    for (std::size_t i = 0; i < n_; ++i)
      window_uavs_[i].data_bits += uav_results_[i].rate_bps * slot_s_;
    --window_slots_left_;
  }
  slot_result_.index = slot_counter_;
  slot_result_.start = slot_start_;
  slot_result_.sub_intervals = subs_;
  slot_result_.sub_sinr_db = sub_sinr_db_;
  slot_result_.jammer_channels = jammers_.channels();
  slot_result_.listen_only = listening_;
  ++slot_counter_;
  for (int c : touched_) {
    const auto uc = static_cast<std::size_t>(c);
    uav_on_[uc] = 0;
    jam_avg_w_[uc] = 0.0;
    touched_flag_[uc] = 0;
    if (cfg_.rssi_model == RssiModel::kUav) {
      for (std::size_t i = 0; i < n_; ++i) jam_avg_uav_w_[i * mu_ + uc] = 0.0;
    }
  }
  touched_.clear();
  for (const Observer& o : observers_) {
    if (o.fn != nullptr) o.fn(o.ctx, slot_result_);
  }
  if (window_open_ && window_slots_left_ == 0) {
    window_open_ = false;
    for (UavWindowResult& w : window_uavs_) w.mu = w.data_bits >= cfg_.tau_0 * w.r_max_bits;
    if (window_done_ != nullptr) window_done_(window_ctx_, window_result_);
  }
  if (e.remaining > 1) {
    kernel_.schedule_at(now, start_type_, SlotStart{e.remaining - 1}, kSlotStartPriority);
  } else {
    run_active_ = false;
    // The hops from here to the next run's first slot are applied there in one step.
    if (cfg_.jammer.fast_forward) jammers_.suspend();
    if (stop_at_end_) {
      stop_at_end_ = false;
      kernel_.stop();
    }
  }
}

}  // namespace cosearch::radio
