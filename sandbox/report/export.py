"""`sandbox export DIR --csv`: a run's time series as one CSV table, readable without numpy.

One row per control step (as in log.npz) and one column per scalar: `t`, then every other channel
in the NPZ's (sorted) order, a channel of shape (3,) as `x0[0]`, `x0[1]`, `x0[2]`, one of shape
(n, 3, 3) as `R[i][j][k]`, C order (the last index runs fastest), as numpy's `reshape` flattens.

Each value is written with Python's `repr`, the shortest text that parses back to the same float64,
so reading the CSV gives the NPZ's numbers bit for bit (NaN and infinities as `nan`, `inf`, `-inf`,
which `float()`, numpy and pandas all read).
"""

from __future__ import annotations

import csv
import itertools
import re
from pathlib import Path

import numpy as np

from sandbox.core.errors import ConfigError
from sandbox.run.log import read_log

_COLUMN = re.compile(r"^(?P<name>[^\[\]]+)(?P<index>(\[\d+\])*)$")


def require_run_dir(run_dir: Path, flag: str = "run_dir") -> Path:
    run_dir = Path(run_dir)
    if not (run_dir / "log.npz").is_file():
        raise ConfigError(flag, f"no log.npz in {run_dir}; give a folder that `sandbox run --out DIR` wrote")
    return run_dir


def column_names(name: str, shape: tuple[int, ...]) -> list[str]:
    """`x0`, (3,) -> ['x0[0]', 'x0[1]', 'x0[2]']; a scalar channel keeps its bare name."""
    return [name + "".join(f"[{i}]" for i in index) for index in itertools.product(*(range(d) for d in shape))]


def csv_table(channels: dict[str, np.ndarray]) -> tuple[list[str], np.ndarray]:
    """(header, (K, columns) float64 table) in the CSV's column order."""
    names = ["t"] + [n for n in channels if n != "t"]
    header, blocks = [], []
    k = len(channels["t"])
    for name in names:
        array = np.asarray(channels[name], dtype=np.float64)
        header += column_names(name, array.shape[1:])
        blocks.append(array.reshape(k, -1))
    return header, np.concatenate(blocks, axis=1)


def write_csv(run_dir: Path, out: Path | None = None) -> Path:
    """run_dir/log.npz -> `out` (default run_dir/log.csv); returns the path written."""
    run_dir = require_run_dir(run_dir)
    channels, _meta = read_log(run_dir / "log.npz")
    header, table = csv_table(channels)
    out = Path(out) if out is not None else run_dir / "log.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    with out.open("w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(header)
        for row in table.tolist():  # Python floats: repr is the shortest round-trip text
            writer.writerow(map(repr, row))
    return out


def read_csv(path: Path) -> dict[str, np.ndarray]:
    """The inverse of `write_csv`: {channel: (K, *shape) array}, shapes rebuilt from the header."""
    with Path(path).open(newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        table = np.array([[float(v) for v in row] for row in reader], dtype=np.float64).reshape(-1, len(header))
    groups: dict[str, list[tuple[tuple[int, ...], int]]] = {}
    for col, label in enumerate(header):
        m = _COLUMN.match(label)
        if m is None:
            raise ConfigError(str(path), f"column '{label}' is not NAME or NAME[i][j]...")
        index = tuple(int(i) for i in re.findall(r"\[(\d+)\]", m.group("index")))
        groups.setdefault(m.group("name"), []).append((index, col))
    out = {}
    for name, cols in groups.items():
        shape = tuple(d + 1 for d in cols[-1][0])  # C order: the last column holds the largest index
        out[name] = table[:, [c for _, c in cols]].reshape((len(table),) + shape)
    return out
