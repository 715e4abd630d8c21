#!/usr/bin/python3
"""Env.step calls per second and VecEnv physics steps per second (BENCHMARKS.md "Python").

    PYTHONPATH=build/python /usr/bin/python3 python/tools/bench_env.py [N]
"""
import time, numpy as np, quadtether, sys
cfg = quadtether.default_config()
outer = {"controller.nn.inputs": ["e_x", "xdot_q", "phi", "phidot"], "controller.nn.outputs": ["theta_ref"]}
env = quadtether.Env(config=cfg, scenario="delivery", overrides=outer)
obs, _ = env.reset(seed=1)
y = np.zeros(1)
n = 0; t0 = time.perf_counter()
while time.perf_counter() - t0 < 3.0:
    obs, r, te, tr, info = env.step(y); n += 1
    if te or tr: env.reset(seed=1)
dt = time.perf_counter() - t0
print(f"Env.step (period = dt = 0.001 s, 1 physics step): {n/dt:.0f} calls/s, {1e6*dt/n:.1f} us/call")
N = int(sys.argv[1]) if len(sys.argv) > 1 else 1024
vec = quadtether.VecEnv(N, config=cfg, scenario="delivery", overrides=dict(outer, **{"controller.nn.period": 0.02}))
O, _ = vec.reset(seed=1)
Y = np.zeros((N, 1))
k = 0; t0 = time.perf_counter()
while time.perf_counter() - t0 < 5.0:
    O, R, T, U, I = vec.step(Y); k += 1
dt = time.perf_counter() - t0
print(f"VecEnv({N}), period 0.02 s ({vec.period_steps} physics steps): {k/dt:.1f} steps/s, {k*N*vec.period_steps/dt/1e6:.2f} M physics steps/s")
