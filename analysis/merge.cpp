#include "analysis/merge.h"

#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "analysis/sqlite.h"
#include "des/error.h"

namespace cosearch::analysis {
namespace {

constexpr std::string_view kSource = "merge_src";

std::string quoted(std::string_view name) {
  std::string out = "\"";
  for (char ch : name) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string sql_text(std::string_view s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'') out += '\'';
    out += ch;
  }
  return out + "'";
}

/// The ordinary (stored, not generated) columns of `schema`.`table`, in order.
std::vector<std::string> columns(Connection& c, std::string_view schema, std::string_view table) {
  std::vector<std::string> out;
  Statement st(c.raw(), fmt::format("PRAGMA {}.table_info({})", quoted(schema), quoted(table)));
  while (st.step()) out.push_back(st.column_text(1));
  return out;
}

std::string join(const std::vector<std::string>& cols, std::string_view prefix) {
  std::string out;
  for (const std::string& col : cols) {
    if (!out.empty()) out += ", ";
    out += std::string(prefix) + quoted(col);
  }
  return out;
}

}  // namespace

namespace detail {

void check_source(const std::string& source_path) {
  // Opening read-only runs the store's checks (a SQLite file, ours, not a newer schema).
  Store probe(source_path, StoreOptions{.read_only = true});
}

void attach(Store& dest, const std::string& source_path) {
  dest.exec(fmt::format("ATTACH DATABASE {} AS {}", sql_text(source_path), kSource));
}

void detach(Store& dest) { dest.exec(fmt::format("DETACH DATABASE {}", kSource)); }

void detach_noexcept(Store& dest) noexcept {
  try {
    detach(dest);
  } catch (...) {
    // Not attached (the ATTACH itself failed).
  }
}

MergeResult copy_attached(Connection& c) {
  MergeResult result;
  const std::vector<std::string> run_cols = columns(c, "main", "runs");
  std::vector<std::string> copied;  // runs columns other than run_id present in the source
  const std::vector<std::string> src_run_cols = columns(c, kSource, "runs");
  for (const std::string& col : run_cols) {
    if (col == "run_id") continue;
    for (const std::string& s : src_run_cols) {
      if (s == col) copied.push_back(col);
    }
  }
  // Runs in source order, each with a fresh id in the destination.
  c.exec("CREATE TEMP TABLE IF NOT EXISTS merge_map(old_id INTEGER PRIMARY KEY, new_id INTEGER)");
  c.exec("DELETE FROM temp.merge_map");
  {
    std::vector<std::int64_t> old_ids;
    Statement ids(c.raw(), fmt::format("SELECT run_id FROM {}.runs ORDER BY run_id", kSource));
    while (ids.step()) old_ids.push_back(ids.column_int(0));
    Statement ins(c.raw(), fmt::format("INSERT INTO main.runs({0}) SELECT {0} FROM {1}.runs "
                                       "WHERE run_id = ?",
                                       join(copied, ""), kSource));
    Statement map(c.raw(), "INSERT INTO temp.merge_map(old_id, new_id) VALUES (?, ?)");
    for (std::int64_t old_id : old_ids) {
      ins.bind_int(1, old_id);
      ins.run();
      const std::int64_t new_id = c.last_insert_rowid();
      result.run_ids[old_id] = new_id;
      map.bind_int(1, old_id);
      map.bind_int(2, new_id);
      map.run();
    }
    result.rows["runs"] = static_cast<std::int64_t>(old_ids.size());
  }
  // Every other table of the source: its rows under the new run ids, or as they are.
  std::vector<std::pair<std::string, std::string>> tables;  // name, CREATE statement
  {
    Statement st(c.raw(), fmt::format("SELECT name, sql FROM {}.sqlite_master WHERE type = "
                                      "'table' AND name NOT LIKE 'sqlite_%' ORDER BY name",
                                      kSource));
    while (st.step()) tables.emplace_back(st.column_text(0), st.column_text(1));
  }
  for (const auto& [name, create] : tables) {
    if (name == "runs" || name == "meta") continue;
    std::vector<std::string> dest_cols = columns(c, "main", name);
    if (dest_cols.empty()) {
      c.exec(create);  // unqualified: created in main
      dest_cols = columns(c, "main", name);
    }
    const std::vector<std::string> src_cols = columns(c, kSource, name);
    std::vector<std::string> common;
    bool has_run_id = false;
    for (const std::string& col : dest_cols) {
      for (const std::string& s : src_cols) {
        if (s != col) continue;
        if (col == "run_id") {
          has_run_id = true;
        } else {
          common.push_back(col);
        }
      }
    }
    if (has_run_id) {
      c.exec(fmt::format("INSERT INTO main.{0}(run_id{1}{2}) SELECT m.new_id{1}{3} FROM {4}.{0} "
                         "AS p JOIN temp.merge_map AS m ON m.old_id = p.run_id",
                         quoted(name), common.empty() ? "" : ", ", join(common, ""),
                         join(common, "p."), kSource));
    } else {
      c.exec(fmt::format("INSERT INTO main.{0}({1}) SELECT {1} FROM {2}.{0}", quoted(name),
                         join(common, ""), kSource));
    }
    result.rows[name] = c.query_int("SELECT changes()").value_or(0);
  }
  return result;
}

}  // namespace detail

MergeResult merge_database(Store& dest, const std::string& source_path) {
  return merge_database(dest, source_path, [](Connection&, const MergeResult&) {});
}

}  // namespace cosearch::analysis
