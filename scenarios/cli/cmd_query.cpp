// `cosearch query DB NAME`: prints one documented view of a results database (or the result
// of a query file) as a table, CSV or JSON lines, for users without the sqlite3 shell.
#include <iostream>

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include "analysis/query.h"
#include "analysis/schema.h"
#include "analysis/store.h"
#include "des/error.h"
#include "scenarios/cli/cli.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {

int cmd_query(const std::vector<std::string>& args) {
  std::string db, name, sql;
  bool csv = false, json = false, list = false;
  std::int64_t run_id = -1;
  std::size_t limit = 0;
  po::options_description desc(
      "cosearch query DB NAME [options]\n\n"
      "Prints the view NAME of the results database DB (see --list; analysis/SCHEMA.md\n"
      "documents every column). NAME may also be a query file, e.g.\n"
      "analysis/queries/throughput_vs_jammers.sql.\n\noptions");
  desc.add_options()("help,h", "show this help")("list", po::bool_switch(&list),
                                                 "list the views and what each holds")(
      "csv", po::bool_switch(&csv), "CSV with a header line (NULL is an empty field)")(
      "json", po::bool_switch(&json), "one JSON object per row on stdout")(
      "run", po::value(&run_id), "only the rows of this run_id")(
      "limit", po::value(&limit), "at most this many rows")("sql", po::value(&sql),
                                                            "run this SELECT instead of a view");
  po::options_description hidden;
  hidden.add_options()("db", po::value(&db))("name", po::value(&name));
  po::options_description all;
  all.add(desc).add(hidden);
  po::positional_options_description pos;
  pos.add("db", 1).add("name", 1);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
  po::notify(vm);
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (csv && json) throw InputError("", "--csv", "", "choose one of --csv and --json");
  const analysis::OutputFormat format = csv    ? analysis::OutputFormat::kCsv
                                        : json ? analysis::OutputFormat::kJson
                                               : analysis::OutputFormat::kTable;
  if (db.empty() || (name.empty() && sql.empty() && !list)) {
    std::cerr << desc << "\n";
    return 2;
  }
  analysis::Store store(db, {.read_only = true});
  analysis::ResultTable result;
  if (list) {
    result.columns = {"view", "summary"};
    for (const analysis::ViewInfo& v : analysis::documented_views()) {
      result.rows.push_back({std::string(v.name), std::string(v.summary)});
    }
  } else if (!sql.empty()) {
    result = store.query(sql);
  } else if (name.size() > 4 && name.ends_with(".sql")) {
    result = analysis::read_query_file(store, name);
  } else {
    result = analysis::read_view(
        store, name, run_id >= 0 ? std::optional<std::int64_t>(run_id) : std::nullopt, limit);
  }
  std::cout << analysis::format_result(result, format);
  if (format == analysis::OutputFormat::kTable) {
    fmt::print(stderr, "({} row{})\n", result.rows.size(), result.rows.size() == 1 ? "" : "s");
  }
  return 0;
}

}  // namespace cosearch::scenarios
