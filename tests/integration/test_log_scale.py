"""Logs at scale: decimation and channel selection (scenario `log:`), metrics that see every step
whatever the log keeps, spilling to per-channel files, and sweeps that keep a decimated log."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from sandbox.api import make_runner, simulate
from sandbox.run.log import read_log
from sandbox.run.metrics import MetricsAccumulator, compute_metrics, slack_metrics
from sandbox.sweep import load_sweep, run_sweep

CIRCLE = "scenarios/circle.yaml"


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("full")
    result, runner = simulate(CIRCLE, duration=5.0, out=out)
    return out, result, read_log(out / "log.npz")[0]


def _same_figures(a: dict, b: dict, rel: float = 1e-12) -> None:
    """Equal figures; RMS sums taken in pieces may differ in the last bits (1e-12 relative)."""
    assert a.keys() == b.keys()
    for name in a:
        if isinstance(a[name], float):
            assert b[name] == pytest.approx(a[name], rel=rel, abs=1e-300), name
        else:
            assert a[name] == b[name], name


def test_decimated_log_keeps_every_kth_row_and_the_last_and_its_metrics_see_every_step(full_run, tmp_path):
    out_full, full_result, full = full_run
    result, runner = simulate(CIRCLE, duration=5.0, out=tmp_path,
                              overrides={"log.rate_hz": 50, "log.channels": ["x0", "tension", "R"]})
    channels, meta = read_log(tmp_path / "log.npz")
    assert sorted(channels) == ["R", "t", "tension", "x0"]  # "t" is always kept
    assert meta["log_rate_hz"] == 50.0
    # 2500 control steps at 500 Hz: rows 0, 10, ..., 2490 and the last step, 2499.
    np.testing.assert_array_equal(channels["t"][:-1], full["t"][::10])
    assert channels["t"][-1] == full["t"][-1]
    np.testing.assert_array_equal(channels["x0"][:-1], full["x0"][::10])
    np.testing.assert_array_equal(channels["tension"][-1], full["tension"][-1])
    # The metrics are the full-rate ones, not the decimated log's: compare with both.
    _same_figures(full_result.metrics, result.metrics)
    assert compute_metrics(full)["tension_min_N"] == result.metrics["tension_min_N"]
    decimated_min = float(channels["tension"].min())
    assert decimated_min >= result.metrics["tension_min_N"]


def test_metrics_in_pieces_equal_one_pass_across_slack_boundaries():
    """Cut a constructed log at every row: the slack events that straddle a cut still count."""
    rng = np.random.default_rng(3)
    k, n = 40, 3
    taut = (rng.random((k, n)) > 0.3).astype(float)
    broken = np.zeros((k, n))
    broken[25:, 2] = 1.0
    R = np.tile(np.eye(3), (k, n, 1, 1))
    channels = {"t": np.arange(k) * 0.002, "x0": rng.normal(size=(k, 3)), "x0_ref": np.zeros((k, 3)),
                "R0": np.tile(np.eye(3), (k, 1, 1)), "R0_ref": np.tile(np.eye(3), (k, 1, 1)),
                "tension": rng.normal(5, 2, (k, n)), "stretch": rng.normal(0, 1e-3, (k, n)),
                "thrust": rng.normal(10, 1, (k, n)), "R": R, "taut": taut, "broken": broken,
                "m_bar": rng.normal(1, 0.1, (k, 3)), "J_bar": rng.normal(1, 0.1, (k, 3))}
    whole = compute_metrics(channels)
    assert whole["slack_events"] == slack_metrics(channels)["slack_events"] > 0
    for cuts in ([1], [7, 8, 30], list(range(1, k))):
        acc = MetricsAccumulator()
        for a, b in zip([0, *cuts], [*cuts, k]):
            acc.add({name: v[a:b] for name, v in channels.items()})
        _same_figures(whole, acc.result())


def test_a_spilled_log_writes_the_same_bytes_as_one_held_in_memory(full_run, tmp_path):
    out_full, _, _ = full_run
    runner = make_runner(CIRCLE, duration=5.0)
    runner.log.memory_rows = 1100  # spill after the second chunk of 1024 rows
    runner.run()
    runner.a.plant.close()
    assert runner.log.spilled_rows == 2048
    runner.save(tmp_path)
    digest = lambda p: hashlib.sha256(p.read_bytes()).hexdigest()  # noqa: E731
    assert digest(tmp_path / "log.npz") == digest(out_full / "log.npz")
    assert runner.log.channel("x0", last=3).shape == (3, 3)
    runner.log.close()


def test_a_sweep_keeps_a_decimated_log_by_default_and_the_full_one_on_request(tmp_path):
    base = {"name": "s", "base": "scenarios/hover.yaml", "duration_s": 1.0,
            "axes": [{"field": "seed", "values": [0]}]}
    run_sweep(load_sweep(base), tmp_path / "d", workers=1, progress=False, plot=False)
    run_sweep(load_sweep({**base, "log": "full"}), tmp_path / "f", workers=1, progress=False, plot=False)
    decimated = read_log(tmp_path / "d" / "runs" / "r0000" / "log.npz")[0]
    full = read_log(tmp_path / "f" / "runs" / "r0000" / "log.npz")[0]
    assert len(full["t"]) == 500 and len(decimated["t"]) == 11  # 10 Hz over 1 s, and the last step
    np.testing.assert_array_equal(decimated["x0"][:-1], full["x0"][::50])
