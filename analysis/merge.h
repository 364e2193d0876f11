#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "analysis/store.h"

namespace cosearch::analysis {

/// What merge_database() copied.
struct MergeResult {
  /// run_id in the source file -> run_id in the destination.
  std::map<std::int64_t, std::int64_t> run_ids;
  /// Rows copied per table (the runs table included).
  std::map<std::string, std::int64_t> rows;
};

/// Copies every run of the results database `source_path` into `dest`, in ONE transaction of
/// `dest`: each runs row gets a fresh run_id in `dest` (source order kept) and every row of
/// every table with a run_id column follows it under the new id; the training-trace tables
/// (trace_rollouts, trace_steps: keyed by trace name) are copied as they are. Tables of the
/// source that `dest` lacks are created from the source's definition. Nothing else of `dest`
/// changes, so merging parts one by one gives the same rows as writing them into one file.
///
/// `before_commit(conn, result)` runs inside the transaction after the copy (the study records
/// its cell there, so a cell's rows and its "done" mark commit together). Throws InputError
/// when the source is not a cosearch results database, StoreError when the copy fails (e.g. a
/// trace name present in both files); either way `dest` is unchanged.
template <class F>
MergeResult merge_database(Store& dest, const std::string& source_path, F&& before_commit);

/// merge_database() with nothing extra in the transaction.
MergeResult merge_database(Store& dest, const std::string& source_path);

namespace detail {
/// The copy itself, inside the caller's open transaction on `c`, from the file attached as
/// schema `merge_src`.
MergeResult copy_attached(Connection& c);
void attach(Store& dest, const std::string& source_path);
void detach(Store& dest);
void detach_noexcept(Store& dest) noexcept;
/// Throws InputError unless `source_path` opens as a cosearch results database.
void check_source(const std::string& source_path);
}  // namespace detail

template <class F>
MergeResult merge_database(Store& dest, const std::string& source_path, F&& before_commit) {
  detail::check_source(source_path);
  // SQLite attaches and detaches only outside a transaction.
  detail::attach(dest, source_path);
  try {
    MergeResult r = dest.write_transaction([&](Connection& c) {
      MergeResult m = detail::copy_attached(c);
      before_commit(c, m);
      return m;
    });
    detail::detach(dest);
    return r;
  } catch (...) {
    detail::detach_noexcept(dest);
    throw;
  }
}

}  // namespace cosearch::analysis
