#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "analysis/sqlite.h"

namespace cosearch::analysis {

/// One SQL value as read back: NULL, integer, real or text.
using Value = std::variant<std::monostate, std::int64_t, double, std::string>;

/// A whole query result, held in memory.
struct ResultTable {
  std::vector<std::string> columns;
  std::vector<std::vector<Value>> rows;
};

/// How a Store opens its file.
struct StoreOptions {
  /// Never create or change the file (the `query` and `report` commands).
  bool read_only = false;
  /// How long a writer waits for another process's or thread's write lock before failing, ms.
  int busy_timeout_ms = 60'000;
};

/// The results database: one SQLite connection to one file, with the versioned schema of
/// analysis/schema.h created on first open. Opening a file that is not a SQLite database, a
/// SQLite database that is not a cosearch results database, or one with a newer schema
/// version throws cosearch::InputError naming the file (the CLI exits with status 2).
///
/// Connection settings: WAL journal, synchronous = NORMAL, foreign keys on, a busy timeout so
/// that two processes writing the same file wait on each other. Every member function takes
/// the store's mutex, so threads may share one Store (their writes are serialised); one Store
/// per thread on the same file works too (SQLite's locks serialise them).
class Store {
 public:
  explicit Store(std::string path, StoreOptions options = {});
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::string& path() const { return path_; }
  bool read_only() const { return options_.read_only; }

  /// Runs `fn(Connection&)` inside BEGIN IMMEDIATE ... COMMIT under the mutex; any exception
  /// rolls the transaction back and propagates. Returns what `fn` returns.
  /// A failure of the database (disk full, the file deleted or replaced under us, a lock not
  /// obtained) throws StoreError naming the file.
  template <class F>
  auto write_transaction(F&& fn) {
    std::lock_guard lock(mutex_);
    check_still_there();
    try {
      conn_.exec("BEGIN IMMEDIATE");
    } catch (const StoreError& e) {
      fail_with_path(e);
    }
    try {
      if constexpr (std::is_void_v<decltype(fn(conn_))>) {
        fn(conn_);
        conn_.exec("COMMIT");
      } else {
        auto result = fn(conn_);
        conn_.exec("COMMIT");
        return result;
      }
    } catch (const StoreError& e) {
      rollback_noexcept();
      fail_with_path(e);
    } catch (...) {
      rollback_noexcept();
      throw;
    }
  }

  /// Runs one SELECT (or PRAGMA) and returns every row. Throws StoreError on SQL errors.
  ResultTable query(std::string_view sql);
  /// Runs statements that return nothing (outside the run writer; e.g. DELETE in tests).
  void exec(std::string_view sql);
  /// The names of the views present in the file, sorted.
  std::vector<std::string> view_names();

 private:
  enum class Contents { kEmpty, kOurs };
  Contents inspect();
  void create_schema();
  void refresh_derived();
  void rollback_noexcept() noexcept;
  // Throws StoreError when the file at path_ is no longer the one this connection writes
  // (deleted, renamed or replaced while open): SQLite would go on committing into the
  // unlinked inode, and every later run would be lost without a word.
  void check_still_there();
  [[noreturn]] void fail_with_path(const StoreError& e) const;

  std::string path_;
  StoreOptions options_;
  std::mutex mutex_;
  Connection conn_;
};

/// The current UTC time as ISO 8601 with milliseconds, "2026-12-12T07:15:15.123Z".
std::string utc_now_iso();

}  // namespace cosearch::analysis
