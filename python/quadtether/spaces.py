"""Observation and action spaces: gymnasium.spaces.Box when gymnasium imports, else a small
Box of our own with the same low, high, shape and dtype."""

import numpy as np

try:  # gymnasium is optional: not a dependency, used when it is there
    from gymnasium.spaces import Box as _GymBox
except Exception:  # pragma: no cover - depends on the machine
    _GymBox = None


class _Box:
    """A box in R^n: low and high bounds (arrays of shape), shape and dtype."""

    def __init__(self, low, high, shape, dtype=np.float64):
        self.dtype = np.dtype(dtype)
        self.shape = tuple(shape)
        self.low = np.broadcast_to(np.asarray(low, self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, self.dtype), self.shape).copy()
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and bool(np.all(x >= self.low))
                and bool(np.all(x <= self.high)))

    def sample(self):
        """A point: uniform where both bounds are finite, else normal around the finite one."""
        lo, hi = self.low, self.high
        out = self._rng.standard_normal(self.shape)
        both = np.isfinite(lo) & np.isfinite(hi)
        out[both] = self._rng.uniform(lo[both], hi[both])
        only_lo = np.isfinite(lo) & ~np.isfinite(hi)
        out[only_lo] = lo[only_lo] + self._rng.exponential(size=int(only_lo.sum()))
        only_hi = ~np.isfinite(lo) & np.isfinite(hi)
        out[only_hi] = hi[only_hi] - self._rng.exponential(size=int(only_hi.sum()))
        return out.astype(self.dtype)

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def Box(low, high, shape, dtype=np.float64):
    """gymnasium.spaces.Box(low, high, shape, dtype) when gymnasium imports, else our Box."""
    if _GymBox is not None:
        return _GymBox(low=low, high=high, shape=tuple(shape), dtype=dtype)
    return _Box(low, high, shape, dtype)
