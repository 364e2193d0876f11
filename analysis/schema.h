#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

namespace cosearch::analysis {

/// Version of the tables written by this build (meta.schema_version and PRAGMA user_version).
/// A database with a higher version is refused. Within a version, views may change (they are
/// recreated on open) and tables may be added (created on open), but no table may change.
/// Version 2 adds train_episodes.imitation and train_episodes.anchor_loss; a writer opening a
/// version-1 file adds the two columns (NULL on its rows) and marks the file version 2.
inline constexpr int kSchemaVersion = 2;
/// PRAGMA application_id of every cosearch results database: 'CoSR'.
inline constexpr std::int32_t kApplicationId = 0x436F5352;

/// The CREATE TABLE / CREATE INDEX statements of version kSchemaVersion.
std::string_view schema_tables_sql();
/// The CREATE VIEW statements: the stable query interface documented in analysis/SCHEMA.md.
std::string_view schema_views_sql();

/// One documented view.
struct ViewInfo {
  std::string_view name;
  std::string_view summary;
};
/// Every documented view, in the order `cosearch query DB --list` prints them.
const std::vector<ViewInfo>& documented_views();

}  // namespace cosearch::analysis
