"""`sandbox sweep`: expansion, process-pool runs, results written run by run, resume, failures, dask."""

from __future__ import annotations

import csv
import shutil

import pytest

from sandbox.cli import main
from sandbox.core.errors import ConfigError
from sandbox.sweep import load_sweep, run_sweep
from sandbox.sweep.results import read_table
from sandbox.sweep.worker import run_one

TIMING = {"wall_s", "realtime_factor"}  # the only columns that differ between two runs of one sweep
GRID = {"name": "grid", "base": "scenarios/hover.yaml", "duration_s": 0.5, "axes": [
    {"field": "payload.mass_kg", "values": [1.0, 2.0]},
    {"field": "controller.name", "values": ["baseline", "adaptive_neuro"]},
    {"field": "seed", "range": [0, 2]}]}


def _table(path):
    return [{k: v for k, v in row.items() if k not in TIMING} for row in read_table(path)]


def _raising_run(task):
    """A run function for the process pool that fails on a 3 kg payload (imported by the spawned child)."""
    if task["overrides"].get("payload.mass_kg") == 3.0:
        raise RuntimeError("boom on purpose\nsecond line")
    return run_one(task)


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "grid"
    done = run_sweep(load_sweep(GRID), out, workers=2, progress=False)
    return out, done


def test_grid_sweep_writes_one_row_per_run(fresh):
    out, done = fresh
    assert done["total"] == done["ran"] == 8 and done["statuses"] == {"completed": 8}
    rows = read_table(out / "results.csv")
    assert [r["run_id"] for r in rows] == [f"r{k:04d}" for k in range(8)]
    combos = [(float(r["payload.mass_kg"]), r["controller.name"], int(r["seed"])) for r in rows]
    assert combos == [(m, c, s) for m in (1.0, 2.0) for c in ("baseline", "adaptive_neuro") for s in (0, 1)]
    assert all(r["status"] == "completed" and float(r["pos_rms_m"]) >= 0 for r in rows)
    assert all((out / "runs" / r["run_id"] / name).is_file() for r in rows for name in ("log.npz", "metrics.json"))
    assert (out / "summary.png").is_file() and (out / "manifest.json").is_file()
    # a heavier true payload than the model's 1 kg tracks worse
    assert float(rows[4]["pos_rms_m"]) > float(rows[0]["pos_rms_m"])


def test_resume_runs_only_the_missing_runs(fresh, tmp_path):
    src, _ = fresh
    out = tmp_path / "grid"
    shutil.copytree(src, out)
    shutil.rmtree(out / "runs" / "r0001")                      # a run folder lost
    (out / "runs" / "r0006" / "metrics.json").unlink()          # killed before metrics.json
    rows = read_table(out / "results.csv")                      # killed between metrics.json and its row
    with (out / "results.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, list(rows[0]))
        writer.writeheader()
        writer.writerows(r for r in rows if r["run_id"] != "r0005")
    kept = {rid: (out / "runs" / rid / "metrics.json").stat().st_mtime_ns
            for rid in ("r0000", "r0002", "r0003", "r0004", "r0007")}
    with pytest.raises(ConfigError, match="--resume"):
        run_sweep(load_sweep(GRID), out, progress=False)         # without --resume the folder is not reused
    done = run_sweep(load_sweep(GRID), out, workers=2, resume=True, progress=False)
    assert done["ran"] == 3 and done["skipped"] == 5
    assert {rid: (out / "runs" / rid / "metrics.json").stat().st_mtime_ns for rid in kept} == kept
    assert _table(out / "results.csv") == _table(src / "results.csv")
    again = run_sweep(load_sweep(GRID), out, resume=True, progress=False)
    assert again["ran"] == 0 and _table(out / "results.csv") == _table(src / "results.csv")


def test_failed_and_diverged_runs_are_recorded_and_the_sweep_goes_on(tmp_path):
    sweep = load_sweep({"base": "scenarios/hover.yaml", "duration_s": 0.5, "axes": [
        {"field": "payload.mass_kg", "values": [1.0, 3.0]},
        {"field": "divergence.max_position_error_m", "values": [2.0, 0.0001]}]})
    done = run_sweep(sweep, tmp_path / "s", workers=2, run_fn=_raising_run, progress=False)
    rows = read_table(tmp_path / "s" / "results.csv")
    assert [r["status"] for r in rows] == ["completed", "diverged", "error", "error"]
    assert done["statuses"] == {"completed": 1, "diverged": 1, "error": 2}
    assert "exceeds divergence.max_position_error_m" in rows[1]["reason"]
    assert rows[2]["reason"] == "RuntimeError: boom on purpose second line"


def test_cli_sweep_exit_0_with_diverged_runs(tmp_path, capsys):
    (tmp_path / "s.yaml").write_text(
        "base: scenarios/hover.yaml\nduration_s: 0.3\naxes:\n"
        "  - {field: divergence.max_position_error_m, values: [2.0, 0.0001]}\n")
    assert main(["sweep", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "o"), "--workers", "2"]) == 0
    assert "1 completed, 1 diverged" in capsys.readouterr().out
    assert [r["status"] for r in read_table(tmp_path / "o" / "results.csv")] == ["completed", "diverged"]


@pytest.mark.parametrize("text, field", [
    ("base: scenarios/hover.yaml\naxes: [{field: seed, values: [0]}]\nbogus: 1\n", "bogus: unknown field"),
    ("base: scenarios/hover.yaml\naxes: [{field: seed, values: 3}]\n", "axes[0].values: expected array"),
    ("base: scenarios/hover.yaml\naxes: [{field: seed, values: [0], range: [0, 2]}]\n", "axes[0]: give exactly one"),
    ("base: scenarios/hover.yaml\naxes: [{field: seed, uniform: [0, 1]}]\n", "axes[0].samples"),
    ("base: scenarios/nope.yaml\naxes: [{field: seed, values: [0]}]\n", "base: scenario file not found"),
    ("base: scenarios/hover.yaml\naxes: [{field: payload.mass_kg, values: [1, -1]}]\n", "payload.mass_kg: expected"),
    ("base: scenarios/hover.yaml\naxes: [{field: payload.bogus, values: [1]}]\n", "payload.bogus: unknown field"),
    ("base: scenarios/hover.yaml\naxes: [{field: controller.name, values: [baseline, pid]}]\n", "controller.name"),
])
def test_bad_sweep_file_is_one_line_exit_2_before_any_run(tmp_path, capsys, text, field):
    (tmp_path / "s.yaml").write_text(text)
    assert main(["sweep", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and field in err, err
    assert not (tmp_path / "o").exists()


def test_dask_local_cluster_gives_the_local_table(fresh, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    src, _ = fresh
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cluster:
        done = run_sweep(load_sweep(GRID), tmp_path / "d", scheduler=cluster.scheduler_address, progress=False)
    assert done["ran"] == 8
    assert _table(tmp_path / "d" / "results.csv") == _table(src / "results.csv")


def test_set_fixes_a_field_of_every_run_and_resume_refuses_changed_settings(tmp_path):
    spec = {"base": "scenarios/hover.yaml", "duration_s": 0.3, "set": {"divergence.max_position_error_m": 0.0001},
            "axes": [{"field": "payload.mass_kg", "values": [1.0, 2.0]}]}
    done = run_sweep(load_sweep(spec), tmp_path / "s", workers=2, progress=False, plot=False)
    rows = read_table(tmp_path / "s" / "results.csv")
    assert done["statuses"] == {"diverged": 2} and "divergence.max_position_error_m" not in rows[0]
    assert all("exceeds divergence.max_position_error_m = 0.0001 m" in r["reason"] for r in rows)
    for changed, word in (({**spec, "duration_s": 0.4}, "duration_s"),
                          ({**spec, "set": {"divergence.max_position_error_m": 1.0}}, "set")):
        with pytest.raises(ConfigError, match=f"--resume: the sweep's {word} differ"):
            run_sweep(load_sweep(changed), tmp_path / "s", resume=True, progress=False)
    with pytest.raises(ConfigError, match="both swept and fixed by set"):
        load_sweep({**spec, "set": {"payload.mass_kg": 3.0}})


def test_also_moves_more_fields_with_an_axis(tmp_path):
    """`also` gives other fields the axis's value in every run: here a rotor's spin-down time constant
    follows its spin-up one, so each run's scenario has the one motor lag both ways. A field tied
    twice, or tied and swept or fixed, is refused."""
    spec = {"base": "scenarios/hover.yaml", "duration_s": 0.2, "set": {"actuation.model": "rotors"},
            "axes": [{"field": "actuation.rotors.time_constant_up_s", "values": [0.01, 0.04],
                      "also": ["actuation.rotors.time_constant_down_s"]}]}
    sweep = load_sweep(spec)
    got = [sweep.overrides(run) for run in sweep.runs]
    assert [(o["actuation.rotors.time_constant_up_s"], o["actuation.rotors.time_constant_down_s"]) for o in got] \
        == [(0.01, 0.01), (0.04, 0.04)]
    from sandbox.config.load import load_scenario

    rotors = load_scenario(spec["base"], got[1]).actuation.rotors
    assert rotors.time_constant_up_s == rotors.time_constant_down_s == 0.04
    assert sweep.manifest()["tied"] == {"actuation.rotors.time_constant_down_s": "actuation.rotors.time_constant_up_s"}
    for bad in ("actuation.rotors.time_constant_up_s", "actuation.model"):  # an axis itself, a fixed field
        axes = [{**spec["axes"][0], "also": [bad]}]
        with pytest.raises(ConfigError, match="already swept, tied or fixed by set"):
            load_sweep({**spec, "axes": axes})
