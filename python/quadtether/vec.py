"""quadtether.VecEnv: n environments stepped in C in one call, on all cores."""

import numpy as np

from . import _lib as L
from .env import ConfigError, RULES, _Handle, default_config, draw_vary, overrides_list, reward_of
from .spaces import Box


class VecEnv:
    """n environments of one config, scenario and overrides, stepped together in C on threads
    (threads=0: every core). Environment i is seeded seed + i.

    Auto-reset as Gymnasium's vector API does it by default (next-step): when environment i
    ends (terminated or truncated) in a step, the following step() resets it instead of
    stepping it and returns its first observation, reward 0 and terminated = truncated = False.
    Each auto-reset seeds it n more than its last episode (seed + i + n k), drawing vary again.
    """

    metadata = {"autoreset_mode": "NextStep"}

    def __init__(self, n, config=None, scenario=None, overrides=None, threads=0):
        self.num_envs = int(n)
        self._sets = overrides_list(overrides)
        arr, keep = L.strings(self._sets)
        err = L.errbuf()
        cfg = config or default_config()
        b = L.qt_batch_new(cfg.encode(), scenario.encode() if scenario else None, arr,
                           len(self._sets), self.num_envs, int(threads), err, len(err))
        if not b:
            raise ConfigError(err.value.decode())
        self._b = b
        self._h = [L.qt_batch_env(b, i) for i in range(self.num_envs)]
        self._vary = None
        self.varied = {}  # {key: array over the environments} drawn at their last reset
        self._setup()
        self._seeds = np.zeros(self.num_envs, dtype=np.uint64)
        self._ended = np.ones(self.num_envs, dtype=bool)
        self._started = False
        self._vary = None
        self._configured = np.zeros(self.num_envs, dtype=bool)
        self._flags = np.zeros(self.num_envs, dtype=np.intc)

    def _setup(self):
        r = _Handle(self._h[0])
        self.observation_names, self.action_names = r.obs_names, r.act_names
        self.single_observation_space = Box(-np.inf, np.inf, (r.nobs,), np.float64)
        self.single_action_space = Box(-np.inf, np.inf, (r.nact,), np.float64)
        self.observation_space = Box(-np.inf, np.inf, (self.num_envs, r.nobs), np.float64)
        self.action_space = Box(-np.inf, np.inf, (self.num_envs, r.nact), np.float64)
        self.reward_weights = np.stack([_Handle(h).get(L.FIELD_REWARD_W) for h in self._h]) \
            if self._vary else np.tile(r.get(L.FIELD_REWARD_W), (self.num_envs, 1))
        self.period_steps = L.qt_env_period_steps(self._h[0])
        self.rules = RULES

    def _get(self, field):
        w = L.qt_field_width(self._h[0], field)
        out = np.empty((self.num_envs, w))
        L.qt_batch_get(self._b, field, L.dptr(out))
        return out

    def _reset_some(self, mask):
        """Reset the environments of mask with their seeds, drawing vary for each."""
        if self._vary:
            for i in np.flatnonzero(mask):
                drawn, sets = draw_vary(self._vary, int(self._seeds[i]))
                for k, v in drawn.items():
                    self.varied.setdefault(k, np.full(self.num_envs, np.nan))[i] = v
                self._configure(i, sets)
        else:
            for i in np.flatnonzero(mask & self._configured):
                self._configure(i, [])
        m = np.ascontiguousarray(mask, dtype=np.uint8)
        seeds = np.ascontiguousarray(self._seeds, dtype=np.uint64)
        L.qt_batch_reset(self._b, m.ctypes.data_as(L.C.c_char_p),
                         seeds.ctypes.data_as(L.C.POINTER(L.C.c_uint64)))
        self._ended[mask] = False

    def _configure(self, i, sets):
        arr, keep = L.strings(sets)
        err = L.errbuf()
        if L.qt_env_configure(self._h[i], arr, len(sets), err, len(err)) != 0:
            raise ConfigError(err.value.decode())
        self._configured[i] = bool(sets)

    def reset(self, seed=None, options=None):
        """Reset every environment, env i with seed + i (seed None: the config's sim.seed).
        options={"vary": {...}} as Env.reset. Returns (obs of shape (n, nobs), infos)."""
        if seed is None:
            seed = L.qt_env_seed(self._h[0]) if not self._started else int(self._seeds[0]) + \
                self.num_envs
        self._vary = (options or {}).get("vary")
        self.varied = {}
        self._seeds = np.arange(self.num_envs, dtype=np.uint64) + np.uint64(seed)
        self._reset_some(np.ones(self.num_envs, dtype=bool))
        if self._vary:
            self._setup()
        self._started = True
        return self._get(L.FIELD_OBS), self._infos()

    def step(self, actions):
        """Step every environment with its row of actions (n, nact): (obs, rewards,
        terminated, truncated, infos), arrays over the environments."""
        if not self._started:
            raise RuntimeError("step() before reset(): call reset()")
        Y = np.ascontiguousarray(actions, dtype=np.float64)
        if Y.shape != self.action_space.shape:
            raise ValueError(f"actions have shape {Y.shape}, the action space "
                             f"{self.action_space.shape}")
        ended = self._ended.copy()
        Ys = np.where(ended[:, None], 0.0, Y)
        if not np.all(np.isfinite(Ys)):
            bad = np.argwhere(~np.isfinite(Ys))[0]
            raise ValueError(f"action [{bad[0]}, {bad[1]}] is not finite")
        err = L.errbuf()
        if L.qt_batch_step(self._b, L.dptr(Ys), self._flags.ctypes.data_as(L._ip), err,
                           len(err)) != 0:
            raise RuntimeError(err.value.decode())
        f = self._flags
        terminated = (f == L.STEP_TERMINATED) & ~ended
        truncated = (f == L.STEP_TRUNCATED) & ~ended
        state, ref = self._get(L.FIELD_STATE), self._get(L.FIELD_REF)
        rewards = reward_of(self.reward_weights, state, ref, Ys)
        infos = self._infos()
        if ended.any():
            # next-step auto-reset: the ones that ended last step start again
            self._seeds[ended] += np.uint64(self.num_envs)
            self._reset_some(ended)
            rewards[ended] = 0.0
            infos = self._infos()
        self._ended |= terminated | truncated
        return self._get(L.FIELD_OBS), rewards, terminated, truncated, infos

    def _infos(self):
        costs = self._get(L.FIELD_COSTS)
        return {
            "t": self._get(L.FIELD_TIME)[:, 0],
            "cost": costs.sum(axis=1),
            "costs": costs,
            "constraint_values": self._get(L.FIELD_MARGINS),
            "Q": self._get(L.FIELD_TENSION)[:, 0],
            "scenario_step": self._get(L.FIELD_SCN_STEP)[:, 0].astype(int),
            "ref": self._get(L.FIELD_REF),
            "state": self._get(L.FIELD_STATE),
        }

    def close(self):
        if getattr(self, "_b", None):
            L.qt_batch_free(self._b)
            self._b = None

    def __del__(self):
        self.close()
