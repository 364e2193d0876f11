#include "analysis/store.h"

#include <fstream>
#include <set>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "analysis/schema.h"
#include "des/error.h"
#include "tests/analysis/temp_dir.h"

namespace cosearch::analysis {
namespace {

using testing::TempDir;

std::int64_t int_at(Store& s, const std::string& sql) {
  const ResultTable t = s.query(sql);
  return std::get<std::int64_t>(t.rows.at(0).at(0));
}
std::string text_at(Store& s, const std::string& sql) {
  const ResultTable t = s.query(sql);
  return std::get<std::string>(t.rows.at(0).at(0));
}

// Runs raw SQL on a file with the plain SQLite API (someone else's program).
void raw_exec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  EXPECT_EQ(rc, SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

// Returns the InputError message of opening `path`, or "" when it opened.
std::string open_error(const std::string& path, StoreOptions options = {}) {
  try {
    Store s(path, options);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    return e.what();
  }
  return "";
}

TEST(Store, FirstOpenCreatesVersionedSchema) {
  TempDir dir;
  Store s(dir.file("a.db"));
  EXPECT_EQ(text_at(s, "SELECT value FROM meta WHERE key = 'schema_version'"), "2");
  EXPECT_EQ(int_at(s, "PRAGMA user_version"), kSchemaVersion);
  EXPECT_EQ(int_at(s, "PRAGMA application_id"), 0x436F5352);
  EXPECT_EQ(text_at(s, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(int_at(s, "PRAGMA foreign_keys"), 1);
  EXPECT_EQ(int_at(s, "PRAGMA synchronous"), 1);  // NORMAL
  EXPECT_EQ(int_at(s, "PRAGMA busy_timeout"), 60000);
  for (const char* table :
       {"runs", "run_params", "episodes", "cycles", "uav_cycles", "targets", "tpm", "tpm_changes", "slots",
        "jammer_slots", "events", "event_types", "train_episodes"}) {
    EXPECT_EQ(int_at(s, fmt::format("SELECT count(*) FROM sqlite_master WHERE type = 'table' "
                                    "AND name = '{}'",
                                    table)),
              1)
        << table;
  }
}

TEST(Store, ReopenKeepsRowsAndSchema) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  {
    Store s(path);
    s.exec("INSERT INTO runs(status, trace_level) VALUES ('done', 'cycles')");
  }
  Store again(path);
  EXPECT_EQ(int_at(again, "SELECT count(*) FROM runs"), 1);
  EXPECT_EQ(int_at(again, "SELECT count(*) FROM meta WHERE key = 'schema_version'"), 1);
  Store ro(path, {.read_only = true});
  EXPECT_EQ(int_at(ro, "SELECT count(*) FROM runs"), 1);
}

TEST(Store, EveryDocumentedViewExistsAndNoOther) {
  TempDir dir;
  Store s(dir.file("a.db"));
  std::set<std::string> documented;
  for (const ViewInfo& v : documented_views()) documented.insert(std::string(v.name));
  const std::vector<std::string> in_db = s.view_names();
  EXPECT_EQ(std::set<std::string>(in_db.begin(), in_db.end()), documented);
  EXPECT_TRUE(documented.count("throughput") && documented.count("coverage_curve") &&
              documented.count("search_steps"));
  // Every view runs on an empty database.
  for (const std::string& v : in_db) EXPECT_NO_THROW(s.query("SELECT * FROM " + v)) << v;
}

TEST(Store, ChangedViewsAreRecreatedOnOpen) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  { Store s(path); }
  // An older build of the same schema version left a different view definition behind.
  raw_exec(path,
           "DROP VIEW search_steps; CREATE VIEW search_steps AS SELECT 1 AS stale; "
           "CREATE VIEW someone_elses AS SELECT 2 AS kept; "
           "UPDATE meta SET value = 'old' WHERE key = 'views_digest';");
  Store s(path);
  EXPECT_EQ(int_at(s, "SELECT kept FROM someone_elses"), 2);
  const ResultTable t = s.query("SELECT * FROM search_steps");
  ASSERT_FALSE(t.columns.empty());
  EXPECT_EQ(t.columns[0], "run_id");
}

TEST(Store, TablesAddedWithinTheVersionAreCreatedOnOpen) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  { Store s(path); }
  // A file made before train_episodes existed (same schema version).
  raw_exec(path,
           "DROP VIEW training_curve; DROP TABLE train_episodes; "
           "UPDATE meta SET value = 'old' WHERE key = 'tables_digest';");
  Store s(path);
  EXPECT_EQ(int_at(s, "SELECT count(*) FROM sqlite_master WHERE name = 'train_episodes'"), 1);
  EXPECT_NO_THROW(s.query("SELECT * FROM training_curve"));
}

TEST(Store, AVersionOneFileIsUpgradedByAWriterAndLeftAloneByAReader) {
  TempDir dir;
  const std::string path = dir.file("v1.db");
  { Store s(path); }
  // The file as version 1 made it: train_episodes without imitation and anchor_loss, one row.
  raw_exec(path,
           "DROP VIEW training_curve; ALTER TABLE train_episodes DROP COLUMN anchor_loss; "
           "ALTER TABLE train_episodes DROP COLUMN imitation; "
           "UPDATE meta SET value = '1' WHERE key = 'schema_version'; PRAGMA user_version = 1; "
           "UPDATE meta SET value = 'old' WHERE key IN ('tables_digest', 'views_digest'); "
           "INSERT INTO runs(run_id, status, trace_level) VALUES (1, 'done', 'summary'); "
           "INSERT INTO train_episodes(run_id, task, algo, episode, reward) "
           "VALUES (1, 'search', 'mappo', 0, -2.5);");
  const auto columns = [](Store& s) {
    return int_at(s, "SELECT count(*) FROM pragma_table_info('train_episodes')");
  };
  {
    Store reader(path, {.read_only = true});
    EXPECT_EQ(columns(reader), 13);  // run_id and the 12 of version 1
    EXPECT_EQ(int_at(reader, "PRAGMA user_version"), 1);
  }
  Store s(path);
  EXPECT_EQ(columns(s), 15);
  EXPECT_EQ(text_at(s, "SELECT value FROM meta WHERE key = 'schema_version'"), "2");
  EXPECT_EQ(int_at(s, "PRAGMA user_version"), 2);
  // The old row keeps its figures, with NULL in the new columns, and the view reads them.
  EXPECT_EQ(int_at(s,
                   "SELECT count(*) FROM training_curve WHERE reward = -2.5 AND "
                   "imitation IS NULL AND anchor_loss IS NULL"),
            1);
  // Opening it again changes nothing more.
  Store again(path);
  EXPECT_EQ(columns(again), 15);
}

TEST(Store, TextFileIsRefusedNamingTheFile) {
  TempDir dir;
  const std::string path = dir.file("notes.txt");
  std::ofstream(path) << "these are my notes, not a database\n";
  const std::string msg = open_error(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a SQLite database"), std::string::npos) << msg;
  // Not touched: still the text.
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "these are my notes, not a database");
}

TEST(Store, ForeignSqliteDatabaseIsRefused) {
  TempDir dir;
  const std::string path = dir.file("other.db");
  raw_exec(path, "CREATE TABLE invoices(id INTEGER PRIMARY KEY, amount REAL);");
  const std::string msg = open_error(path);
  EXPECT_NE(msg.find("not a cosearch results database"), std::string::npos) << msg;
  EXPECT_NE(msg.find("invoices"), std::string::npos) << msg;
  EXPECT_NE(open_error(path, {.read_only = true}), "");
}

TEST(Store, OurApplicationIdWithoutMetaIsRefused) {
  TempDir dir;
  const std::string path = dir.file("odd.db");
  raw_exec(path, "PRAGMA application_id = 1131369298; CREATE TABLE t(x);");
  EXPECT_NE(open_error(path).find("no schema_version"), std::string::npos);
}

TEST(Store, NewerSchemaVersionIsRefused) {
  TempDir dir;
  const std::string path = dir.file("future.db");
  { Store s(path); }
  raw_exec(path,
           "UPDATE meta SET value = '3' WHERE key = 'schema_version'; "
           "PRAGMA user_version = 3;");
  const std::string msg = open_error(path);
  EXPECT_NE(msg.find("schema_version = \"3\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("newer than this build"), std::string::npos) << msg;
  EXPECT_NE(open_error(path, {.read_only = true}), "");
}

TEST(Store, ReadOnlyOpenOfMissingFileFailsAndCreatesNothing) {
  TempDir dir;
  const std::string path = dir.file("missing.db");
  EXPECT_NE(open_error(path, {.read_only = true}).find("cannot open"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(Store, ReadOnlyOpenOfEmptyFileIsRefused) {
  TempDir dir;
  const std::string path = dir.file("empty.db");
  { const std::ofstream empty(path); }  // created, zero bytes
  EXPECT_NE(open_error(path, {.read_only = true}).find("empty database"), std::string::npos);
}

TEST(Store, ReadOnlyStoreRejectsWrites) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  { Store s(path); }
  Store ro(path, {.read_only = true});
  EXPECT_THROW(ro.exec("INSERT INTO runs(status, trace_level) VALUES ('done', 'cycles')"),
               StoreError);
}

// WAL: a reader opened while a writer holds its transaction neither blocks nor sees the
// uncommitted run.
TEST(Store, ReadersSeeOnlyCommittedRunsAndDoNotBlock) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  Store writer(path);
  std::int64_t seen_during = -1;
  writer.write_transaction([&](Connection& c) {
    c.exec("INSERT INTO runs(status, trace_level) VALUES ('done', 'cycles')");
    Store reader(path, {.read_only = true, .busy_timeout_ms = 0});
    seen_during = int_at(reader, "SELECT count(*) FROM runs");
  });
  EXPECT_EQ(seen_during, 0);
  Store reader(path, {.read_only = true});
  EXPECT_EQ(int_at(reader, "SELECT count(*) FROM runs"), 1);
}

TEST(Store, QueryRejectsTwoStatements) {
  TempDir dir;
  Store s(dir.file("a.db"));
  EXPECT_THROW(s.query("SELECT 1; SELECT 2"), StoreError);
  EXPECT_EQ(s.query("-- a comment\nSELECT 41 + 1 AS x; -- trailing\n").rows.at(0).at(0),
            Value(std::int64_t{42}));
}

TEST(Store, UtcTimestampIsIso8601) {
  const std::string t = utc_now_iso();
  ASSERT_EQ(t.size(), 24u) << t;  // 2026-12-12T07:15:15.123Z
  EXPECT_EQ(t[4], '-');
  EXPECT_EQ(t[10], 'T');
  EXPECT_EQ(t[19], '.');
  EXPECT_EQ(t.back(), 'Z');
}

}  // namespace
}  // namespace cosearch::analysis
