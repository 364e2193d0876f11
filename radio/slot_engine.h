#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "des/kernel.h"
#include "des/random.h"
#include "des/time.h"
#include "radio/channel_policy.h"
#include "radio/config.h"
#include "radio/jammer.h"

/// The spectrum slot as event handlers on the des kernel (MODEL §2 stage T2, §4).
namespace cosearch::radio {

/// A UAV's position: horizontal coordinates in the area (m) and altitude above ground (m).
struct UavPosition {
  double x_m = 0.0;
  double y_m = 0.0;
  double altitude_m = 100.0;
};

/// One UAV's outcome in one slot.
struct UavSlotResult {
  int channel = kNoChannel;
  /// SINR at the GCS in dB. For a slot split by hops: the SINR whose Shannon rate equals the
  /// slot's mean rate (the sub-intervals' own values are in SlotResult::sub_sinr_db).
  /// -infinity for a silent UAV.
  double sinr_db = 0.0;
  double rate_bps = 0.0;  ///< mean over the slot: sum over sub-intervals of rate x share
  bool jammed = false;    ///< a jammer was on the UAV's channel during some of the slot
  bool collided = false;  ///< another UAV used the same channel
  bool switched = false;  ///< the channel differs from the UAV's previous (transmitting) slot
};

/// A piece of a slot with constant jammer state.
struct SubInterval {
  des::Time start;
  des::Time length;
};

/// Everything one slot produced. Spans point into the engine and stay valid until the next
/// slot ends.
struct SlotResult {
  std::uint64_t index = 0;  ///< the engine's slot counter
  des::Time start;
  des::Time length;
  std::span<const UavSlotResult> uavs;
  /// The sub-intervals (one unless a jammer hopped inside the slot); lengths sum to `length`.
  std::span<const SubInterval> sub_intervals;
  /// sub_intervals.size() x N, row-major: SINR (dB) of each UAV in each sub-interval.
  std::span<const double> sub_sinr_db;
  /// N x M, row-major: the RSSI (dBm) UAV i observes for this slot, i.e. its observation for
  /// the next slot (MODEL §4, paper Eq. 38, per RadioConfig::rssi_model), time-averaged in watts
  /// over the sub-intervals.
  std::span<const double> rssi_dbm;
  std::span<const int> jammer_channels;  ///< at the slot's end
  /// No UAV transmitted (a window's sensing slot or step_idle_slot()): the slot counts towards
  /// no rate, window or statistic; its RSSI is the next observation.
  bool listen_only = false;
};

/// One UAV's upload window (MODEL §3, "Upload success", paper Eq. 26).
struct UavWindowResult {
  double data_bits = 0.0;   ///< R_i(t): sum over the N_c slots of rate x slot length
  double r_max_bits = 0.0;  ///< R_max,i(t): N_c x interference-free rate x slot length
  bool mu = false;          ///< R_i >= tau_0 R_max,i
};

/// The outcome of N_c slots of stage T2.
struct WindowResult {
  des::Time start;
  int slots = 0;
  std::span<const UavWindowResult> uavs;
};

/// Jammer layout, if the caller fixes it; empty vectors are drawn from the seed (positions
/// from stream "radio.jammer_positions", start channels from "radio.jammer_phases").
struct JammerLayout {
  std::vector<Point> positions_m;
  std::vector<int> start_channels;
};

/// Runs spectrum slots on a des::Kernel: SlotStart asks the ChannelPolicy for every UAV's
/// channel; jammer hops inside the slot split it into sub-intervals; SlotEnd rates each
/// sub-interval (SINR at the GCS, paper Eq. 11; rate, Eq. 16), weights the rates by length,
/// sets the jammed / collided / switched flags, computes the RSSI each UAV observes next slot
/// (Eq. 38) and adds the slot to the open upload window. Jammer -> GCS fading is Exp(1), drawn
/// from stream "radio.fading" once per jammer, channel and slot (only for the channels the
/// jammers occupy, so the stream does not depend on the policy). With rssi_model = uav the
/// jammer -> UAV link is the mean air-to-ground loss without fading, and UAV -> UAV is free
/// space over the 3-D distance.
///
/// Event order at one instant: SlotEnd (priority 2), jammer hops (4), SlotStart (6).
/// Per-UAV gains are computed when positions change; nothing allocates per slot.
///
/// Two ways to drive it:
///  - inside a larger simulation: schedule_window() / schedule_slots() and let the owner run
///    the kernel; the window callback fires at the end of the last slot;
///  - standalone (tasks, tests, benchmarks): run_window(), run_slots() or step_slot(), which
///    run the kernel until the requested slots are done (kernel.stop() at the last SlotEnd).
class SlotEngine {
 public:
  using SlotObserver = void (*)(void* ctx, const SlotResult& slot);
  using WindowCallback = void (*)(void* ctx, const WindowResult& window);

  /// Registers the slot handlers and the jammer clocks on `kernel` (once). The jammers are
  /// not started: call start_jammers(). `cfg` must validate().
  SlotEngine(des::Kernel& kernel, const RadioConfig& cfg, std::size_t uav_count,
             const des::SeedTree& seeds, const JammerLayout& layout = {});
  SlotEngine(const SlotEngine&) = delete;
  SlotEngine& operator=(const SlotEngine&) = delete;

  // --- set-up (between slots) -------------------------------------------------------------
  /// Sets every UAV's position (N entries) and recomputes the gains and interference-free rates.
  void set_uav_positions(std::span<const UavPosition> positions);
  /// The policy that picks the channels; must outlive its use.
  void set_policy(ChannelPolicy& policy) { policy_ = &policy; }
  /// Replaces every observer by `fn` (null: none). Observers are called at the end of every
  /// slot with its SlotResult (a recorder).
  void set_slot_observer(SlotObserver fn, void* ctx);
  /// Adds one more end-of-slot observer (a recorder beside a task adapter); returns a handle
  /// for remove_slot_observer. Observers run in the order added and must not start slots.
  std::size_t add_slot_observer(SlotObserver fn, void* ctx);
  void remove_slot_observer(std::size_t handle);
  /// Starts the jammer clocks with time origin `epoch`, from the given start channels (or the
  /// layout's / seed-drawn ones when empty).
  void start_jammers(des::Time epoch, std::span<const int> start_channels = {});
  /// Forgets the previous channels and RSSI (a new episode): the next policy call sees no
  /// previous channel and an RSSI at the noise floor.
  void reset_observations();

  // --- inside a larger simulation ------------------------------------------------------------
  /// Schedules an upload window starting at `start`: the sensing slot when
  /// RadioConfig::sensing_slot (listen-only), then N_c upload slots; `done` is called at the end
  /// of the last slot with the window's R_i, R_max,i and mu_i (upload slots only).
  void schedule_window(des::Time start, WindowCallback done, void* ctx);
  /// Schedules `count` back-to-back slots starting at `start` (no window accounting).
  void schedule_slots(des::Time start, std::uint64_t count);

  // --- standalone ----------------------------------------------------------------------------
  /// Runs one upload window starting at `start` (>= now) and returns it.
  const WindowResult& run_window(des::Time start);
  /// Runs `count` back-to-back slots starting at `start` (>= now); the observer sees each.
  void run_slots(des::Time start, std::uint64_t count);
  /// Runs one slot starting now and returns it (the RL step: set the policy's actions first).
  const SlotResult& step_slot();
  /// Runs one slot starting now in which no UAV transmits: its RSSI becomes the next
  /// observation (MODEL §5: the first observation of an episode).
  const SlotResult& step_idle_slot();

  // --- state ---------------------------------------------------------------------------------
  const SlotResult& last_slot() const { return slot_result_; }
  const WindowResult& last_window() const { return window_result_; }
  bool in_slot() const { return in_slot_; }
  std::size_t uav_count() const { return n_; }
  int channel_count() const { return m_; }
  des::Time slot_length() const { return slot_len_; }
  std::uint64_t slots_run() const { return slot_counter_; }
  /// Per UAV: interference-free rate B log2(1 + P_u G_i / (B sigma^2)) at its position.
  std::span<const double> free_rate_bps() const { return free_rate_bps_; }
  /// Per UAV: P_u G_i at the GCS (W).
  std::span<const double> signal_w() const { return signal_w_; }
  double noise_w() const { return noise_w_; }
  double noise_dbm() const { return noise_dbm_; }
  const JammerBank& jammers() const { return jammers_; }
  std::span<const Point> jammer_positions() const { return jammer_pos_; }
  Point gcs() const { return gcs_; }
  const RadioConfig& config() const { return cfg_; }

 private:
  struct SlotStart {
    std::uint64_t remaining;  // slots left in this run, including this one
  };
  struct SlotEnd {
    std::uint64_t remaining;
  };
  void on_slot_start(const SlotStart& e);
  void on_slot_end(const SlotEnd& e);
  void on_hop(des::Time t);
  void close_sub_interval(des::Time t);
  void compute_rssi();
  double fading(std::size_t j, int channel);
  void begin_run(des::Time start, std::uint64_t count, bool stop_at_end);
  friend class des::Kernel;

  des::Kernel& kernel_;
  RadioConfig cfg_;
  std::size_t n_;
  int m_;
  std::size_t mu_;  // m_ as size_t
  des::Time slot_len_;
  double slot_s_;
  double bandwidth_hz_;
  double tx_w_;
  double jammer_w_;
  double noise_w_;
  double noise_dbm_;
  AirToGroundParams a2g_;
  Point gcs_;
  des::SeedTree seeds_;
  des::Rng fading_rng_;
  JammerBank jammers_;
  std::vector<Point> jammer_pos_;
  std::vector<int> jammer_start_;
  des::EventType<SlotStart> start_type_;
  des::EventType<SlotEnd> end_type_;
  ChannelPolicy* policy_ = nullptr;
  struct Observer {
    SlotObserver fn;
    void* ctx;
  };
  std::vector<Observer> observers_;  // removed entries have fn == nullptr
  WindowCallback window_done_ = nullptr;
  void* window_ctx_ = nullptr;

  // Geometry-derived (set_uav_positions).
  std::vector<UavPosition> uav_pos_;
  std::vector<double> signal_w_, free_rate_bps_;
  std::vector<double> free_sinr_db_;    // N: 10 lg(S_i / (B sigma^2))
  std::vector<double> alone_rssi_dbm_;  // N: what the others see when UAV i is alone, unjammed
  std::vector<double> jam_gcs_w_;       // J: P_J x ground-link gain at the GCS, before fading
  std::vector<double> jam_uav_w_;       // J x N: P_J x air-to-ground gain at UAV i (rssi_model uav)
  std::vector<double> aa_w_;            // N x N: P_u x air-to-air gain, what UAV i hears from n

  // Slot state.
  bool in_slot_ = false;
  bool run_active_ = false;
  bool stop_at_end_ = false;
  bool idle_ = false;
  bool listening_ = false;  // the current slot is listen-only
  bool window_open_ = false;
  bool sensing_pending_ = false;  // the open window's sensing slot is still to come
  int window_slots_left_ = 0;
  std::uint64_t slot_counter_ = 0;
  des::Time slot_start_{}, sub_start_{};
  std::vector<int> channels_, prev_channels_, next_channels_;
  std::vector<int> uav_on_;            // M: UAVs on each channel this slot
  std::vector<double> rate_acc_;       // N: sum of rate x share
  std::vector<char> jammed_;           // N
  std::vector<double> jam_now_w_;      // M: jamming at the GCS in the current sub-interval
  std::vector<double> jam_avg_w_;      // M: time-averaged over the slot (RSSI)
  std::vector<double> jam_avg_uav_w_;  // N x M: jamming at the UAVs, time-averaged (rssi uav)
  std::vector<char> touched_flag_;     // M: channel has jamming or UAVs this slot
  std::vector<int> touched_;
  std::vector<double> fade_;  // J x M
  std::vector<std::uint64_t> fade_stamp_;
  std::vector<SubInterval> subs_;
  std::vector<double> sub_sinr_db_;
  std::vector<double> rssi_dbm_;  // N x M
  std::vector<UavSlotResult> uav_results_;
  std::vector<double> genie_share_;
  GenieView genie_view_;
  SlotResult slot_result_;
  std::vector<UavWindowResult> window_uavs_;
  WindowResult window_result_;
};

}  // namespace cosearch::radio
