"""`sandbox compare` and `sandbox bench` as a user runs them: exit codes, files written, JSON keys.

Subprocesses from a temporary folder, short runs (0.2 s of hover; bench --duration 0.3).
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from tests.support.paths import REPO

PNG = b"\x89PNG\r\n\x1a\n"
FIGURES = ("tracking.png", "mass_phi_x.png", "inertia_phi_R.png")


def sandbox(tmp_path: Path, *argv: str, timeout: float = 300) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.run([sys.executable, "-m", "sandbox.cli", *argv], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=timeout)


def table_row(report: str, label: str) -> list[str]:
    """The cells after the label of the report's table row `| label | a | b |` ("" for the header)."""
    line = next(ln for ln in report.splitlines() if ln.startswith(f"| {label} |" if label else "| | "))
    return [cell.strip() for cell in line.strip("|").split("|")[1:]]


def test_compare_writes_a_run_per_controller_the_report_and_the_figures(tmp_path):
    result = sandbox(tmp_path, "compare", "hover.yaml", "--out", "cmp", "--set", "duration_s=0.2")
    assert result.returncode == 0, result.stderr
    out = tmp_path / "cmp"
    assert result.stdout.splitlines()[-1] == f"report: {Path('cmp') / 'report.md'}"
    metrics = {}
    for name in ("baseline", "adaptive_neuro"):  # DIR/<controller>/ as `sandbox run` writes it
        assert (out / name / "log.npz").is_file()
        metrics[name] = m = json.loads((out / name / "metrics.json").read_text())
        assert (m["controller"], m["scenario"], m["status"]) == (name, "hover", "completed")
        assert m["t_end"] == pytest.approx(0.2)
        with np.load(out / name / "log.npz") as log:
            assert log["t"].shape == (100,)  # a row per control step: 0.2 s at 500 Hz
    report = (out / "report.md").read_text()
    assert table_row(report, "")[:2] == ["baseline", "adaptive_neuro"]
    assert table_row(report, "status") == ["completed", "completed"]
    # The ratios are those of the two metrics.json files, as printed (3 decimals).
    for key, column in (("pos_rms_m", 0), ("att_rms_deg", 1)):
        expected = metrics["adaptive_neuro"][key] / metrics["baseline"][key]
        assert float(table_row(report, "adaptive_neuro")[column]) == pytest.approx(expected, abs=5e-4)
    for figure in FIGURES:
        data = (out / figure).read_bytes()
        assert data.startswith(PNG) and len(data) > 20_000, figure  # a drawn figure, not an empty canvas
    printed = {line.split()[0]: line.split()[1] for line in result.stdout.splitlines()[:2]}
    assert printed == {"baseline": "completed", "adaptive_neuro": "completed"}


def test_compare_of_one_controller_writes_only_its_folder(tmp_path):
    result = sandbox(tmp_path, "compare", "hover.yaml", "--controllers", "adaptive_neuro", "--out", "cmp",
                     "--set", "duration_s=0.1")
    assert result.returncode == 0, result.stderr
    out = tmp_path / "cmp"
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["adaptive_neuro"]
    report = (out / "report.md").read_text()
    assert table_row(report, "status") == ["completed"] and "Ratios to" not in report


BENCH_KEYS = ("physics_us_per_control_step", "readout_us_per_control_step", "controller_us_per_control_step",
              "logging_us_per_control_step")


def test_bench_prints_and_writes_the_real_time_factors_and_the_split(tmp_path):
    result = sandbox(tmp_path, "bench", "--duration", "0.3", "--json", "bench.json")
    assert result.returncode == 0, result.stderr
    figures = json.loads((tmp_path / "bench.json").read_text())
    for key in ("closed_loop_rtf", "physics_rtf", *BENCH_KEYS):
        value = figures[key]
        assert isinstance(value, float) and math.isfinite(value) and value > 0.0, (key, value)
    assert figures["ratio"] == pytest.approx(figures["closed_loop_rtf"] / figures["physics_rtf"], rel=1e-12)
    # The printed ratio is the file's.
    printed = re.search(r"^\s*ratio\s+([\d.]+)", result.stdout, re.MULTILINE)
    assert printed and float(printed.group(1)) == pytest.approx(figures["ratio"], abs=0.005), result.stdout
