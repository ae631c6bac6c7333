"""The run log: one row per control step, written as a deterministic NPZ file.

Channels (K control steps, n quadrotors; frames as in sandbox.conventions) are listed in
docs/log-format.md. The file holds no wall-clock data and is written with fixed zip timestamps, so
the same scenario and seed give a byte-identical `log.npz` (its SHA-256 is a regression check).
"""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np

from sandbox.layout import Layout

LOG_FORMAT_VERSION = 1
_FIXED_ZIP_TIME = (1980, 1, 1, 0, 0, 0)


class RunLog:
    """One growable (K, size) array per group of channels; each control step adds one row to each.

    A group is a `Layout` (the plant's state, the controller's telemetry, ...); `channels()` splits
    the groups into named channels of shape (K, *shape)."""

    def __init__(self, layouts: dict[str, Layout], capacity: int):
        self.layouts = dict(layouts)
        self.capacity = max(int(capacity), 1)
        self.size = 0
        self.rows = {g: np.zeros((self.capacity, lay.size)) for g, lay in self.layouts.items()}
        self._group_of = {name: g for g, lay in self.layouts.items() for name in lay.slices}

    def record(self, rows: dict[str, list | np.ndarray]) -> None:
        k = self.size
        if k == self.capacity:
            self.capacity *= 2
            for g, arr in self.rows.items():
                grown = np.zeros((self.capacity, arr.shape[1]))
                grown[:k] = arr
                self.rows[g] = grown
        for g, row in rows.items():
            self.rows[g][k] = row
        self.size = k + 1

    def channels(self) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}
        for g, lay in self.layouts.items():
            out.update(lay.unpack(self.rows[g][: self.size]))
        return out

    def channel(self, name: str, last: int | None = None) -> np.ndarray:
        """One channel, optionally only its last `last` rows (the web app's plots)."""
        g = self._group_of[name]
        start = 0 if last is None else max(self.size - last, 0)
        sl, shape = self.layouts[g].slices[name]
        rows = self.rows[g][start: self.size, sl]
        return rows.reshape((rows.shape[0],) + shape)

    def last(self, name: str) -> np.ndarray:
        return self.channel(name, last=1)[0]

    def __contains__(self, name: str) -> bool:
        return name in self._group_of


def write_log(path: Path, channels: dict[str, np.ndarray], meta: dict) -> None:
    """NPZ (a zip of .npy files) readable with `np.load`; `meta` is stored as JSON in `meta.npy`."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    entries = dict(sorted(channels.items()))
    entries["meta"] = np.array(json.dumps({"log_format_version": LOG_FORMAT_VERSION, **meta}, sort_keys=True))
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, array in entries.items():
            buffer = io.BytesIO()
            array = np.asarray(array)  # (ascontiguousarray would turn the 0-d meta string into 1-d)
            np.lib.format.write_array(buffer, array if array.flags.c_contiguous else array.copy(), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_FIXED_ZIP_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, buffer.getvalue())


def read_log(path: Path) -> tuple[dict[str, np.ndarray], dict]:
    with np.load(Path(path), allow_pickle=False) as data:
        channels = {k: data[k] for k in data.files if k != "meta"}
        meta = json.loads(data["meta"].item()) if "meta" in data.files else {}
    return channels, meta
