#include "radio/config.h"

#include <cmath>
#include <string>

#include <fmt/format.h>

namespace cosearch::radio {
namespace {

std::string num(double v) { return fmt::format("{}", v); }

struct Checker {
  ConfigProblems& out;
  void add(std::string key, std::string value, std::string what) {
    out.push_back(ConfigProblem{std::move(key), std::move(value), std::move(what)});
  }
  void positive(const char* key, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) add(key, num(v), "must be > 0");
  }
  void finite(const char* key, double v) {
    if (!std::isfinite(v)) add(key, num(v), "must be a finite number");
  }
};

}  // namespace

ConfigProblems validate(const RadioConfig& cfg) {
  ConfigProblems problems;
  Checker c{problems};
  if (cfg.channels < 1 || cfg.channels > 4096) {
    c.add("radio.channels", num(cfg.channels), "must be in [1, 4096]");
  }
  c.positive("radio.carrier_hz", cfg.carrier_hz);
  c.positive("radio.bandwidth_hz", cfg.bandwidth_hz);
  c.finite("radio.tx_power_dbm", cfg.tx_power_dbm);
  c.finite("radio.noise_psd_dbm_per_mhz", cfg.noise_psd_dbm_per_mhz);
  c.positive("radio.b1", cfg.b1);
  c.positive("radio.b2", cfg.b2);
  if (!(cfg.los_excess_db >= 0.0) || !std::isfinite(cfg.los_excess_db)) {
    c.add("radio.los_excess_db", num(cfg.los_excess_db), "must be >= 0 dB");
  }
  if (!(cfg.nlos_excess_db >= 0.0) || !std::isfinite(cfg.nlos_excess_db)) {
    c.add("radio.nlos_excess_db", num(cfg.nlos_excess_db), "must be >= 0 dB");
  }
  if (!(cfg.tau_0 > 0.0 && cfg.tau_0 <= 1.0))
    c.add("radio.tau_0", num(cfg.tau_0), "must be in (0, 1]");
  if (!(cfg.switch_penalty >= 0.0 && cfg.switch_penalty <= 1.0)) {
    c.add("radio.switch_penalty", num(cfg.switch_penalty), "must be in [0, 1]");
  }
  if (!(cfg.slot_s >= 1e-6 && cfg.slot_s <= 3600.0)) {
    c.add("radio.slot_s", num(cfg.slot_s), "must be in [1e-6, 3600] s");
  }
  if (cfg.upload_slots < 1) c.add("radio.upload_slots", num(cfg.upload_slots), "must be >= 1");
  c.positive("radio.area_side_m", cfg.area_side_m);
  for (auto [key, v] :
       {std::pair{"radio.gcs_x_m", cfg.gcs_x_m}, std::pair{"radio.gcs_y_m", cfg.gcs_y_m}}) {
    if (v && !(*v >= 0.0 && *v <= cfg.area_side_m)) {
      c.add(key, num(*v), fmt::format("must be in [0, {}] (inside the area)", cfg.area_side_m));
    }
  }

  const JammerConfig& j = cfg.jammer;
  if (j.count < 0 || j.count > 1024) c.add("jammer.count", num(j.count), "must be in [0, 1024]");
  c.finite("jammer.power_dbm", j.power_dbm);
  c.positive("jammer.dwell_slots", j.dwell_slots);
  if (!(j.hop_offset_slots >= 0.0 && j.hop_offset_slots < j.dwell_slots)) {
    c.add("jammer.hop_offset_slots", num(j.hop_offset_slots),
          fmt::format("must be in [0, dwell_slots = {})", j.dwell_slots));
  }
  if (j.phase == JammerPhase::kExplicit) {
    if (static_cast<int>(j.start_channels.size()) != j.count) {
      c.add("jammer.start_channels", fmt::format("{} values", j.start_channels.size()),
            fmt::format("must list one channel per jammer ({})", j.count));
    }
    for (int ch : j.start_channels) {
      if (ch < 0 || ch >= cfg.channels) {
        c.add("jammer.start_channels", num(ch), fmt::format("must be in [0, {})", cfg.channels));
      }
    }
  }
  if (!j.positions_m.empty()) {
    if (static_cast<int>(j.positions_m.size()) != j.count) {
      c.add("jammer.positions_m", fmt::format("{} points", j.positions_m.size()),
            fmt::format("must list one point per jammer ({})", j.count));
    }
    for (const Point& p : j.positions_m) {
      if (!(p.x_m >= 0.0 && p.x_m <= cfg.area_side_m && p.y_m >= 0.0 && p.y_m <= cfg.area_side_m)) {
        c.add("jammer.positions_m", fmt::format("({}, {})", p.x_m, p.y_m),
              "must lie inside the area");
      }
    }
  } else {
    // Drawn positions need room: the farthest corner from the GCS must be beyond the radius.
    if (!(j.min_gcs_distance_m >= 0.0)) {
      c.add("jammer.min_gcs_distance_m", num(j.min_gcs_distance_m), "must be >= 0");
    } else if (cfg.area_side_m > 0.0) {
      const Point g = gcs_position(cfg);
      const double fx = std::max(g.x_m, cfg.area_side_m - g.x_m);
      const double fy = std::max(g.y_m, cfg.area_side_m - g.y_m);
      if (j.min_gcs_distance_m >= 0.95 * std::hypot(fx, fy)) {
        c.add("jammer.min_gcs_distance_m", num(j.min_gcs_distance_m),
              "leaves no room in the area to place the jammers");
      }
    }
  }
  if (j.reactive_window_slots < 1) {
    c.add("jammer.reactive_window_slots", num(j.reactive_window_slots), "must be >= 1");
  }
  return problems;
}

AirToGroundParams air_to_ground_params(const RadioConfig& cfg) {
  return environment_params(cfg.environment,
                            AirToGroundParams{.a = cfg.b2,
                                              .b = cfg.b1,
                                              .los_excess_db = cfg.los_excess_db,
                                              .nlos_excess_db = cfg.nlos_excess_db});
}

Point gcs_position(const RadioConfig& cfg) {
  return Point{cfg.gcs_x_m.value_or(cfg.area_side_m / 2.0),
               cfg.gcs_y_m.value_or(cfg.area_side_m / 2.0)};
}

int window_slots(const RadioConfig& cfg) { return cfg.upload_slots + (cfg.sensing_slot ? 1 : 0); }

des::Time slot_length(const RadioConfig& cfg) { return des::Time::from_seconds(cfg.slot_s); }

des::Time jammer_dwell(const RadioConfig& cfg) {
  return des::Time::from_seconds(cfg.slot_s * cfg.jammer.dwell_slots);
}

des::Time jammer_hop_offset(const RadioConfig& cfg) {
  return des::Time::from_seconds(cfg.slot_s * cfg.jammer.hop_offset_slots);
}

std::vector<int> jammer_start_channels(const RadioConfig& cfg, des::Rng& rng) {
  const int n = cfg.jammer.count;
  std::vector<int> out(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    int ch = 0;
    switch (cfg.jammer.phase) {
      case JammerPhase::kRandom:
        ch = static_cast<int>(rng.uniform_int(static_cast<std::uint64_t>(cfg.channels)));
        break;
      case JammerPhase::kAligned:
        ch = 0;
        break;
      case JammerPhase::kSpread:
        ch = j * cfg.channels / n;
        break;
      case JammerPhase::kExplicit:
        ch = cfg.jammer.start_channels.at(static_cast<std::size_t>(j));
        break;
    }
    out[static_cast<std::size_t>(j)] = ch;
  }
  return out;
}

std::vector<Point> jammer_positions(const RadioConfig& cfg, des::Rng& rng) {
  if (!cfg.jammer.positions_m.empty()) return cfg.jammer.positions_m;
  const Point g = gcs_position(cfg);
  std::vector<Point> out;
  out.reserve(static_cast<std::size_t>(cfg.jammer.count));
  while (static_cast<int>(out.size()) < cfg.jammer.count) {
    const Point p{rng.uniform(0.0, cfg.area_side_m), rng.uniform(0.0, cfg.area_side_m)};
    if (std::hypot(p.x_m - g.x_m, p.y_m - g.y_m) >= cfg.jammer.min_gcs_distance_m) out.push_back(p);
  }
  return out;
}

std::string_view to_string(RssiModel v) { return v == RssiModel::kGcs ? "gcs" : "uav"; }
std::string_view to_string(JammerPattern v) {
  switch (v) {
    case JammerPattern::kSweep:
      return "sweep";
    case JammerPattern::kRandom:
      return "random";
    case JammerPattern::kReactive:
      return "reactive";
  }
  return "sweep";
}
std::string_view to_string(SweepDirection v) { return v == SweepDirection::kUp ? "up" : "down"; }
std::string_view to_string(JammerPhase v) {
  switch (v) {
    case JammerPhase::kRandom:
      return "random";
    case JammerPhase::kAligned:
      return "aligned";
    case JammerPhase::kSpread:
      return "spread";
    case JammerPhase::kExplicit:
      return "explicit";
  }
  return "random";
}

std::optional<RssiModel> parse_rssi_model(std::string_view s) {
  if (s == "gcs") return RssiModel::kGcs;
  if (s == "uav") return RssiModel::kUav;
  return std::nullopt;
}
std::optional<JammerPattern> parse_jammer_pattern(std::string_view s) {
  for (auto v : {JammerPattern::kSweep, JammerPattern::kRandom, JammerPattern::kReactive}) {
    if (s == to_string(v)) return v;
  }
  return std::nullopt;
}
std::optional<SweepDirection> parse_sweep_direction(std::string_view s) {
  if (s == "up") return SweepDirection::kUp;
  if (s == "down") return SweepDirection::kDown;
  return std::nullopt;
}
std::optional<JammerPhase> parse_jammer_phase(std::string_view s) {
  for (auto v : {JammerPhase::kRandom, JammerPhase::kAligned, JammerPhase::kSpread,
                 JammerPhase::kExplicit}) {
    if (s == to_string(v)) return v;
  }
  return std::nullopt;
}

}  // namespace cosearch::radio
