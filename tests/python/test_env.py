"""quadtether.Env and VecEnv against the CLI, each other and themselves."""

import numpy as np
import pytest

import quadtether
from conftest import CONFIG, STATES

OUTER = {"controller.nn.inputs": ["e_x", "xdot_q", "phi", "phidot"],
         "controller.nn.outputs": ["theta_ref"]}


def test_replay_reproduces_cli_telemetry_bit_for_bit(cli):
    # the cascade flies the delivery's start in the CLI; the Env replays the applied commands
    # as rotor thrusts and winch speed, one physics step a step
    sets = ["sim.duration=3.0"]
    tel = cli("--scenario", "delivery", *sum([["--set", s] for s in sets], []))
    env = quadtether.Env(config=CONFIG, scenario="delivery", overrides=sets + [
        "controller.nn.inputs=[x_q]", "controller.nn.outputs=[T1, T2, T3, T4, u_l]"])
    assert env.period_steps == 1
    env.reset(seed=1)
    n = len(tel["t"])
    u = np.stack([tel[c] for c in ["T1", "T2", "T3", "T4", "u_l"]], axis=1)
    s0 = env.state
    assert np.array_equal(s0, np.array([tel[c][0] for c in STATES]))
    for k in range(n - 1):
        obs, r, term, trunc, info = env.step(u[k])
        want = np.array([tel[c][k + 1] for c in STATES])
        assert np.array_equal(env.state, want), (k, env.state - want)
        # the tension the step's physics step started with
        assert info["Q"] == tel["Q"][k], k
        assert not term
    assert trunc
    assert env.t == tel["t"][-1]


@pytest.mark.parametrize("vary", [None, {"model.m_p": ("uniform", 0.3, 1.0)}])
def test_vecenv_equals_separate_envs(vary):
    sets = dict(OUTER, **{"controller.nn.period": 0.01})
    vec = quadtether.VecEnv(3, config=CONFIG, scenario="gust", overrides=sets, threads=2)
    envs = [quadtether.Env(config=CONFIG, scenario="gust", overrides=sets) for _ in range(3)]
    opts = {"vary": vary} if vary else None
    O, _ = vec.reset(seed=7, options=opts)
    obs = [e.reset(seed=7 + i, options=opts)[0] for i, e in enumerate(envs)]
    assert np.array_equal(O, np.stack(obs))
    rng = np.random.default_rng(0)
    for k in range(60):
        Y = 0.05 * rng.standard_normal((3, 1))
        O, R, T, U, info = vec.step(Y)
        for i, e in enumerate(envs):
            o, r, t, u, inf = e.step(Y[i])
            assert np.array_equal(O[i], o) and R[i] == r and T[i] == t and U[i] == u
            assert np.array_equal(info["state"][i], e.state)
            assert np.array_equal(info["constraint_values"][i], inf["constraint_values"])
    if vary:
        # the draws differ between environments: their tensions do
        assert len(set(info["Q"].tolist())) == 3
    vec.close()


@pytest.mark.parametrize("scenario,vary", [("delivery", None),
                                            ("gust", {"model.m_p": ("uniform", 0.3, 1.0)})])
def test_vecenv_on_threads_equals_single_envs_through_episodes(scenario, vary):
    # 7 environments (two packs of the batch, the second not full) on 2 threads, each against
    # a single Env with its seeds and actions, step for step through episodes that end
    # (truncated; in the gust, swings that abort) and start again (next-step auto-reset: seed
    # + n, vary drawn again); the delivery's start on the vector path, the gust's wind on the
    # scalar one
    n = 7
    sets = dict(OUTER, **{"controller.nn.period": 0.02, "sim.duration": 1.5,
                          "safety.action": "abort", "safety.swing_max": 0.1})
    vec = quadtether.VecEnv(n, config=CONFIG, scenario=scenario, overrides=sets, threads=2)
    envs = [quadtether.Env(config=CONFIG, scenario=scenario, overrides=sets) for _ in range(n)]
    opts = {"vary": vary} if vary else None
    seeds = [3 + i for i in range(n)]
    O, _ = vec.reset(seed=3, options=opts)
    for i, e in enumerate(envs):
        assert np.array_equal(O[i], e.reset(seed=seeds[i], options=opts)[0])
    ended = [False] * n
    rng = np.random.default_rng(1)
    terminated = truncated = 0
    for k in range(200):
        Y = 0.3 * rng.standard_normal((n, 1))
        O, R, T, U, info = vec.step(Y)
        for i, e in enumerate(envs):
            if ended[i]:
                seeds[i] += n
                o, inf = e.reset(seed=seeds[i], options=opts)
                r = t = u = 0.0
                ended[i] = False
            else:
                o, r, t, u, inf = e.step(Y[i])
                ended[i] = t or u
            assert np.array_equal(O[i], o), (k, i)
            assert R[i] == r and T[i] == t and U[i] == u, (k, i)
            assert np.array_equal(info["state"][i], e.state), (k, i)
            for key in ["constraint_values", "costs", "ref"]:
                assert np.array_equal(info[key][i], inf[key]), (k, i, key)
            for key in ["t", "Q", "scenario_step"]:
                assert info[key][i] == inf[key], (k, i, key)
        terminated += int(T.sum())
        truncated += int(U.sum())
    assert truncated > 0 and (terminated > 0) == (scenario == "gust")
    vec.close()


def test_seeds_reproduce_and_differ():
    sets = dict(OUTER, **{"disturbances.noise.phi": 0.01, "controller.nn.period": 0.01})

    def fly(seed):
        env = quadtether.Env(config=CONFIG, scenario="gust", overrides=sets)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(50):
            obs = env.step(np.array([-0.2 * obs[0]]))[0]
            out.append(obs)
        return np.array(out)

    a, b, c = fly(3), fly(3), fly(4)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def _pd_outer(x):
    # controllers/pd_outer.onnx: Gemm (W, B, transB) then Clip, its weights as the README gives
    W = np.array([[-0.2, 0.35, -1.0, -0.4]])
    return np.clip(x @ W.T + 0.0, -0.35, 0.35)


def test_network_through_nn_equals_env_policy(cli):
    # the same network flown by controller.type nn and as a numpy policy through Env
    import os
    from conftest import SRC
    model = os.path.join(SRC, "controllers", "pd_outer.onnx")
    sets = ["sim.duration=20", "controller.nn.period=0.01",
            "controller.nn.input_scale=[2.0, 1.0, 0.5, 1.0]",
            "controller.nn.output_offset=[0.001]", "controller.nn.output_scale=[1.5]"]
    args = ["--scenario", "delivery", "--set", "controller.type=nn",
            "--set", "controller.nn.model=" + model,
            "--set", "controller.nn.inputs=[e_x, xdot_q, phi, phidot]",
            "--set", "controller.nn.outputs=[theta_ref]"]
    tel = cli(*args, *sum([["--set", s] for s in sets], []))
    env = quadtether.Env(config=CONFIG, scenario="delivery", overrides=sets + [
        "controller.nn.inputs=[e_x, xdot_q, phi, phidot]", "controller.nn.outputs=[theta_ref]"])
    obs, _ = env.reset(seed=1)
    states = [env.state]
    while True:
        obs, r, term, trunc, info = env.step(_pd_outer(obs))
        states.append(env.state)
        if term or trunc:
            break
    got = np.array(states)
    want = np.stack([tel[c] for c in STATES], axis=1)[::env.period_steps]
    assert got.shape == want.shape
    assert np.max(np.abs(got - want)) < 1e-6


def test_info_costs_and_events():
    env = quadtether.Env(config=CONFIG, scenario="swing", overrides=dict(
        OUTER, **{"safety.swing_max": 0.05, "controller.nn.period": 0.01}))
    obs, info = env.reset(seed=1)
    assert set(info) >= {"cost", "costs", "constraint_values", "events", "Q", "scenario_step"}
    assert info["costs"].shape == (len(quadtether.RULES),)
    swing = quadtether.RULES.index("swing_limit")
    seen_cost = seen_event = False
    for _ in range(300):
        obs, r, term, trunc, info = env.step(np.array([0.2]))  # a tilt held: it swings
        seen_cost |= info["costs"][swing] == 1.0 and info["constraint_values"][swing] < 0
        seen_event |= any(e["kind"] == "swing_limit" for e in info["events"])
        assert info["cost"] == info["costs"].sum() and r <= 0.0
    assert seen_cost and seen_event


def test_vecenv_autoreset_next_step():
    sets = dict(OUTER, **{"sim.duration": 0.05, "controller.nn.period": 0.01})
    vec = quadtether.VecEnv(2, config=CONFIG, overrides=sets)
    O0, _ = vec.reset(seed=1)
    for k in range(5):
        O, R, T, U, info = vec.step(np.zeros((2, 1)))
    assert U.all() and not T.any()
    O, R, T, U, info = vec.step(np.zeros((2, 1)))
    assert np.all(info["t"] == 0.0) and not U.any() and np.all(R == 0.0)
    O, R, T, U, info = vec.step(np.zeros((2, 1)))
    assert np.allclose(info["t"], 0.01)


def test_vary_draws_per_reset():
    env = quadtether.Env(config=CONFIG, overrides=OUTER)
    vary = {"model.m_p": ("uniform", 0.3, 1.0), "initial.phi": ("normal", 0.0, 0.1)}
    a = env.reset(seed=1, options={"vary": vary})[1]["Q"]
    env.step(np.zeros(1))
    qa = env.step(np.zeros(1))[4]["Q"]
    env.reset(seed=2, options={"vary": vary})
    env.step(np.zeros(1))
    qb = env.step(np.zeros(1))[4]["Q"]
    env.reset(seed=1, options={"vary": vary})
    env.step(np.zeros(1))
    qc = env.step(np.zeros(1))[4]["Q"]
    assert qa != qb and qa == qc and a == 0.0
    with pytest.raises(ValueError, match="uniform"):
        env.reset(seed=1, options={"vary": {"model.m_p": ("triangle", 1, 2)}})


def test_spaces_and_names():
    env = quadtether.Env(config=CONFIG, overrides=OUTER)
    assert env.observation_space.shape == (4,) and env.action_space.shape == (1,)
    assert env.observation_space.dtype == np.float64
    assert env.observation_names == ["e_x", "xdot_q", "phi", "phidot"]
    assert env.action_names == ["theta_ref"]
    assert env.state.dtype == np.float64 and env.state.shape == (10,)


def test_bad_use_gets_clear_exceptions():
    with pytest.raises(quadtether.ConfigError, match="model.frobnicate"):
        quadtether.Env(config=CONFIG, overrides=dict(OUTER, **{"model.frobnicate": 1}))
    with pytest.raises(quadtether.ConfigError, match="controller.nn.inputs"):
        quadtether.Env(config=CONFIG)
    env = quadtether.Env(config=CONFIG, overrides=dict(OUTER, **{"sim.duration": 0.002}))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(1))
    env.reset(seed=1)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(2))
    with pytest.raises(ValueError, match="not finite"):
        env.step(np.array([np.nan]))
    env.step(np.zeros(1))
    assert env.step(np.zeros(1))[3]
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(1))
    vec = quadtether.VecEnv(2, config=CONFIG, overrides=OUTER)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="not finite"):
        vec.step(np.array([[0.0], [np.inf]]))
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((3, 1)))


def test_expert_rollouts_give_the_cascade_values():
    obs, y = quadtether.expert_rollouts(
        2, config=CONFIG, scenario="delivery",
        overrides={"controller.nn.inputs": ["e_z", "zdot_q", "theta", "thetadot"],
                   "controller.nn.outputs": ["T_tot", "tau"], "controller.nn.period": 0.01},
        max_steps=50)
    assert obs.shape == (100, 4) and y.shape == (100, 2)
    assert np.all(np.isfinite(y))
    # hover thrust at the start: about (m_q + m_p) g
    assert 5.0 < y[0, 0] < 30.0
