"""`sandbox serve --atlas DIR`: the maps of a robustness atlas in the web app, and every cell a
button that opens that scenario live, with the cell's field values, the atlas's fixed `set` and
duration, the chosen controller and seed.

DIR is what `sandbox atlas` wrote (sandbox/atlas/): atlas.json (base scenario, duration, `set`,
the two axes with their values, controllers, seeds), cells.csv (one row per cell x controller x
seed) and atlas.png (the maps). The page shows atlas.png and, under it, the grid of cells laid out
as on the maps: one row of buttons per value of the vertical axis (the highest on top), one button
per value of the horizontal axis, each marked with the chosen controller's result there (all
seeds completed, some, none). A click opens the cell; the panel then lists that cell's rows of
cells.csv, so the live run can be set against what the atlas recorded (same scenario and seed:
the same run, as `sandbox run` would fly it).
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sandbox.core.errors import ConfigError
from sandbox.sweep.spec import resolve_base
from web.controls import ORDER

IMAGE_WIDTH_PX = 1100  # atlas.png is drawn at 300 dpi; the page gets a smaller copy
MARKS = {"all": "●", "some": "◐", "none": "✕", "missing": "·"}


def check_atlas_dir(folder: str | Path) -> Path:
    folder = Path(folder)
    missing = [name for name in ("atlas.json", "cells.csv") if not (folder / name).is_file()]
    if missing:
        raise ConfigError("--atlas", f"no {' and no '.join(missing)} in {folder}; give a folder `sandbox atlas "
                          f"ATLAS.yaml --out DIR` wrote")
    return folder


@dataclass(frozen=True)
class Cell:
    """An atlas cell opened live: the atlas's base scenario with the cell's fields (and the atlas's
    fixed `set`), its seed, its controller and the atlas's duration."""

    label: str
    base: Path
    overrides: dict
    seed: int
    controller: str
    duration: float | None = None


def value_text(v) -> str:
    """An axis value as cells.csv writes it (sandbox/atlas/cells.py): repr of a float, str otherwise."""
    return repr(v) if isinstance(v, float) else str(v)


def _labels(values: list) -> list[str]:
    short = [f"{v:.4g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v) for v in values]
    return short if len(set(short)) == len(short) else [value_text(v) for v in values]


class AtlasView:
    def __init__(self, session, server, folder: str | Path):
        self.session = session
        self.folder = check_atlas_dir(folder)
        self.spec = json.loads((self.folder / "atlas.json").read_text())
        with (self.folder / "cells.csv").open(newline="") as f:
            self.rows = list(csv.DictReader(f))
        self.x, self.y = self.spec["axes"]
        self.base = resolve_base(self.spec["base"], self.folder, "atlas")
        self.x_labels, self.y_labels = _labels(self.x["values"]), _labels(self.y["values"])
        gui = server.gui
        with gui.add_folder(f"Atlas: {self.spec['name']}", order=ORDER["atlas"]):
            png = self.folder / "atlas.png"
            if png.is_file():
                gui.add_image(_read_png(png), label=None, format="png")
            gui.add_markdown(self._legend())
            self.controller = gui.add_dropdown("Controller", tuple(self.spec["controllers"]),
                                               initial_value=self.spec["controllers"][0])
            self.seed = gui.add_dropdown("Seed", tuple(str(s) for s in self.spec["seeds"]),
                                         initial_value=str(self.spec["seeds"][0]))
            self.grid = []  # one button group per vertical-axis value, highest first
            for j in reversed(range(len(self.y["values"]))):
                group = gui.add_button_group(f"{self._short(self.y)} = {self.y_labels[j]}", self._options(j))
                group.on_click(lambda event, j=j: self._clicked(j, event.target.value))
                self.grid.append((j, group))
            gui.add_markdown(f"columns: {self._short(self.x)} = {', '.join(self.x_labels)}")
            self.result = gui.add_markdown("")
        self.controller.on_update(lambda _e: self._refresh())

    @staticmethod
    def _short(axis: dict) -> str:
        return axis["field"].rsplit(".", 1)[-1]

    def _legend(self) -> str:
        d = self.spec.get("description") or ""
        return (f"{d}  \nbase `{Path(self.spec['base']).name}`, {self.spec.get('duration_s') or 'scenario'} s, "
                f"{len(self.spec['seeds'])} seed(s). A button is a cell: {MARKS['all']} every seed completed, "
                f"{MARKS['some']} some, {MARKS['none']} none. Click one to fly it live.")

    def outcome(self, i: int, j: int, controller: str) -> list[dict]:
        """cells.csv rows of cell (i, j) for a controller, one per seed."""
        xv, yv = value_text(self.x["values"][i]), value_text(self.y["values"][j])
        return [r for r in self.rows if r[self.x["field"]] == xv and r[self.y["field"]] == yv
                and r["controller"] == controller]

    def _mark(self, i: int, j: int, controller: str) -> str:
        rows = [r for r in self.outcome(i, j, controller) if r["status"] != "missing"]
        if not rows:
            return MARKS["missing"]
        done = sum(r["status"] == "completed" for r in rows)
        return MARKS["all"] if done == len(rows) else MARKS["none"] if done == 0 else MARKS["some"]

    def _options(self, j: int) -> tuple[str, ...]:
        c = self.controller.value if hasattr(self, "controller") else self.spec["controllers"][0]
        return tuple(f"{label} {self._mark(i, j, c)}" for i, label in enumerate(self.x_labels))

    def _refresh(self) -> None:
        for j, group in self.grid:
            group.options = self._options(j)

    def _clicked(self, j: int, option: str) -> None:
        options = self._options(j)
        if option in options:
            self.open(options.index(option), j)

    def cell(self, i: int, j: int, controller: str | None = None, seed: int | None = None):
        """The App's Cell for column i, row j (axis indices), with a controller and seed of the atlas."""
        controller = controller or self.controller.value
        seed = int(self.seed.value) if seed is None else int(seed)
        xv, yv = self.x["values"][i], self.y["values"][j]
        label = f"{self._short(self.x)} = {self.x_labels[i]}, {self._short(self.y)} = {self.y_labels[j]}, seed {seed}"
        overrides = {**self.spec.get("set", {}), self.x["field"]: xv, self.y["field"]: yv}
        for axis, value in ((self.x, xv), (self.y, yv)):  # fields tied to an axis take its value too
            overrides.update({other: value for other in axis.get("also", [])})
        return Cell(label, Path(self.base), overrides, seed, controller, self.spec.get("duration_s"))

    def open(self, i: int, j: int, controller: str | None = None, seed: int | None = None) -> None:
        """What a click does: the cell's scenario, live, and the atlas's rows for it beside it."""
        cell = self.cell(i, j, controller, seed)
        rows = self.outcome(i, j, cell.controller)
        lines = [f"seed {r['seed']}: **{r['status']}** at t = {r['t_end_s']} s, pos_rms {r['pos_rms_m'] or '-'} m"
                 + (f" ({r['reason']})" if r["reason"] else "") for r in rows]
        self.result.content = f"**opened {cell.label} [{cell.controller}]**; the atlas recorded:  \n" + "  \n".join(lines)
        self.session.open_cell(cell)


def _read_png(path: Path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as file:
        img = file.convert("RGB")
        if img.width > IMAGE_WIDTH_PX:
            img = img.resize((IMAGE_WIDTH_PX, round(img.height * IMAGE_WIDTH_PX / img.width)))
        return np.asarray(img)
