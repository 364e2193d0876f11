#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cosearch::scenarios::study {

/// What a cell of a study does.
enum class CellKind : std::uint8_t { kTrain, kEval };

/// One cell of a study: one child `cosearch train` or `cosearch run`, all-or-nothing. Its key
/// is stable across runs of the same study file (a label naming the cell, then a digest of
/// the exact command), so a restarted study finds what already finished.
struct Cell {
  std::string key;      ///< "train.spectrum:mappo:seed=1#3f2a9c01"
  std::string label;    ///< the key without the digest
  CellKind kind = CellKind::kTrain;
  std::string section;  ///< "train.spectrum" or "eval.search"
  std::string task;     ///< train: spectrum|search
  std::string algo;     ///< train: mappo|ippo|qmix|iql
  std::int64_t seed = 0;  ///< train: the learner's seed; eval: the scenario seed
  std::string params;   ///< the grid point and fixed keys, "radio.switch_penalty=0.1"
  /// eval: the methods, a baseline name or the algorithm of a checkpoint ("mappo").
  std::string spectrum, search;
  bool spectrum_learned = false, search_learned = false;
  /// eval: the learner seed of the checkpoint(s) played (0 when none is learned).
  std::int64_t train_seed = 0;
  /// The child's arguments after the program name, without --db (the runner adds its part).
  std::vector<std::string> args;
  /// train: the checkpoint it writes. eval: none.
  std::string checkpoint;
  /// Indices (into Plan::cells) of the train cells whose checkpoints this cell plays.
  std::vector<std::size_t> deps;
  /// Expected wall time on one core, s: orders the queue and weighs the progress.
  double cost_s = 1;
};

/// A study file expanded into its cells, in file order (train sections first, as written).
struct Plan {
  std::string path;      ///< the study file, as given
  std::string scenario;  ///< the base scenario, resolved against the study file's folder
  std::string work_dir;  ///< checkpoints, logs and part databases of the cells
  std::uint64_t digest = 0;  ///< of the study file's text
  std::vector<Cell> cells;
};

/// Reads a study file (INI, the scenario reader's syntax: `[section]`, `key = value`, `#`/`;`
/// comments) and expands it. Sections: [study] (scenario, seeds, threads), [train.NAME]
/// (task, algos, episodes, slots, envs, threads, seeds, grid.KEY, set.KEY) and [eval.NAME]
/// (spectrum, search, episodes, seed, trace, set.KEY; `@NAME[.ALGO[.SEED]]` plays the
/// checkpoints of [train.NAME]). `work_dir` holds the cells' files. Every problem throws
/// InputError naming file:line, key and value; every scenario key and value is checked
/// against the base scenario before anything runs. docs/STUDY.md describes the format.
Plan load_plan(const std::string& path, const std::string& work_dir);

/// The shard (0 .. shards - 1) of each cell when a study is split into `shards` jobs
/// (`--shard I/N`, a job array): the training cells and the evaluations that play no
/// checkpoint in turn by their order in the plan; an evaluation goes with the training cells
/// it plays when they share a shard, else -1: it waits for the final pass over the merged
/// database (docs/STUDY.md). Deterministic: the same file gives the same shards anywhere.
std::vector<int> shard_cells(const Plan& plan, int shards);

}  // namespace cosearch::scenarios::study
