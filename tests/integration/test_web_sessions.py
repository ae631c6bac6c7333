"""What a web session leaves behind and what can be done with it: a saved session replays headless
bit for bit (`sandbox run --replay-events`), two controllers side by side are their solo runs, the
realistic stages' sliders are events too and show in the scene, an atlas cell opens its scenario
live, and a saved log plays back in the replay app. Runs of a few hundred control steps."""

import json

import numpy as np
import pytest

from sandbox.api import make_runner
from sandbox.cli import main
from sandbox.run.log import read_log
from sandbox.run.replay import replay_events
from sandbox.run.runner import ExitStatus
from tests.support.paths import REPO
from web.app import App
from web.session import Session

GROUP_B = REPO / "scenarios" / "paper_group_b_cable.yaml"
HOVER = REPO / "scenarios" / "hover.yaml"
# Rotors, drag and a mean wind with Dryden turbulence (carried at an explicit speed), motion capture.
REALISTIC = {"actuation.model": "rotors", "aerodynamics.enabled": True, "aerodynamics.rotor_drag.enabled": False,
             "wind.mean_mps": [0.5, 0.0, 0.0], "wind.turbulence.wind_speed_20ft_mps": 0.5,
             "wind.turbulence.advection_speed_mps": 0.5, "sensing.model": "mocap_gyro"}


def _channels_equal(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for name in a:
        assert a[name].tobytes() == b[name].tobytes(), name


def test_a_saved_session_with_three_slider_moves_replays_headless_bit_for_bit(tmp_path, capsys):
    """The session alone (no server): the commands three slider moves send (tests/integration/test_web_app.py
    checks that the sliders send them), at three steps, saved and replayed."""
    session = Session(GROUP_B, "adaptive_neuro", runs_dir=tmp_path / "runs")
    try:
        session.advance(100)
        session.set_payload_mass(6.0)
        session.advance(120)
        session.set_tunable("gamma_x_scale", 10.0)  # the log slider at 1: x10
        session.advance(90)
        session.set_disturbance(amplitude=2.0)
        session.advance(90)
        fut = session.save_run(tmp_path / "session")
        session.apply_pending()
        saved = fut.result(timeout=5)
    finally:
        session.close()
    channels, meta = read_log(saved / "log.npz")
    moves = [(e["step"], e["kind"], e["name"], e["value"]) for e in meta["events"] if e["kind"] != "speed"]
    assert moves == [(100, "payload_mass", "", 6.0), (220, "tunable", "gamma_x_scale", 10.0)] + [
        (310, "disturbance", ch, 2.0) for ch in ("payload_force", "payload_moment", "quad_force", "quad_moment")]
    # The scenario as it was built, not as the sliders left it; the tunables are logged as channels.
    assert meta["scenario"]["payload"]["mass_kg"] == 5.0 and meta["seed"] == meta["scenario"]["seed"]
    assert channels["tune_gamma_x_scale"][219] == 1.0 and channels["tune_gamma_x_scale"][220] == pytest.approx(10.0)
    metrics = json.loads((saved / "metrics.json").read_text())
    assert metrics["status"] == "interactive" and metrics["t_end"] == pytest.approx(0.8)
    assert metrics["wall_s"] > 0 and metrics["realtime_factor"] == pytest.approx(metrics["t_end"] / metrics["wall_s"])
    replay = replay_events(saved)
    assert replay.identical, replay.differences
    assert replay.saved_rows == 400 and replay.events == len(meta["events"])
    assert replay.runner.events == meta["events"]
    # The command line says the same, and writes the replayed run.
    assert main(["run", "--replay-events", str(saved), "--out", str(tmp_path / "again")]) == 0
    assert "are reproduced exactly" in capsys.readouterr().out
    _channels_equal(read_log(tmp_path / "again" / "log.npz")[0], channels)


def test_the_replay_compares_the_window_a_web_log_keeps(tmp_path):
    """The web log keeps only its newest rows: the replay keeps the same window and must match it."""
    r = make_runner(GROUP_B, "baseline", duration=3600, log_keep_s=0.5)
    for k in range(700):
        if k in (100, 300, 500):
            r.apply_event("payload_mass", "", 5.0 + k / 500)
        r.step()
    r.save(tmp_path / "saved", status=ExitStatus.INTERACTIVE, extra_meta={"log_keep_s": 0.5})
    r.close()
    saved, meta = read_log(tmp_path / "saved" / "log.npz")
    assert meta["log_start_s"] > 0.5 and saved["t"][0] == meta["log_start_s"]  # rows were let go
    replay = replay_events(tmp_path / "saved")
    assert replay.identical and replay.saved_rows == len(saved["t"])
    # A changed event is caught: the replay must differ from the saved rows.
    meta["events"][-1]["value"] += 1e-9
    from sandbox.run.log import write_log

    write_log(tmp_path / "edited" / "log.npz", saved, meta)
    edited = replay_events(tmp_path / "edited")
    assert not edited.identical and any("payload_mass_true" in d for d in edited.differences)
    assert main(["run", "--replay-events", str(tmp_path / "edited"), "--out", str(tmp_path / "o")]) == 1


def test_side_by_side_runs_are_their_solo_runs_on_the_same_seed(tmp_path):
    """Two controllers stepped together, every slider acting on both: each saved log equals the
    solo run of its controller with the same events at the same steps."""
    app = App(GROUP_B, "baseline", port=0, runs_dir=tmp_path / "runs", compare="adaptive_neuro")
    try:
        assert [r.scenario.controller.name for r in app.lanes] == ["baseline", "adaptive_neuro"]
        assert app.lanes[0].scenario.seed == app.lanes[1].scenario.seed
        app.advance(150)
        app.controls.mass.value = 7.0
        app.set_tunable("eta_m", 0.05)  # the adaptive one's only: the baseline has no use for it
        app.advance(150)
        assert app.side_scene is not None and app.side_scene.is_ghost
        app.render(with_path=True, plots=True)  # what the simulation thread draws each frame
        assert np.allclose(app.scene.payload.position, app.lanes[0].last_state[:3])
        assert np.allclose(app.side_scene.payload.position, app.lanes[1].last_state[:3])
        fut = app.save_run(tmp_path / "pair")
        app.apply_pending()
        out = fut.result(timeout=5)
        events = {r.scenario.controller.name: list(r.events) for r in app.lanes}
    finally:
        app.stop()
    assert [e["kind"] for e in events["baseline"]] == ["speed", "payload_mass"]
    assert [e["kind"] for e in events["adaptive_neuro"]] == ["speed", "payload_mass", "tunable"]
    for name in ("baseline", "adaptive_neuro"):
        solo = make_runner(GROUP_B, name, duration=3600, log_keep_s=120.0)
        solo.schedule_events(events[name])
        for _ in range(300):
            assert solo.step()
        solo.close()
        _channels_equal(read_log(out / name / "log.npz")[0], solo.log.channels())
        assert replay_events(out / name).identical
    # `sandbox plot` of the pair: each run's figures and the comparison's, the live changes marked
    assert main(["plot", str(out)]) == 0
    assert all((out / f"{stem}.png").is_file() for stem in ("tracking", "mass_phi_x", "inertia_phi_R"))
    assert (out / "baseline" / "position.png").is_file() and (out / "adaptive_neuro" / "errors.png").is_file()
    from sandbox.report.compare import make_figures

    tracking = make_figures({n: read_log(out / n / "log.npz") for n in events})["tracking"]
    marks = sorted((round(float(line.get_xdata()[0]), 6), line.get_color()) for line in tracking.axes[0].get_lines()
                   if list(line.get_ydata()) == [0, 1])
    t_change = 150 * app.lanes[0].control_dt
    assert marks == [(t_change, "tab:blue"), (t_change, "tab:red")]  # the runs' events differ: each in its colour


def test_realistic_sliders_are_events_and_the_scene_shows_wind_and_rotor_limits(tmp_path):
    app = App(HOVER, port=0, runs_dir=tmp_path / "runs", overrides=REALISTIC)
    try:
        assert {"noise_scale", "wind_speed", "turbulence", "motor_tau"} <= set(app.knobs)
        app.advance(20)
        w = app.controls.knob_widgets
        w["wind_speed"].slider.value = 2.0
        w["turbulence"].slider.value = 1.0
        w["noise_scale"].slider.value = 2.0
        w["motor_tau"].box.value = "0.03"
        w["motor_tau"].form.submit()
        app.advance(40)
        a = app.runner.a
        assert a.aerodynamics.wind_field.mean_speed == 2.0 and a.aerodynamics.wind_field.w20 == 1.0
        assert a.sensors.noise_scale == 2.0 and a.actuator.time_constant_up == a.actuator.time_constant_down == 0.03
        # The scene's wind arrows: from each body along its wind, 0.1 m per m/s.
        from web.scene import WIND_M_PER_MPS, rotor_colours

        app.render(with_path=False, plots=True)
        log = app.runner.log
        wind, x, x0 = log.last("wind_velocity"), log.last("x"), log.last("x0")
        arrows = np.asarray(app.scene.wind.points)
        assert app.scene.wind.visible and arrows.shape == (4, 2, 3)
        np.testing.assert_allclose(arrows[:, 0], np.vstack([x, x0]), atol=1e-6)
        np.testing.assert_allclose(arrows[:, 1] - arrows[:, 0], WIND_M_PER_MPS * wind, atol=1e-6)
        assert abs(wind[-1, 0] - 2.0) < 0.5  # the payload's wind: the mean plus weak turbulence
        limit = log.last("rotor_at_limit")
        shown = [list(map(tuple, [r.color for r in rotors])) for rotors in app.scene.rotors]
        assert shown == [rotor_colours(limit[i], True) for i in range(3)]
        reduced = log.last("mixer_reduced")
        app.session.publish()
        want = ", ".join(f"q{i} " + "+".join(p for p, on in zip(("thrust", "tilt", "yaw"), row) if on)
                         for i, row in enumerate(reduced) if row.any())
        assert app.state.mixer == want
        print("rotors at a limit:", limit.tolist(), "mixer:", app.state.mixer)
        fut = app.save_run(tmp_path / "real")
        app.apply_pending()
        saved = fut.result(timeout=5)
    finally:
        app.stop()
    kinds = [e["kind"] for e in read_log(saved / "log.npz")[1]["events"]]
    assert kinds == ["speed", "wind_speed", "turbulence", "noise_scale", "motor_tau"]
    assert replay_events(saved).identical


def test_rotor_colours_flag_the_rotors_at_a_limit():
    from web.scene import ROTOR_RGB, rotor_colours

    assert rotor_colours([1, 0, -1, 0], True) == [ROTOR_RGB["top"], ROTOR_RGB["front"], ROTOR_RGB["bottom"],
                                                  ROTOR_RGB["back"]]


@pytest.fixture(scope="module")
def atlas_dir(tmp_path_factory):
    """A 2 x 1 atlas of hover, 0.4 s: a light and a heavy payload (beyond the thrust limit); the
    second axis also sets a field of its own (`also`), which the opened cell must carry."""
    from sandbox.atlas import load_atlas, run_atlas

    root = tmp_path_factory.mktemp("atlas")
    spec = root / "atlas.yaml"
    spec.write_text(f"name: web_cells\nbase: {HOVER}\nduration_s: 0.4\n"
                    "set: {divergence.max_position_error_m: 0.05}\n"
                    "axes:\n  - {field: payload.mass_kg, values: [1.0, 14.0]}\n"
                    "  - {field: controller.allocation.cable_angle_deg, values: [30.0],\n"
                    "     also: [divergence.max_attitude_error_deg]}\n"
                    "controllers: [baseline]\nseeds: [3]\n")
    run_atlas(load_atlas(spec), root / "out", workers=2, progress=False)
    return root / "out"


def test_an_atlas_cell_opens_its_scenario_live_and_flies_the_run_the_atlas_recorded(tmp_path, atlas_dir):
    app = App(HOVER, port=0, runs_dir=tmp_path / "runs", atlas=atlas_dir)
    try:
        view = app.atlas
        assert [label for _, g in view.grid for label in g.options][0].startswith("1 ")
        for i in (0, 1):
            view.open(i, 0)  # what a click on the cell's button does
            app.advance(0)
            s = app.runner.scenario
            assert s.payload.mass_kg == [1.0, 14.0][i] and s.seed == 3 and s.controller.name == "baseline"
            assert s.divergence.max_position_error_m == 0.05 and app.runner.duration == 0.4
            assert s.divergence.max_attitude_error_deg == 30.0  # tied to the second axis by `also`
            assert app.state.cell.startswith(f"mass_kg = {[1, 14][i]}")
            while app.advance(100):
                pass
            row = view.outcome(i, 0, "baseline")[0]
            assert app.state.status == row["status"] and f"{app.runner.t:.3f}" == row["t_end_s"]
            assert f"opened {app.state.cell}" in view.result.content
        assert app.state.runs[0][1] == "diverged"  # 14 kg is beyond what three rotors lift
        app.reset()  # the cell again, from its start
        app.advance(1)
        assert app.runner.scenario.payload.mass_kg == 14.0 and app.state.t == app.runner.control_dt
        app.set_scenario("hover")  # a scenario from the menu leaves the cell
        app.advance(1)
        assert app.state.cell is None and app.runner.scenario.payload.mass_kg == 1.0
    finally:
        app.stop()


def test_replay_app_draws_each_log_at_the_scrubbed_time(tmp_path):
    from web.replay import ReplayApp

    for name in ("baseline", "adaptive_neuro"):
        r = make_runner(HOVER, name, duration=0.5, overrides={"payload.mass_kg": 2.0})
        r.run()
        r.close()
        r.save(tmp_path / "cmp" / name)
    app = ReplayApp(tmp_path / "cmp", port=0)
    try:
        assert [r.label for r in app.selected] == ["adaptive_neuro", "baseline"]  # both: the second ghosted
        for t in (0.1, 0.3337, 0.499):
            rows = app.draw(t)
            for rec, row, scene in zip(app.selected, rows, (app.scene, app.side_scene)):
                assert rec.t[row] <= t < rec.t[row] + rec.control_dt + 1e-12
                assert np.allclose(scene.payload.position, rec.channels["x0"][row], atol=0)
                assert np.allclose(scene.quads[1].position, rec.channels["x"][row, 1], atol=0)
        app.select("baseline", None)
        app._configure()
        assert len(app.selected) == 1 and not app.side_scene.payload.visible
    finally:
        app.stop()


@pytest.mark.parametrize("argv, line", [
    (["serve", "--port", "0", "--replay", "{tmp}/none"], "error: --replay: no log.npz in {tmp}/none nor in its subfolders"),
    (["serve", "--port", "0", "--replay", "{tmp}", "--controller", "baseline"],
     "error: --replay: plays a saved log as it was; drop --controller"),
    (["serve", "--port", "0", "--atlas", "{tmp}"], "error: --atlas: no atlas.json and no cells.csv in {tmp}"),
    (["serve", "--port", "0", "--compare", "pid"], "error: --compare: unknown controller 'pid'; allowed: baseline, "
                                                   "adaptive_neuro, team_pd"),
    (["serve", "--port", "0", "--compare", "baseline"],
     "error: --compare: side by side needs another controller than baseline; allowed: adaptive_neuro"),
    (["run", "--replay-events", "{tmp}"], "error: --replay-events: no log.npz in {tmp}"),
    (["run", "--replay-events", "{tmp}", "--seed", "3"], "error: --replay-events: replays the saved scenario, seed, "
                                                         "controller and events as they were; drop --seed"),
])
def test_bad_web_and_replay_flags_are_one_line_exit_2(argv, line, tmp_path, capsys):
    assert main([a.format(tmp=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(line.format(tmp=tmp_path)), err
