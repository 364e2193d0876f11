// `cosearch export CKPT --out POLICY [--db RESULTS.db] [--note TEXT]`: the policy file of a
// MAPPO/IPPO checkpoint (learning::export_policy: the actors alone), with its provenance: the
// training run that wrote the checkpoint, as its results database recorded it, and the
// revision that exported it. What `scenarios/policies/` ships.
#include <filesystem>
#include <iostream>

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include "analysis/store.h"
#include "des/error.h"
#include "learning/policy.h"
#include "scenarios/cli/cli.h"
#include "scenarios/cli/options.h"
#include "scenarios/world/world.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {
namespace {

std::string text_of(const analysis::Value& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&v)) return fmt::format("{}", *d);
  return "";
}

// The training run of `db` whose checkpoint parameter names `ckpt` (the latest, if several),
// as lines of provenance: the command that repeats it and what it recorded.
std::string training_provenance(const std::string& db, const std::string& ckpt) {
  analysis::Store store(db, {.read_only = true});
  const std::string name = std::filesystem::path(ckpt).filename().string();
  const analysis::ResultTable q = store.query(
      "SELECT r.run_id, r.scenario_path, coalesce(r.overrides, ''), r.seed, r.episodes, "
      "r.threads, coalesce(r.git_revision, ''), coalesce(r.finished_at, ''), "
      "(SELECT value FROM run_params p WHERE p.run_id = r.run_id AND p.key = 'task'), "
      "(SELECT value FROM run_params p WHERE p.run_id = r.run_id AND p.key = 'algo'), "
      "c.value, "
      "coalesce((SELECT value FROM run_params p WHERE p.run_id = r.run_id AND p.key = 'slots'), "
      "''), "
      "coalesce((SELECT value FROM run_params p WHERE p.run_id = r.run_id AND p.key = 'envs'), "
      "'1'), "
      "coalesce((SELECT value FROM run_params p WHERE p.run_id = r.run_id AND p.key = "
      "'rollout_steps'), '0') "
      "FROM runs r JOIN run_params c ON c.run_id = r.run_id AND c.key = 'checkpoint' "
      "WHERE r.kind = 'train' AND r.status = 'done' ORDER BY r.run_id DESC");
  for (const auto& row : q.rows) {
    const std::string path = text_of(row.at(10));
    if (path != ckpt && std::filesystem::path(path).filename().string() != name) continue;
    std::string overrides;  // the options that differ from train's defaults, then the keys
    if (!text_of(row.at(11)).empty()) overrides += " --slots " + text_of(row.at(11));
    if (text_of(row.at(12)) != "1") overrides += " --envs " + text_of(row.at(12));
    if (text_of(row.at(13)) != "0") overrides += " --rollout-steps " + text_of(row.at(13));
    const std::string ov = text_of(row.at(2));
    for (std::size_t a = 0; a < ov.size();) {  // "k=v k=v" -> " --k=v --k=v"
      std::size_t b = ov.find(' ', a);
      if (b == std::string::npos) b = ov.size();
      if (b > a) overrides += " --" + ov.substr(a, b - a);
      a = b + 1;
    }
    return fmt::format(
        "trained by: cosearch train {} {} --algo {} --episodes {} --seed {} --threads {}{}\n"
        "training revision: {}\nfinished: {}\nrecorded as run {} of {}\n",
        text_of(row.at(8)), text_of(row.at(1)), text_of(row.at(9)), text_of(row.at(4)),
        text_of(row.at(3)), text_of(row.at(5)), overrides, text_of(row.at(6)), text_of(row.at(7)),
        text_of(row.at(0)), std::filesystem::path(db).filename().string());
  }
  throw InputError(db, "checkpoint", ckpt, "no finished training run wrote this checkpoint");
}

}  // namespace

int cmd_export(const std::vector<std::string>& args) {
  std::string out, db, note;
  po::options_description desc(
      "cosearch export CHECKPOINT --out POLICY [--db RESULTS.db] [--note TEXT] [--half]\n\n"
      "Writes the policy file of a MAPPO/IPPO checkpoint: its actors alone (no critics,\n"
      "optimiser state or random streams), which `cosearch run --spectrum|--search POLICY`\n"
      "plays exactly as the checkpoint. The file records its provenance: with --db, the\n"
      "training run that wrote the checkpoint (its command, seed and revision); --note adds\n"
      "free text. `cosearch export POLICY --show` prints a policy file's provenance.\n\noptions");
  bool show = false, half = false;
  desc.add_options()("help,h", "show this help")("out", po::value(&out), "the policy file")(
      "half", po::bool_switch(&half), "store the weights as binary16 (half the bytes)")(
      "db", po::value(&db), "results database of the training run")(
      "note", po::value(&note), "free text to record")("show", po::bool_switch(&show),
                                                       "print the provenance of a policy file");
  ParsedCommand cmd = parse_command(args, desc, {"checkpoint"}, /*allow_overrides=*/false);
  if (cmd.vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (cmd.positional.size() != 1) throw InputError("", "checkpoint", "", "expected one file");
  const std::string ckpt = cmd.positional[0];
  if (show) {
    const auto policy = learning::Policy::load(ckpt);
    if (policy->provenance().empty()) {
      throw InputError(ckpt, "", "", "a training checkpoint, not a policy file: no provenance");
    }
    std::cout << policy->provenance();
    return 0;
  }
  if (out.empty()) throw InputError("", "--out", "", "name the policy file to write");
  std::string provenance =
      fmt::format("source: {}\n", std::filesystem::path(ckpt).filename().string());
  if (!db.empty()) provenance += training_provenance(db, ckpt);
  if (!note.empty()) provenance += "note: " + note + "\n";
  provenance += fmt::format("exported by: cosearch {}\n", git_revision());
  if (half) provenance += "weights: binary16\n";
  learning::export_policy(ckpt, out, provenance, half);
  const auto bytes = [](const std::string& p) {
    return static_cast<double>(std::filesystem::file_size(p));
  };
  fmt::print(stderr, "exported {} ({:.1f} MB) to {} ({:.1f} MB)\n", ckpt, bytes(ckpt) / 1e6, out,
             bytes(out) / 1e6);
  return 0;
}

}  // namespace cosearch::scenarios
