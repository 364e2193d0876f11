#include "scenarios/study/study_file.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string_view>

#include <fmt/format.h>

#include "des/error.h"
#include "des/random.h"
#include "mission/policy.h"
#include "radio/channel_policy.h"
#include "scenarios/config/ini.h"
#include "scenarios/config/scenario.h"

namespace cosearch::scenarios::study {
namespace {

namespace fs = std::filesystem;

struct Entry {
  std::string key, value, where;
};
struct Section {
  std::string name, where;
  std::vector<Entry> entries;
};

using ini::trim;

// The sections of a study file in order, with their entries (scenarios/config/ini.h).
std::vector<Section> read_ini(std::string_view text, const std::string& name) {
  std::vector<Section> out;
  std::map<std::string, std::string> seen_sections;
  std::map<std::string, std::string> seen_keys;  // "section.key" -> where
  ini::for_each_line(text, name, [&](const ini::Line& line) {
    if (line.is_section) {
      const std::string sec(line.section);
      if (auto it = seen_sections.find(sec); it != seen_sections.end()) {
        throw InputError(line.where, "", "",
                         fmt::format("duplicate section [{}] (first at {})", sec, it->second));
      }
      seen_sections[sec] = line.where;
      out.push_back(Section{sec, line.where, {}});
      return;
    }
    const std::string key(line.key);
    const std::string value(line.value);
    if (out.empty()) throw InputError(line.where, key, value, "key outside a [section]");
    const std::string full = out.back().name + "." + key;
    if (auto it = seen_keys.find(full); it != seen_keys.end()) {
      throw InputError(line.where, key, value,
                       fmt::format("duplicate key (first set at {})", it->second));
    }
    seen_keys[full] = line.where;
    out.back().entries.push_back(Entry{key, value, line.where});
  });
  return out;
}

std::vector<std::string> split_list(const Entry& e) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : e.value + ",") {
    if (c == ',') {
      const std::string v(trim(cur));
      if (v.empty()) throw InputError(e.where, e.key, e.value, "empty item in the list");
      out.push_back(v);
      cur.clear();
    } else {
      cur += c;
    }
  }
  return out;
}

std::int64_t to_int(const Entry& e, std::string_view text, std::int64_t lo, std::int64_t hi) {
  std::int64_t v = 0;
  std::size_t used = 0;
  try {
    v = std::stoll(std::string(text), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) {
    throw InputError(e.where, e.key, e.value, "expected an integer");
  }
  if (v < lo || v > hi) {
    throw InputError(e.where, e.key, e.value, fmt::format("must be in [{}, {}]", lo, hi));
  }
  return v;
}

std::string hex(std::uint64_t v) { return fmt::format("{:016x}", v); }

/// The settings of one section, read once: unknown keys are errors.
struct SectionReader {
  const Section& s;
  std::set<std::string> allowed;
  std::map<std::string, const Entry*> by_key;
  std::vector<const Entry*> grid, set;

  SectionReader(const Section& sec, std::set<std::string> keys, bool scenario_keys)
      : s(sec), allowed(std::move(keys)) {
    for (const Entry& e : s.entries) {
      if (scenario_keys && e.key.rfind("grid.", 0) == 0 && s.name.rfind("train.", 0) == 0) {
        grid.push_back(&e);
      } else if (scenario_keys && e.key.rfind("set.", 0) == 0) {
        set.push_back(&e);
      } else if (allowed.count(e.key) != 0) {
        by_key[e.key] = &e;
      } else {
        std::string list;
        for (const std::string& k : allowed) list += (list.empty() ? "" : ", ") + k;
        if (scenario_keys) {
          list += s.name.rfind("train.", 0) == 0 ? ", grid.KEY, set.KEY" : ", set.KEY";
        }
        throw InputError(e.where, e.key, e.value,
                         fmt::format("unknown key in [{}] (keys: {})", s.name, list));
      }
    }
  }
  const Entry* get(const std::string& k) const {
    auto it = by_key.find(k);
    return it == by_key.end() ? nullptr : it->second;
  }
  const Entry& need(const std::string& k) const {
    const Entry* e = get(k);
    if (e == nullptr) throw InputError(s.where, k, "", fmt::format("[{}] needs this key", s.name));
    return *e;
  }
};

/// A fixed scenario key: checked against the base scenario at once, with the study file's line.
Override checked_override(const std::string& scenario, const Entry& e, const std::string& key,
                          const std::string& value) {
  try {
    (void)Scenario::load(scenario, {Override{key, value}});
  } catch (const InputError& err) {
    throw InputError(e.where, e.key, value, err.reason());
  }
  return Override{key, value};
}

std::string params_text(const std::vector<Override>& ov) {
  std::string out;
  for (const Override& o : ov) out += fmt::format("{}{}={}", out.empty() ? "" : ",", o.key, o.value);
  return out;
}

// Expected wall time of a cell on one core, from the README's measured rates: spectrum PPO
// 32.5 s per 10^6 slots (QMIX/IQL taken as twice), search MAPPO about 0.6 s per episode of the
// full schedule, heuristic evaluations about 0.02 s and learned search playback 0.4 s an episode.
double train_cost(const std::string& task, const std::string& algo, std::int64_t episodes,
                  std::int64_t slots) {
  const double value_based = (algo == "qmix" || algo == "iql") ? 2.0 : 1.0;
  if (task == "spectrum") return 3.3e-5 * double(episodes * slots) * value_based + 0.2;
  return 0.6 * double(episodes) * value_based + 1.0;
}

}  // namespace

Plan load_plan(const std::string& path, const std::string& work_dir) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "", "cannot read the study file");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::vector<Section> sections = read_ini(text, path);

  Plan plan;
  plan.path = path;
  plan.work_dir = work_dir;
  plan.digest = des::fnv1a64(text);
  const Section* study = nullptr;
  for (const Section& s : sections) {
    if (s.name == "study") {
      study = &s;
    } else if (s.name.rfind("train.", 0) != 0 && s.name.rfind("eval.", 0) != 0) {
      throw InputError(s.where, "", "",
                       fmt::format("unknown section [{}] (sections: study, train.NAME, eval.NAME)",
                                   s.name));
    } else if (s.name.find('.') == s.name.size() - 1) {
      throw InputError(s.where, "", "", fmt::format("section [{}] needs a NAME", s.name));
    }
  }
  if (study == nullptr) throw InputError(path, "", "", "no [study] section");
  const SectionReader sr(*study, {"scenario", "seeds", "threads"}, false);
  {
    const Entry& e = sr.need("scenario");
    const fs::path p = fs::path(path).parent_path() / e.value;
    plan.scenario = p.lexically_normal().string();
    try {
      (void)Scenario::load(plan.scenario);
    } catch (const InputError& err) {
      throw InputError(e.where, e.key, e.value, fmt::format("{} ({})", err.reason(), plan.scenario));
    }
  }
  std::vector<std::int64_t> study_seeds{1};
  if (const Entry* e = sr.get("seeds")) {
    study_seeds.clear();
    for (const std::string& v : split_list(*e)) study_seeds.push_back(to_int(*e, v, 0, 1LL << 53));
  }
  std::int64_t study_threads = 1;
  if (const Entry* e = sr.get("threads")) study_threads = to_int(*e, e->value, 1, 256);

  // The scenario enters the keys by its text, not its path: the same study run from another
  // folder (or machine, for shards) has the same cells.
  std::string scenario_id;
  {
    std::ifstream sin(plan.scenario, std::ios::binary);
    std::ostringstream sss;
    sss << sin.rdbuf();
    scenario_id = "scenario#" + hex(des::fnv1a64(sss.str()));
  }
  std::map<std::string, std::vector<std::size_t>> trained;  // train.NAME -> its cells
  const auto cell_file = [&](const std::string& label, const char* ext) {
    return (fs::path(work_dir) / (hex(des::fnv1a64(label)) + ext)).string();
  };
  // The digest covers the command except where its files go (--out, checkpoint paths), so a
  // cell's key does not depend on the work folder.
  const auto finish_key = [](Cell& c, const std::vector<std::string>& digest_args) {
    std::string joined;
    for (const std::string& a : digest_args) joined += a + '\x1f';
    c.key = fmt::format("{}#{:08x}", c.label, des::fnv1a64(joined) & 0xffffffffu);
  };

  for (const Section& s : sections) {
    if (s.name.rfind("train.", 0) == 0) {
      const SectionReader r(s, {"task", "algos", "episodes", "slots", "envs", "threads", "seeds"},
                            true);
      const Entry& te = r.need("task");
      if (te.value != "spectrum" && te.value != "search") {
        throw InputError(te.where, te.key, te.value, "expected spectrum or search");
      }
      const Entry& ae = r.need("algos");
      std::vector<std::string> algos = split_list(ae);
      for (const std::string& a : algos) {
        if (a != "mappo" && a != "ippo" && a != "qmix" && a != "iql") {
          throw InputError(ae.where, ae.key, a, "expected mappo, ippo, qmix or iql");
        }
      }
      const std::int64_t episodes =
          r.get("episodes") ? to_int(*r.get("episodes"), r.get("episodes")->value, 1, 1'000'000)
                            : 1000;
      std::int64_t slots = 1000;
      if (const Entry* e = r.get("slots")) {
        if (te.value != "spectrum") throw InputError(e->where, e->key, e->value, "only for task = spectrum");
        slots = to_int(*e, e->value, 1, 1'000'000);
      }
      const std::int64_t envs = r.get("envs") ? to_int(*r.get("envs"), r.get("envs")->value, 1, 256) : 1;
      const std::int64_t threads =
          r.get("threads") ? to_int(*r.get("threads"), r.get("threads")->value, 1, 256) : study_threads;
      std::vector<std::int64_t> seeds = study_seeds;
      if (const Entry* e = r.get("seeds")) {
        seeds.clear();
        for (const std::string& v : split_list(*e)) seeds.push_back(to_int(*e, v, 0, 1LL << 53));
      }
      std::vector<Override> fixed;
      for (const Entry* e : r.set) {
        fixed.push_back(checked_override(plan.scenario, *e, e->key.substr(4), e->value));
      }
      std::vector<std::vector<Override>> points{{}};
      for (const Entry* e : r.grid) {
        const std::string key = e->key.substr(5);
        std::vector<std::vector<Override>> next;
        for (const auto& p : points) {
          for (const std::string& v : split_list(*e)) {
            auto q = p;
            q.push_back(checked_override(plan.scenario, *e, key, v));
            next.push_back(std::move(q));
          }
        }
        points = std::move(next);
      }
      for (const std::string& algo : algos) {
        for (std::int64_t seed : seeds) {
          for (const auto& point : points) {
            Cell c;
            c.kind = CellKind::kTrain;
            c.section = s.name;
            c.task = te.value;
            c.algo = algo;
            c.seed = seed;
            std::vector<Override> ov = fixed;
            ov.insert(ov.end(), point.begin(), point.end());
            c.params = params_text(ov);
            c.label = fmt::format("{}:{}:seed={}{}{}", s.name, algo, seed, point.empty() ? "" : ":",
                                  params_text(point));
            try {
              (void)Scenario::load(plan.scenario, ov);
            } catch (const InputError& err) {
              throw InputError(s.where, "", "", fmt::format("cell {}: {}", c.label, err.what()));
            }
            c.args = {"train", c.task, plan.scenario, "--algo", algo,
                      "--episodes", std::to_string(episodes), "--seed", std::to_string(seed),
                      "--threads", std::to_string(threads), "--envs", std::to_string(envs),
                      "--trace-store", "none"};
            if (c.task == "spectrum") {
              c.args.push_back("--slots");
              c.args.push_back(std::to_string(slots));
            }
            for (const Override& o : ov) c.args.push_back(fmt::format("--{}={}", o.key, o.value));
            std::vector<std::string> digest_args = c.args;
            digest_args[2] = scenario_id;
            finish_key(c, digest_args);
            c.checkpoint = cell_file(c.key, ".ckpt");
            c.args.push_back("--out");
            c.args.push_back(c.checkpoint);
            c.cost_s = train_cost(c.task, algo, episodes, slots) * (threads > 1 ? 0.7 : 1.0);
            trained[s.name].push_back(plan.cells.size());
            plan.cells.push_back(std::move(c));
          }
        }
      }
      continue;
    }
    if (s.name.rfind("eval.", 0) != 0) continue;
    const SectionReader r(s, {"spectrum", "search", "episodes", "seed", "trace"}, true);
    const std::int64_t episodes =
        r.get("episodes") ? to_int(*r.get("episodes"), r.get("episodes")->value, 1, 1'000'000) : 20;
    const std::int64_t seed =
        r.get("seed") ? to_int(*r.get("seed"), r.get("seed")->value, 0, 1LL << 53) : 1000;
    std::string trace = "cycles";
    if (const Entry* e = r.get("trace")) {
      trace = e->value;
      if (trace != "summary" && trace != "cycles" && trace != "full") {
        throw InputError(e->where, e->key, e->value, "expected summary, cycles or full");
      }
    }
    std::vector<Override> fixed;
    for (const Entry* e : r.set) {
      fixed.push_back(checked_override(plan.scenario, *e, e->key.substr(4), e->value));
    }
    // One method of one half: a baseline by name, or a train cell's checkpoint.
    struct Method {
      std::string name, label, policy;
      bool learned = false;
      std::size_t cell = 0;
    };
    const auto methods = [&](const char* half) {
      const Entry& e = r.need(half);
      const bool spectrum = std::string_view(half) == "spectrum";
      std::vector<Method> out;
      for (const std::string& item : split_list(e)) {
        if (item.front() != '@') {
          bool known = false;
          std::string names;
          const auto list = spectrum ? radio::channel_policy_names() : mission::search_policy_names();
          for (std::string_view n : list) {
            known = known || n == item;
            names += fmt::format("{}{}", names.empty() ? "" : ", ", n);
          }
          if (spectrum) {
            known = known || item == "perfect";
            names += ", perfect";
          }
          if (!known) {
            throw InputError(e.where, e.key, item,
                             fmt::format("unknown policy (policies: {}; or @TRAIN[.ALGO[.SEED]])",
                                         names));
          }
          out.push_back(Method{item, item, item, false, 0});
          continue;
        }
        // @NAME[.ALGO[.SEED]]
        std::vector<std::string> parts;
        std::string cur;
        for (char ch : item.substr(1) + ".") {
          if (ch == '.') {
            parts.push_back(cur);
            cur.clear();
          } else {
            cur += ch;
          }
        }
        if (parts.empty() || parts.size() > 3 || parts[0].empty()) {
          throw InputError(e.where, e.key, item, "expected @TRAIN, @TRAIN.ALGO or @TRAIN.ALGO.SEED");
        }
        auto it = trained.find("train." + parts[0]);
        if (it == trained.end()) {
          throw InputError(e.where, e.key, item,
                           fmt::format("no [train.{}] section above this one", parts[0]));
        }
        std::size_t matched = 0;
        for (std::size_t idx : it->second) {
          const Cell& t = plan.cells[idx];
          if (parts.size() > 1 && t.algo != parts[1]) continue;
          if (parts.size() > 2 && std::to_string(t.seed) != parts[2]) continue;
          if (t.task != half) {
            throw InputError(e.where, e.key, item,
                             fmt::format("[train.{}] trains the {} task, not {}", parts[0], t.task,
                                         half));
          }
          out.push_back(Method{t.algo, t.label, t.checkpoint, true, idx});
          ++matched;
        }
        if (matched == 0) throw InputError(e.where, e.key, item, "matches no training cell");
      }
      return out;
    };
    const std::vector<Method> spectra = methods("spectrum");
    const std::vector<Method> searches = methods("search");
    for (const Method& sp : spectra) {
      for (const Method& se : searches) {
        Cell c;
        c.kind = CellKind::kEval;
        c.section = s.name;
        c.seed = seed;
        c.spectrum = sp.name;
        c.search = se.name;
        c.spectrum_learned = sp.learned;
        c.search_learned = se.learned;
        std::vector<Override> ov;
        for (const Method* m : {&sp, &se}) {
          if (!m->learned) continue;
          const Cell& t = plan.cells[m->cell];
          c.deps.push_back(m->cell);
          if (c.train_seed == 0) c.train_seed = t.seed;
          // The checkpoint's own scenario keys (e.g. the switch penalty it was trained with).
          for (const Override& o : [&] {
                 std::vector<Override> tov;
                 for (std::size_t i = 0; i + 1 < t.args.size(); ++i) {
                   const std::string& a = t.args[i];
                   if (a.rfind("--", 0) == 0 && a.find('.') != std::string::npos &&
                       a.find('=') != std::string::npos) {
                     const auto eq = a.find('=');
                     tov.push_back(Override{a.substr(2, eq - 2), a.substr(eq + 1)});
                   }
                 }
                 return tov;
               }()) {
            ov.push_back(o);
          }
        }
        ov.insert(ov.end(), fixed.begin(), fixed.end());
        c.params = params_text(ov);
        c.label = fmt::format("{}:spectrum={}:search={}", s.name, sp.label, se.label);
        try {
          (void)Scenario::load(plan.scenario, ov);
        } catch (const InputError& err) {
          throw InputError(s.where, "", "", fmt::format("cell {}: {}", c.label, err.what()));
        }
        c.args = {"run", plan.scenario, "--spectrum", sp.policy, "--search", se.policy,
                  "--episodes", std::to_string(episodes), "--seed", std::to_string(seed),
                  "--trace", trace};
        for (const Override& o : ov) c.args.push_back(fmt::format("--{}={}", o.key, o.value));
        std::vector<std::string> digest_args = c.args;
        digest_args[1] = scenario_id;
        if (sp.learned) digest_args[3] = "@" + plan.cells[sp.cell].key;
        if (se.learned) digest_args[5] = "@" + plan.cells[se.cell].key;
        finish_key(c, digest_args);
        c.cost_s = double(episodes) * ((se.learned ? 0.4 : 0.02) + (trace == "full" ? 0.05 : 0)) + 0.1;
        plan.cells.push_back(std::move(c));
      }
    }
  }
  if (plan.cells.empty()) throw InputError(path, "", "", "the study has no [train.NAME] or [eval.NAME] cells");
  // Two cells with one key would run once: the grid has a repeated value.
  std::set<std::string> keys;
  for (const Cell& c : plan.cells) {
    if (!keys.insert(c.key).second) {
      throw InputError(path, "", "", fmt::format("cell {} appears twice (a repeated value?)", c.label));
    }
  }
  return plan;
}

std::vector<int> shard_cells(const Plan& plan, int shards) {
  std::vector<int> out(plan.cells.size(), -1);
  int next = 0;
  for (std::size_t i = 0; i < plan.cells.size(); ++i) {
    const Cell& c = plan.cells[i];
    if (c.deps.empty()) {
      out[i] = next++ % shards;
      continue;
    }
    int s = out[c.deps.front()];
    for (std::size_t d : c.deps) {
      if (out[d] != s) s = -1;
    }
    out[i] = s;
  }
  return out;
}

}  // namespace cosearch::scenarios::study
