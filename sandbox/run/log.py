"""The run log: one row per logged control step, kept in chunks of bounded memory, written as a
deterministic NPZ file.

Channels (K logged steps, n quadrotors; frames as in sandbox.core.conventions) are listed in
docs/reference/log-format.md. The file holds no wall-clock data and is written with fixed zip timestamps, so
the same scenario and seed give a byte-identical `log.npz` (its SHA-256 is a regression check).

Memory. The runner writes each row straight into the current chunk (a (CHUNK_ROWS, width) float64
table) through `slot()`. A full chunk is first shown to `observe` (the runner's metrics, which so
see every control step), then stored: only every `every`-th row (the scenario's `log.rate_hz`) and
only the selected channels (`log.channels`). Stored chunks stay in memory until the log outgrows
`MEMORY_ROWS`; then every channel spills to a raw float64 file of its own in a temporary folder,
and `write` streams each file into its NPZ entry in blocks, so neither the run nor the writing of a
long log holds more than a few chunks. `keep` instead holds only the newest rows (the web app's
open-ended run, whose saved log then starts later than t = 0: `dropped` rows are gone).
"""

from __future__ import annotations

import json
import shutil
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from sandbox.core.layout import Layout

LOG_FORMAT_VERSION = 2
_FIXED_ZIP_TIME = (1980, 1, 1, 0, 0, 0)
CHUNK_ROWS = 1024
MEMORY_ROWS = 16384  # stored rows held in memory before spilling (about 26 MB at 200 columns)
_WRITE_BLOCK_BYTES = 1 << 23  # 8 MB: the piece of a spilled channel read and written at a time


class RunLog:
    def __init__(self, layouts: dict[str, Layout], keep: int | None = None, select: list[str] | None = None,
                 every: int = 1, observe=None, spill_dir: str | Path | None = None, chunk: int = CHUNK_ROWS,
                 memory_rows: int | None = None):
        """layouts: the groups in row order; keep: hold only about the newest `keep` stored rows
        (between keep and keep + chunk); select: channel names to store (None: all); every: store
        every `every`-th row (row 0, every, 2 every, ...; the newest row is always readable);
        observe: called with each chunk of full rows (all columns, every row) before it is stored;
        spill_dir: where a long log spills (None: the system's temporary folder); memory_rows:
        stored rows held in memory before spilling (None: MEMORY_ROWS)."""
        self._spill: Path | None = None  # the folder of per-channel raw files (first: __del__ needs it)
        self.layouts = dict(layouts)
        self.keep = int(keep) if keep else None
        self.every = max(int(every), 1)
        self.observe = observe
        # With a window, chunks of half the window keep the held rows within [keep, 2 keep].
        self.chunk_rows = max(int(chunk) if not self.keep else min(int(chunk), self.keep * self.every // 2), 1)
        self.memory_rows = int(MEMORY_ROWS if memory_rows is None else memory_rows)
        self._columns: dict[str, slice] = {}
        start = 0
        for g, lay in self.layouts.items():
            self._columns[g] = slice(start, start + lay.size)
            start += lay.size
        self.width = start
        self.full_layout = Layout([f for lay in self.layouts.values() for f in lay.fields])
        self._group_of = {name: g for g, lay in self.layouts.items() for name in lay.slices}
        names = list(self._group_of) if select is None else list(select)
        unknown = [name for name in names if name not in self._group_of]
        if unknown:
            raise KeyError(f"unknown log channels {unknown}; allowed: {', '.join(self._group_of)}")
        # The stored columns: every selected channel, in row order, so a stored chunk is a column subset.
        self._stored_fields: list[tuple[str, tuple[int, ...]]] = []
        cols: list[int] = []
        for g, lay in self.layouts.items():
            base = self._columns[g].start
            for name, shape in lay.fields:
                if name in names:
                    sl, _ = lay.slices[name]
                    cols.extend(range(base + sl.start, base + sl.stop))
                    self._stored_fields.append((name, shape))
        self.stored_layout = Layout(self._stored_fields)
        self._take = None if len(cols) == self.width else np.array(cols, dtype=np.int64)
        self.table = np.zeros((self.chunk_rows, self.width))  # the chunk being filled
        self.filled = 0  # rows of `table` in use
        self.rows_written = 0  # full rows committed before the chunk being filled
        self._newest: np.ndarray | None = None  # the newest full row, once its chunk is stored
        self._chunks: list[np.ndarray] = []  # stored chunks in memory (stored columns only)
        self._memory = 0  # rows in _chunks
        self._spill_dir = spill_dir
        self._spilled = 0  # rows in each spill file
        self.dropped = 0  # stored rows let go by `keep`

    # ------------------------------------------------------------------ writing
    def slot(self) -> int:
        """Index of the row of `table` to write next; call `commit` after writing it."""
        return self.filled

    def commit(self) -> None:
        self.filled += 1
        if self.filled == self.chunk_rows:
            self._store()

    def append(self, row: np.ndarray) -> None:
        """Write one whole row (the general path; the runner writes into `table` directly)."""
        self.table[self.filled] = row
        self.commit()

    def _on_grid(self, first: int, count: int) -> np.ndarray:
        """Indices, within `count` rows starting at full row `first`, of the rows to store."""
        return np.arange((-first) % self.every, count, self.every)

    def _select(self, rows: np.ndarray, first: int) -> np.ndarray:
        """The stored part of full rows starting at full row `first`: grid rows, stored columns."""
        if self.every > 1:
            rows = rows[self._on_grid(first, rows.shape[0])]
        return rows.copy() if self._take is None else rows[:, self._take]

    def _store(self) -> None:
        rows = self.table[: self.filled]
        if self.observe is not None:
            self.observe(rows)
        stored = self._select(rows, self.rows_written)
        self._newest = rows[-1].copy() if (self.rows_written + self.filled - 1) % self.every else None
        self.rows_written += self.filled
        self.filled = 0
        if self.keep:
            self._chunks.append(stored)
            self._memory += stored.shape[0]
            while self._chunks and self._memory - self._chunks[0].shape[0] >= self.keep:
                self._memory -= self._chunks[0].shape[0]
                self.dropped += self._chunks.pop(0).shape[0]
            return
        if self._spill is None and self._memory + stored.shape[0] > self.memory_rows:
            self._open_spill()
        if self._spill is not None:
            self._write_spill(stored, self._spilled)
            self._spilled += stored.shape[0]
        else:
            self._chunks.append(stored)
            self._memory += stored.shape[0]

    def _spill_file(self, name: str) -> Path:
        assert self._spill is not None  # asked for only once the log spilled
        return self._spill / f"{name}.f64"

    def _open_spill(self) -> None:
        """Move the chunks in memory to one raw float64 file per channel (deleted with the log)."""
        self._spill = Path(tempfile.mkdtemp(prefix="sandbox-log-", dir=self._spill_dir))
        for name, _ in self._stored_fields:
            self._spill_file(name).touch()
        for chunk in self._chunks:
            self._write_spill(chunk, self._spilled)
            self._spilled += chunk.shape[0]
        self._chunks, self._memory = [], 0

    def _write_spill(self, stored: np.ndarray, at_row: int) -> None:
        """Write stored rows into every channel's file from row `at_row` on (in place, so rows
        written past the end by a read of the tail are overwritten by the next chunk)."""
        for name, _ in self._stored_fields:
            sl, shape = self.stored_layout.slices[name]
            with open(self._spill_file(name), "r+b") as f:
                f.seek(at_row * (sl.stop - sl.start) * 8)
                np.ascontiguousarray(stored[:, sl]).tofile(f)

    def close(self) -> None:
        if self._spill is not None:
            shutil.rmtree(self._spill, ignore_errors=True)
            self._spill = None

    def __del__(self):
        self.close()

    # ------------------------------------------------------------------ reading
    def _tail(self) -> np.ndarray:
        """The stored part of the rows not yet in a stored chunk, plus the newest row if it is off
        the grid (so a decimated log always ends with the run's last step)."""
        rows = self.table[: self.filled]
        tail = rows[self._on_grid(self.rows_written, self.filled)] if self.every > 1 else rows
        newest = None
        if self.filled and (self.rows_written + self.filled - 1) % self.every:
            newest = rows[-1:]
        elif not self.filled and self._newest is not None:
            newest = self._newest[None, :]
        if newest is not None:
            tail = np.concatenate([tail, newest], axis=0)
        return tail if self._take is None else tail[:, self._take]

    @property
    def size(self) -> int:
        """Rows a reader gets now (stored rows, the grid rows of the chunk being filled, the newest)."""
        return self._spilled + self._memory + self._tail().shape[0]

    @property
    def spilled_rows(self) -> int:
        """Stored rows in the spill files (0 while the log is held in memory)."""
        return self._spilled

    @property
    def chunk(self) -> int:
        return self.chunk_rows

    @property
    def capacity(self) -> int:
        """Rows held in memory: the chunk being filled and the stored chunks."""
        return self.chunk_rows + self._memory

    def _spilled_with_tail(self, tail: np.ndarray) -> int:
        """Write the tail past the spilled rows (without counting it) and return the rows to map."""
        self._write_spill(tail, self._spilled)
        return self._spilled + tail.shape[0]

    def _spilled_channel(self, name: str, rows: int) -> np.ndarray:
        sl, shape = self.stored_layout.slices[name]
        return np.memmap(self._spill_file(name), dtype=np.float64, mode="r", shape=(rows,) + shape)

    def channels(self) -> dict[str, np.ndarray]:
        """{name: (K, *shape)} for every stored channel (memory maps once the log has spilled)."""
        tail = self._tail()
        if self._spill is not None:
            rows = self._spilled_with_tail(tail)
            return {name: self._spilled_channel(name, rows) for name, _ in self._stored_fields}
        parts = list(self._chunks) + [tail]
        return self.stored_layout.unpack(np.concatenate(parts, axis=0) if len(parts) > 1 else parts[0].copy())

    def channel(self, name: str, last: int | None = None) -> np.ndarray:
        """One channel, optionally only its last `last` rows (the web app's plots)."""
        if name not in self.stored_layout.slices:
            raise KeyError(name)
        sl, shape = self.stored_layout.slices[name]
        whole_tail = self._tail()
        tail = whole_tail[:, sl]
        if last is not None and tail.shape[0] >= last:
            rows = tail[tail.shape[0] - last:]
        elif self._spill is not None:
            total = self._spilled_with_tail(whole_tail)
            mapped = self._spilled_channel(name, total)
            return np.array(mapped if last is None else mapped[max(total - last, 0):])
        else:
            pieces, need = [tail], None if last is None else last - tail.shape[0]
            for chunk in reversed(self._chunks):
                if need is not None and need <= 0:
                    break
                part = chunk[:, sl]
                if need is not None:
                    part = part[max(part.shape[0] - need, 0):]
                    need -= part.shape[0]
                pieces.append(part)
            rows = np.concatenate(pieces[::-1], axis=0)
        return rows.reshape((rows.shape[0],) + shape)

    def last(self, name: str) -> np.ndarray:
        """The newest row's value of any channel, stored or not (the run's latest step)."""
        if self.filled:
            row = self.table[self.filled - 1]
        elif self._newest is not None:
            row = self._newest
        elif self.rows_written:
            row = self.table[self.chunk_rows - 1]  # the stored chunk's last row is still in the table
        else:
            raise KeyError(f"{name}: the log has no rows yet")
        sl, shape = self.full_layout.slices[name]
        return row[sl].reshape(shape).copy()

    def __contains__(self, name: str) -> bool:
        return name in self.stored_layout.slices

    def write(self, path: Path, meta: dict) -> None:
        """log.npz of the stored channels: `write_log`, with a spilled log streamed from its files."""
        if self._spill is None:
            write_log(path, self.channels(), meta)
            return
        rows = self._spilled_with_tail(self._tail())
        sources = {name: (self._spill_file(name), (rows,) + shape) for name, shape in self._stored_fields}
        write_log(path, {}, meta, spilled=sources)


def write_log(path: Path, channels: dict[str, np.ndarray], meta: dict, spilled: dict | None = None) -> None:
    """NPZ (a zip of .npy files) readable with `np.load`; `meta` is stored as JSON in `meta.npy`.

    spilled: {name: (raw float64 file, shape)}, channels whose rows are read from their file in
    blocks of about 8 MB and streamed into their entry, so a long log is written without being
    loaded whole. The bytes are those `np.save` writes for the same array."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    sources = {**channels, **(spilled or {})}
    entries = {name: sources[name] for name in sorted(sources)}
    entries["meta"] = np.array(json.dumps({"log_format_version": LOG_FORMAT_VERSION, **meta}, sort_keys=True))
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, source in entries.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_FIXED_ZIP_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            if isinstance(source, tuple):
                _write_spilled(archive, info, *source)
                continue
            array = np.asarray(source)  # (ascontiguousarray would turn the 0-d meta string into 1-d)
            with archive.open(info, mode="w", force_zip64=array.nbytes > 2**31 - 2**20) as entry:
                np.lib.format.write_array(entry, array, allow_pickle=False)


def _write_spilled(archive: zipfile.ZipFile, info: zipfile.ZipInfo, file: Path, shape: tuple[int, ...]) -> None:
    """One .npy entry from a raw float64 file: np.save's header (format 1.0), then the rows."""
    per_row = int(np.prod(shape[1:], dtype=np.int64))
    nbytes = shape[0] * per_row * 8
    header = {"descr": np.lib.format.dtype_to_descr(np.dtype(np.float64)), "fortran_order": False, "shape": shape}
    block = max(_WRITE_BLOCK_BYTES // (8 * max(per_row, 1)), 1)
    with archive.open(info, mode="w", force_zip64=nbytes > 2**31 - 2**20) as entry, open(file, "rb") as f:
        np.lib.format.write_array_header_1_0(entry, header)
        for start in range(0, shape[0], block):
            count = min(block, shape[0] - start) * per_row
            entry.write(np.fromfile(f, dtype=np.float64, count=count).tobytes())


def read_log(path: Path) -> tuple[dict[str, np.ndarray], dict]:
    with np.load(Path(path), allow_pickle=False) as data:
        channels = {k: data[k] for k in data.files if k != "meta"}
        meta = json.loads(data["meta"].item()) if "meta" in data.files else {}
    return channels, meta
