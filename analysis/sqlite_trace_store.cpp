#include "analysis/sqlite_trace_store.h"

#include <algorithm>
#include <cstring>

#include <sqlite3.h>

#include "learning/error.h"

namespace cosearch::analysis {
namespace {

constexpr const char* kTraceSchema = R"sql(
CREATE TABLE IF NOT EXISTS trace_rollouts(
  trace TEXT NOT NULL, rollout INTEGER NOT NULL, created_at TEXT NOT NULL,
  steps INTEGER NOT NULL, envs INTEGER NOT NULL, agents INTEGER NOT NULL,
  obs_dim INTEGER NOT NULL, state_dim INTEGER NOT NULL, actions INTEGER NOT NULL,
  obs_map_h INTEGER, obs_map_w INTEGER, obs_map_c INTEGER,
  state_map_h INTEGER, state_map_w INTEGER, state_map_c INTEGER, max_steps INTEGER,
  last_obs BLOB, last_state BLOB, last_mask BLOB,
  UNIQUE (trace, rollout));
CREATE TABLE IF NOT EXISTS trace_steps(
  trace TEXT NOT NULL, rollout INTEGER NOT NULL, t INTEGER NOT NULL, env INTEGER NOT NULL,
  obs BLOB, state BLOB, mask BLOB, action BLOB, log_prob BLOB, value BLOB, reward BLOB,
  next_value BLOB, reward_mean REAL, terminated INTEGER NOT NULL, truncated INTEGER NOT NULL,
  label BLOB,
  PRIMARY KEY (trace, rollout, t, env)) WITHOUT ROWID;
)sql";

// Vector blobs start with a tag byte:
//   'D' delta against the previous step: [u32 n][i32 index x n][f32 value x n];
//   'R' raw: [f32 x width] (when most entries changed, as RSSI with fading does);
//   'O' the state equals the agents' observations concatenated (MODEL §5's spectrum state):
//       nothing else is stored.
constexpr char kDelta = 'D', kRaw = 'R', kObsConcat = 'O';

void encode(const learning::Delta& d, const float* cur, std::size_t width, std::string& out) {
  const auto n = static_cast<std::uint32_t>(d.index.size());
  if (8 * static_cast<std::size_t>(n) + 4 >= 4 * width) {
    out.resize(1 + 4 * width);
    out[0] = kRaw;
    std::memcpy(out.data() + 1, cur, 4 * width);
    return;
  }
  out.resize(1 + 4 + 8 * static_cast<std::size_t>(n));
  out[0] = kDelta;
  std::memcpy(out.data() + 1, &n, 4);
  std::memcpy(out.data() + 5, d.index.data(), 4 * static_cast<std::size_t>(n));
  std::memcpy(out.data() + 5 + 4 * static_cast<std::size_t>(n), d.value.data(), 4 * static_cast<std::size_t>(n));
}

/// Applies a blob to `inout` (which holds the previous step's vector).
void decode(const void* blob, int bytes, float* inout, std::size_t width, learning::Delta& d) {
  const auto* p = static_cast<const char*>(blob);
  if (bytes < 1) throw learning::Error("trace store: corrupt vector blob");
  if (p[0] == kRaw) {
    if (static_cast<std::size_t>(bytes) != 1 + 4 * width) throw learning::Error("trace store: corrupt raw blob");
    std::memcpy(inout, p + 1, 4 * width);
    return;
  }
  std::uint32_t n = 0;
  if (p[0] != kDelta || bytes < 5) throw learning::Error("trace store: corrupt delta blob");
  std::memcpy(&n, p + 1, 4);
  if (static_cast<std::size_t>(bytes) != 5 + 8 * static_cast<std::size_t>(n)) {
    throw learning::Error("trace store: corrupt delta blob");
  }
  d.index.resize(n);
  d.value.resize(n);
  std::memcpy(d.index.data(), p + 5, 4 * static_cast<std::size_t>(n));
  std::memcpy(d.value.data(), p + 5 + 4 * static_cast<std::size_t>(n), 4 * static_cast<std::size_t>(n));
  for (std::uint32_t k = 0; k < n; ++k) {
    if (d.index[k] < 0 || static_cast<std::size_t>(d.index[k]) >= width) throw learning::Error("trace store: delta index out of range");
  }
  learning::apply_delta(d, {inout, width});
}

// SQLITE_STATIC: SQLite reads the bytes in place, without a copy; every caller keeps them
// alive and unchanged until the statement has run.
template <class T>
void bind_array(Statement& st, int col, const T* data, std::size_t count) {
  sqlite3_bind_blob(st.raw(), col, data, static_cast<int>(count * sizeof(T)), SQLITE_STATIC);
}

void bind_bytes(Statement& st, int col, const std::string& bytes) {
  sqlite3_bind_blob(st.raw(), col, bytes.data(), static_cast<int>(bytes.size()), SQLITE_STATIC);
}

template <class T>
void read_array(Statement& st, int col, T* data, std::size_t count) {
  const int bytes = sqlite3_column_bytes(st.raw(), col);
  if (static_cast<std::size_t>(bytes) != count * sizeof(T)) {
    throw learning::Error("trace store: array of unexpected size");
  }
  if (count > 0) std::memcpy(data, sqlite3_column_blob(st.raw(), col), count * sizeof(T));
}

// After a failed statement inside BEGIN ... COMMIT; SQLite may have rolled back already.
void rollback_quietly(Connection& c) noexcept {
  try {
    c.exec("ROLLBACK");
  } catch (...) {
    // Nothing left to roll back.
  }
}

}  // namespace

SqliteTraceStore::SqliteTraceStore(const std::string& path, std::string trace)
    : conn_(path, /*read_only=*/false), trace_{std::move(trace)} {
  // The busy timeout first, so that enable_wal and the schema wait for another process
  // opening the same file (the results database of a run or sweep, or a second trainer).
  conn_.set_busy_timeout(60'000);
  conn_.enable_wal();
  conn_.exec("PRAGMA synchronous = NORMAL");
  conn_.exec("PRAGMA wal_autocheckpoint = 16384");
  conn_.exec("BEGIN IMMEDIATE");
  try {
    conn_.exec(kTraceSchema);
    // A database from before the teacher's labels (Rollout::label): its steps read as
    // unlabelled (NULL), and new ones store their labels.
    if (!conn_
             .query_int(
                 "SELECT count(*) FROM pragma_table_info('trace_steps') WHERE name = 'label'")
             .value_or(0)) {
      conn_.exec("ALTER TABLE trace_steps ADD COLUMN label BLOB");
    }
    conn_.exec("COMMIT");
  } catch (...) {
    rollback_quietly(conn_);
    throw;
  }
  Statement& st = conn_.cached("SELECT count(*) FROM trace_rollouts WHERE trace = ?1");
  st.reset();
  st.bind_text(1, trace_);
  count_ = st.step() ? st.column_int(0) : 0;
  st.reset();
}

std::optional<std::string> SqliteTraceStore::latest_trace(const std::string& path) {
  Connection c(path, /*read_only=*/true);
  if (!c.query_int("SELECT count(*) FROM sqlite_master WHERE name = 'trace_rollouts'").value_or(0)) {
    return std::nullopt;
  }
  return c.query_text("SELECT trace FROM trace_rollouts ORDER BY rowid DESC LIMIT 1");
}

std::int64_t SqliteTraceStore::write_rollout(const learning::Rollout& r) {
  const std::int64_t id = count_;
  const learning::TaskSpec& s = r.spec;
  const std::size_t n = static_cast<std::size_t>(s.num_agents);
  const std::size_t obs_w = n * static_cast<std::size_t>(s.obs_dim);
  const std::size_t state_w = static_cast<std::size_t>(s.state_dim);
  const std::size_t mask_w = n * static_cast<std::size_t>(s.num_actions);
  conn_.exec("BEGIN IMMEDIATE");
  try {
    Statement& ro = conn_.cached(
        "INSERT INTO trace_rollouts VALUES (?1, ?2, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?3, ?4, "
        "?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18)");
    ro.reset();
    ro.bind_text(1, trace_);
    ro.bind_int(2, id);
    ro.bind_int(3, r.steps);
    ro.bind_int(4, r.envs);
    ro.bind_int(5, s.num_agents);
    ro.bind_int(6, s.obs_dim);
    ro.bind_int(7, s.state_dim);
    ro.bind_int(8, s.num_actions);
    ro.bind_int(9, s.obs_map.height);
    ro.bind_int(10, s.obs_map.width);
    ro.bind_int(11, s.obs_map.channels);
    ro.bind_int(12, s.state_map.height);
    ro.bind_int(13, s.state_map.width);
    ro.bind_int(14, s.state_map.channels);
    ro.bind_int(15, s.max_steps);
    bind_array(ro, 16, r.last_obs.data(), r.last_obs.size());
    bind_array(ro, 17, r.last_state.data(), r.last_state.size());
    bind_array(ro, 18, r.last_mask.data(), r.last_mask.size());
    ro.run();

    Statement& st = conn_.cached(
        "INSERT INTO trace_steps (trace, rollout, t, env, obs, state, mask, action, log_prob, "
        "value, "
        "reward, next_value, reward_mean, terminated, truncated, label) "
        "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)");
    std::vector<float> zero_obs(obs_w, 0.0f), zero_state(state_w, 0.0f);
    learning::Delta d;
    std::string obs_blob, state_blob;
    for (int t = 0; t < r.steps; ++t) {
      for (int e = 0; e < r.envs; ++e) {
        const std::size_t ei = r.env_index(t, e);
        const std::size_t ai = r.agent_index(t, e, 0);
        st.reset();
        sqlite3_bind_text(st.raw(), 1, trace_.data(), static_cast<int>(trace_.size()), SQLITE_STATIC);
        st.bind_int(2, id);
        st.bind_int(3, t);
        st.bind_int(4, e);
        const float* obs = r.obs.data() + ai * static_cast<std::size_t>(s.obs_dim);
        const float* prev_obs = t == 0 ? zero_obs.data()
                                       : r.obs.data() + r.agent_index(t - 1, e, 0) * static_cast<std::size_t>(s.obs_dim);
        learning::encode_delta({prev_obs, obs_w}, {obs, obs_w}, d);
        encode(d, obs, obs_w, obs_blob);
        bind_bytes(st, 5, obs_blob);
        const float* state = r.state.data() + ei * state_w;
        if (state_w == obs_w && std::memcmp(state, obs, 4 * state_w) == 0) {
          state_blob.assign(1, kObsConcat);
        } else {
          const float* prev_state =
              t == 0 ? zero_state.data() : r.state.data() + r.env_index(t - 1, e) * state_w;
          learning::encode_delta({prev_state, state_w}, {state, state_w}, d);
          encode(d, state, state_w, state_blob);
        }
        bind_bytes(st, 6, state_blob);
        bind_array(st, 7, r.mask.data() + ai * static_cast<std::size_t>(s.num_actions), mask_w);
        bind_array(st, 8, r.action.data() + ai, n);
        bind_array(st, 9, r.log_prob.data() + ai, n);
        bind_array(st, 10, r.value.data() + ai, n);
        bind_array(st, 11, r.reward.data() + ai, n);
        bind_array(st, 12, r.next_value.data() + ai, n);
        double mean = 0;
        for (std::size_t i = 0; i < n; ++i) mean += r.reward[ai + i];
        st.bind_double(13, n ? mean / double(n) : 0.0);
        st.bind_int(14, r.terminated[ei]);
        st.bind_int(15, r.truncated[ei]);
        const bool labelled = std::any_of(r.label.begin() + static_cast<std::ptrdiff_t>(ai),
                                          r.label.begin() + static_cast<std::ptrdiff_t>(ai + n),
                                          [](std::int32_t l) { return l >= 0; });
        if (labelled) {
          bind_array(st, 16, r.label.data() + ai, n);
        } else {
          sqlite3_bind_null(st.raw(), 16);  // the common case: no teacher after the imitation
        }
        st.run();
      }
    }
    conn_.exec("COMMIT");
  } catch (...) {
    rollback_quietly(conn_);
    throw;
  }
  ++count_;
  return id;
}

void SqliteTraceStore::read_rollout(std::int64_t id, learning::Rollout& out) const {
  Statement& ro = conn_.cached(
      "SELECT steps, envs, agents, obs_dim, state_dim, actions, obs_map_h, obs_map_w, obs_map_c, "
      "state_map_h, state_map_w, state_map_c, max_steps, last_obs, last_state, last_mask "
      "FROM trace_rollouts WHERE trace = ?1 AND rollout = ?2");
  ro.reset();
  ro.bind_text(1, trace_);
  ro.bind_int(2, id);
  if (!ro.step()) {
    ro.reset();
    throw learning::Error("trace store: no rollout " + std::to_string(id) + " in trace " + trace_);
  }
  learning::TaskSpec s;
  const int steps = static_cast<int>(ro.column_int(0));
  const int envs = static_cast<int>(ro.column_int(1));
  s.num_agents = static_cast<int>(ro.column_int(2));
  s.obs_dim = static_cast<int>(ro.column_int(3));
  s.state_dim = static_cast<int>(ro.column_int(4));
  s.num_actions = static_cast<int>(ro.column_int(5));
  s.obs_map = {static_cast<int>(ro.column_int(6)), static_cast<int>(ro.column_int(7)), static_cast<int>(ro.column_int(8))};
  s.state_map = {static_cast<int>(ro.column_int(9)), static_cast<int>(ro.column_int(10)), static_cast<int>(ro.column_int(11))};
  s.max_steps = static_cast<int>(ro.column_int(12));
  out.resize(steps, envs, s);
  out.last_obs.resize(static_cast<std::size_t>(sqlite3_column_bytes(ro.raw(), 13)) / sizeof(float));
  read_array(ro, 13, out.last_obs.data(), out.last_obs.size());
  out.last_state.resize(static_cast<std::size_t>(sqlite3_column_bytes(ro.raw(), 14)) / sizeof(float));
  read_array(ro, 14, out.last_state.data(), out.last_state.size());
  out.last_mask.resize(static_cast<std::size_t>(sqlite3_column_bytes(ro.raw(), 15)));
  read_array(ro, 15, out.last_mask.data(), out.last_mask.size());
  ro.reset();

  const std::size_t n = static_cast<std::size_t>(s.num_agents);
  const std::size_t obs_w = n * static_cast<std::size_t>(s.obs_dim);
  const std::size_t state_w = static_cast<std::size_t>(s.state_dim);
  const std::size_t mask_w = n * static_cast<std::size_t>(s.num_actions);
  Statement& st = conn_.cached(
      "SELECT t, env, obs, state, mask, action, log_prob, value, reward, next_value, terminated, "
      "truncated, label FROM trace_steps WHERE trace = ?1 AND rollout = ?2 ORDER BY t, env");
  st.reset();
  st.bind_text(1, trace_);
  st.bind_int(2, id);
  learning::Delta d;
  int rows = 0;
  while (st.step()) {
    const int t = static_cast<int>(st.column_int(0));
    const int e = static_cast<int>(st.column_int(1));
    if (t < 0 || t >= steps || e < 0 || e >= envs) throw learning::Error("trace store: step out of range");
    const std::size_t ei = out.env_index(t, e);
    const std::size_t ai = out.agent_index(t, e, 0);
    float* obs = out.obs.data() + ai * static_cast<std::size_t>(s.obs_dim);
    if (t > 0) std::memcpy(obs, out.obs.data() + out.agent_index(t - 1, e, 0) * static_cast<std::size_t>(s.obs_dim), obs_w * sizeof(float));
    decode(sqlite3_column_blob(st.raw(), 2), sqlite3_column_bytes(st.raw(), 2), obs, obs_w, d);
    float* state = out.state.data() + ei * state_w;
    const auto* sb = static_cast<const char*>(sqlite3_column_blob(st.raw(), 3));
    if (sqlite3_column_bytes(st.raw(), 3) == 1 && sb[0] == kObsConcat) {
      if (state_w != obs_w) throw learning::Error("trace store: state reference of the wrong width");
      std::memcpy(state, obs, 4 * state_w);
    } else {
      if (t > 0) std::memcpy(state, out.state.data() + out.env_index(t - 1, e) * state_w, state_w * sizeof(float));
      decode(sb, sqlite3_column_bytes(st.raw(), 3), state, state_w, d);
    }
    read_array(st, 4, out.mask.data() + ai * static_cast<std::size_t>(s.num_actions), mask_w);
    read_array(st, 5, out.action.data() + ai, n);
    read_array(st, 6, out.log_prob.data() + ai, n);
    read_array(st, 7, out.value.data() + ai, n);
    read_array(st, 8, out.reward.data() + ai, n);
    read_array(st, 9, out.next_value.data() + ai, n);
    out.terminated[ei] = static_cast<std::uint8_t>(st.column_int(10));
    out.truncated[ei] = static_cast<std::uint8_t>(st.column_int(11));
    if (sqlite3_column_type(st.raw(), 12) != SQLITE_NULL) {
      read_array(st, 12, out.label.data() + ai, n);
    }  // else the -1 of resize(): no label
    ++rows;
  }
  st.reset();
  if (rows != steps * envs) throw learning::Error("trace store: rollout " + std::to_string(id) + " is incomplete");
}

std::int64_t SqliteTraceStore::rollout_count() const { return count_; }

}  // namespace cosearch::analysis
