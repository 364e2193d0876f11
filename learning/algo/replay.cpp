#include "learning/algo/replay.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/assert.h"

namespace cosearch::learning {

namespace {

constexpr std::uint8_t kFinal = 1;       // an episode's final inputs: no transition starts here
constexpr std::uint8_t kTerminated = 2;  // the transition from this row ended the episode
constexpr std::uint8_t kOwnState = 4;    // the state sits in the state ring, not derived

template <class T>
void put(std::uint8_t* dst, const T* src, std::size_t count) {
  std::memcpy(dst, src, count * sizeof(T));
}
template <class T>
void get(const std::uint8_t* src, T* dst, std::size_t count) {
  std::memcpy(dst, src, count * sizeof(T));
}

}  // namespace

TransitionReplay::TransitionReplay(const TaskSpec& task, std::int64_t capacity_steps)
    : task_{task}, capacity_{capacity_steps} {
  COSEARCH_ASSERT(capacity_steps >= 2, "TransitionReplay: capacity below 2");
  COSEARCH_ASSERT(task.num_actions <= 256, "TransitionReplay: actions stored as u8");
  const int n = task.num_agents;
  map_ = task.obs_map.size();
  tail_ = task.obs_dim - map_;
  const MapShape& sm = task.state_map;
  derivable_ = task.state_dim == n * task.obs_dim &&
               (map_ == 0 ? sm.empty()
                          : sm.height == task.obs_map.height && sm.width == task.obs_map.width &&
                                sm.channels == n * task.obs_map.channels);
  // Per agent: the map's u8 codes, its lo and step as floats, the tail as floats.
  agent_bytes_ = static_cast<std::size_t>(map_) + (map_ > 0 ? 2 * sizeof(float) : 0) +
                 static_cast<std::size_t>(tail_) * sizeof(float);
  const auto un = static_cast<std::size_t>(n);
  mask_offset_ = un * agent_bytes_;
  action_offset_ = mask_offset_ + un * static_cast<std::size_t>(task.num_actions);
  reward_offset_ = action_offset_ + un;
  flags_offset_ = reward_offset_ + un * sizeof(float);
  row_bytes_ = flags_offset_ + 1;
}

std::size_t TransitionReplay::allocated_bytes() const {
  return rows_.size() + states_.size() * sizeof(float);
}

bool TransitionReplay::state_is_derived(const float* obs, const float* state) const {
  if (!derivable_) return false;
  const int n = task_.num_agents;
  const int c = task_.obs_map.channels;
  const int cells = map_ > 0 ? map_ / c : 0;
  for (int p = 0; p < cells; ++p) {
    for (int i = 0; i < n; ++i) {
      const float* o =
          obs + static_cast<std::size_t>(i) * task_.obs_dim + static_cast<std::size_t>(p) * c;
      const float* s = state + (static_cast<std::size_t>(p) * n + i) * c;
      for (int k = 0; k < c; ++k) {
        if (o[k] != s[k]) return false;
      }
    }
  }
  const float* s_tail = state + static_cast<std::size_t>(n) * map_;
  for (int i = 0; i < n; ++i) {
    const float* o = obs + static_cast<std::size_t>(i) * task_.obs_dim + map_;
    for (int k = 0; k < tail_; ++k) {
      if (o[k] != s_tail[static_cast<std::size_t>(i) * tail_ + k]) return false;
    }
  }
  return true;
}

void TransitionReplay::write_row(const float* obs, const float* state, const std::uint8_t* mask,
                                 const std::int32_t* action, const float* reward,
                                 std::uint8_t flags) {
  const int n = task_.num_agents;
  const auto un = static_cast<std::size_t>(n);
  std::uint8_t* dst = row(next_);
  const std::uint8_t old_flags = held_ == capacity_ ? dst[flags_offset_] : kFinal;
  for (int i = 0; i < n; ++i) {
    const float* o = obs + static_cast<std::size_t>(i) * task_.obs_dim;
    std::uint8_t* a = dst + static_cast<std::size_t>(i) * agent_bytes_;
    if (map_ > 0) {
      // Affine u8 code over this map's range: the error is at most half a step.
      const auto [lo_it, hi_it] = std::minmax_element(o, o + map_);
      const float lo = *lo_it;
      const float step = (*hi_it - lo) / 255.0f;
      const float inv = step > 0 ? 1.0f / step : 0.0f;
      for (int k = 0; k < map_; ++k) {
        a[k] = static_cast<std::uint8_t>(std::lround(std::clamp((o[k] - lo) * inv, 0.0f, 255.0f)));
      }
      put(a + map_, &lo, 1);
      put(a + map_ + sizeof(float), &step, 1);
      put(a + map_ + 2 * sizeof(float), o + map_, static_cast<std::size_t>(tail_));
    } else {
      put(a, o, static_cast<std::size_t>(tail_));
    }
  }
  put(dst + mask_offset_, mask, un * static_cast<std::size_t>(task_.num_actions));
  for (std::size_t i = 0; i < un; ++i) {
    dst[action_offset_ + i] = static_cast<std::uint8_t>(action != nullptr ? action[i] : 0);
  }
  if (reward != nullptr) {
    put(dst + reward_offset_, reward, un);
  } else {
    std::memset(dst + reward_offset_, 0, un * sizeof(float));
  }
  if (!state_is_derived(obs, state)) {
    if (states_.empty()) {
      states_.assign(
          static_cast<std::size_t>(capacity_) * static_cast<std::size_t>(task_.state_dim), 0.0f);
    }
    std::copy_n(state, task_.state_dim,
                states_.begin() + static_cast<std::ptrdiff_t>(next_ * task_.state_dim));
    flags |= kOwnState;
  }
  dst[flags_offset_] = flags;
  if ((old_flags & kFinal) == 0) --transitions_;
  if ((flags & kFinal) == 0) ++transitions_;
  held_ = std::min(held_ + 1, capacity_);
  next_ = (next_ + 1) % capacity_;
}

void TransitionReplay::add_episode(const Rollout& e) {
  COSEARCH_ASSERT(e.envs == 1 && e.spec == task_, "TransitionReplay: episode shape");
  COSEARCH_ASSERT(e.steps + 1 <= capacity_, "TransitionReplay: episode longer than the replay");
  // Allocated with the first episode, so that a learner loaded only to act holds no replay.
  if (rows_.empty()) rows_.assign(static_cast<std::size_t>(capacity_) * row_bytes_, 0);
  const auto n = static_cast<std::size_t>(task_.num_agents);
  const auto d = static_cast<std::size_t>(task_.obs_dim);
  const auto sd = static_cast<std::size_t>(task_.state_dim);
  const auto na = static_cast<std::size_t>(task_.num_actions);
  for (int t = 0; t < e.steps; ++t) {
    const auto ts = static_cast<std::size_t>(t);
    write_row(e.obs.data() + ts * n * d, e.state.data() + ts * sd, e.mask.data() + ts * n * na,
              e.action.data() + ts * n, e.reward.data() + ts * n,
              e.terminated[ts] != 0 ? kTerminated : std::uint8_t{0});
  }
  write_row(e.last_obs.data(), e.last_state.data(), e.last_mask.data(), nullptr, nullptr, kFinal);
}

void TransitionReplay::read_obs(const std::uint8_t* src, int agent, float* out) const {
  const std::uint8_t* a = src + static_cast<std::size_t>(agent) * agent_bytes_;
  if (map_ > 0) {
    float lo = 0, step = 0;
    get(a + map_, &lo, 1);
    get(a + map_ + sizeof(float), &step, 1);
    for (int k = 0; k < map_; ++k) out[k] = lo + static_cast<float>(a[k]) * step;
    get(a + map_ + 2 * sizeof(float), out + map_, static_cast<std::size_t>(tail_));
  } else {
    get(a, out, static_cast<std::size_t>(tail_));
  }
}

void TransitionReplay::read_state(std::int64_t r, float* out) const {
  const std::uint8_t* src = row(r);
  if ((src[flags_offset_] & kOwnState) != 0) {
    std::copy_n(states_.begin() + static_cast<std::ptrdiff_t>(r * task_.state_dim), task_.state_dim,
                out);
    return;
  }
  // The observations side by side: map channels interleaved per cell, then the tails.
  const int n = task_.num_agents;
  const int c = task_.obs_map.channels;
  const int cells = map_ > 0 ? map_ / c : 0;
  for (int i = 0; i < n; ++i) {
    const std::uint8_t* a = src + static_cast<std::size_t>(i) * agent_bytes_;
    float* tail = out + static_cast<std::size_t>(n) * map_ + static_cast<std::size_t>(i) * tail_;
    if (map_ > 0) {
      float lo = 0, step = 0;
      get(a + map_, &lo, 1);
      get(a + map_ + sizeof(float), &step, 1);
      for (int p = 0; p < cells; ++p) {
        float* s = out + (static_cast<std::size_t>(p) * n + i) * c;
        const std::uint8_t* code = a + static_cast<std::size_t>(p) * c;
        for (int k = 0; k < c; ++k) s[k] = lo + static_cast<float>(code[k]) * step;
      }
      get(a + map_ + 2 * sizeof(float), tail, static_cast<std::size_t>(tail_));
    } else {
      get(a, tail, static_cast<std::size_t>(tail_));
    }
  }
}

void TransitionReplay::sample(int batch, Rng& rng, TransitionBatch& out) const {
  COSEARCH_ASSERT(transitions_ > 0, "TransitionReplay::sample: no transitions");
  const int n = task_.num_agents;
  const int d = task_.obs_dim;
  const int na = task_.num_actions;
  const auto un = static_cast<std::size_t>(n);
  const auto ub = static_cast<std::size_t>(batch);
  out.obs.resize(un);
  out.next_obs.resize(un);
  for (std::size_t i = 0; i < un; ++i) {
    out.obs[i].resize(batch, d);
    out.next_obs[i].resize(batch, d);
  }
  out.state.resize(batch, task_.state_dim);
  out.next_state.resize(batch, task_.state_dim);
  out.next_mask.resize(ub * un * static_cast<std::size_t>(na));
  out.action.resize(ub * un);
  out.reward.resize(batch, n);
  out.not_done.resize(ub);
  for (int b = 0; b < batch; ++b) {
    // Uniform over the rows that start a transition: reject the episodes' final rows.
    std::int64_t r = 0;
    do {
      r = static_cast<std::int64_t>(rng.uniform_int(static_cast<std::uint64_t>(held_)));
    } while ((row(r)[flags_offset_] & kFinal) != 0);
    const std::int64_t next = (r + 1) % capacity_;
    const std::uint8_t* cur = row(r);
    const std::uint8_t* nxt = row(next);
    const auto ubb = static_cast<std::size_t>(b);
    for (int i = 0; i < n; ++i) {
      read_obs(cur, i, out.obs[static_cast<std::size_t>(i)].row(b).data());
      read_obs(nxt, i, out.next_obs[static_cast<std::size_t>(i)].row(b).data());
      out.action[ubb * un + static_cast<std::size_t>(i)] =
          cur[action_offset_ + static_cast<std::size_t>(i)];
      float rew = 0;
      get(cur + reward_offset_ + static_cast<std::size_t>(i) * sizeof(float), &rew, 1);
      out.reward(b, i) = rew;
    }
    get(nxt + mask_offset_, out.next_mask.data() + ubb * un * static_cast<std::size_t>(na),
        un * static_cast<std::size_t>(na));
    read_state(r, out.state.row(b).data());
    read_state(next, out.next_state.row(b).data());
    out.not_done[ubb] = (cur[flags_offset_] & kTerminated) != 0 ? 0.0f : 1.0f;
  }
}

}  // namespace cosearch::learning
