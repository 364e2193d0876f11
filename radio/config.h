#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "des/error.h"
#include "des/random.h"
#include "des/time.h"
#include "radio/channel_model.h"

/// Configuration of the radio layer: one aggregate with MODEL §1 / §4 defaults as member
/// initialisers. Field names are the scenario keys: section [radio] -> "radio.<field>",
/// section [jammer] -> "jammer.<field>".
namespace cosearch::radio {

/// A point on the ground plane in metres (origin at the area's south-west corner).
struct Point {
  double x_m = 0.0;
  double y_m = 0.0;
  friend bool operator==(const Point&, const Point&) = default;
};

/// Which RSSI a UAV observes (MODEL §4, paper Eq. 38; key `radio.rssi_model`).
enum class RssiModel {
  kGcs,  ///< the power at the GCS, as printed in the paper (default)
  kUav,  ///< what the UAV itself hears: jammers air-to-ground, other UAVs air-to-air
};

/// How a jammer picks its channels (key `jammer.pattern`).
enum class JammerPattern {
  kSweep,     ///< the paper's sweep: start channel, +-1 channel per dwell, wrapping at M
  kRandom,    ///< uniform hop to one of the other M-1 channels each dwell (own stream)
  kReactive,  ///< jams the channel(s) most used by the UAVs over the last k slots
};

/// Sweep direction (key `jammer.direction`).
enum class SweepDirection { kUp, kDown };

/// How the jammers' start channels are chosen (key `jammer.phase`).
enum class JammerPhase {
  kRandom,    ///< drawn from the seed, independently per jammer (two may share; the default)
  kAligned,   ///< every jammer starts on channel 0
  kSpread,    ///< jammer j starts on floor(j M / count)
  kExplicit,  ///< `start_channels` lists them
};

/// The jammers (MODEL §1: 3 ground jammers sweeping upward, one slot per channel).
struct JammerConfig {
  int count = 3;
  JammerPattern pattern = JammerPattern::kSweep;
  double power_dbm = 60.0;  ///< P_J
  /// Time on one channel, in slots (> 0); 1 = the paper's one slot per channel.
  double dwell_slots = 1.0;
  /// Hop phase offset in slots, in [0, dwell_slots): jammers hop at epoch + offset + k dwell
  /// for k = 1, 2, ... (0 = hops on slot boundaries, the paper).
  double hop_offset_slots = 0.0;
  SweepDirection direction = SweepDirection::kUp;
  JammerPhase phase = JammerPhase::kRandom;
  std::vector<int> start_channels;  ///< with phase = explicit: one per jammer, in [0, M)
  /// Explicit ground positions (one per jammer); empty = drawn from the seed inside the area
  /// at least `min_gcs_distance_m` from the GCS.
  std::vector<Point> positions_m;
  double min_gcs_distance_m = 500.0;
  int reactive_window_slots = 10;  ///< k of the reactive pattern
  /// Exp(1) small-scale fading on the jammer -> GCS link (MODEL §4); false fixes f = 1.
  bool fading = true;
  /// Between slot runs (upload windows) the jammers' clocks stop and the next run's first slot
  /// brings them to their state in one step (JammerBank::resume): the same channels as hop by
  /// hop for sweeping and reactive jammers, the same law (other draws) for random hopping.
  /// false runs every hop as a kernel event (the reference the benchmark compares).
  bool fast_forward = true;
};

/// Radio parameters (MODEL §1 and §4). The UAVs' positions and altitude are not configuration:
/// they come in at run time (SlotEngine::set_uav_positions).
struct RadioConfig {
  int channels = 16;                              ///< M
  double carrier_hz = 2e9;                        ///< f_c
  double bandwidth_hz = 1e6;                      ///< B, per channel
  double tx_power_dbm = 23.0;                     ///< P_u
  double noise_psd_dbm_per_mhz = -100.0;          ///< sigma^2
  double b1 = 0.13;                               ///< LoS S-curve slope b (MODEL §4: b = b_1)
  double b2 = 11.9;                               ///< LoS S-curve offset a (MODEL §4: a = b_2)
  double los_excess_db = 0.0;                     ///< eta_LoS (paper: 0)
  double nlos_excess_db = 20.0;                   ///< psi_NLoS
  Environment environment = Environment::kPaper;  ///< non-paper presets override b1..nlos
  LossAverage loss_average = LossAverage::kDb;
  RssiModel rssi_model = RssiModel::kGcs;
  double tau_0 = 0.9;             ///< relative upload threshold, in (0, 1]
  double switch_penalty = 0.1;    ///< varsigma_0, in [0, 1]
  double slot_s = 0.1;            ///< spectrum slot length
  int upload_slots = 10;          ///< N_c
  /// A listen-only slot opens every upload window: no UAV transmits, and its RSSI (the jammers
  /// and noise alone, as a radio senses before it sends) is the observation of the window's
  /// first upload slot; the N_c upload slots follow it. false: the paper's literal window of
  /// N_c slots, whose first slot sees the previous window's last RSSI (a cycle earlier).
  bool sensing_slot = true;
  double area_side_m = 5000.0;    ///< square area (for the GCS and jammer placement)
  std::optional<double> gcs_x_m;  ///< GCS position; default the area centre
  std::optional<double> gcs_y_m;
  JammerConfig jammer;
};

/// Every problem with `cfg`, each naming its scenario key, value and allowed range, e.g.
/// {"radio.tau_0", "1.3", "must be in (0, 1]"}. Empty when the configuration is usable.
ConfigProblems validate(const RadioConfig& cfg);

/// The resolved air-to-ground constants: the preset of `cfg.environment`, or b2/b1/excesses.
AirToGroundParams air_to_ground_params(const RadioConfig& cfg);
/// The GCS ground position (the area centre unless gcs_x_m / gcs_y_m are set).
Point gcs_position(const RadioConfig& cfg);
/// The slot length as kernel time (rounded to the nanosecond).
des::Time slot_length(const RadioConfig& cfg);
/// Slots one upload window occupies: N_c, plus the sensing slot when there is one.
int window_slots(const RadioConfig& cfg);
/// The jammer dwell and hop offset as kernel time.
des::Time jammer_dwell(const RadioConfig& cfg);
des::Time jammer_hop_offset(const RadioConfig& cfg);

/// The jammers' start channels per `cfg.jammer.phase`; random phases draw from `rng`.
std::vector<int> jammer_start_channels(const RadioConfig& cfg, des::Rng& rng);
/// The jammers' positions: the explicit list, or uniform draws in the area at least
/// min_gcs_distance_m from the GCS (rejection sampling from `rng`).
std::vector<Point> jammer_positions(const RadioConfig& cfg, des::Rng& rng);

/// Scenario spellings: "gcs"/"uav"; "sweep"/"random"/"reactive"; "up"/"down";
/// "random"/"aligned"/"spread"/"explicit". parse_* return nullopt for unknown text.
std::string_view to_string(RssiModel v);
std::string_view to_string(JammerPattern v);
std::string_view to_string(SweepDirection v);
std::string_view to_string(JammerPhase v);
std::optional<RssiModel> parse_rssi_model(std::string_view s);
std::optional<JammerPattern> parse_jammer_pattern(std::string_view s);
std::optional<SweepDirection> parse_sweep_direction(std::string_view s);
std::optional<JammerPhase> parse_jammer_phase(std::string_view s);

}  // namespace cosearch::radio
