"""A long log for the benchmarks: a public session's test log played forwards, then backwards,
and so on, until `minutes` of 1 kHz samples (q stays continuous at each turn; q̇ and τ flip
sign there, which the detector may report as events: the benchmarks time, they do not score).
"""

import gzip
import pathlib

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
SOURCE = REPO / "tests" / "fixtures" / "sessions" / "clean" / "test_00.csv.gz"


def long_log(path: pathlib.Path, minutes: float) -> int:
    """Writes the log at `path` (plain CSV, the sessions' layout); returns its rows."""
    with gzip.open(SOURCE, "rt") as f:
        header = f.readline()
        data = np.loadtxt(f, delimiter=",")
    dt = data[1, 0] - data[0, 0]
    n = int(round(minutes * 60 / dt))
    parts, rows, forward = [], 0, True
    while rows < n:
        block = data if forward else data[::-1].copy()
        if not forward:
            block[:, 7:19] *= -1.0
        parts.append(block[: n - rows])
        rows += len(parts[-1])
        forward = not forward
    out = np.concatenate(parts)
    out[:, 0] = np.arange(n) * dt
    with open(path, "w") as f:
        f.write(header)
        np.savetxt(f, out, delimiter=",", fmt="%.17g")
    return n
