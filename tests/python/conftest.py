"""Shared set-up of the Python suite: the program and the source tree meson test names
(QUADTETHER, QT_SOURCE), a CLI runner and CSV reader."""

import csv
import os
import subprocess

import numpy as np
import pytest

SRC = os.environ.get("QT_SOURCE", os.path.join(os.path.dirname(__file__), "..", ".."))
CONFIG = os.path.join(SRC, "config.yaml")
PROG = os.environ.get("QUADTETHER", os.path.join(SRC, "build", "quadtether"))


def run_cli(tmp_path, *args):
    """quadtether run ARGS --csv FILE: the telemetry as {column: float64 array}."""
    out = tmp_path / "run.csv"
    r = subprocess.run([PROG, "run", "--config", CONFIG, *args, "--csv", str(out), "--quiet"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with open(out) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


STATES = ["x_q", "z_q", "theta", "xdot_q", "zdot_q", "thetadot", "l", "phi", "ldot", "phidot"]


@pytest.fixture
def cli(tmp_path):
    return lambda *args: run_cli(tmp_path, *args)
