"""vary of Env and VecEnv is the campaign's: the same grammar and the same values for a seed,
drawn by the same C code (config/vary.h through qt_vary_draw)."""

import csv
import subprocess

import numpy as np
import pytest

import quadtether
from conftest import CONFIG, PROG

OUTER = {"controller.nn.inputs": ["e_x", "xdot_q", "phi", "phidot"],
         "controller.nn.outputs": ["theta_ref"]}
# every distribution, and keys whose values show in the state at reset (initial.*)
VARY = ["initial.x_q=uniform(-1,1)", "initial.phi=normal(0,0.1)",
        "model.m_p=lognormal(-0.7,0.1)", "initial.z_q=loguniform(3,6)",
        "initial.l=choice(0.8,1.2,1.6)", "model.tension_iterations=int(5,40)"]


def campaign_values(tmp_path, seed, runs):
    """runs.csv of `quadtether campaign --vary VARY...` as {key: array over the runs}."""
    out = tmp_path / "camp"
    args = [PROG, "campaign", "--config", CONFIG, "--scenario", "gust", "--runs", str(runs),
            "--seed", str(seed), "--set", "sim.duration=0.05", "--jobs", "2", "--out", str(out)]
    for v in VARY:
        args += ["--vary", v]
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with open(out / "runs.csv") as f:
        rows = list(csv.DictReader(l for l in f if not l.startswith("#")))
    assert [int(r["index"]) for r in rows] == list(range(runs))
    assert [int(r["seed"]) for r in rows] == [seed + i for i in range(runs)]
    return {k: np.array([float(r[k]) for r in rows]) for k in (v.split("=")[0] for v in VARY)}


def test_vecenv_draws_what_the_campaign_writes(tmp_path):
    n, seed = 5, 11
    want = campaign_values(tmp_path, seed, 2 * n)
    vec = quadtether.VecEnv(n, config=CONFIG, scenario="gust", overrides=OUTER, threads=2)
    _, info = vec.reset(seed=seed, options={"vary": VARY})
    for key in want:
        assert np.array_equal(vec.varied[key], want[key][:n]), key
    # and they are what flies: the initial state holds them
    assert np.array_equal(info["state"][:, 0], want["initial.x_q"][:n])
    assert np.array_equal(info["state"][:, 7], want["initial.phi"][:n])
    assert np.array_equal(info["state"][:, 6], want["initial.l"][:n])
    # a second reset goes on with seeds seed + n ...: the campaign's next runs
    vec.reset(options={"vary": VARY})
    for key in want:
        assert np.array_equal(vec.varied[key], want[key][n:]), key
    vec.close()
    # one Env reset with seed S + i draws run i's values
    env = quadtether.Env(config=CONFIG, scenario="gust", overrides=OUTER)
    env.reset(seed=seed + 3, options={"vary": VARY})
    assert env.varied == {k: want[k][3] for k in want}
    env.close()


def test_spellings_are_one_grammar():
    env = quadtether.Env(config=CONFIG, overrides=OUTER)
    env.reset(seed=4, options={"vary": ["model.m_p=uniform(0.3,1)", "initial.l=choice(1,2)"]})
    a = env.varied
    env.reset(seed=4, options={"vary": {"model.m_p": "uniform(0.3, 1)",
                                        "initial.l": ("choice", [1, 2])}})
    b = env.varied
    env.reset(seed=4, options={"vary": {"model.m_p": ("uniform", 0.3, 1.0),
                                        "initial.l": ("choice", 1, 2), "initial.phi": 0.05}})
    assert a == b == env.varied and env.state[7] == 0.05
    # the campaign's refusals, in its words
    for spec, msg in [("beta(1,2)", "unknown distribution"), ("uniform(2,1)", "a > b"),
                      ("range(0,1)", "range(a,b) is the box falsify searches"),
                      ("normal(0)", "expected two numbers")]:
        with pytest.raises(quadtether.ConfigError, match=msg.replace("(", r"\(").replace(")", r"\)")):
            env.reset(seed=1, options={"vary": {"model.m_p": spec}})
    with pytest.raises(quadtether.ConfigError, match="model.nope: not a numeric key"):
        env.reset(seed=1, options={"vary": ["model.nope=uniform(0,1)"]})
    env.close()
