"""DIR/results.csv: one row per finished run, appended and flushed run by run.

Columns: run_id, the swept fields, status, reason, then every scalar of metrics.json (lists as JSON).
A row whose keys the header lacks makes the file be rewritten with the wider header (atomically)."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

SKIP = {"status", "reason", "final_estimates", "controller", "scenario", "seed"}


def make_row(run_id: str, values: dict, summary: dict) -> dict:
    row = {"run_id": run_id, **{k: _cell(v) for k, v in values.items()},
           "status": summary.get("status", "error"), "reason": summary.get("reason", "")}
    for key, value in summary.items():
        if key not in SKIP and key not in row:
            row[key] = _cell(value)
    return row


def _cell(value):
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return "" if value is None else value


class ResultsTable:
    def __init__(self, path: Path, fields: list[str]):
        self.path = Path(path)
        self.header = ["run_id", *fields, "status", "reason"]
        self.rows: list[dict] = []

    def _extend_header(self, row: dict) -> bool:
        new = [k for k in row if k not in self.header]
        self.header += new
        return bool(new)

    def append(self, row: dict) -> None:
        self.rows.append(row)
        if self._extend_header(row) or not self.path.exists():
            self.rewrite()
            return
        with self.path.open("a", newline="") as f:
            csv.DictWriter(f, self.header, restval="").writerow(row)
            f.flush()
            os.fsync(f.fileno())

    def rewrite(self, order: list[str] | None = None) -> None:
        if order is not None:
            rank = {rid: i for i, rid in enumerate(order)}
            self.rows.sort(key=lambda r: rank.get(r["run_id"], len(rank)))
        for row in self.rows:
            self._extend_header(row)
        tmp = self.path.with_suffix(".csv.tmp")
        with tmp.open("w", newline="") as f:
            writer = csv.DictWriter(f, self.header, restval="")
            writer.writeheader()
            writer.writerows(self.rows)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)


def read_run_ids(path: Path) -> set[str]:
    if not Path(path).is_file():
        return set()
    with Path(path).open(newline="") as f:
        return {row["run_id"] for row in csv.DictReader(f) if row.get("run_id")}


def read_table(path: Path) -> list[dict]:
    with Path(path).open(newline="") as f:
        return list(csv.DictReader(f))
