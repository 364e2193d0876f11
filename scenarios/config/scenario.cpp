#include "scenarios/config/scenario.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include <fmt/format.h>

#include "des/error.h"
#include "radio/channel_model.h"
#include "scenarios/config/ini.h"

namespace cosearch::scenarios {
namespace {

// ---- value parsing: strict, whole-string, with messages that say what is expected ----------

struct BadValue {
  std::string what;
};

using ini::starts_comment;
using ini::trim;

double to_real(std::string_view s, std::string_view unit = {}) {
  s = trim(s);
  double v = 0;
  const auto* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (s.empty() || ec != std::errc{} || p != end || !std::isfinite(v)) {
    throw BadValue{unit.empty() ? "expected a number" : fmt::format("expected a number in {}", unit)};
  }
  return v;
}

std::int64_t to_int64(std::string_view s) {
  s = trim(s);
  std::int64_t v = 0;
  const auto* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (s.empty() || ec != std::errc{} || p != end) throw BadValue{"expected a whole number"};
  return v;
}

int to_int(std::string_view s) {
  const std::int64_t v = to_int64(s);
  if (v < -1000000000 || v > 1000000000) throw BadValue{"expected a whole number of sensible size"};
  return static_cast<int>(v);
}

std::uint64_t to_uint64(std::string_view s) {
  s = trim(s);
  std::uint64_t v = 0;
  const auto* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (s.empty() || ec != std::errc{} || p != end) {
    throw BadValue{"expected a whole number in [0, 2^64)"};
  }
  return v;
}

bool to_bool(std::string_view s) {
  s = trim(s);
  if (s == "true" || s == "1" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "0" || s == "no" || s == "off") return false;
  throw BadValue{"expected true or false"};
}

// A teacher for imitation or its anchor (mission::make_search_policy's names); `or_empty`
// also takes the empty text, which leaves the choice to learning.imitation_teacher.
std::string teacher_name(std::string_view v, bool or_empty) {
  std::string name(trim(v));
  if (name == "greedy" || name == "tour" || name == "rollout" || name == "oracle-tour" ||
      (or_empty && name.empty())) {
    return name;
  }
  throw BadValue{or_empty ? "expected greedy, tour, rollout, oracle-tour or nothing"
                          : "expected greedy, tour, rollout or oracle-tour"};
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const auto p = s.find(sep, start);
    out.push_back(trim(s.substr(start, p == std::string_view::npos ? s.npos : p - start)));
    if (p == std::string_view::npos) break;
    start = p + 1;
  }
  if (out.size() == 1 && out[0].empty()) out.clear();
  return out;
}

/// "x,y; x,y; ..." as pairs.
template <class T, class F>
std::vector<T> to_pairs(std::string_view s, F make) {
  std::vector<T> out;
  for (std::string_view item : split(s, ';')) {
    const auto xy = split(item, ',');
    if (xy.size() != 2) throw BadValue{"expected a list of pairs \"x,y; x,y; ...\""};
    out.push_back(make(xy[0], xy[1]));
  }
  return out;
}

std::string fmt_real(double v) { return fmt::format("{}", v); }
std::string fmt_bool(bool v) { return v ? "true" : "false"; }

template <class E>
std::string enum_choices(std::initializer_list<E> all) {
  std::string out;
  for (E e : all) {
    if (!out.empty()) out += ", ";
    out += std::string(radio::to_string(e));
  }
  return out;
}

// ---- the key table --------------------------------------------------------------------------

struct KeyDef {
  std::string key;
  std::string kind;
  std::string help;
  std::function<void(Scenario&, std::string_view)> set;
  std::function<std::string(const Scenario&)> get;
};

#define COSEARCH_REAL(KEY, FIELD, UNIT, HELP)                                               \
  KeyDef {                                                                                  \
    KEY, "real", HELP, [](Scenario& s, std::string_view v) { s.FIELD = to_real(v, UNIT); }, \
        [](const Scenario& s) { return fmt_real(s.FIELD); }                                 \
  }
#define COSEARCH_INT(KEY, FIELD, HELP)                                               \
  KeyDef {                                                                           \
    KEY, "integer", HELP, [](Scenario& s, std::string_view v) { s.FIELD = to_int(v); }, \
        [](const Scenario& s) { return fmt::format("{}", s.FIELD); }                 \
  }
#define COSEARCH_BOOL(KEY, FIELD, HELP)                                              \
  KeyDef {                                                                           \
    KEY, "bool", HELP, [](Scenario& s, std::string_view v) { s.FIELD = to_bool(v); }, \
        [](const Scenario& s) { return fmt_bool(s.FIELD); }                          \
  }

// A key naming one of an enum's values: PARSE reads a name, radio::to_string writes it,
// the values after HELP are the ones the error message lists.
#define COSEARCH_ENUM(KEY, FIELD, PARSE, HELP, ...)                                 \
  KeyDef {                                                                          \
    KEY, "text", HELP,                                                              \
        [](Scenario& s, std::string_view v) {                                       \
          auto e = PARSE(trim(v));                                                  \
          if (!e) throw BadValue{"expected one of " + enum_choices({__VA_ARGS__})}; \
          s.FIELD = *e;                                                             \
        },                                                                          \
        [](const Scenario& s) { return std::string(radio::to_string(s.FIELD)); }    \
  }

// A real key that may be left empty (the field is then unset).
#define COSEARCH_OPTIONAL_REAL(KEY, FIELD, UNIT, HELP)                                 \
  KeyDef {                                                                             \
    KEY, "real", HELP,                                                                 \
        [](Scenario& s, std::string_view v) {                                          \
          if (trim(v).empty()) {                                                       \
            s.FIELD.reset();                                                           \
          } else {                                                                     \
            s.FIELD = to_real(v, UNIT);                                                \
          }                                                                            \
        },                                                                             \
        [](const Scenario& s) { return s.FIELD ? fmt_real(*s.FIELD) : std::string(); } \
  }

std::string cells_text(const std::vector<mission::Cell>& cells) {
  std::string out;
  for (const auto& c : cells) out += fmt::format("{}{},{}", out.empty() ? "" : "; ", c.x, c.y);
  return out;
}

void add_area_keys(std::vector<KeyDef>& t) {
  t.push_back(KeyDef{"area.size_m", "real", "side of a square area (sets width_m and height_m)",
                     [](Scenario& s, std::string_view v) {
                       s.mission.area.width_m = s.mission.area.height_m = to_real(v, "metres");
                     },
                     nullptr});
  t.push_back(COSEARCH_REAL("area.width_m", mission.area.width_m, "metres", "area extent along x"));
  t.push_back(
      COSEARCH_REAL("area.height_m", mission.area.height_m, "metres", "area extent along y"));
  t.push_back(COSEARCH_REAL("area.cell_m", mission.area.cell_m, "metres",
                            "grid cell side L = distance flown in one search cycle"));
}

void add_uav_keys(std::vector<KeyDef>& t) {
  t.push_back(COSEARCH_INT("uav.count", mission.uav.count, "number of UAVs N"));
  t.push_back(COSEARCH_REAL("uav.altitude_m", mission.uav.altitude_m, "metres", "altitude H"));
  t.push_back(COSEARCH_REAL("uav.speed_mps", mission.uav.speed_mps, "m/s", "speed v"));
  t.push_back(KeyDef{"uav.start_cells", "list",
                     "start cells \"x,y; x,y; ...\" (empty: spread along the south edge)",
                     [](Scenario& s, std::string_view v) {
                       s.mission.uav.start_cells =
                           to_pairs<mission::Cell>(v, [](std::string_view x, std::string_view y) {
                             return mission::Cell{to_int(x), to_int(y)};
                           });
                     },
                     [](const Scenario& s) { return cells_text(s.mission.uav.start_cells); }});
  t.push_back(COSEARCH_INT("uav.start_heading", mission.uav.start_heading,
                           "initial heading 0..7 counter-clockwise from east (2 = north)"));
}

void add_sensor_keys(std::vector<KeyDef>& t) {
  t.push_back(COSEARCH_REAL("sensor.radius_m", mission.sensor.radius_m, "metres",
                            "detection radius r_c (horizontal)"));
  t.push_back(COSEARCH_REAL("sensor.p_d", mission.sensor.p_d, "", "detection probability P_d"));
  t.push_back(COSEARCH_REAL("sensor.p_f", mission.sensor.p_f, "", "false-alarm probability P_f"));
  t.push_back(COSEARCH_BOOL("sensor.noiseless", mission.sensor.noiseless,
                            "what-if: every reading is the truth; the maps still update with "
                            "the increments of p_d and p_f"));
}

void add_tpm_keys(std::vector<KeyDef>& t) {
  t.push_back(COSEARCH_REAL("tpm.eta_0", mission.tpm.eta_0, "", "absence threshold"));
  t.push_back(COSEARCH_REAL("tpm.eta_1", mission.tpm.eta_1, "", "presence threshold"));
  t.push_back(COSEARCH_REAL("tpm.q_clamp", mission.tpm.q_clamp, "", "log-odds bound |Q|"));
  t.push_back(COSEARCH_REAL("tpm.k_q", mission.tpm.k_q, "", "uncertainty exp(-k_q |Q|)"));
  t.push_back(COSEARCH_REAL("tpm.sigma_0_cells", mission.tpm.sigma_0_cells, "cells",
                            "prior spread along x (Eq. 47)"));
  t.push_back(COSEARCH_REAL("tpm.sigma_1_cells", mission.tpm.sigma_1_cells, "cells",
                            "prior spread along y (Eq. 47)"));
  t.push_back(COSEARCH_INT("tpm.targets", mission.tpm.targets, "stationary targets"));
  t.push_back(COSEARCH_INT("tpm.min_target_separation", mission.tpm.min_target_separation,
                           "Chebyshev distance between targets, cells"));
  t.push_back(COSEARCH_BOOL("tpm.targets_on_border", mission.tpm.targets_on_border,
                            "allow targets on border cells"));
  t.push_back(COSEARCH_REAL("tpm.prior_error_sigma", mission.tpm.prior_error_sigma, "cells",
                            "Gaussian error of the prior centres"));
  t.push_back(KeyDef{"tpm.layout_seed", "integer",
                     "empty: a new target layout per episode; a seed: every episode searches "
                     "the layout drawn from it (the paper's fixed training environment)",
                     [](Scenario& s, std::string_view v) {
                       if (trim(v).empty())
                         s.mission.tpm.layout_seed.reset();
                       else
                         s.mission.tpm.layout_seed = to_uint64(v);
                     },
                     [](const Scenario& s) {
                       return s.mission.tpm.layout_seed
                                  ? fmt::format("{}", *s.mission.tpm.layout_seed)
                                  : std::string();
                     }});
  t.push_back(COSEARCH_BOOL("tpm.freeze_resolved", mission.tpm.freeze_resolved,
                            "resolved cells take no further updates"));
  t.push_back(COSEARCH_BOOL("tpm.retain_unsent_updates", mission.tpm.retain_unsent_updates,
                            "a failed upload's increments wait for the next upload"));
}

void add_timing_keys(std::vector<KeyDef>& t) {
  t.push_back(COSEARCH_REAL("timing.cycle_s", mission.timing.cycle_s, "seconds",
                            "search decision cycle T_S"));
  t.push_back(COSEARCH_REAL("timing.sense_offset_s", mission.timing.sense_offset_s, "seconds",
                            "T1 sense, after the cycle start"));
  t.push_back(COSEARCH_REAL("timing.upload_offset_s", mission.timing.upload_offset_s, "seconds",
                            "T2 upload window start"));
  t.push_back(COSEARCH_REAL("timing.fuse_offset_s", mission.timing.fuse_offset_s, "seconds",
                            "T3 fusion at the GCS"));
  t.push_back(COSEARCH_REAL("timing.broadcast_offset_s", mission.timing.broadcast_offset_s,
                            "seconds", "T4 broadcast of the GTPM"));
  t.push_back(COSEARCH_REAL("timing.decide_offset_s", mission.timing.decide_offset_s, "seconds",
                            "heading decision and move"));
}

void add_radio_keys(std::vector<KeyDef>& t) {
  t.push_back(COSEARCH_INT("radio.channels", radio.channels, "channels M"));
  t.push_back(COSEARCH_REAL("radio.carrier_hz", radio.carrier_hz, "Hz", "carrier f_c"));
  t.push_back(COSEARCH_REAL("radio.bandwidth_hz", radio.bandwidth_hz, "Hz", "channel bandwidth B"));
  t.push_back(COSEARCH_REAL("radio.tx_power_dbm", radio.tx_power_dbm, "dBm", "UAV power P_u"));
  t.push_back(COSEARCH_REAL("radio.noise_psd_dbm_per_mhz", radio.noise_psd_dbm_per_mhz, "dBm/MHz",
                            "noise power spectral density sigma^2"));
  t.push_back(COSEARCH_REAL("radio.b1", radio.b1, "", "LoS S-curve slope b"));
  t.push_back(COSEARCH_REAL("radio.b2", radio.b2, "", "LoS S-curve offset a"));
  t.push_back(COSEARCH_REAL("radio.los_excess_db", radio.los_excess_db, "dB", "LoS excess loss"));
  t.push_back(COSEARCH_REAL("radio.nlos_excess_db", radio.nlos_excess_db, "dB",
                            "NLoS excess loss psi_NLoS"));
  t.push_back(COSEARCH_ENUM(
      "radio.environment", radio.environment, radio::parse_environment,
      "air-to-ground constants: paper, suburban, urban, dense_urban, high_rise",
      radio::Environment::kPaper, radio::Environment::kSuburban, radio::Environment::kUrban,
      radio::Environment::kDenseUrban, radio::Environment::kHighRise));
  t.push_back(COSEARCH_ENUM("radio.loss_average", radio.loss_average, radio::parse_loss_average,
                            "mean path loss averaged in dB (the paper) or linear powers",
                            radio::LossAverage::kDb, radio::LossAverage::kLinear));
  t.push_back(COSEARCH_ENUM("radio.rssi_model", radio.rssi_model, radio::parse_rssi_model,
                            "RSSI seen by a UAV: gcs (the paper) or uav", radio::RssiModel::kGcs,
                            radio::RssiModel::kUav));
  t.push_back(COSEARCH_REAL("radio.tau_0", radio.tau_0, "", "upload success threshold (relative)"));
  t.push_back(COSEARCH_REAL("radio.switch_penalty", radio.switch_penalty, "",
                            "channel-switch penalty varsigma_0"));
  t.push_back(COSEARCH_REAL("radio.slot_s", radio.slot_s, "seconds", "spectrum slot length"));
  t.push_back(COSEARCH_INT("radio.upload_slots", radio.upload_slots,
                           "spectrum slots N_c in the upload window T2"));
  t.push_back(COSEARCH_BOOL("radio.sensing_slot", radio.sensing_slot,
                            "a listen-only slot opens each upload window (false: the paper's "
                            "N_c slots alone)"));
  t.push_back(COSEARCH_OPTIONAL_REAL("radio.gcs_x_m", radio.gcs_x_m, "metres",
                                     "GCS position x (empty: the area centre)"));
  t.push_back(COSEARCH_OPTIONAL_REAL("radio.gcs_y_m", radio.gcs_y_m, "metres",
                                     "GCS position y (empty: the area centre)"));
}

void add_jammer_keys(std::vector<KeyDef>& t) {
  t.push_back(COSEARCH_INT("jammer.count", radio.jammer.count, "ground jammers"));
  t.push_back(COSEARCH_ENUM("jammer.pattern", radio.jammer.pattern, radio::parse_jammer_pattern,
                            "sweep (the paper), random or reactive", radio::JammerPattern::kSweep,
                            radio::JammerPattern::kRandom, radio::JammerPattern::kReactive));
  t.push_back(COSEARCH_REAL("jammer.power_dbm", radio.jammer.power_dbm, "dBm", "jammer power P_J"));
  t.push_back(COSEARCH_REAL("jammer.dwell_slots", radio.jammer.dwell_slots, "slots",
                            "time on one channel"));
  t.push_back(COSEARCH_REAL("jammer.hop_offset_slots", radio.jammer.hop_offset_slots, "slots",
                            "hop phase offset against the slot clock"));
  t.push_back(COSEARCH_ENUM("jammer.direction", radio.jammer.direction,
                            radio::parse_sweep_direction, "sweep direction: up or down",
                            radio::SweepDirection::kUp, radio::SweepDirection::kDown));
  t.push_back(COSEARCH_ENUM("jammer.phase", radio.jammer.phase, radio::parse_jammer_phase,
                            "start channels: random (from the seed), aligned, spread or explicit",
                            radio::JammerPhase::kRandom, radio::JammerPhase::kAligned,
                            radio::JammerPhase::kSpread, radio::JammerPhase::kExplicit));
  t.push_back(KeyDef{"jammer.start_channels", "list",
                     "with phase = explicit: one start channel per jammer, \"3, 7, 11\"",
                     [](Scenario& s, std::string_view v) {
                       s.radio.jammer.start_channels.clear();
                       for (auto item : split(v, ','))
                         s.radio.jammer.start_channels.push_back(to_int(item));
                     },
                     [](const Scenario& s) {
                       return fmt::format("{}", fmt::join(s.radio.jammer.start_channels, ", "));
                     }});
  t.push_back(KeyDef{"jammer.positions_m", "list",
                     "jammer ground positions \"x,y; x,y\" (empty: drawn from the seed)",
                     [](Scenario& s, std::string_view v) {
                       s.radio.jammer.positions_m =
                           to_pairs<radio::Point>(v, [](std::string_view x, std::string_view y) {
                             return radio::Point{to_real(x, "metres"), to_real(y, "metres")};
                           });
                     },
                     [](const Scenario& s) {
                       std::string out;
                       for (const auto& p : s.radio.jammer.positions_m) {
                         out += fmt::format("{}{},{}", out.empty() ? "" : "; ", p.x_m, p.y_m);
                       }
                       return out;
                     }});
  t.push_back(COSEARCH_REAL("jammer.min_gcs_distance_m", radio.jammer.min_gcs_distance_m, "metres",
                            "drawn jammers stand at least this far from the GCS"));
  t.push_back(COSEARCH_INT("jammer.reactive_window_slots", radio.jammer.reactive_window_slots,
                           "reactive jammer: slots of channel use it looks back on"));
  t.push_back(COSEARCH_BOOL("jammer.fading", radio.jammer.fading,
                            "Exp(1) small-scale fading on the jammer-to-GCS link"));
  t.push_back(COSEARCH_BOOL("jammer.fast_forward", radio.jammer.fast_forward,
                            "advance the jammers in one step between slot runs (false: "
                            "every hop is a kernel event)"));
}

void add_learning_keys(std::vector<KeyDef>& t) {
  auto int_list = [](std::vector<int> LearningConfig::*field, const char* key, const char* help) {
    return KeyDef{key, "list", help,
                  [field](Scenario& s, std::string_view v) {
                    std::vector<int> out;
                    for (auto item : split(v, ',')) {
                      const int n = to_int(item);
                      if (n < 1 || n > 65536)
                        throw BadValue{"expected positive layer widths, \"64, 64\""};
                      out.push_back(n);
                    }
                    s.learning.*field = std::move(out);
                  },
                  [field](const Scenario& s) {
                    return fmt::format("{}", fmt::join(s.learning.*field, ", "));
                  }};
  };
  t.push_back(int_list(&LearningConfig::spectrum_hidden, "learning.spectrum_hidden",
                       "spectrum actor and critic hidden widths"));
  t.push_back(int_list(&LearningConfig::search_conv, "learning.search_conv",
                       "search nets: 3x3 conv channels on the map (empty: none)"));
  t.push_back(int_list(&LearningConfig::search_hidden, "learning.search_hidden",
                       "search nets: hidden widths after the map"));
  t.push_back(KeyDef{"learning.search_obs", "text",
                     "search observation: ego (windows of the work left centred on the UAV) "
                     "or map (the LTPM as p, the paper's)",
                     [](Scenario& s, std::string_view v) {
                       const std::string_view w = trim(v);
                       if (w == "map") {
                         s.learning.search_obs = SearchObs::kMap;
                       } else if (w == "ego") {
                         s.learning.search_obs = SearchObs::kEgo;
                       } else {
                         throw BadValue{"expected one of map, ego"};
                       }
                     },
                     [](const Scenario& s) {
                       return std::string(s.learning.search_obs == SearchObs::kEgo ? "ego" : "map");
                     }});
  t.push_back(COSEARCH_BOOL("learning.spectrum_windows", learning.spectrum_windows,
                            "spectrum task in upload windows, as the co-simulation plays "
                            "(false: contiguous slots)"));
  t.push_back(KeyDef{"learning.spectrum_jammer_counts", "list",
                     "spectrum task: each episode's jammer count drawn from this list, "
                     "\"0, 1, 2, 3, 4, 5, 6\" (empty: jammer.count)",
                     [](Scenario& s, std::string_view v) {
                       std::vector<int> out;
                       for (auto item : split(v, ',')) {
                         const int n = to_int(item);
                         if (n < 0 || n > 64) throw BadValue{"expected jammer counts in [0, 64]"};
                         out.push_back(n);
                       }
                       s.learning.spectrum_jammer_counts = std::move(out);
                     },
                     [](const Scenario& s) {
                       return fmt::format("{}", fmt::join(s.learning.spectrum_jammer_counts, ", "));
                     }});
  t.push_back(COSEARCH_REAL("learning.search_time_cost", learning.search_time_cost, "",
                            "search reward cost per cycle (MODEL §5's optional time cost)"));
  t.push_back(COSEARCH_BOOL("learning.search_teammates", learning.search_teammates,
                            "search ego view: 2 more channels with the teammates' cells "
                            "(false: the paper's o_i)"));
  t.push_back(COSEARCH_BOOL("learning.search_teammate_headings", learning.search_teammate_headings,
                            "search ego view with teammates: 2 more channels with the cell each "
                            "teammate reaches next on its last heading"));
  t.push_back(COSEARCH_REAL("learning.search_shaping", learning.search_shaping, "",
                            "search reward: potential-based shaping toward the nearest "
                            "unresolved cell (0: none)"));
  t.push_back(COSEARCH_BOOL("learning.share_parameters", learning.share_parameters,
                            "PPO: one actor and critic for all agents, with an agent one-hot"));
  t.push_back(COSEARCH_INT(
      "learning.imitation_episodes", learning.imitation_episodes,
      "MAPPO/IPPO, search: first episodes imitate learning.imitation_teacher (DAgger), then "
      "PPO (0: pure PPO)"));
  t.push_back(COSEARCH_INT(
      "learning.imitation_memory", learning.imitation_memory,
      "imitation: DAgger's aggregate, the last N labelled samples per network that every "
      "imitation update draws from (0: its own rollout only)"));
  t.push_back(COSEARCH_REAL(
      "learning.imitation_anchor", learning.imitation_anchor, "",
      "MAPPO/IPPO, search: after the imitation, PPO's actor loss gains this times the "
      "cross-entropy of the teacher's labels (learning.anchor_teacher) on the states visited (0: "
      "plain PPO)"));
  t.push_back(
      KeyDef{"learning.imitation_teacher", "text",
             "search policy that learning.imitation_episodes imitates: greedy, tour, rollout or "
             "oracle-tour (it knows the layout: a privileged teacher)",
             [](Scenario& s, std::string_view v) {
               s.learning.imitation_teacher = teacher_name(v, false);
             },
             [](const Scenario& s) { return s.learning.imitation_teacher; }});
  t.push_back(KeyDef{
      "learning.anchor_teacher", "text",
      "search policy whose labels learning.imitation_anchor keeps beside PPO: greedy, tour, "
      "rollout or oracle-tour; empty (the default): learning.imitation_teacher",
      [](Scenario& s, std::string_view v) { s.learning.anchor_teacher = teacher_name(v, true); },
      [](const Scenario& s) { return s.learning.anchor_teacher; }});
  t.push_back(COSEARCH_REAL("learning.spectrum_actor_lr", learning.spectrum_actor_lr, "",
                            "Adam learning rate"));
  t.push_back(COSEARCH_REAL("learning.spectrum_critic_lr", learning.spectrum_critic_lr, "",
                            "Adam learning rate"));
  t.push_back(COSEARCH_REAL("learning.search_actor_lr", learning.search_actor_lr, "",
                            "Adam learning rate"));
  t.push_back(COSEARCH_REAL("learning.search_critic_lr", learning.search_critic_lr, "",
                            "Adam learning rate"));
    // [learning]: the learners' hyperparameters (docs/QMIX.md; PpoConfig and QmixConfig hold
    // the same defaults). Validated in validate_learning().
    t.push_back(COSEARCH_REAL("learning.gamma", learning.gamma, "", "discount factor (every algorithm)"));
    t.push_back(COSEARCH_REAL("learning.adam_eps", learning.adam_eps, "", "Adam epsilon (every algorithm)"));
    t.push_back(COSEARCH_REAL("learning.ppo_gae_lambda", learning.ppo_gae_lambda, "", "MAPPO/IPPO: GAE lambda"));
    t.push_back(COSEARCH_REAL("learning.ppo_clip", learning.ppo_clip, "", "MAPPO/IPPO: clip ratio epsilon"));
    t.push_back(COSEARCH_INT("learning.ppo_epochs", learning.ppo_epochs, "MAPPO/IPPO: passes over each rollout"));
    t.push_back(COSEARCH_INT("learning.ppo_minibatches", learning.ppo_minibatches, "MAPPO/IPPO: minibatches per pass"));
    t.push_back(COSEARCH_REAL("learning.ppo_entropy_coef", learning.ppo_entropy_coef, "", "MAPPO/IPPO: entropy bonus coefficient"));
    t.push_back(COSEARCH_REAL("learning.ppo_value_loss_coef", learning.ppo_value_loss_coef, "", "MAPPO/IPPO: value loss coefficient"));
    t.push_back(COSEARCH_REAL("learning.ppo_max_grad_norm", learning.ppo_max_grad_norm, "", "MAPPO/IPPO: gradient norm clip"));
    t.push_back(COSEARCH_REAL("learning.q_lr", learning.q_lr, "", "QMIX/IQL: Adam learning rate (both tasks)"));
    t.push_back(COSEARCH_INT("learning.q_buffer_steps", learning.q_buffer_steps, "QMIX/IQL: replay capacity in steps"));
    t.push_back(COSEARCH_INT("learning.q_batch_size", learning.q_batch_size, "QMIX/IQL: transitions per minibatch"));
    t.push_back(COSEARCH_INT("learning.q_update_every", learning.q_update_every, "QMIX/IQL: environment steps between update rounds"));
    t.push_back(COSEARCH_INT("learning.q_minibatches", learning.q_minibatches, "QMIX/IQL: gradient steps per update round"));
    t.push_back(COSEARCH_INT("learning.q_learning_starts", learning.q_learning_starts, "QMIX/IQL: transitions in the replay before the first update"));
    t.push_back(COSEARCH_INT("learning.q_target_update_steps", learning.q_target_update_steps, "QMIX/IQL: environment steps between target-network copies"));
    t.push_back(COSEARCH_REAL("learning.q_epsilon_start", learning.q_epsilon_start, "", "QMIX/IQL: exploration rate at the start"));
    t.push_back(COSEARCH_REAL("learning.q_epsilon_finish", learning.q_epsilon_finish, "", "QMIX/IQL: exploration rate after the anneal"));
    t.push_back(COSEARCH_REAL("learning.q_epsilon_anneal", learning.q_epsilon_anneal, "", "QMIX/IQL: fraction of the run's episodes over which epsilon falls linearly"));
    t.push_back(COSEARCH_BOOL("learning.q_double", learning.q_double, "QMIX/IQL: double Q (the online net picks the next action)"));
    t.push_back(COSEARCH_REAL("learning.q_max_grad_norm", learning.q_max_grad_norm, "", "QMIX/IQL: gradient norm clip"));
    t.push_back(COSEARCH_INT("learning.q_mixer_embed", learning.q_mixer_embed, "QMIX: mixing network width"));
    t.push_back(COSEARCH_INT("learning.q_hypernet_embed", learning.q_hypernet_embed, "QMIX: hypernetwork hidden width"));
}

void add_run_keys(std::vector<KeyDef>& t) {
  t.push_back(KeyDef{"run.seed", "integer",
                     "the scenario seed: every random stream derives from it",
                     [](Scenario& s, std::string_view v) { s.run.seed = to_uint64(v); },
                     [](const Scenario& s) { return fmt::format("{}", s.run.seed); }});
  t.push_back(COSEARCH_INT("run.episodes", run.episodes, "episodes to run"));
  t.push_back(COSEARCH_INT("run.max_cycles", mission.max_cycles, "search cycle limit per episode"));
  t.push_back(
      KeyDef{"run.trace", "text", "what to store: summary, cycles or full",
             [](Scenario& s, std::string_view v) {
               auto l = des::trace_level_from_name(trim(v));
               if (!l) throw BadValue{"expected one of summary, cycles, full"};
               s.run.trace = *l;
             },
             [](const Scenario& s) { return std::string(des::trace_level_name(s.run.trace)); }});
  t.push_back(KeyDef{"run.spectrum", "text", "channel policy name or checkpoint file",
                     [](Scenario& s, std::string_view v) { s.run.spectrum = std::string(trim(v)); },
                     [](const Scenario& s) { return s.run.spectrum; }});
  t.push_back(KeyDef{"run.search", "text", "search policy name or checkpoint file",
                     [](Scenario& s, std::string_view v) { s.run.search = std::string(trim(v)); },
                     [](const Scenario& s) { return s.run.search; }});
  t.push_back(COSEARCH_INT("run.rollout_samples", mission.rollout.samples,
                           "rollout search policy: simulations per candidate action"));
  t.push_back(COSEARCH_REAL("run.rollout_margin", mission.rollout.margin, "cycles",
                            "rollout search policy: cycles an action must save on average to "
                            "replace greedy's"));
}

// One table per section ([area], [uav], ...); `cosearch keys` and the resolved scenario text
// list the keys in this order.
const std::vector<KeyDef>& key_table() {
  static const std::vector<KeyDef> table = [] {
    std::vector<KeyDef> t;
    add_area_keys(t);
    add_uav_keys(t);
    add_sensor_keys(t);
    add_tpm_keys(t);
    add_timing_keys(t);
    add_radio_keys(t);
    add_jammer_keys(t);
    add_learning_keys(t);
    add_run_keys(t);
    return t;
  }();
  return table;
}
#undef COSEARCH_REAL
#undef COSEARCH_INT
#undef COSEARCH_BOOL
#undef COSEARCH_ENUM
#undef COSEARCH_OPTIONAL_REAL

const KeyDef* find_key(std::string_view key) {
  for (const KeyDef& k : key_table()) {
    if (k.key == key) return &k;
  }
  return nullptr;
}

std::string nearest_key(std::string_view key) {
  // A hint for typos: the known key with the longest common prefix in the same section.
  std::string best;
  std::size_t best_len = 0;
  for (const KeyDef& k : key_table()) {
    std::size_t n = 0;
    while (n < k.key.size() && n < key.size() && k.key[n] == key[n]) ++n;
    if (n > best_len) {
      best_len = n;
      best = k.key;
    }
  }
  const auto dot = key.find('.');
  return dot != std::string_view::npos && best_len > dot + 1 ? best : std::string();
}

void set_key(Scenario& s, const std::string& key, std::string_view value, const std::string& where) {
  const KeyDef* def = find_key(key);
  if (def == nullptr) {
    const std::string hint = nearest_key(key);
    throw InputError(where, key, std::string(trim(value)),
                     hint.empty() ? "unknown key (`cosearch keys` lists them)"
                                  : fmt::format("unknown key; did you mean {}?", hint));
  }
  try {
    // Every value must read back from the resolved text as written: no control characters,
    // and no # or ; where the file reader would take it for a comment (overrides bypass it).
    const std::string_view v = trim(value);
    for (std::size_t i = 0; i < v.size(); ++i) {
      const char c = v[i];
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t') throw BadValue{"control character in the value"};
      if (starts_comment(v, i)) {
        throw BadValue{"a value may not hold # or ; at its start or after a space or = (they "
                       "start comments)"};
      }
    }
    def->set(s, value);
  } catch (const BadValue& e) {
    throw InputError(where, key, std::string(trim(value)), e.what);
  }
  s.origins[key] = KeyOrigin{where, std::string(trim(value))};
}

void apply_text(Scenario& s, std::string_view text, const std::string& name) {
  std::string section;
  std::map<std::string, int> seen;
  ini::for_each_line(text, name, [&](const ini::Line& line) {
    if (line.is_section) {
      section = std::string(line.section);
      bool known = false;
      for (const KeyDef& k : key_table()) known = known || k.key.rfind(section + ".", 0) == 0;
      if (!known) {
        throw InputError(line.where, "", "",
                         fmt::format("unknown section [{}] (sections: area, uav, sensor, tpm, "
                                     "timing, radio, jammer, learning, run)", section));
      }
      return;
    }
    if (section.empty()) {
      throw InputError(line.where, std::string(line.key), std::string(line.value),
                       "key outside a [section]");
    }
    const std::string key = section + "." + std::string(line.key);
    if (auto it = seen.find(key); it != seen.end()) {
      throw InputError(line.where, key, std::string(line.value),
                       fmt::format("duplicate key (first set on line {})", it->second));
    }
    seen[key] = line.number;
    set_key(s, key, line.value, line.where);
  });
}

void apply_overrides(Scenario& s, const std::vector<Override>& overrides) {
  for (const Override& o : overrides) {
    set_key(s, o.key, o.value, "--" + o.key);
    s.overrides.push_back(o);
  }
}

// The learners' hyperparameters, each against its allowed range (docs/QMIX.md).
void validate_learning(const LearningConfig& l, ConfigProblems& problems) {
  auto real = [&](const char* key, double v, bool ok, const char* range) {
    if (!(ok && std::isfinite(v))) problems.push_back({key, fmt_real(v), range});
  };
  auto integer = [&](const char* key, int v, int lo, int hi) {
    if (v < lo || v > hi) {
      problems.push_back({key, fmt::format("{}", v), fmt::format("must be in [{}, {}]", lo, hi)});
    }
  };
  real("learning.gamma", l.gamma, l.gamma >= 0 && l.gamma <= 1, "must be in [0, 1]");
  real("learning.adam_eps", l.adam_eps, l.adam_eps > 0 && l.adam_eps < 1, "must be in (0, 1)");
  real("learning.ppo_gae_lambda", l.ppo_gae_lambda, l.ppo_gae_lambda >= 0 && l.ppo_gae_lambda <= 1,
       "must be in [0, 1]");
  real("learning.ppo_clip", l.ppo_clip, l.ppo_clip > 0 && l.ppo_clip < 1, "must be in (0, 1)");
  integer("learning.ppo_epochs", l.ppo_epochs, 1, 1000);
  integer("learning.ppo_minibatches", l.ppo_minibatches, 1, 65536);
  integer("learning.imitation_episodes", l.imitation_episodes, 0, 100'000'000);
  integer("learning.imitation_memory", l.imitation_memory, 0, 10'000'000);
  real("learning.imitation_anchor", l.imitation_anchor, l.imitation_anchor >= 0,
       "must be a finite number >= 0");
  real("learning.ppo_entropy_coef", l.ppo_entropy_coef, l.ppo_entropy_coef >= 0,
       "must be a finite number >= 0");
  real("learning.ppo_value_loss_coef", l.ppo_value_loss_coef, l.ppo_value_loss_coef > 0,
       "must be a finite number > 0");
  real("learning.ppo_max_grad_norm", l.ppo_max_grad_norm, l.ppo_max_grad_norm > 0,
       "must be a finite number > 0");
  real("learning.q_lr", l.q_lr, l.q_lr > 0 && l.q_lr < 1, "must be in (0, 1)");
  integer("learning.q_buffer_steps", l.q_buffer_steps, 2, 100'000'000);
  integer("learning.q_batch_size", l.q_batch_size, 1, 65536);
  integer("learning.q_update_every", l.q_update_every, 1, 1'000'000);
  integer("learning.q_minibatches", l.q_minibatches, 0, 1000);
  integer("learning.q_learning_starts", l.q_learning_starts, 1, std::max(1, l.q_buffer_steps));
  integer("learning.q_target_update_steps", l.q_target_update_steps, 1, 100'000'000);
  real("learning.q_epsilon_start", l.q_epsilon_start, l.q_epsilon_start >= 0 && l.q_epsilon_start <= 1,
       "must be in [0, 1]");
  real("learning.q_epsilon_finish", l.q_epsilon_finish,
       l.q_epsilon_finish >= 0 && l.q_epsilon_finish <= 1, "must be in [0, 1]");
  real("learning.q_epsilon_anneal", l.q_epsilon_anneal,
       l.q_epsilon_anneal >= 0 && l.q_epsilon_anneal <= 1, "must be in [0, 1]");
  real("learning.q_max_grad_norm", l.q_max_grad_norm, l.q_max_grad_norm > 0,
       "must be a finite number > 0");
  integer("learning.q_mixer_embed", l.q_mixer_embed, 1, 4096);
  integer("learning.q_hypernet_embed", l.q_hypernet_embed, 1, 4096);
}

void validate_all(Scenario& s, const std::string& name) {
  // The radio places jammers and the GCS in a square of side area_side_m.
  s.radio.area_side_m = s.mission.area.width_m;
  ConfigProblems problems;
  if (s.mission.area.width_m != s.mission.area.height_m) {
    problems.push_back({"area.height_m", fmt_real(s.mission.area.height_m),
                        fmt::format("must equal area.width_m = {} (the radio model places the "
                                    "GCS and jammers in a square area)", s.mission.area.width_m)});
  }
  if (s.run.episodes < 1) {
    problems.push_back({"run.episodes", fmt::format("{}", s.run.episodes), "must be at least 1"});
  }
  for (auto [lr_key, v] : {std::pair{"learning.spectrum_actor_lr", s.learning.spectrum_actor_lr},
                         std::pair{"learning.spectrum_critic_lr", s.learning.spectrum_critic_lr},
                         std::pair{"learning.search_actor_lr", s.learning.search_actor_lr},
                         std::pair{"learning.search_critic_lr", s.learning.search_critic_lr}}) {
    if (!(v > 0 && v < 1)) problems.push_back({lr_key, fmt_real(v), "must be in (0, 1)"});
  }
  if (!(s.learning.search_time_cost >= 0 && std::isfinite(s.learning.search_time_cost))) {
    problems.push_back({"learning.search_time_cost", fmt_real(s.learning.search_time_cost),
                        "must be a finite number >= 0"});
  }
  if (!(s.learning.search_shaping >= 0 && std::isfinite(s.learning.search_shaping))) {
    problems.push_back({"learning.search_shaping", fmt_real(s.learning.search_shaping),
                        "must be a finite number >= 0"});
  }
  if (s.learning.search_teammates && s.learning.search_obs != SearchObs::kEgo) {
    problems.push_back({"learning.search_teammates", "true", "needs learning.search_obs = ego"});
  }
  if (s.learning.search_teammate_headings && !s.learning.search_teammates) {
    problems.push_back(
        {"learning.search_teammate_headings", "true", "needs learning.search_teammates = true"});
  }
  if (!s.learning.spectrum_jammer_counts.empty() &&
      (!s.radio.jammer.positions_m.empty() || !s.radio.jammer.start_channels.empty())) {
    problems.push_back({"learning.spectrum_jammer_counts",
                        fmt::format("{}", fmt::join(s.learning.spectrum_jammer_counts, ", ")),
                        "needs jammer.positions_m and jammer.start_channels empty (one per "
                        "jammer, and the count varies)"});
  }
  if (s.learning.spectrum_hidden.empty()) {
    problems.push_back({"learning.spectrum_hidden", "", "needs at least one hidden layer"});
  }
  validate_learning(s.learning, problems);
  for (auto& p : radio::validate(s.radio)) problems.push_back(std::move(p));
  const double window_s = s.radio.slot_s * radio::window_slots(s.radio);
  for (auto& p : mission::validate(s.mission, s.radio.slot_s > 0 && s.radio.upload_slots > 0 ? window_s : 0.0)) {
    problems.push_back(std::move(p));
  }
  if (problems.empty()) return;
  // One line per problem; the first becomes the InputError, the rest follow it.
  auto where_of = [&](const std::string& key) {
    auto it = s.origins.find(key);
    if (it != s.origins.end()) return it->second.where;
    return name.empty() ? std::string("<defaults>") : name + " (default)";
  };
  std::string more;
  for (std::size_t i = 1; i < problems.size(); ++i) {
    more += fmt::format("\nerror: {}: {} = \"{}\": {}", where_of(problems[i].key), problems[i].key,
                        problems[i].value, problems[i].what);
  }
  throw InputError(where_of(problems[0].key), problems[0].key, problems[0].value,
                   problems[0].what + more);
}

}  // namespace

Scenario Scenario::parse(std::string_view text, const std::string& name,
                         const std::vector<Override>& overrides) {
  Scenario s;
  s.path = name;
  apply_text(s, text, name);
  apply_overrides(s, overrides);
  validate_all(s, name);
  return s;
}

Scenario Scenario::load(const std::string& path, const std::vector<Override>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "", "cannot read the scenario file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "", "", "error while reading the scenario file");
  return parse(ss.str(), path, overrides);
}

Scenario Scenario::defaults(const std::vector<Override>& overrides) {
  Scenario s;
  apply_overrides(s, overrides);
  validate_all(s, "");
  return s;
}

std::string Scenario::get(std::string_view key) const {
  const KeyDef* def = find_key(key);
  if (def == nullptr || !def->get) throw InputError("", std::string(key), "", "unknown key");
  return def->get(*this);
}

std::string Scenario::resolved_text() const {
  std::string out = "# cosearch scenario, every key resolved (defaults, file and overrides)\n";
  std::string section;
  for (const KeyDef& k : key_table()) {
    if (!k.get) continue;  // shorthands
    const auto dot = k.key.find('.');
    const std::string sec = k.key.substr(0, dot);
    if (sec != section) {
      out += fmt::format("\n[{}]\n", sec);
      section = sec;
    }
    out += fmt::format("{} = {}\n", k.key.substr(dot + 1), k.get(*this));
  }
  return out;
}

std::string Scenario::overrides_text() const {
  std::string out;
  for (const Override& o : overrides) out += fmt::format("{}{}={}", out.empty() ? "" : " ", o.key, o.value);
  return out;
}

std::vector<KeyInfo> scenario_keys() {
  std::vector<KeyInfo> out;
  for (const KeyDef& k : key_table()) out.push_back({k.key, k.kind, k.help});
  return out;
}

Override parse_override(std::string_view arg) {
  std::string_view a = arg;
  if (a.substr(0, 2) == "--") a.remove_prefix(2);
  const auto eq = a.find('=');
  if (eq == std::string_view::npos || eq == 0 || a.substr(0, eq).find('.') == std::string_view::npos) {
    throw InputError("", std::string(arg), "", "expected an override --section.key=value");
  }
  return Override{std::string(trim(a.substr(0, eq))), std::string(trim(a.substr(eq + 1)))};
}

}  // namespace cosearch::scenarios
