#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "analysis/store.h"

namespace cosearch::analysis {

/// How format_result prints a ResultTable.
enum class OutputFormat {
  kTable,  ///< aligned columns with a header and a rule, numbers right-aligned, NULL as "NULL"
  kCsv,    ///< RFC 4180: header line, fields quoted when needed, NULL as an empty field
  kJson,   ///< JSON lines: one object per row, {"column": value, ...}, NULL as null
};

/// Reads the documented view `name` (see documented_views()), optionally only the rows of
/// `run_id`, and `limit` rows at most (0: all). An unknown name throws InputError listing the
/// views.
ResultTable read_view(Store& store, std::string_view name,
                      std::optional<std::int64_t> run_id = std::nullopt, std::size_t limit = 0);

/// Reads a query file (one SELECT, e.g. analysis/queries/NAME.sql). An unreadable file throws
/// InputError; SQL errors throw StoreError.
ResultTable read_query_file(Store& store, const std::string& path);

/// Formats `table`. Reals print in full precision (shortest round-trip form) in CSV and JSON
/// and with 6 significant digits in tables.
std::string format_result(const ResultTable& table, OutputFormat format);

}  // namespace cosearch::analysis
