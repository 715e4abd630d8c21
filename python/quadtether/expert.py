"""expert_rollouts: (observation, the cascade's value of each output) pairs while the PID
cascade flies randomised runs: the data for behaviour cloning."""

import numpy as np

from .env import Env


def expert_rollouts(episodes, config=None, scenario=None, overrides=None, vary=None, seed=0,
                    max_steps=None):
    """Fly episodes runs with the PID cascade (seeds seed, seed + 1, ...; vary as
    Env.reset's options). Returns (obs, expert) arrays of shape (N, nobs) and (N, nact):
    each observation with the cascade's value of every controller.nn.outputs signal at that
    update, converted back to raw outputs y = (value - offset) / scale."""
    env = Env(config=config, scenario=scenario, overrides=overrides)
    env.expert(True)
    off = np.array([_offset(env, j) for j in range(env.action_space.shape[0])])
    scale = np.array([_scale(env, j) for j in range(env.action_space.shape[0])])
    zero = np.zeros(env.action_space.shape)
    xs, ys = [], []
    for k in range(episodes):
        obs, info = env.reset(seed=seed + k, options={"vary": vary} if vary else None)
        n = 0
        while True:
            o = obs
            obs, _, term, trunc, info = env.step(zero)
            xs.append(o)
            ys.append((info["expert"] - off) / scale)
            n += 1
            if term or trunc or (max_steps is not None and n >= max_steps):
                break
    env.close()
    return np.array(xs), np.array(ys)


def _offset(env, j):
    from . import _lib as L
    return L.qt_env_act_offset(env._h, j)


def _scale(env, j):
    from . import _lib as L
    return L.qt_env_act_scale(env._h, j)
