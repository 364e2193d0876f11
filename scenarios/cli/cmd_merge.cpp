// `cosearch merge PART.db ... --db ALL.db`: the results databases of shards (`cosearch study
// --shard I/N`, or any runs) merged into one, each part in one transaction with fresh run ids.
#include <initializer_list>
#include <iostream>
#include <set>

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include "analysis/merge.h"
#include "analysis/store.h"
#include "des/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/cli/options.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {
namespace {

// The git revisions and study files the runs of one database came from.
struct Origin {
  std::set<std::string> revisions, studies, cells;
};

Origin origin_of(analysis::Store& s) {
  Origin o;
  for (const auto& row : s.query("SELECT DISTINCT coalesce(git_revision, '') FROM runs").rows) {
    o.revisions.insert(std::get<std::string>(row.at(0)));
  }
  for (const auto& row : s.query("SELECT study, cell FROM study_cells").rows) {
    o.studies.insert(std::get<std::string>(row.at(0)));
    o.cells.insert(std::get<std::string>(row.at(1)));
  }
  return o;
}

std::string joined(const std::set<std::string>& s) {
  std::string out;
  for (const std::string& v : s) out += (out.empty() ? "" : ", ") + (v.empty() ? "(none)" : v);
  return out;
}

}  // namespace

int cmd_merge(const std::vector<std::string>& args) {
  std::string db;
  bool force = false;
  po::options_description desc(
      "cosearch merge PART.db [PART.db ...] --db ALL.db [--force]\n\n"
      "Copies every run of each part into ALL.db (created if missing) with fresh run ids, one\n"
      "transaction per part. Refuses parts whose runs come from another git revision or another\n"
      "study file than the first part's (and than ALL.db's), unless --force.\n\noptions");
  desc.add_options()("help,h", "show this help")("db", po::value(&db), "the merged database")(
      "force", po::bool_switch(&force), "merge parts of different revisions or studies");
  ParsedCommand cmd = parse_command(args, desc, {"part..."}, /*allow_overrides=*/false);
  if (cmd.vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (db.empty()) throw InputError("", "--db", "", "the merged database is required");
  if (cmd.positional.empty()) throw InputError("", "part", "", "expected part databases");
  // Check every part before writing anything.
  Origin first;
  bool have_first = false;
  std::vector<Origin> origins;
  for (const std::string& part : cmd.positional) {
    if (part == db) throw InputError(part, "", "", "a part cannot be the merged database itself");
    analysis::Store s(part, analysis::StoreOptions{.read_only = true});
    origins.push_back(origin_of(s));
    if (!have_first && !origins.back().revisions.empty()) {
      first = origins.back();
      have_first = true;
    }
  }
  analysis::Store dest(db);
  const Origin existing = origin_of(dest);
  for (std::size_t i = 0; i < origins.size() && !force; ++i) {
    for (const Origin* other : std::initializer_list<const Origin*>{&first, &existing}) {
      if (other->revisions.empty()) continue;
      if (!origins[i].revisions.empty() && origins[i].revisions != other->revisions) {
        throw InputError(cmd.positional[i], "git_revision", joined(origins[i].revisions),
                         fmt::format("not the revision of the other runs ({}); --force merges "
                                     "anyway",
                                     joined(other->revisions)));
      }
      if (!origins[i].studies.empty() && !other->studies.empty() &&
          origins[i].studies != other->studies) {
        throw InputError(cmd.positional[i], "study", joined(origins[i].studies),
                         fmt::format("not the study of the other parts ({}); --force merges "
                                     "anyway",
                                     joined(other->studies)));
      }
    }
  }
  // A study cell is done once: a part merged twice, or two shards that share a cell, would
  // hold it twice.
  std::set<std::string> cells = existing.cells;
  for (std::size_t i = 0; i < origins.size(); ++i) {
    for (const std::string& c : origins[i].cells) {
      if (!cells.insert(c).second) {
        throw InputError(cmd.positional[i], "cell", c,
                         fmt::format("already in {} or an earlier part (merged twice?)", db));
      }
    }
  }
  std::size_t runs = 0;
  for (const std::string& part : cmd.positional) {
    const analysis::MergeResult r = analysis::merge_database(dest, part);
    runs += r.run_ids.size();
    fmt::print(stderr, "merged {}: {} runs\n", part, r.run_ids.size());
  }
  fmt::print(stderr, "results: {} runs from {} parts in {}\n", runs, cmd.positional.size(), db);
  return 0;
}

}  // namespace cosearch::scenarios
