#include "scenarios/view/episode.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "des/error.h"
#include "des/random.h"
#include "mission/sensor.h"
#include "radio/config.h"
#include "scenarios/config/scenario.h"

namespace cosearch::scenarios::view {
namespace {

std::int64_t as_int(const analysis::Value& v, std::int64_t fallback = 0) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return *i;
  if (const auto* d = std::get_if<double>(&v)) return static_cast<std::int64_t>(*d);
  return fallback;
}
double as_double(const analysis::Value& v, double fallback = 0) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return fallback;
}
std::string as_text(const analysis::Value& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  return {};
}
bool is_null(const analysis::Value& v) { return std::holds_alternative<std::monostate>(v); }

/// A JSON string literal: quotes, backslashes and control characters escaped.
std::string quoted(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// A number that reads back exactly (coverage must equal the database's bit for bit).
std::string num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "null"; }

bool has_view(analysis::Store& store, std::string_view name) {
  const auto t = store.query(fmt::format(
      "SELECT count(*) FROM sqlite_master WHERE type = 'view' AND name = '{}'", name));
  return !t.rows.empty() && as_int(t.rows[0][0]) > 0;
}

}  // namespace

int cell_code(double p, const mission::TpmModel& model) {
  if (!(p > 0.0)) return 0;
  if (!(p < 1.0)) return 1000;
  const double q = mission::log_odds_from_probability(p);
  if (mission::resolved_absent(q, model)) return 0;
  if (mission::resolved_present(q, model)) return 1000;
  return static_cast<int>(std::clamp<long>(std::lround(p * 1000), 1, 999));
}

void fill_scene(RunMeta& meta, const std::string& scenario_text, std::uint64_t seed) {
  if (scenario_text.empty()) return;
  Scenario sc;
  try {
    sc = Scenario::parse(scenario_text, "runs.scenario_text", {});
  } catch (const InputError&) {
    return;  // a scenario from an older revision: the page draws no GCS, jammers or footprint
  }
  meta.cell_m = sc.mission.area.cell_m;
  meta.footprint_reach = mission::make_footprint(sc.mission.sensor.radius_m, meta.cell_m).reach;
  meta.tpm = mission::make_tpm_model(sc.mission.sensor, sc.mission.tpm);
  meta.eta_0 = sc.mission.tpm.eta_0;
  meta.eta_1 = sc.mission.tpm.eta_1;
  const radio::Point gcs = radio::gcs_position(sc.radio);
  meta.gcs_x = gcs.x_m / meta.cell_m;
  meta.gcs_y = gcs.y_m / meta.cell_m;
  // The slot engine's draw (radio/slot_engine.cpp): the explicit list, or stream
  // "radio.jammer_positions" of the run seed.
  std::vector<radio::Point> jp = sc.radio.jammer.positions_m;
  if (jp.empty() && sc.radio.jammer.count > 0) {
    des::Rng rng = des::SeedTree(seed).stream("radio.jammer_positions");
    jp = radio::jammer_positions(sc.radio, rng);
  }
  for (const radio::Point& p : jp) {
    meta.jammer_x.push_back(p.x_m / meta.cell_m);
    meta.jammer_y.push_back(p.y_m / meta.cell_m);
  }
}

RunMeta load_run_meta(analysis::Store& store, std::int64_t run_id) {
  const auto t = store.query(fmt::format(
      "SELECT l.run_id, l.kind, l.status, l.trace_level, l.label, l.spectrum_policy, "
      "l.search_policy, s.episodes, l.grid_x, l.grid_y, l.uavs, l.channels, l.slots_per_cycle, "
      "l.cycle_limit, l.seed, r.scenario_text FROM run_list l JOIN run_summary s USING (run_id) "
      "JOIN runs r USING (run_id) WHERE l.run_id = {}",
      run_id));
  if (t.rows.empty()) {
    throw InputError(store.path(), "--run", std::to_string(run_id), "no such run");
  }
  const auto& r = t.rows[0];
  RunMeta m;
  m.run_id = as_int(r[0]);
  m.kind = as_text(r[1]);
  m.status = as_text(r[2]);
  m.trace_level = as_text(r[3]);
  m.label = as_text(r[4]);
  m.spectrum = as_text(r[5]);
  m.search = as_text(r[6]);
  m.episodes = as_int(r[7]);
  m.nx = as_int(r[8]);
  m.ny = as_int(r[9]);
  m.uavs = as_int(r[10]);
  m.channels = as_int(r[11]);
  m.slots_per_cycle = as_int(r[12]);
  m.cycle_limit = as_int(r[13]);
  fill_scene(m, as_text(r[15]), static_cast<std::uint64_t>(as_int(r[14])));
  return m;
}

EpisodeData load_episode(analysis::Store& store, std::int64_t run_id, std::int64_t episode) {
  EpisodeData ep;
  ep.meta = load_run_meta(store, run_id);
  ep.episode = episode;
  ep.complete = true;
  const std::string where = fmt::format("run_id = {} AND episode = {}", run_id, episode);
  const auto steps = store.query("SELECT cycles FROM search_steps WHERE " + where);
  if (steps.rows.empty()) {
    throw InputError(store.path(), "--episode", std::to_string(episode),
                     fmt::format("run {} has no such episode", run_id));
  }
  const std::int64_t nx = ep.meta.nx, ny = ep.meta.ny, n = ep.meta.uavs;

  // Coverage per cycle (cycle 0 = initial); one frame per cycle stored.
  for (const auto& r : store.query("SELECT cycle, coverage FROM coverage_curve WHERE " + where +
                                   " ORDER BY cycle")
                           .rows) {
    const std::int64_t c = as_int(r[0]);
    if (c == 0) {
      ep.initial_coverage = as_double(r[1]);
      continue;
    }
    CycleFrame f;
    f.cycle = c;
    f.coverage = as_double(r[1]);
    f.uavs.resize(static_cast<std::size_t>(std::max<std::int64_t>(n, 0)));
    ep.cycles.push_back(std::move(f));
  }
  auto frame_at = [&](std::int64_t cycle) -> CycleFrame* {
    if (cycle < 1 || cycle > static_cast<std::int64_t>(ep.cycles.size())) return nullptr;
    return &ep.cycles[static_cast<std::size_t>(cycle - 1)];
  };
  for (const auto& r : store.query("SELECT cycle, uav, x, y, mu, heading, data_bits FROM "
                                   "trajectories WHERE " + where)
                           .rows) {
    CycleFrame* f = frame_at(as_int(r[0]));
    const std::int64_t u = as_int(r[1]);
    if (f == nullptr || u < 0 || u >= n) continue;
    UavAt& a = f->uavs[static_cast<std::size_t>(u)];
    a.x = as_int(r[2]);
    a.y = as_int(r[3]);
    a.mu = as_int(r[4]) != 0;
    a.heading = as_int(r[5], -1);
    f->uploads_ok += a.mu ? 1 : 0;
    f->uploaded_bits += as_double(r[6]);
  }
  if (nx > 0 && ny > 0) {
    for (const auto& r :
         store.query("SELECT x, y, p FROM tpm_map WHERE " + where + " AND stage = 'initial'").rows) {
      if (ep.initial_p.empty()) ep.initial_p.assign(static_cast<std::size_t>(nx * ny), 0.0);
      const std::int64_t x = as_int(r[0]), y = as_int(r[1]);
      if (x >= 0 && x < nx && y >= 0 && y < ny) {
        ep.initial_p[static_cast<std::size_t>(y * nx + x)] = as_double(r[2]);
      }
    }
  }
  if (has_view(store, "map_changes")) {
    for (const auto& r : store.query("SELECT cycle, x, y, p FROM map_changes WHERE " + where +
                                     " ORDER BY cycle, x, y")
                             .rows) {
      if (CycleFrame* f = frame_at(as_int(r[0]))) {
        f->changes.push_back(MapChange{as_int(r[1]), as_int(r[2]), as_double(r[3])});
        ep.has_map_changes = true;
      }
    }
  }
  for (const auto& r :
       store.query("SELECT x, y, found FROM target_layout WHERE " + where + " ORDER BY target").rows) {
    ep.targets.push_back({as_int(r[0]), as_int(r[1]), is_null(r[2]) ? -1 : int(as_int(r[2]))});
  }
  // trace = full: each UAV's channel per slot, and the jammed channels.
  const std::int64_t nc = ep.meta.slots_per_cycle;
  if (nc > 0 && n > 0) {
    for (const auto& r : store.query("SELECT cycle, slot, uav, channel, jammed, collided FROM "
                                     "slot_choices WHERE " + where)
                             .rows) {
      CycleFrame* f = frame_at(as_int(r[0]));
      const std::int64_t s = as_int(r[1]), u = as_int(r[2]);
      if (f == nullptr || s < 0 || s >= nc || u < 0 || u >= n) continue;
      if (!f->has_slots) {
        f->has_slots = true;
        f->channel.assign(static_cast<std::size_t>(nc * n), -1);
        f->flags.assign(static_cast<std::size_t>(nc * n), 0);
        f->jammed.assign(static_cast<std::size_t>(nc), 0);
      }
      const auto k = static_cast<std::size_t>(s * n + u);
      f->channel[k] = static_cast<std::int16_t>(as_int(r[3]));
      f->flags[k] = static_cast<std::uint8_t>((as_int(r[4]) != 0 ? 1 : 0) |
                                              (as_int(r[5]) != 0 ? 2 : 0));
    }
    for (const auto& r : store.query("SELECT cycle, slot, channel FROM jammed_channels WHERE " +
                                     where)
                             .rows) {
      CycleFrame* f = frame_at(as_int(r[0]));
      const std::int64_t s = as_int(r[1]), c = as_int(r[2]);
      if (f == nullptr || !f->has_slots || s < 0 || s >= nc || c < 0 || c >= 64) continue;
      f->jammed[static_cast<std::size_t>(s)] |= std::uint64_t{1} << c;
    }
  }
  return ep;
}

std::string runs_json(analysis::Store& store) {
  std::string out = "{\"type\":\"runs\",\"runs\":[";
  const auto t = store.query(
      "SELECT l.run_id, l.kind, l.status, l.trace_level, l.label, l.spectrum_policy, "
      "l.search_policy, s.episodes FROM run_list l JOIN run_summary s USING (run_id) "
      "ORDER BY l.run_id");
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const auto& r = t.rows[i];
    out += fmt::format(
        "{}{{\"run\":{},\"kind\":{},\"status\":{},\"trace\":{},\"label\":{},\"spectrum\":{},"
        "\"search\":{},\"episodes\":{}}}",
        i ? "," : "", as_int(r[0]), quoted(as_text(r[1])), quoted(as_text(r[2])),
        quoted(as_text(r[3])), quoted(as_text(r[4])), quoted(as_text(r[5])),
        quoted(as_text(r[6])), as_int(r[7]));
  }
  return out + "]}";
}

std::string header_json(const EpisodeData& ep, bool live) {
  const RunMeta& m = ep.meta;
  std::string out = fmt::format(
      "{{\"type\":\"header\",\"live\":{},\"complete\":{},\"run\":{},\"episode\":{},"
      "\"meta\":{{\"kind\":{},\"status\":{},\"trace\":{},\"label\":{},\"spectrum\":{},"
      "\"search\":{},\"episodes\":{},\"nx\":{},\"ny\":{},\"uavs\":{},\"channels\":{},"
      "\"slots_per_cycle\":{},\"cycle_limit\":{},\"reach\":{},\"eta\":[{},{}],\"gcs\":[{},{}],"
      "\"jammers\":[",
      live ? "true" : "false", ep.complete ? "true" : "false", m.run_id, ep.episode,
      quoted(m.kind), quoted(m.status), quoted(m.trace_level), quoted(m.label),
      quoted(m.spectrum), quoted(m.search), m.episodes, m.nx, m.ny, m.uavs, m.channels,
      m.slots_per_cycle, m.cycle_limit, m.footprint_reach, num(m.eta_0), num(m.eta_1),
      num(m.gcs_x), num(m.gcs_y));
  for (std::size_t j = 0; j < m.jammer_x.size(); ++j) {
    out += fmt::format("{}[{},{}]", j ? "," : "", num(m.jammer_x[j]), num(m.jammer_y[j]));
  }
  out += fmt::format("]}},\"initial_coverage\":{},\"cycles\":{},\"initial\":[",
                     num(ep.initial_coverage), ep.cycles.size());
  // Cell codes (p in thousandths, resolved cells 0 and 1000): the map is drawn in colour.
  for (std::size_t k = 0; k < ep.initial_p.size(); ++k) {
    out += fmt::format("{}{}", k ? "," : "", cell_code(ep.initial_p[k], m.tpm));
  }
  out += "],\"targets\":[";
  for (std::size_t k = 0; k < ep.targets.size(); ++k) {
    out += fmt::format("{}[{},{},{}]", k ? "," : "", ep.targets[k].x, ep.targets[k].y,
                       ep.targets[k].found);
  }
  out += "],\"lacks\":[";
  bool first = true;
  auto lack = [&](std::string_view what) {
    out += fmt::format("{}{}", first ? "" : ",", quoted(what));
    first = false;
  };
  const bool has_slots =
      std::any_of(ep.cycles.begin(), ep.cycles.end(), [](const CycleFrame& f) { return f.has_slots; });
  if (ep.initial_p.empty() && ep.cycles.empty()) {
    lack("this run was stored at trace = summary: no map, trails or channels; run it again with "
         "--trace cycles (map and trails) or --trace full (and the channel waterfall)");
  } else {
    if (!ep.has_map_changes && !ep.cycles.empty() && !live) {
      lack("no map_changes rows (a database from before the view): the map shows the initial "
           "p throughout");
    }
    if (!has_slots && m.trace_level != "full" && m.spectrum != "perfect") {
      lack("trace = " + m.trace_level +
           ": no slots stored, so no channel waterfall; run with --trace full for it");
    }
    if (m.spectrum == "perfect") lack("spectrum = perfect: no radio slots ran, no waterfall");
  }
  out += "],\"series\":{\"coverage\":[";
  for (std::size_t k = 0; k < ep.cycles.size(); ++k) {
    out += fmt::format("{}{}", k ? "," : "", num(ep.cycles[k].coverage));
  }
  out += "],\"mbit\":[";
  for (std::size_t k = 0; k < ep.cycles.size(); ++k) {
    out += fmt::format("{}{}", k ? "," : "", num(ep.cycles[k].uploaded_bits / 1e6));
  }
  return out + "]}}";
}

std::string frame_json(const EpisodeData& ep, const CycleFrame& f) {
  std::string out = fmt::format("{{\"c\":{},\"cov\":{},\"ok\":{},\"mbit\":{},\"u\":[", f.cycle,
                                num(f.coverage), f.uploads_ok, num(f.uploaded_bits / 1e6));
  for (std::size_t i = 0; i < f.uavs.size(); ++i) {
    const UavAt& u = f.uavs[i];
    out += fmt::format("{}[{},{},{},{}]", i ? "," : "", u.x, u.y, u.mu ? 1 : 0, u.heading);
  }
  out += "],\"d\":[";
  for (std::size_t i = 0; i < f.changes.size(); ++i) {
    const MapChange& c = f.changes[i];
    out += fmt::format("{}{},{},{}", i ? "," : "", c.x, c.y, cell_code(c.p, ep.meta.tpm));
  }
  out += "]";
  if (f.has_slots) {
    out += ",\"s\":[";
    for (std::size_t k = 0; k < f.channel.size(); ++k) {
      // channel * 4 + flags: one small integer per UAV and slot.
      out += fmt::format("{}{}", k ? "," : "", f.channel[k] * 4 + f.flags[k]);
    }
    out += "],\"j\":[";
    for (std::size_t s = 0; s < f.jammed.size(); ++s) {
      // Bit sets as decimal strings would exceed JS's 2^53; send the channel lists instead.
      out += s ? ",[" : "[";
      bool first = true;
      for (int c = 0; c < 64; ++c) {
        if ((f.jammed[s] >> c) & 1U) {
          out += fmt::format("{}{}", first ? "" : ",", c);
          first = false;
        }
      }
      out += "]";
    }
    out += "]";
  }
  return out + "}";
}

std::string frames_json(const EpisodeData& ep, std::int64_t from, std::int64_t count) {
  std::string out = fmt::format("{{\"type\":\"frames\",\"run\":{},\"episode\":{},\"frames\":[",
                                ep.meta.run_id, ep.episode);
  const auto total = static_cast<std::int64_t>(ep.cycles.size());
  const std::int64_t lo = std::max<std::int64_t>(from, 1);
  const std::int64_t hi = std::min<std::int64_t>(from + count - 1, total);
  for (std::int64_t c = lo; c <= hi; ++c) {
    if (c > lo) out += ',';
    out += frame_json(ep, ep.cycles[static_cast<std::size_t>(c - 1)]);
  }
  return out + "]}";
}

}  // namespace cosearch::scenarios::view
