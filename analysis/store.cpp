#include "analysis/store.h"

#include <chrono>
#include <ctime>

#include <fmt/format.h>
#include <sqlite3.h>

#include "analysis/schema.h"
#include "des/error.h"
#include "des/random.h"

namespace cosearch::analysis {
namespace {

Connection open_connection(const std::string& path, bool read_only) {
  try {
    return Connection(path, read_only);
  } catch (const StoreError& e) {
    throw InputError(path, "", "", fmt::format("cannot open the results database: {}", e.what()));
  }
}

std::string views_digest() { return fmt::format("{:016x}", des::fnv1a64(schema_views_sql())); }
std::string tables_digest() { return fmt::format("{:016x}", des::fnv1a64(schema_tables_sql())); }

// Brings a file of an older schema version to kSchemaVersion, inside the caller's write
// transaction: the tables it lacks are created, and a version-1 train_episodes gains the
// columns of version 2 (NULL on the rows it holds).
void upgrade_schema(Connection& c) {
  c.exec(schema_tables_sql());
  const std::pair<std::string_view, std::string_view> added[] = {{"imitation", "INTEGER"},
                                                                 {"anchor_loss", "REAL"}};
  for (const auto& [column, type] : added) {
    const auto have = c.query_int(fmt::format(
        "SELECT count(*) FROM pragma_table_info('train_episodes') WHERE name = '{}'", column));
    if (have.value_or(0) == 0) {
      c.exec(fmt::format("ALTER TABLE train_episodes ADD COLUMN {} {}", column, type));
    }
  }
  c.exec(
      fmt::format("PRAGMA user_version = {}; UPDATE meta SET value = '{}' WHERE key = "
                  "'schema_version'",
                  kSchemaVersion, kSchemaVersion));
}

Value read_value(const Statement& st, int col) {
  switch (st.column_type(col)) {
    case SQLITE_NULL:
      return std::monostate{};
    case SQLITE_INTEGER:
      return st.column_int(col);
    case SQLITE_FLOAT:
      return st.column_double(col);
    default:
      return st.column_text(col);
  }
}

}  // namespace

Store::Store(std::string path, StoreOptions options)
    : path_{std::move(path)}, options_{options}, conn_{open_connection(path_, options.read_only)} {
  conn_.set_busy_timeout(options_.busy_timeout_ms);
  const Contents contents = inspect();
  if (options_.read_only) {
    if (contents == Contents::kEmpty) {
      throw InputError(path_, "", "", "empty database, not a cosearch results database");
    }
    conn_.exec("PRAGMA query_only = ON");
    return;
  }
  // A fresh file becomes WAL before its first table; an existing one of ours already is.
  // (journal_mode stays "memory" for ":memory:", which is fine.) Another process may be
  // opening the same new file right now: enable_wal waits for it, as busy_timeout alone
  // does not (see Connection::enable_wal). The schema is then created under BEGIN IMMEDIATE
  // after a second look (create_schema), so exactly one of them creates it.
  conn_.enable_wal();
  conn_.exec(
      "PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON; PRAGMA temp_store = MEMORY; "
      "PRAGMA cache_size = -32768");
  if (contents == Contents::kEmpty) {
    create_schema();
  } else {
    refresh_derived();
  }
}

Store::Contents Store::inspect() {
  std::int64_t objects = 0;
  std::int64_t app_id = 0;
  try {
    objects = conn_.query_int("SELECT count(*) FROM sqlite_master").value_or(0);
    app_id = conn_.query_int("PRAGMA application_id").value_or(0);
  } catch (const StoreError&) {
    const int code = sqlite3_errcode(conn_.raw()) & 0xff;
    if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT) {
      throw InputError(path_, "", "",
                       fmt::format("not a SQLite database ({})", sqlite3_errmsg(conn_.raw())));
    }
    // A read-only directory (no -shm/-wal can be made), a lock, an I/O error: not the file.
    throw StoreError(fmt::format("results database {}: cannot read it ({})", path_,
                                 sqlite3_errmsg(conn_.raw())));
  }
  if (objects == 0 && app_id == 0) return Contents::kEmpty;
  if (app_id != kApplicationId) {
    std::string tables;
    Statement st(conn_.raw(),
                 "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name LIMIT 6");
    int n = 0;
    while (st.step()) {
      if (n++) tables += ", ";
      tables += n > 5 ? std::string("...") : st.column_text(0);
    }
    throw InputError(path_, "", "",
                     fmt::format("a SQLite database but not a cosearch results "
                                 "database (application_id {:#x}, expected {:#x}; "
                                 "tables: {})",
                                 app_id, kApplicationId, tables.empty() ? "none" : tables));
  }
  std::optional<std::string> version;
  try {
    version = conn_.query_text("SELECT value FROM meta WHERE key = 'schema_version'");
  } catch (const StoreError&) {
    version.reset();
  }
  if (!version) {
    throw InputError(path_, "", "",
                     "has the cosearch application id but no schema_version in "
                     "a meta table: not a cosearch results database");
  }
  int v = 0;
  try {
    v = std::stoi(*version);
  } catch (const std::exception&) {
    v = 0;
  }
  if (v > kSchemaVersion) {
    throw InputError(path_, "schema_version", *version,
                     fmt::format("newer than this build of cosearch supports ({}); use a newer "
                                 "cosearch to read it",
                                 kSchemaVersion));
  }
  if (v < 1) {
    throw InputError(path_, "schema_version", *version, "not a schema version cosearch knows");
  }
  return Contents::kOurs;
}

void Store::create_schema() {
  bool created = false;
  write_transaction([&](Connection& c) {
    // Another process may have created it between our first look and our write lock.
    if (inspect() == Contents::kOurs) return;
    c.exec(schema_tables_sql());
    c.exec(schema_views_sql());
    c.exec(fmt::format("PRAGMA application_id = {}; PRAGMA user_version = {}", kApplicationId,
                       kSchemaVersion));
    Statement ins(c.raw(), "INSERT INTO meta(key, value) VALUES (?, ?)");
    const std::pair<std::string, std::string> meta[] = {
        {"schema_version", std::to_string(kSchemaVersion)},
        {"views_digest", views_digest()},
        {"tables_digest", tables_digest()},
        {"created_at", utc_now_iso()},
        {"created_by", "cosearch analysis::Store"},
    };
    for (const auto& [k, v] : meta) {
      ins.bind_text(1, k);
      ins.bind_text(2, v);
      ins.run();
    }
    created = true;
  });
  if (!created) refresh_derived();
}

void Store::refresh_derived() {
  const std::string views = views_digest();
  const std::string tables = tables_digest();
  const std::string version = std::to_string(kSchemaVersion);
  auto stored = [&](const char* key) {
    return conn_.query_text(fmt::format("SELECT value FROM meta WHERE key = '{}'", key));
  };
  {
    std::lock_guard lock(mutex_);
    if (stored("views_digest") == views && stored("tables_digest") == tables &&
        stored("schema_version") == version) {
      return;
    }
  }
  write_transaction([&](Connection& c) {
    Statement up(c.raw(), "INSERT OR REPLACE INTO meta(key, value) VALUES (?, ?)");
    // An older schema version (another writer may have upgraded it since our first look).
    bool views_stale = stored("views_digest") != views;
    if (stored("schema_version") != version) {
      upgrade_schema(c);
      views_stale = true;
    }
    // Tables added to this schema version since the file was made (all IF NOT EXISTS); the
    // views are then recreated too, as they may read the new tables.
    if (stored("tables_digest") != tables) {
      views_stale = true;
      c.exec(schema_tables_sql());
      up.bind_text(1, "tables_digest");
      up.bind_text(2, tables);
      up.run();
    }
    // Views are derived from the tables of this schema version: this build's definitions win.
    if (views_stale) {
      // Only our own views: other tools' views in the same file stay.
      for (const ViewInfo& v : documented_views()) {
        c.exec(fmt::format("DROP VIEW IF EXISTS \"{}\"", v.name));
      }
      c.exec(schema_views_sql());
      up.bind_text(1, "views_digest");
      up.bind_text(2, views);
      up.run();
    }
  });
  conn_.clear_cache();
}

void Store::check_still_there() {
  int moved = 0;
  if (sqlite3_file_control(conn_.raw(), "main", SQLITE_FCNTL_HAS_MOVED, &moved) == SQLITE_OK &&
      moved != 0) {
    throw StoreError(fmt::format("results database {}: the file was deleted or replaced while "
                                 "cosearch was writing it; nothing more is written",
                                 path_));
  }
}

void Store::fail_with_path(const StoreError& e) const {
  throw StoreError(fmt::format("results database {}: {}", path_, e.what()));
}

void Store::rollback_noexcept() noexcept {
  try {
    conn_.exec("ROLLBACK");
  } catch (...) {
    // Nothing to roll back (SQLite may already have rolled back on a hard error).
  }
}

ResultTable Store::query(std::string_view sql) {
  std::lock_guard lock(mutex_);
  sqlite3_stmt* raw = nullptr;
  const char* tail = nullptr;
  int rc = sqlite3_prepare_v2(conn_.raw(), sql.data(), static_cast<int>(sql.size()), &raw, &tail);
  if (rc != SQLITE_OK) {
    throw StoreError(fmt::format("cannot run query: {}", sqlite3_errmsg(conn_.raw())));
  }
  if (raw == nullptr) throw StoreError("cannot run query: no SQL statement in it");
  sqlite3_finalize(raw);
  // The rest must be whitespace and comments only: one statement per query.
  const std::size_t used = static_cast<std::size_t>(tail - sql.data());
  if (used < sql.size()) {
    sqlite3_stmt* next = nullptr;
    rc = sqlite3_prepare_v2(conn_.raw(), tail, static_cast<int>(sql.size() - used), &next, nullptr);
    sqlite3_finalize(next);
    if (rc != SQLITE_OK || next != nullptr) {
      throw StoreError("cannot run query: expected a single SQL statement");
    }
  }
  Statement st(conn_.raw(), sql.substr(0, used));
  ResultTable out;
  const int n = st.column_count();
  for (int i = 0; i < n; ++i) out.columns.push_back(st.column_name(i));
  while (st.step()) {
    std::vector<Value> row;
    row.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) row.push_back(read_value(st, i));
    out.rows.push_back(std::move(row));
  }
  return out;
}

void Store::exec(std::string_view sql) {
  std::lock_guard lock(mutex_);
  conn_.exec(sql);
}

std::vector<std::string> Store::view_names() {
  std::lock_guard lock(mutex_);
  std::vector<std::string> names;
  Statement st(conn_.raw(), "SELECT name FROM sqlite_master WHERE type = 'view' ORDER BY name");
  while (st.step()) names.push_back(st.column_text(0));
  return names;
}

std::string utc_now_iso() {
  const auto now = std::chrono::system_clock::now();
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", tm.tm_year + 1900, tm.tm_mon + 1,
                     tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms % 1000);
}

}  // namespace cosearch::analysis
