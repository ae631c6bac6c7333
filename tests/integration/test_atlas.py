"""`sandbox atlas`: the hover atlas crosses the rotors' thrust limit where the URDF and the cable geometry
put it; a killed and resumed atlas, and one on a dask LocalCluster, give the uninterrupted cells.csv byte
for byte; bad atlas files are one line, exit 2, before any run."""

from __future__ import annotations

import contextlib
import csv
import io
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from sandbox.atlas import load_atlas, run_atlas
from sandbox.atlas.plot import boundary_segments, edges
from sandbox.atlas.spec import AxisInfo
from sandbox.cli import main
from sandbox.config.load import load_scenario
from sandbox.plant.urdf_params import read_quadrotor, resolve_urdf
from tests.support.paths import REPO

ATLAS_FILE = REPO / "atlases" / "hover_thrust_limit.yaml"
DURATION_S = 3.0  # every run above the limit in this grid diverges by 1.7 s
MASSES_KG = [3.0, 7.0, 9.3, 12.0]
ANGLES_DEG = [10.0, 35.0, 60.0]
RUNS = len(MASSES_KG) * len(ANGLES_DEG) * 2


def carryable_mass_kg(angle_deg: float) -> float:
    """The payload mass the rotors can hold at hover with the cables at angle_deg from the vertical.

    Each quadrotor carries its own weight, its rod's (the payload hangs from the rods, the quadrotors
    hold them) and the vertical share m0 g / n of the payload; the allocation's internal force adds
    the horizontal m0 g tan(angle) / n. The thrust is the magnitude of the sum:
        (g (m_q + m_rod) + m0 g / n)^2 + (m0 g tan(angle) / n)^2 = thrust_max^2, solved for m0."""
    s = load_scenario(REPO / "scenarios" / "hover.yaml")
    quad = read_quadrotor(resolve_urdf(s.quadrotors.urdf))
    g, n = s.plant.gravity_mps2, s.quadrotors.count
    b = g * (quad.mass + s.cables.rod_mass_kg)
    k = 1.0 + math.tan(math.radians(angle_deg)) ** 2
    share = (-b + math.sqrt(b * b - k * (b * b - quad.thrust_max ** 2))) / k  # m0 g / n
    return share * n / g


def _cells(path: Path) -> list[dict]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def thrust_atlas(tmp_path_factory):
    root = tmp_path_factory.mktemp("atlas")
    atlas = load_atlas(ATLAS_FILE)  # the grid the assertions below are written for
    assert [a.values for a in atlas.axes] == [MASSES_KG, ANGLES_DEG] and atlas.sweep.duration_s == DURATION_S
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["atlas", str(ATLAS_FILE), "--out", str(root / "a"), "--workers", "2"]) == 0
    return root, root / "a", printed.getvalue()


def test_hover_atlas_crosses_the_thrust_limit_where_urdf_and_cable_angle_put_it(thrust_atlas):
    _, out, printed = thrust_atlas
    rows = _cells(out / "cells.csv")
    assert len(rows) == RUNS
    above = below = 0
    for r in rows:
        mass, angle = float(r["payload.mass_kg"]), float(r["controller.allocation.cable_angle_deg"])
        limit = carryable_mass_kg(angle)
        if mass > limit:  # the rotors cannot hold it: the run must end early
            above += 1
            assert r["status"] in ("diverged", "stopped") and float(r["t_end_s"]) < DURATION_S, (r, limit)
            assert r["reason"], r
        elif mass <= 0.75 * limit:  # well inside: the whole run flies
            below += 1
            assert r["status"] == "completed" and float(r["t_end_s"]) == DURATION_S, (r, limit)
            assert float(r["pos_rms_m"]) < 0.2 and float(r["tension_min_N"]) > 0, r
    # 7 kg is well below the limit at 10 deg (9.8 kg) and above it at 60 deg (5.5 kg): the angle matters.
    assert carryable_mass_kg(60.0) < 7.0 <= 0.75 * carryable_mass_kg(10.0)
    assert above == 2 * 6 and below == 2 * 4
    # metrics only: no run keeps a log
    assert len(list(out.glob("runs/*/metrics.json"))) == RUNS and not list(out.glob("runs/*/log.npz"))
    assert (out / "atlas.png").stat().st_size > 10_000 and (out / "atlas.pdf").read_bytes().startswith(b"%PDF")
    assert f"= {RUNS} runs ({RUNS} run now, 0 already done)" in printed
    assert f"cost: {RUNS} runs x " in printed and "CPU-s per run" in printed and "CPU-h" in printed
    # the region printed per controller is the cells that completed (one seed)
    for name in ("baseline", "adaptive_neuro"):
        inside = sum(r["status"] == "completed" for r in rows if r["controller"] == name)
        assert f"{name}: {inside} of 12 cells" in printed


def test_resume_after_a_kill_mid_way_gives_the_same_cells(thrust_atlas):
    root, reference, _ = thrust_atlas
    out = root / "killed"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    cmd = [sys.executable, "-m", "sandbox.cli", "atlas", str(ATLAS_FILE), "--out", str(out), "--workers", "2"]
    # its own process group, so that the kill takes the pool's worker processes with it
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            results = out / "results.csv"
            if results.is_file() and len(results.read_text().splitlines()) - 1 >= 6:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the atlas finished before it could be killed"
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    finished = len(list(out.glob("runs/*/metrics.json")))
    assert 6 <= finished < RUNS and not (out / "cells.csv").exists()
    assert main(["atlas", str(ATLAS_FILE), "--out", str(out), "--workers", "2"]) == 2  # no --resume
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["atlas", str(ATLAS_FILE), "--out", str(out), "--workers", "2", "--resume"]) == 0
    assert f"{RUNS - finished} run now, {finished} already done" in printed.getvalue()
    assert (out / "cells.csv").read_bytes() == (reference / "cells.csv").read_bytes()


def test_dask_local_cluster_gives_the_same_cells(thrust_atlas):
    distributed = pytest.importorskip("dask.distributed")
    root, reference, _ = thrust_atlas
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cluster:
        done = run_atlas(load_atlas(ATLAS_FILE), root / "dask", scheduler=cluster.scheduler_address,
                         progress=False)
    assert done["ran"] == RUNS and done["workers"] is None and len(done["cpu_s"]) == RUNS
    assert (root / "dask" / "cells.csv").read_bytes() == (reference / "cells.csv").read_bytes()
    assert not list((root / "dask").glob("runs/*/log.npz"))


def test_region_boundary_is_the_cell_edges_between_inside_and_outside():
    inside = np.array([[True, True, True], [True, False, False]])  # [x index, y index]
    xe, ye = np.array([0.0, 1.0, 2.0]), np.array([0.0, 10.0, 20.0, 30.0])
    segs = sorted(tuple(map(tuple, s)) for s in boundary_segments(inside, xe, ye))
    # x = 1 between the two columns where they differ (y cells 1 and 2), y = 10 inside column 1
    assert segs == sorted([((1.0, 10.0), (1.0, 20.0)), ((1.0, 20.0), (1.0, 30.0)), ((1.0, 10.0), (2.0, 10.0))])
    centres, e = edges(AxisInfo("cables.length_m", [0.1, 1.0, 10.0], "log", ""))
    assert np.allclose(e, [10 ** -1.5, 10 ** -0.5, 10 ** 0.5, 10 ** 1.5]) and list(centres) == [0.1, 1.0, 10.0]


GOOD = "base: scenarios/hover.yaml\ncontrollers: [baseline]\nseeds: 1\n"
AXES = "axes:\n  - {field: payload.mass_kg, values: [1, 2]}\n  - {field: cables.length_m, values: [1]}\n"


@pytest.mark.parametrize("text, field", [
    (GOOD + AXES + "bogus: 1\n", "bogus: unknown field; allowed: base, axes"),
    (GOOD + "axes:\n  - {field: payload.mass_kg, values: [1, 2]}\n", "axes: expected array of length >= 2"),
    (GOOD + "axes:\n  - {field: payload.mass_kg, values: [1]}\n  - {field: cables.length_m, values: [1]}\n"
     "  - {field: seed, values: [1]}\n", "axes: expected array of length <= 2"),
    (GOOD.replace("[baseline]", "[baseline, pid]") + AXES,
     "controllers[1]: invalid enum value 'pid'; allowed: 'baseline', 'adaptive_neuro'"),
    (GOOD.replace("seeds: 1", "seeds: 0") + AXES, "seeds: expected int >= 1, got 0"),
    (GOOD + "axes:\n  - {field: payload.mass_kg, values: [1, 2], linspace: [1, 2, 3]}\n"
     "  - {field: cables.length_m, values: [1]}\n", "axes[0]: give exactly one of linspace, logspace, values"),
    (GOOD + "axes:\n  - {field: payload.mass_kg, values: [1]}\n  - {field: cables.length_m, logspace: [0, 1, 3]}\n",
     "axes[1].logspace: first and last must be > 0"),
    (GOOD + "axes:\n  - {field: payload.mass_kg, values: [1]}\n  - {field: seed, values: [0, 1]}\n",
     "axes[1].field: 'seed' is an atlas dimension of its own: give it as seeds"),
    (GOOD + "axes:\n  - {field: payload.mass_kg, values: [1]}\n  - {field: payload.mass_kg, values: [2]}\n",
     "axes[1].field: 'payload.mass_kg' is already axes[0]"),
    (GOOD + "axes:\n  - {field: payload.mass_kg, linspace: [-1, 2, 3]}\n  - {field: cables.length_m, values: [1]}\n",
     "payload.mass_kg: expected float > 0.0, got -1.0 (atlas run r0000"),
    (GOOD + "axes:\n  - {field: payload.bogus, values: [1]}\n  - {field: cables.length_m, values: [1]}\n",
     "payload.bogus: unknown field; allowed: urdf, mass_kg, inertia_kgm2"),
    (GOOD + AXES + "set: {payload.mass_kg: 3}\n", "axes[0].field: 'payload.mass_kg' is both an axis and fixed by set"),
    (GOOD.replace("hover.yaml", "nope.yaml") + AXES, "base: scenario file not found: scenarios/nope.yaml"),
    ("base: [\n", "not valid YAML"),
])
def test_bad_atlas_file_is_one_line_exit_2_before_any_run(tmp_path, capsys, text, field):
    (tmp_path / "a.yaml").write_text(text)
    assert main(["atlas", str(tmp_path / "a.yaml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and field in err, err
    assert not (tmp_path / "o").exists()


def test_bad_workers_flag_is_one_line_exit_2(tmp_path, capsys):
    (tmp_path / "a.yaml").write_text(GOOD + AXES)
    assert main(["atlas", str(tmp_path / "a.yaml"), "--out", str(tmp_path / "o"), "--workers", "0"]) == 2
    assert capsys.readouterr().err == "error: --workers: must be at least 1; got 0\n"


@pytest.mark.parametrize("path", sorted((REPO / "atlases").glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_atlases_are_valid(path):
    from sandbox.config.disturbance import DisturbanceConfig

    if "disturbances.scale" in path.read_text() and "scale" not in DisturbanceConfig.__struct_fields__:
        pytest.skip("disturbances.scale is not in the scenario schema on this branch yet")
    atlas = load_atlas(path)  # every run's scenario is validated
    cells = len(atlas.axes[0].values) * len(atlas.axes[1].values)
    assert len(atlas.sweep.runs) == cells * len(atlas.controllers) * len(atlas.seeds)
    if path.stem == "group_b_mass_disturbance":  # docs/results/robustness.md's atlas 1
        assert [a.field for a in atlas.axes] == ["payload.mass_kg", "disturbances.scale"]
        assert (atlas.axes[0].values[0], atlas.axes[0].values[-1], atlas.axes[1].values[-1]) == (0.5, 8.0, 1.5)
        assert cells == 120 and atlas.seeds == [0, 1, 2] and atlas.sweep.duration_s == 20
        assert atlas.controllers == ["baseline", "adaptive_neuro"]
