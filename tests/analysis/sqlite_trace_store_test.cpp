#include "analysis/sqlite_trace_store.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "learning/error.h"

namespace cosearch::analysis {
namespace {

learning::Rollout make_rollout(int steps, int envs, unsigned salt) {
  learning::TaskSpec spec;
  spec.num_agents = 3;
  spec.obs_dim = 30;  // a 5 x 5 map and five features
  spec.state_dim = 40;
  spec.num_actions = 9;
  spec.obs_map = {5, 5, 1};
  spec.max_steps = 500;
  learning::Rollout r;
  r.resize(steps, envs, spec);
  unsigned x = salt;
  auto next = [&] { x = x * 1664525u + 1013904223u; return x; };
  // Maps change in a few cells per step, as a search map does.
  for (int t = 0; t < steps; ++t) {
    for (int e = 0; e < envs; ++e) {
      for (int i = 0; i < 3; ++i) {
        float* o = r.obs.data() + r.agent_index(t, e, i) * 30;
        if (t > 0) std::copy_n(r.obs.data() + r.agent_index(t - 1, e, i) * 30, 30, o);
        o[next() % 30] = float(next() % 1000) / 1000.0f;
        r.action[r.agent_index(t, e, i)] = static_cast<std::int32_t>(next() % 9);
        if (t % 2 == 1) r.label[r.agent_index(t, e, i)] = static_cast<std::int32_t>(next() % 9);
        r.log_prob[r.agent_index(t, e, i)] = -float(next() % 100) / 37.0f;
        r.value[r.agent_index(t, e, i)] = float(next() % 100) / 7.0f;
        r.reward[r.agent_index(t, e, i)] = float(next() % 100) / 11.0f;
        r.next_value[r.agent_index(t, e, i)] = float(next() % 100) / 13.0f;
        for (int a = 0; a < 9; ++a) r.mask[r.agent_index(t, e, i) * 9 + a] = (next() & 1) != 0;
      }
      float* s = r.state.data() + r.env_index(t, e) * 40;
      s[next() % 40] = -0.0f;  // bit patterns, not values, must survive
      s[next() % 40] = float(next());
      r.terminated[r.env_index(t, e)] = t == steps - 1 && e == 0;
      r.truncated[r.env_index(t, e)] = t == steps - 1 && e == 1;
    }
  }
  r.last_obs.assign(static_cast<std::size_t>(envs) * 3 * 30, 0.25f);
  r.last_state.assign(static_cast<std::size_t>(envs) * 40, 0.5f);
  r.last_mask.assign(static_cast<std::size_t>(envs) * 3 * 9, 1);
  return r;
}

std::string fresh(const char* name) {
  std::string p = ::testing::TempDir() + "/" + name;
  std::filesystem::remove(p);
  return p;
}

TEST(SqliteTraceStore, RolloutsReadBackBitForBit) {
  const std::string db = fresh("trace_rt.db");
  SqliteTraceStore store(db, "t1");
  const learning::Rollout a = make_rollout(40, 2, 1), b = make_rollout(7, 2, 2);
  EXPECT_EQ(store.write_rollout(a), 0);
  EXPECT_EQ(store.write_rollout(b), 1);
  learning::Rollout back;
  store.read_rollout(0, back);
  EXPECT_TRUE(back == a);
  store.read_rollout(1, back);
  EXPECT_TRUE(back == b);
  EXPECT_THROW(store.read_rollout(2, back), learning::Error);
}

TEST(SqliteTraceStore, ADatabaseFromBeforeTheLabelsGainsThem) {
  // A trace database whose trace_steps has no label column (as written before the teacher's
  // labels were kept): opening it adds the column; its old steps read as unlabelled (-1),
  // new rollouts keep their labels.
  const std::string db = fresh("trace_old.db");
  const learning::Rollout a = make_rollout(6, 2, 7);
  {
    SqliteTraceStore store(db, "old");
    store.write_rollout(a);
  }
  sqlite3* c = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &c), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(c, "ALTER TABLE trace_steps DROP COLUMN label", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(c);
  SqliteTraceStore store(db, "old");
  learning::Rollout back;
  store.read_rollout(0, back);
  learning::Rollout unlabelled = a;
  std::fill(unlabelled.label.begin(), unlabelled.label.end(), -1);
  EXPECT_TRUE(back == unlabelled);
  EXPECT_EQ(store.write_rollout(a), 1);
  store.read_rollout(1, back);
  EXPECT_TRUE(back == a);
}

TEST(SqliteTraceStore, TracesAreSeparateAndSurviveReopening) {
  const std::string db = fresh("trace_two.db");
  {
    SqliteTraceStore one(db, "one"), two(db, "two");
    one.write_rollout(make_rollout(5, 1, 3));
    two.write_rollout(make_rollout(5, 1, 4));
    two.write_rollout(make_rollout(5, 1, 5));
  }
  SqliteTraceStore again(db, "two");
  EXPECT_EQ(again.rollout_count(), 2);
  EXPECT_EQ(SqliteTraceStore(db, "one").rollout_count(), 1);
  EXPECT_EQ(SqliteTraceStore::latest_trace(db).value_or(""), "two");
  learning::Rollout back;
  again.read_rollout(1, back);
  EXPECT_TRUE(back == make_rollout(5, 1, 5));
}

TEST(SqliteTraceStore, MapsAreStoredAsTheCellsThatChanged) {
  // One cell of each agent's 30 inputs changes per step: the obs blobs hold about
  // 4 + 8 x (3 changes) bytes per step, not 3 x 30 x 4 = 360.
  const std::string db = fresh("trace_delta.db");
  SqliteTraceStore store(db, "d");
  store.write_rollout(make_rollout(100, 1, 6));
  Connection c(db, true);
  const double mean_obs_bytes = static_cast<double>(
      c.query_int("SELECT sum(length(obs)) FROM trace_steps WHERE t > 0").value_or(0)) / 99.0;
  EXPECT_LE(mean_obs_bytes, 1 + 4 + 8 * 3);
  EXPECT_GE(mean_obs_bytes, 5.0);
}

TEST(SqliteTraceStore, NoisyVectorsAreRawAndAStateOfObservationsIsAReference) {
  // The spectrum task: every RSSI entry changes each slot (fading), and the state is the
  // three observations concatenated: obs blobs are raw (1 + 4 x 48 bytes), states 1 byte.
  learning::TaskSpec spec;
  spec.num_agents = 3;
  spec.obs_dim = 16;
  spec.state_dim = 48;
  spec.num_actions = 16;
  learning::Rollout r;
  r.resize(20, 1, spec);
  for (std::size_t k = 0; k < r.obs.size(); ++k) {
    const std::size_t block = k / 48;  // a step in every 48 entries
    r.obs[k] = float(k % 97) * 0.37f + float(block);
  }
  for (int t = 0; t < 20; ++t) {
    std::copy_n(r.obs.data() + r.agent_index(t, 0, 0) * 16, 48, r.state.data() + r.env_index(t, 0) * 48);
  }
  const std::string db = fresh("trace_raw.db");
  SqliteTraceStore store(db, "s");
  store.write_rollout(r);
  learning::Rollout back;
  store.read_rollout(0, back);
  EXPECT_TRUE(back == r);
  Connection c(db, true);
  EXPECT_EQ(c.query_int("SELECT max(length(obs)) FROM trace_steps").value_or(0), 1 + 4 * 48);
  EXPECT_EQ(c.query_int("SELECT max(length(state)) FROM trace_steps").value_or(0), 1);
}

}  // namespace
}  // namespace cosearch::analysis
