"""The run log: one row per control step, written as a deterministic NPZ file.

Channels (K control steps, n quadrotors; frames as in sandbox.conventions) are listed in
docs/log-format.md. The file holds no wall-clock data and is written with fixed zip timestamps, so
the same scenario and seed give a byte-identical `log.npz` (its SHA-256 is a regression check).
"""

from __future__ import annotations

import io
import json
import struct
import zipfile
from pathlib import Path

import numpy as np

from sandbox.layout import Layout

LOG_FORMAT_VERSION = 1
_FIXED_ZIP_TIME = (1980, 1, 1, 0, 0, 0)
CHUNK_STEPS = 500  # steps packed as bytes before they are copied into the numpy table at once


class RunLog:
    """One (K, size) table per group of channels; each control step adds one row to each.

    A group is a `Layout` (the plant's state, the controller's telemetry, ...); `channels()` splits
    the groups into named channels of shape (K, *shape).

    The groups are column ranges of one (capacity, width) float64 table. `append_values` is the
    runner's per-step path: it packs the step's Python floats into bytes with one `struct` call
    (converting a float that way costs about a fifth of what numpy's list conversion costs), and
    every `CHUNK_STEPS` steps the packed steps are copied into the table with one numpy call.
    Everything that reads the log (`channels`, `channel`, `last`, `rows`, `size`) sees the packed
    steps too. `record` is the general path (any rows, numpy or lists) and writes immediately."""

    def __init__(self, layouts: dict[str, Layout], capacity: int, chunk: int = CHUNK_STEPS, keep: int | None = None):
        """`keep`: hold only about the newest `keep` rows (between keep and 2 keep), so an open-ended
        run (the web app's) has bounded memory; `dropped` counts the rows let go."""
        self.layouts = dict(layouts)
        self.chunk = max(int(chunk), 1)
        self.keep = int(keep) if keep else None
        self.capacity = max(int(capacity), 1) if not self.keep else min(max(int(capacity), 1), 2 * self.keep + self.chunk)
        self.dropped = 0
        self._columns: dict[str, slice] = {}
        start = 0
        for g, lay in self.layouts.items():
            self._columns[g] = slice(start, start + lay.size)
            start += lay.size
        self.width = start
        self._table = np.zeros((self.capacity, self.width))
        self._stored = 0  # rows in the table
        self._packed: list[bytes] = []  # rows packed by append, not yet in the table
        self._pack = struct.Struct(f"{self.width}d").pack  # native float64, as numpy reads it back
        self._group_of = {name: g for g, lay in self.layouts.items() for name in lay.slices}

    @property
    def size(self) -> int:
        return self._stored + len(self._packed)

    @property
    def rows(self) -> dict[str, np.ndarray]:
        """{group: (capacity, size) table}; rows [0, size) are the logged ones."""
        self._flush()
        return {g: self._table[:, cols] for g, cols in self._columns.items()}

    def append_values(self, *values: float) -> None:
        """One control step as `width` floats: every group's row, in the order of `layouts`
        (the caller star-unpacks its rows: `append_values(t, *state_row, *reference_row, ...)`)."""
        packed = self._packed
        packed.append(self._pack(*values))
        if len(packed) >= self.chunk:
            self._flush()

    def record(self, rows: dict[str, list | np.ndarray]) -> None:
        """One control step given as {group: row} (lists or numpy rows), written at once."""
        self._flush()
        k = self._stored
        self._reserve(k + 1)
        for g, row in rows.items():
            self._table[k, self._columns[g]] = row
        self._stored = k + 1
        self._trim()

    def _trim(self) -> None:
        """Shift the newest `keep` rows to the front once 2 keep are stored: O(1) per row on average."""
        if self.keep and self._stored > 2 * self.keep:
            drop = self._stored - self.keep
            self._table[: self.keep] = self._table[drop: self._stored]
            self._stored = self.keep
            self.dropped += drop

    def _reserve(self, rows: int) -> None:
        if rows > self.capacity:
            while self.capacity < rows:
                self.capacity *= 2
            grown = np.zeros((self.capacity, self.width))
            grown[: self._stored] = self._table[: self._stored]
            self._table = grown

    def _flush(self) -> None:
        packed = self._packed
        m = len(packed)
        if not m:
            return
        k = self._stored
        self._reserve(k + m)
        self._table[k: k + m] = np.frombuffer(b"".join(packed[:m]), dtype=np.float64).reshape(m, self.width)
        self._stored = k + m
        del packed[:m]  # exactly the rows copied (the log is meant for one thread at a time, as before)
        self._trim()

    def _group(self, g: str) -> np.ndarray:
        """(size, group size) rows of one group."""
        self._flush()
        return self._table[: self._stored, self._columns[g]]

    def channels(self) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}
        for g, lay in self.layouts.items():
            out.update(lay.unpack(self._group(g)))
        return out

    def channel(self, name: str, last: int | None = None) -> np.ndarray:
        """One channel, optionally only its last `last` rows (the web app's plots)."""
        g = self._group_of[name]
        self._flush()
        size = self._stored
        start = 0 if last is None else max(size - last, 0)
        sl, shape = self.layouts[g].slices[name]
        cols = self._columns[g]
        rows = self._table[start: size, cols.start + sl.start: cols.start + sl.stop]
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
