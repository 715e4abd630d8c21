"""quadtether.Env: one environment over the C core, one step one network period."""

import os

import numpy as np

from . import _lib as L
from .spaces import Box

RULES = list(L.RULES)  # the safety rules, in the order of costs and constraint_values


class ConfigError(ValueError):
    """The config, a scenario or an override was refused; the message is the loader's."""


def default_config():
    """config.yaml in the working folder, else the one of the source tree the library was built
    from."""
    if os.path.exists("config.yaml"):
        return "config.yaml"
    return os.path.join(L.qt_source_dir().decode(), "config.yaml")


def _yaml(v):
    """A Python value as a YAML scalar or flow list for key=value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_yaml(x) for x in v) + "]"
    return str(v)


def overrides_list(overrides):
    """{"key.path": value} or ["key.path=value"] as the "key.path=value" strings the loader
    takes."""
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{k}={_yaml(v)}" for k, v in overrides.items()]
    return [str(s) for s in overrides]


def vary_items(vary):
    """vary as the "KEY=DIST" items of `quadtether campaign --vary`, and the constants in it.
    vary is a list of "KEY=DIST" strings, or {key: spec} with spec a "DIST" string, a tuple
    (name, a, b, ...) meaning "name(a, b, ...)" (also ("choice", [values])), or a number: a
    constant, set and not drawn."""
    if not vary:
        return [], {}
    if not isinstance(vary, dict):
        return [str(s) for s in vary], {}
    items, const = [], {}
    for key, spec in vary.items():
        if isinstance(spec, str):
            items.append(f"{key}={spec}")
        elif isinstance(spec, (tuple, list)) and spec and isinstance(spec[0], str):
            args = list(spec[1:])
            if len(args) == 1 and isinstance(args[0], (tuple, list, np.ndarray)):
                args = list(args[0])
            try:
                text = ", ".join(repr(float(a)) for a in args)
            except (TypeError, ValueError):
                raise ConfigError(f"vary {key}: {spec!r}: expected (name, numbers...)") from None
            items.append(f"{key}={spec[0]}({text})")
        else:
            const[key] = spec
    return items, const


def draw_vary(vary, seed):
    """What vary sets for seed: ({key: value} of the drawn keys, the "key=value" overrides of
    all). The k-th drawn item is drawn as the k-th --vary of `quadtether campaign`, by the same
    C code: an environment reset with seed S + i gets the values of the campaign's run i."""
    items, const = vary_items(vary)
    try:
        values = L.vary_draw(items, seed) if items else []
    except ValueError as e:
        raise ConfigError(f"vary {e}") from None
    drawn = {it.split("=", 1)[0]: v for it, v in zip(items, values)}
    # as the campaign writes them: whole numbers without a point, for whole-number keys
    sets = [f"{k}={v:.17g}" for k, v in drawn.items()] + overrides_list(const)
    return drawn, sets


def _events(h, seq):
    """The events of h from sequence number seq on, and the next sequence number."""
    cap = 64
    out, events = np.empty(5 * cap), []
    nxt = L.C.c_ulong(0)
    while True:
        n = L.qt_env_events(h, seq, L.dptr(out), cap, L.C.addressof(nxt))
        for k in range(n):
            kind, t0, t1, peak, open_ = out[5 * k:5 * k + 5]
            events.append({"kind": L.qt_event_name(int(kind)).decode(), "t0": float(t0),
                           "t1": float(t1), "peak": float(peak), "open": bool(open_)})
        if n < cap:
            return events, nxt.value
        seq += n


class _Handle:
    """What Env and VecEnv read from one environment handle."""

    def __init__(self, h):
        self.h = h
        self.nobs = L.qt_env_nobs(h)
        self.nact = L.qt_env_nact(h)
        self.obs_names = [L.qt_env_obs_name(h, i).decode() for i in range(self.nobs)]
        self.act_names = [L.qt_env_act_name(h, j).decode() for j in range(self.nact)]
        self.sl, w = L.packed_slices(h)
        self.buf = np.empty(w)
        self.ptr = self.buf.ctypes.data

    def read(self):
        """What a step tells: {name: array} of FIELD_PACKED (copies)."""
        L.qt_env_get(self.h, L.FIELD_PACKED, self.ptr)
        b = self.buf.copy()
        return {k: b[s] for k, s in self.sl.items()}

    def get(self, field):
        out = np.empty(L.qt_field_width(self.h, field))
        L.qt_env_get(self.h, field, L.dptr(out))
        return out


def reward_of(weights, state, ref, y):
    """The default reward: -(w_x e_x^2 + w_z e_z^2 + w_l e_l^2 + w_phi phi^2 + w_effort |y|^2)
    for arrays of states (..., 10), references (..., 3) and actions (..., m)."""
    ex = state[..., 0] - ref[..., 0]
    ez = state[..., 1] - ref[..., 1]
    el = state[..., 6] - ref[..., 2]
    phi = state[..., 7]
    w = np.asarray(weights)
    return -(w[..., 0] * ex * ex + w[..., 1] * ez * ez + w[..., 2] * el * el
             + w[..., 3] * phi * phi + w[..., 4] * np.sum(y * y, axis=-1))


class Env:
    """One environment. Observation: controller.nn.inputs, normalised ((signal - offset) /
    scale); action: the raw outputs y for controller.nn.outputs (command = offset + scale * y,
    the cascade flies the rest). One step is one network period (controller.nn.period, else
    sim.control_dt) of physics steps.

    config: the config file (default: config.yaml here, else the source tree's); scenario: a
    scenario name or file; overrides: {"key.path": value} or ["key.path=value"]."""

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, config=None, scenario=None, overrides=None):
        self._config = config or default_config()
        self._scenario = scenario
        self._sets = overrides_list(overrides)
        arr, keep = L.strings(self._sets)
        err = L.errbuf()
        h = L.qt_env_new(self._config.encode(), scenario.encode() if scenario else None, arr,
                         len(self._sets), err, len(err))
        if not h:
            raise ConfigError(err.value.decode())
        self._h = h
        self._setup()
        self._done = True
        self._configured = False
        self._seed = None
        self.varied = {}  # {key: value} drawn at the last reset

    def _setup(self):
        self._r = _Handle(self._h)
        self.observation_names = self._r.obs_names
        self.action_names = self._r.act_names
        self.observation_space = Box(-np.inf, np.inf, (self._r.nobs,), np.float64)
        self.action_space = Box(-np.inf, np.inf, (self._r.nact,), np.float64)
        self.reward_weights = self._r.get(L.FIELD_REWARD_W)
        self._w = self.reward_weights.tolist()
        self.period_steps = L.qt_env_period_steps(self._h)
        self.dt = L.qt_env_dt(self._h)
        self.period = self.period_steps * self.dt
        self.duration = L.qt_env_duration(self._h)
        self.rules = RULES

    # --- the Gymnasium API ------------------------------------------------------------------

    def reset(self, seed=None, options=None):
        """Back to t = 0 with sim.seed = seed (None: the config's seed the first time, then one
        more each reset). options={"vary": ["KEY=DIST", ...]} (or {key: "DIST" | (name, a, b) |
        constant}) draws those keys before the run as `quadtether campaign --vary` draws its run
        with this seed; the values drawn are in env.varied."""
        self._check_open()
        if seed is None:
            seed = self._seed + 1 if self._seed is not None else L.qt_env_seed(self._h)
        vary = (options or {}).get("vary")
        self.varied = {}
        if vary:
            self.varied, sets = draw_vary(vary, seed)
            self._configure(sets)
        elif self._configured:
            self._configure([])
        self._seed = int(seed)
        L.qt_env_reset(self._h, self._seed)
        self._done = False
        self._seq = 0
        p = self._r.read()
        self._state = p["state"]
        return p["obs"], self._info(p, [])

    def step(self, action):
        """Fly action (shape action_space.shape) for one period: (obs, reward, terminated,
        truncated, info)."""
        self._check_open()
        y = np.ascontiguousarray(action, dtype=np.float64)
        if y.shape != self.action_space.shape:
            raise ValueError(f"action has shape {y.shape}, the action space {self.action_space.shape}"
                             f" ({', '.join(self.action_names)})")
        if self._done:
            raise RuntimeError("step() after the run ended (or before reset()): call reset()")
        err = L.errbuf()
        rc = L.qt_env_step(self._h, L.dptr(y), err, len(err))
        if rc == L.STEP_ERROR:
            raise ValueError(err.value.decode())
        terminated = rc == L.STEP_TERMINATED
        truncated = rc == L.STEP_TRUNCATED
        self._done = terminated or truncated
        p = self._r.read()
        self._state = p["state"]
        events = []
        if p["event_count"][0] != self._seq:
            events, self._seq = _events(self._h, self._seq)
        info = self._info(p, events)
        reward = float(self.reward(p["obs"], y, info))
        return p["obs"], reward, terminated, truncated, info

    def reward(self, obs, action, info):
        """The default reward (env.reward.* in the config); subclass to change it."""
        s, r, w = self._state.tolist(), info["ref"].tolist(), self._w
        ex, ez, el, phi = s[0] - r[0], s[1] - r[1], s[6] - r[2], s[7]
        effort = sum(v * v for v in np.asarray(action).tolist())
        return -(w[0] * ex * ex + w[1] * ez * ez + w[2] * el * el + w[3] * phi * phi
                 + w[4] * effort)

    def close(self):
        if getattr(self, "_h", None):
            L.qt_env_free(self._h)
            self._h = None

    def __del__(self):
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- what it shows ----------------------------------------------------------------------

    @property
    def state(self):
        """The ten states (x_q, z_q, theta, xdot_q, zdot_q, thetadot, l, phi, ldot, phidot)."""
        return self._get(L.FIELD_STATE)

    @property
    def t(self):
        """Time of the state [s]."""
        return float(self._get(L.FIELD_TIME)[0])

    @property
    def status(self):
        """"ok" while the run goes on, else why it stopped ("crashed", "aborted", ...)."""
        return L.qt_env_status(self._h).decode()

    @property
    def reason(self):
        return L.qt_env_reason(self._h).decode()

    def expert(self, on=True):
        """From the next reset the PID cascade flies every loop (actions ignored) and
        info["expert"] is its value of each output at the step's first update."""
        L.qt_env_expert(self._h, 1 if on else 0)

    def signals(self):
        """The observed signals before normalisation."""
        return self._get(L.FIELD_SIGNALS)

    # --- inside -----------------------------------------------------------------------------

    def _check_open(self):
        if not getattr(self, "_h", None):
            raise RuntimeError("the environment is closed")

    def _get(self, field):
        return self._r.get(field)

    def _configure(self, sets):
        arr, keep = L.strings(sets)
        err = L.errbuf()
        if L.qt_env_configure(self._h, arr, len(sets), err, len(err)) != 0:
            raise ConfigError(err.value.decode())
        self._configured = bool(sets)
        self._setup()

    def _info(self, p, events):
        costs = p["costs"]
        return {
            "t": float(p["t"][0]),
            "cost": float(costs.sum()),
            "costs": costs,
            "constraint_values": p["constraint_values"],
            "events": events,
            "Q": float(p["Q"][0]),
            "scenario_step": int(p["scenario_step"][0]),
            "ref": p["ref"],
            "command": p["command"],
            "expert": p["expert"],
        }
