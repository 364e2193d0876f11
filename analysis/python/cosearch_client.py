"""Python client for `cosearch serve` (see PROTOCOL.md at the repository top level).

Standard library and numpy only. A PettingZoo-style parallel environment:

    from cosearch_client import CosearchEnv
    env = CosearchEnv("127.0.0.1", 5555, task="spectrum", seed=1)
    obs, infos = env.reset(seed=1)
    while env.agents:
        actions = {a: int(np.flatnonzero(infos[a]["action_mask"])[0]) for a in env.agents}
        obs, rewards, terminations, truncations, infos = env.step(actions)
    env.close()

For speed there is also an array API without per-agent dicts: reset_arrays() and
step_arrays(actions) return the decoded numpy arrays of the reply directly.

Against a server that speaks protocol version 2 the client steps with compact binary
messages (no JSON per step; PROTOCOL.md, "Compact steps"); against a version-1 server it
falls back to JSON steps. Both give the same results.
"""

import json
import socket
import struct

import numpy as np

PROTOCOL_VERSION = 2
COMPACT_VERSION = 2

_DTYPES = {"f32": np.dtype("<f4"), "u8": np.dtype("u1"), "i32": np.dtype("<i4")}
_F32 = _DTYPES["f32"]
_U8 = _DTYPES["u8"]
_U32 = struct.Struct("<I")
_U32x2 = struct.Struct("<II")
# A compact step reply's fixed part: header_len (0), kind, flags, info count, step, then
# num_agents, obs_dim, num_actions, state_dim.
_COMPACT_FIXED = struct.Struct("<IIIIQIIII")
_COMPACT_STEP = 1


class CosearchError(RuntimeError):
    """An error reply from the server (the message names the problem). `fatal` means the
    server closed the connection after it."""

    def __init__(self, message, fatal=False):
        super().__init__(message)
        self.fatal = fatal


class Reply:
    """One decoded reply: `header` (dict) and `arrays` (name -> numpy array, writable)."""

    __slots__ = ("header", "arrays")

    def __init__(self, header, arrays):
        self.header = header
        self.arrays = arrays


class Connection:
    """The framing layer: sends request headers, receives and decodes replies."""

    def __init__(self, host="127.0.0.1", port=5555, timeout=60.0, op_timeout=None):
        self.sock = socket.create_connection((host, port), timeout=timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        # Blocking mode after connecting: a socket with a timeout polls before every send and
        # receive, two extra system calls per step. op_timeout (seconds) brings them back.
        self.sock.settimeout(op_timeout)
        self._buf = bytearray(1 << 16)
        self._view = memoryview(self._buf)
        self._have = 0
        self._layouts = {}
        self._compact_layouts = {}
        self._last_compact = None
        # Names of a compact step reply's info values (from the reset reply's "info_names").
        self.info_names = ()

    def send_header(self, header_bytes):
        """Sends one request whose header is the JSON text `header_bytes` (bytes)."""
        n = len(header_bytes)
        self.sock.sendall(_U32x2.pack(4 + n, n) + header_bytes)

    def send_raw(self, data):
        self.sock.sendall(data)

    def _fill(self):
        if self._have == len(self._buf):
            self._grow(2 * len(self._buf))
        got = self.sock.recv_into(self._view[self._have:])
        if got == 0:
            raise ConnectionError("cosearch server closed the connection")
        self._have += got

    def _grow(self, size):
        new = bytearray(size)
        new[: self._have] = self._view[: self._have]
        self._view.release()
        self._buf = new
        self._view = memoryview(new)

    def recv_payload(self):
        """The next frame's payload as a bytearray (owned by the caller)."""
        if self._have == 0:
            # The usual case: nothing buffered, and one receive brings exactly one frame.
            got = self.sock.recv_into(self._buf)
            if got >= 4 and got == 4 + _U32.unpack_from(self._buf, 0)[0]:
                return self._buf[4:got]
            if got == 0:
                raise ConnectionError("cosearch server closed the connection")
            self._have = got
        while self._have < 4:
            self._fill()
        total = 4 + _U32.unpack_from(self._buf, 0)[0]
        if total > len(self._buf):
            self._grow(total)
        while self._have < total:
            self._fill()
        payload = bytearray(self._view[4:total])
        rest = self._have - total
        if rest:
            self._buf[:rest] = self._view[total : self._have]
        self._have = rest
        return payload

    def _layout(self, text):
        """(name, dtype, count, offset, shape) per array of an "arrays" JSON list, cached: a
        task's replies repeat the same layout every step."""
        layout = self._layouts.get(text)
        if layout is None:
            layout = []
            for a in json.loads(text):
                count = 1
                for s in a["shape"]:
                    count *= s
                layout.append((a["name"], _DTYPES[a["dtype"]], count, a["offset"], tuple(a["shape"])))
            if len(self._layouts) < 64:
                self._layouts[text] = layout
        return layout

    def _compact_layout(self, sizes):
        """(sizes, info Struct, total bytes, then (name, dtype, shape, offset) per array) of a
        compact step reply with sizes (info count, agents, obs_dim, actions, state_dim)."""
        layout = self._compact_layouts.get(sizes)
        if layout is None:
            k, n, d, m, s = sizes
            off_reward = _COMPACT_FIXED.size + 8 * k
            off_obs = off_reward + 4 * n
            off_mask = off_obs + 4 * n * d
            off_state = off_mask + ((n * m + 3) & ~3)
            layout = (sizes, struct.Struct("<%dd" % k), off_state + 4 * s,
                      (("reward", _F32, (n,), off_reward), ("obs", _F32, (n, d), off_obs),
                       ("mask", _U8, (n, m), off_mask), ("state", _F32, (s,), off_state)))
            if len(self._compact_layouts) < 64:
                self._compact_layouts[sizes] = layout
        return layout

    def _recv_compact(self, payload):
        """Decodes a compact step reply (protocol version 2) into the same Reply as the JSON
        one: header type, step, terminated, truncated, info; arrays reward, obs, mask, state."""
        _, kind, flags, k, step, n, d, m, s = _COMPACT_FIXED.unpack_from(payload, 0)
        layout = self._last_compact
        if layout is None or layout[0] != (k, n, d, m, s):
            layout = self._last_compact = self._compact_layout((k, n, d, m, s))
        if kind != _COMPACT_STEP or layout[2] != len(payload):
            raise CosearchError("malformed compact reply (kind %d, %d bytes)" % (kind, len(payload)))
        names = self.info_names
        if len(names) != k:
            names = ["info_%d" % i for i in range(k)]
        # Integral values read as ints, as they do from the JSON reply's numbers.
        info = {a: (int(v) if v.is_integer() else v)
                for a, v in zip(names, layout[1].unpack_from(payload, _COMPACT_FIXED.size))}
        header = {"type": "step", "step": step, "terminated": bool(flags & 1),
                  "truncated": bool(flags & 2), "info": info}
        rew, obs, mask, state = layout[3]
        return Reply(header, {"reward": np.ndarray(rew[2], _F32, payload, rew[3]),
                              "obs": np.ndarray(obs[2], _F32, payload, obs[3]),
                              "mask": np.ndarray(mask[2], _U8, payload, mask[3]),
                              "state": np.ndarray(state[2], _F32, payload, state[3])})

    def recv(self):
        """The next reply, decoded; raises CosearchError for an error reply."""
        payload = self.recv_payload()
        hlen = _U32.unpack_from(payload, 0)[0]
        if hlen == 0:
            return self._recv_compact(payload)
        base = 4 + hlen
        # The server writes "arrays" last: parse the rest, and the array list through the cache.
        cut = payload.rfind(b',"arrays":[', 4, base)
        if cut < 0:
            header = json.loads(payload[4:base])
            layout = self._layout(json.dumps(header.pop("arrays", [])).encode())
        else:
            header = json.loads(payload[4:cut] + b"}")
            end = payload.rindex(b"]", cut, base) + 1
            layout = self._layout(bytes(payload[cut + 10 : end]))
        if header.get("type") == "error":
            fatal = bool(header.get("fatal"))
            if fatal:
                self.close()
            raise CosearchError(header.get("error", "error"), fatal)
        arrays = {}
        for name, dt, count, off, shape in layout:
            a = np.frombuffer(payload, dtype=dt, count=count, offset=base + off)
            arrays[name] = a.reshape(shape) if len(shape) != 1 else a
        return Reply(header, arrays)

    def request(self, header):
        """Sends `header` (a dict) and returns the decoded reply."""
        self.send_header(json.dumps(header, separators=(",", ":")).encode())
        return self.recv()

    def close(self):
        if self.sock is not None:
            try:
                self.sock.close()
            finally:
                self.sock = None


class CosearchEnv:
    """One environment served by `cosearch serve` (a connection of its own).

    task: "spectrum" or "search" (see `hello`'s task list). seed: the first reset's seed
    (None: the scenario's run.seed + episode index). overrides: scenario overrides for this
    environment, e.g. {"uav.count": 3, "run.max_cycles": 50}. slots: spectrum episode length;
    time_cost: the search task's per-cycle cost. timeout: for connecting; op_timeout: for
    each reply (None: wait as long as the server takes). compact: step with compact binary
    messages when the server speaks protocol version 2 (False: JSON steps, as version 1).
    """

    metadata = {"name": "cosearch", "is_parallelizable": True}

    def __init__(self, host="127.0.0.1", port=5555, task="spectrum", seed=None, overrides=None,
                 slots=None, time_cost=None, timeout=60.0, op_timeout=None, compact=True):
        self.conn = Connection(host, port, timeout, op_timeout)
        try:
            hello = self.conn.request({"type": "hello", "version": PROTOCOL_VERSION}).header
        except CosearchError as e:
            # A version-1 server: speak version 1 (JSON steps).
            if e.fatal or "version" not in str(e):
                raise
            hello = self.conn.request({"type": "hello", "version": 1}).header
        self.version = int(hello.get("version", 1))
        # compact=False keeps JSON steps on a version-2 server (for comparison and tests).
        self.compact = compact and self.version >= COMPACT_VERSION
        self._step_frame = None
        self.server_tasks = list(hello["tasks"])
        self.max_message = hello.get("max_message")
        if task not in self.server_tasks:
            self.close()
            raise ValueError("task %r is not served (served: %s)" % (task, self.server_tasks))
        self.task = task
        self.overrides = dict(overrides or {})
        self.slots = slots
        self.time_cost = time_cost
        self._seed = seed
        self.spec = None
        self.possible_agents = []
        self.agents = []
        self._state = None
        self._mask = None
        self.last_header = None

    # ---- array API ------------------------------------------------------------------------

    def reset_arrays(self, seed=None):
        """Resets; returns the Reply (arrays obs [n, obs_dim], mask [n, actions], state)."""
        req = {"type": "reset", "task": self.task}
        if seed is None:
            seed, self._seed = self._seed, None
        if seed is not None:
            req["seed"] = int(seed)
        if self.overrides:
            req["overrides"] = self.overrides
        if self.slots is not None:
            req["slots"] = int(self.slots)
        if self.time_cost is not None:
            req["time_cost"] = float(self.time_cost)
        rep = self.conn.request(req)
        self.spec = rep.header["spec"]
        n = self.spec["num_agents"]
        self.possible_agents = ["uav_%d" % i for i in range(n)]
        self.agents = list(self.possible_agents)
        self.conn.info_names = tuple(rep.header.get("info_names", ()))
        # A compact step request: u32 payload length, u32 0 (no JSON header), u32 kind (step),
        # one i32 action per agent.
        self._step_frame = struct.Struct("<III%di" % n) if self.compact else None
        self._step_len = 8 + 4 * n
        self._state = rep.arrays["state"]
        self._mask = rep.arrays["mask"]
        self.last_header = rep.header
        return rep

    def step_arrays(self, actions):
        """Steps with one action per agent (a sequence of ints, in agent order); returns the
        Reply (arrays reward [n], obs, mask, state; header terminated, truncated, info)."""
        frame = None
        if self._step_frame is not None:
            try:
                frame = self._step_frame.pack(self._step_len, 0, _COMPACT_STEP, *actions)
            except struct.error:
                frame = None  # not n ints in i32 range: the JSON request reports it exactly
        if frame is not None:
            self.conn.sock.sendall(frame)
        else:
            self.conn.send_header(b'{"type":"step","actions":[%s]}'
                                  % ",".join(str(int(a)) for a in actions).encode())
        rep = self.conn.recv()
        self._state = rep.arrays["state"]
        self._mask = rep.arrays["mask"]
        self.last_header = rep.header
        if rep.header["terminated"] or rep.header["truncated"]:
            self.agents = []
        return rep

    # ---- PettingZoo-style parallel API ------------------------------------------------------

    def reset(self, seed=None, options=None):
        """Returns (observations, infos): dicts keyed by agent name; infos[agent] holds the
        "action_mask" (uint8, 1 = allowed)."""
        rep = self.reset_arrays(seed)
        obs = rep.arrays["obs"]
        mask = rep.arrays["mask"]
        observations = {a: obs[i] for i, a in enumerate(self.possible_agents)}
        infos = {a: {"action_mask": mask[i]} for i, a in enumerate(self.possible_agents)}
        return observations, infos

    def step(self, actions):
        """actions: dict agent -> int. Returns (observations, rewards, terminations,
        truncations, infos). infos[agent] has "action_mask" and the task's figures so far
        (spectrum: genie_fraction, mean_sum_rate_mbps, ...; search: coverage, cycles); at
        the episode's end also "episode" with the episode metrics. After the last step
        `agents` is empty."""
        if not self.agents:
            raise CosearchError("step after the episode ended: call reset()")
        agents = self.possible_agents
        rep = self.step_arrays([actions[a] for a in agents])
        h = rep.header
        arrays = rep.arrays
        term, trunc = h["terminated"], h["truncated"]
        info = h.get("info", {})
        metrics = h.get("metrics")
        observations = dict(zip(agents, arrays["obs"]))  # row views, as obs[i]
        rewards = dict(zip(agents, arrays["reward"].tolist()))
        terminations = dict.fromkeys(agents, term)
        truncations = dict.fromkeys(agents, trunc)
        infos = {}
        for a, mask_row in zip(agents, arrays["mask"]):
            d = info.copy()
            d["action_mask"] = mask_row
            if metrics is not None:
                d["episode"] = metrics
            infos[a] = d
        return observations, rewards, terminations, truncations, infos

    def state(self):
        """The global state (float32 [state_dim]) after the last reset or step."""
        return self._state

    def action_mask(self, agent):
        return self._mask[self.possible_agents.index(agent)]

    def observation_shape(self):
        return (self.spec["obs_dim"],)

    def num_actions(self):
        return self.spec["num_actions"]

    def close(self):
        """Sends `close` (best effort) and closes the connection."""
        if self.conn.sock is not None:
            try:
                self.conn.request({"type": "close"})
            except (OSError, CosearchError):
                pass
            self.conn.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
