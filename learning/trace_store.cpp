#include "learning/trace_store.h"

#include <bit>
#include <string>

#include "learning/error.h"

namespace cosearch::learning {

void encode_delta(std::span<const float> prev, std::span<const float> cur, Delta& out) {
  out.index.clear();
  out.value.clear();
  for (std::size_t k = 0; k < cur.size(); ++k) {
    if (std::bit_cast<std::uint32_t>(prev[k]) != std::bit_cast<std::uint32_t>(cur[k])) {
      out.index.push_back(static_cast<std::int32_t>(k));
      out.value.push_back(cur[k]);
    }
  }
}

void apply_delta(const Delta& delta, std::span<float> inout) {
  for (std::size_t k = 0; k < delta.index.size(); ++k) {
    inout[static_cast<std::size_t>(delta.index[k])] = delta.value[k];
  }
}

namespace {

// Encodes rows [t][e][slot] of width w against [t-1][e][slot] (zeros before t = 0).
void encode_rows(const std::vector<float>& src, int steps, int per_step_rows, int w,
                 std::vector<Delta>& out) {
  out.resize(static_cast<std::size_t>(steps) * per_step_rows);
  const std::vector<float> zeros(static_cast<std::size_t>(w), 0.0f);
  for (int t = 0; t < steps; ++t) {
    for (int r = 0; r < per_step_rows; ++r) {
      const std::size_t row = static_cast<std::size_t>(t) * per_step_rows + r;
      std::span<const float> cur(src.data() + row * w, static_cast<std::size_t>(w));
      std::span<const float> prev =
          t == 0 ? std::span<const float>(zeros)
                 : std::span<const float>(src.data() + (row - per_step_rows) * w,
                                          static_cast<std::size_t>(w));
      encode_delta(prev, cur, out[row]);
    }
  }
}

void decode_rows(const std::vector<Delta>& in, int steps, int per_step_rows, int w,
                 std::vector<float>& dst) {
  for (int t = 0; t < steps; ++t) {
    for (int r = 0; r < per_step_rows; ++r) {
      const std::size_t row = static_cast<std::size_t>(t) * per_step_rows + r;
      std::span<float> cur(dst.data() + row * w, static_cast<std::size_t>(w));
      if (t > 0) {
        std::copy_n(dst.data() + (row - per_step_rows) * w, w, cur.data());
      }
      apply_delta(in[row], cur);
    }
  }
}

}  // namespace

std::int64_t MemoryTraceStore::write_rollout(const Rollout& rollout) {
  Stored s;
  s.rest = rollout;
  s.rest.obs.clear();
  s.rest.state.clear();
  const TaskSpec& sp = rollout.spec;
  encode_rows(rollout.obs, rollout.steps, rollout.envs * sp.num_agents, sp.obs_dim, s.obs);
  encode_rows(rollout.state, rollout.steps, rollout.envs, sp.state_dim, s.state);
  stored_.push_back(std::move(s));
  return static_cast<std::int64_t>(stored_.size()) - 1;
}

void MemoryTraceStore::read_rollout(std::int64_t id, Rollout& out) const {
  if (id < 0 || id >= rollout_count()) {
    throw Error("trace store: no rollout " + std::to_string(id) + " (have " +
                std::to_string(rollout_count()) + ")");
  }
  const Stored& s = stored_[static_cast<std::size_t>(id)];
  out = s.rest;
  const TaskSpec& sp = out.spec;
  const std::size_t te = static_cast<std::size_t>(out.steps) * out.envs;
  out.obs.assign(te * sp.num_agents * sp.obs_dim, 0.0f);
  out.state.assign(te * sp.state_dim, 0.0f);
  decode_rows(s.obs, out.steps, out.envs * sp.num_agents, sp.obs_dim, out.obs);
  decode_rows(s.state, out.steps, out.envs, sp.state_dim, out.state);
}

std::int64_t MemoryTraceStore::stored_obs_entries() const {
  std::int64_t n = 0;
  for (const Stored& s : stored_) {
    for (const Delta& d : s.obs) n += static_cast<std::int64_t>(d.index.size());
    for (const Delta& d : s.state) n += static_cast<std::int64_t>(d.index.size());
  }
  return n;
}

}  // namespace cosearch::learning
