#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace cosearch::analysis {

/// A failure of the database itself while reading or writing (disk full, constraint
/// violated, lock not obtained within the busy timeout). Not bad user input: the CLI exits 1.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One prepared statement (RAII over sqlite3_stmt). Parameters are 1-based as in SQLite;
/// columns 0-based. Text passed to bind_text is copied (SQLITE_TRANSIENT).
class Statement {
 public:
  Statement() = default;
  Statement(sqlite3* db, std::string_view sql);
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  void bind_int(int index, std::int64_t value);
  /// NaN is stored as NULL (SQLite's own rule).
  void bind_double(int index, double value);
  void bind_text(int index, std::string_view value);
  void bind_null(int index);
  /// Empty text binds NULL.
  void bind_text_or_null(int index, std::string_view value);
  void bind_optional(int index, const std::optional<std::int64_t>& value);
  void bind_optional(int index, const std::optional<double>& value);

  /// Steps once: true when a row is ready, false when done. Throws StoreError on failure.
  bool step();
  /// Steps a statement that returns no rows, then resets it for reuse.
  void run();
  /// Resets for reuse (keeps bindings unless clear_bindings).
  void reset();

  int column_count() const;
  /// SQLITE_INTEGER, SQLITE_FLOAT, SQLITE_TEXT, SQLITE_BLOB or SQLITE_NULL.
  int column_type(int col) const;
  std::string column_name(int col) const;
  std::int64_t column_int(int col) const;
  double column_double(int col) const;
  std::string column_text(int col) const;

  sqlite3_stmt* raw() const { return stmt_; }

 private:
  [[noreturn]] void fail(int rc, const char* what) const;
  sqlite3_stmt* stmt_ = nullptr;
  sqlite3* db_ = nullptr;
};

/// One SQLite connection (RAII over sqlite3*) with a cache of prepared statements keyed by
/// their SQL text, so that hot inserts are prepared once per connection. Not thread-safe on
/// its own: Store serialises access.
class Connection {
 public:
  /// Opens `path`; `read_only` never creates the file. Throws StoreError with SQLite's message.
  Connection(const std::string& path, bool read_only);
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection();

  /// How long a statement waits for another connection's lock before failing with
  /// SQLITE_BUSY, ms; also the deadline of enable_wal's retries.
  void set_busy_timeout(int ms);
  /// Switches the file to the WAL journal and returns the journal mode it ends in ("wal";
  /// "memory" for ":memory:"). On a file not yet in WAL (a new one) the switch upgrades a read
  /// lock to a write lock, and SQLite returns SQLITE_BUSY at once instead of calling the busy
  /// handler (it cannot wait while holding the read lock without risking a deadlock). So a
  /// second process opening the same new file would fail: this retries, with a short
  /// backoff, until the busy timeout has passed. Throws StoreError after that.
  std::string enable_wal();
  /// Runs one or more statements that return no rows.
  void exec(std::string_view sql);
  /// The cached prepared statement for `sql` (prepared on first use), reset and ready to bind.
  Statement& cached(const std::string& sql);
  /// A single integer from a one-row query (e.g. a PRAGMA); nullopt when no row or NULL.
  std::optional<std::int64_t> query_int(std::string_view sql);
  /// A single text value from a one-row query; nullopt when no row or NULL.
  std::optional<std::string> query_text(std::string_view sql);
  std::int64_t last_insert_rowid() const;
  /// Drops every cached statement (needed before the schema changes under them).
  void clear_cache();

  sqlite3* raw() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
  int busy_timeout_ms_ = 0;
  std::map<std::string, Statement, std::less<>> cache_;
};

}  // namespace cosearch::analysis
