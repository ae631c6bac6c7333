"""The web app without a browser: GUI handlers -> checks and the command queue -> Runner.apply_event
at a step boundary; refused input; notices that belong to a run; the scene's bodies."""

import random
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from sandbox.control.registry import BUILTIN
from sandbox.control import first_level
from sandbox.core.state import StateView
from web.app import App
from web.session import Session
from web.settings import DISTURBANCE_MAX, MASS_MIN_KG, SPEEDS
from tests.support.paths import REPO

GROUP_B = REPO / "scenarios" / "paper_group_b.yaml"


@pytest.fixture
def app(tmp_path):
    a = App(GROUP_B, port=0, runs_dir=tmp_path / "runs", wait_for_page=False)  # no page opens in these tests
    yield a
    a.stop()


def type_into(app, key, text):
    """What a page does: the box's text arrives, then Enter submits its form."""
    w = app.controls.knob_widgets[key]
    w.box.value = text
    w.form.submit()
    return w


def test_server_binds_localhost_by_default(app):
    assert app.url.startswith("http://127.0.0.1:")
    assert app.server.get_port() > 0


def test_mass_slider_reaches_the_plant_at_the_next_control_step(app):
    plant = app.runner.plant
    assert plant.payload_mass == 5.0
    app.advance(3)
    app.controls.mass.value = 7.5  # what a browser's slider does: the handle's on_update runs
    assert plant.payload_mass == 5.0, "a GUI callback must not touch the plant; only the simulation step does"
    app.advance(1)
    assert plant.payload_mass == 7.5
    assert app.runner.log.last("payload_mass_true") == 7.5  # the step after the change ran with it
    assert app.state.payload_mass == 7.5
    assert app.runner.events[-1] == {"step": 3, "t": 3 * app.runner.control_dt, "kind": "payload_mass", "name": "",
                                     "value": 7.5}
    assert app.controls.knob_widgets["payload_mass"].box.value == "7.5"  # the box shows the value applied
    with pytest.raises(ValueError, match=r"payload mass: 1e\+06 is out of range; allowed: \[0.1, 10\] kg"):
        app.set_payload_mass(1e6)  # refused, not clamped
    app.advance(1)
    assert plant.payload_mass == 7.5


def test_refused_input_gives_the_message_beside_the_box_and_leaves_the_plant_unchanged(app):
    """Out of range or not a number: the message under the box names the control and the allowed
    values, the box shows the value in force again, and nothing reaches the run (no event)."""
    app.advance(2)
    events = list(app.runner.events)
    for text, words in (("50", "payload mass: 50 is out of range; allowed: [0.1, 10] kg"),
                        ("abc", "payload mass: not a number: 'abc'; allowed: [0.1, 10] kg"),
                        (".nan", "payload mass: not a finite number"), ("nan", "payload mass: not a number: 'nan'"),
                        ("", "payload mass: not a number: ''")):
        w = type_into(app, "payload_mass", text)
        assert w.message.visible and words in w.message.content, (text, w.message.content)
        assert w.box.value == "5"
        app.advance(3)
        assert app.runner.plant.payload_mass == 5.0 and app.runner.log.last("payload_mass_true") == 5.0
        assert app.runner.events == events
        assert words in app.state.errors["payload_mass"]
    w = type_into(app, "payload_mass", " 6.25 ")  # a valid value clears the message and applies
    app.advance(1)
    assert not w.message.visible and app.runner.plant.payload_mass == 6.25 and "payload_mass" not in app.state.errors
    # The disturbance amplitude box, with its own range.
    w = type_into(app, "disturbance", "3.5")
    assert "disturbance x: 3.5 is out of range; allowed: [0, 3]" in w.message.content
    app.advance(1)
    assert app.runner.a.disturbances.factors["payload_force"] == 1.0


def test_gain_boxes_take_the_gain_itself_and_the_baselines_unused_gains_are_disabled(app):
    """Typing 0.1 into eta_m gives eta_m = 0.1 (not 10^0.1); the baseline has no use for eta_m,
    so its controls are disabled and a typed value is refused."""
    c = app.controls.knob_widgets
    assert c["tunable:eta_m"].slider.disabled and c["tunable:eta_m"].box.disabled
    assert not c["tunable:h_x0"].slider.disabled and not c["tunable:h_x0"].box.disabled
    w = type_into(app, "tunable:eta_m", "0.1")
    app.advance(1)
    assert "not used by baseline" in w.message.content
    app.set_controller("adaptive_neuro")
    app.advance(1)
    c = app.controls.knob_widgets
    assert not c["tunable:eta_m"].box.disabled
    eta_m = app.runner.scenario.controller.adaptation.eta_m
    assert float(c["tunable:eta_m"].box.value) == eta_m and eta_m < 1  # the scenario's eta_m: the gain, not log10
    type_into(app, "tunable:eta_m", "0.05")
    type_into(app, "tunable:gamma_x_scale", "10")
    type_into(app, "tunable:h_x0", "0")  # 0 switches the term off
    app.advance(1)
    controller = app.runner.controller
    assert controller.tunables.get("eta_m") == 0.05
    assert controller.p3[first_level.GAMMA_X] == pytest.approx([50000.0, 50000.0, 10000.0])  # the kernel's gains
    assert controller.tunables.get("h_x0") == 0.0
    w = type_into(app, "tunable:eta_m", "20")
    assert "eta_m: 20 is out of range; allowed: [1e-05, 10]" in w.message.content
    c["tunable:gamma_x_scale"].slider.value = -1.0  # the slider is logarithmic: 10^-1
    app.advance(1)
    assert controller.tunables.get("gamma_x_scale") == pytest.approx(0.1) and controller.tunables.get("eta_m") == 0.05
    assert c["tunable:gamma_x_scale"].box.value == "0.1"
    assert [e["name"] for e in app.runner.events if e["kind"] == "tunable"] == ["eta_m", "gamma_x_scale", "h_x0",
                                                                               "gamma_x_scale"]


def test_the_estimate_plots_draw_the_adaptation_bounds(app):
    """m_bar against the plant's mass, with m_min and m_max of controller.adaptation (a true mass
    above m_max reads as an estimate stopped at its bound); J_bar with J_max."""
    app.set_controller("adaptive_neuro")
    app.advance(30)
    app.render(with_path=False, plots=True)
    ad = app.runner.scenario.controller.adaptation
    t, *series = app.plots.handles["mass"].data
    assert len(series) == 3 + 1 + 2 + 1  # m_bar x, y, z; the true mass; the two bounds; the live changes
    assert (series[3] == 5.0).all() and (series[4] == ad.m_min).all() and (series[5] == ad.m_max).all()
    _, *J = app.plots.handles["J"].data
    assert [float(j[0]) for j in J[3:6]] == list(ad.J_max)
    app.set_controller("baseline")  # no estimates move: no bounds to draw
    app.advance(30)
    app.render(with_path=False, plots=True)
    assert len(app.plots.handles["mass"].data) == 1 + 3 + 1 + 1


def test_the_live_plots_mark_each_change_where_it_happened(app):
    """A vertical mark (a spike on the 0..1 `events` scale) at the change's time on every chart, and
    the change in words under the plots."""
    app.advance(200)
    app.set_payload_mass(6.5)
    app.set_tunable("h_x0", 2.0)
    app.advance(200)
    app.render(with_path=False, plots=True)
    t_change = 200 * app.runner.control_dt
    for key, h in app.plots.handles.items():
        grid, *series = h.data
        spikes = series[-1]
        assert list(grid[spikes == 1.0]) == [grid[np.searchsorted(grid, t_change)]], key
        assert np.isnan(spikes).sum() == len(grid) - 3, key  # nothing drawn but the spike
    assert app.plots.events.content == f"live changes: t = {t_change:.2f} s m0 6.5 kg, h_x0 2"


def test_disturbance_switches_are_channel_events(app):
    app.controls.dist.value = 2.0
    app.controls.d_moment.value = False
    app.controls.d_quads.value = False
    app.advance(1)
    assert app.runner.a.disturbances.factors == {"payload_force": 2.0, "payload_moment": 0.0, "quad_force": 0.0,
                                                 "quad_moment": 0.0}
    assert [(e["name"], e["value"]) for e in app.runner.events if e["kind"] == "disturbance"] == [
        ("payload_force", 2.0), ("payload_moment", 2.0), ("quad_force", 2.0), ("quad_moment", 2.0),
        ("payload_moment", 0.0), ("quad_force", 0.0), ("quad_moment", 0.0)]
    app.reset()
    app.advance(1)
    assert app.runner.a.disturbances.factors["payload_force"] == 1.0 and app.controls.d_moment.value
    with pytest.raises(ValueError, match="allowed: \\[0, 3\\]"):
        app.set_disturbance(amplitude=99)
    app.set_disturbance(amplitude=DISTURBANCE_MAX)
    app.advance(1)
    assert app.runner.a.disturbances.factors["payload_force"] == DISTURBANCE_MAX


def test_notices_belong_to_the_run_and_go_at_reset(app):
    """A divergence announcement, a refused input and the "saved" line: all gone after Reset."""
    refused = type_into(app, "tunable:h_x0", "abc")
    fut = app.save_run()
    app.controls.mass.value = 9.5  # the baseline with a 1 kg model cannot hold it
    app.advance(5000)
    fut.result(timeout=1)
    st = app.state
    assert st.status == "diverged" and ("exceeds" in st.reason or "tilted" in st.reason)
    assert st.message.startswith("Diverged: t = ")
    app.controls.show_status(st)
    assert app.controls.banner.visible and "Diverged" in app.controls.banner.content
    assert refused.message.visible and "saved" in app.controls.saved.content
    app.advance(10)  # the server keeps going; the runner stays diverged
    app.reset()
    app.advance(10)
    st = app.state
    assert st.status == "running" and st.payload_mass == 5.0 and st.steps == 10
    assert st.message == "" and st.errors == {} and app.controls.saved.content == ""
    assert not app.controls.knob_widgets["tunable:h_x0"].message.visible
    app.controls.show_status(st)
    assert not app.controls.banner.visible


def test_controller_switch_reset_pause_and_step(app):
    app.start()
    app.set_controller("adaptive_neuro")
    _wait(lambda: app.state.controller == "adaptive_neuro" and app.state.t > 0.1)
    assert app.runner.controller.name == "adaptive_neuro" and app.state.epoch == 1
    app.set_payload_mass(6.0)
    app.pause()
    _wait(lambda: app.state.paused)
    t = app.state.t
    time.sleep(0.3)
    assert app.state.t == t, "paused, the simulation must not advance"
    app.step_once()
    _wait(lambda: app.state.t > t)
    assert app.state.t == pytest.approx(t + app.runner.control_dt)
    app.reset()
    _wait(lambda: app.state.epoch == 2)
    st = app.state
    assert st.t == 0.0 and st.paused and st.controller == "adaptive_neuro" and st.payload_mass == 5.0
    assert app.controls.mass.value == 5.0  # the widget shows the restored value
    app.resume()
    _wait(lambda: app.state.t > 0.1)
    kinds = [(e["kind"], e["value"]) for e in app.runner.events]
    assert kinds[:3] == [("speed", 1.0), ("pause", 1.0), ("pause", 0.0)]  # the new run started paused, then resumed
    with pytest.raises(ValueError):
        app.set_controller("pid")
    with pytest.raises(ValueError):
        app.set_scenario("nope")


def test_save_run_writes_log_and_metrics(app, tmp_path):
    app.advance(50)
    fut = app.save_run()
    app.apply_pending()
    out = fut.result(timeout=1)
    assert (out / "log.npz").is_file() and (out / "metrics.json").is_file()
    assert str(out.resolve()) in app.controls.saved.content


def test_scenario_switch_changes_the_scene(app):
    app.set_scenario("four_quads_uneven")
    app.advance(5)
    assert app.runner.scenario.quadrotors.count == 4 and app.state.scenario == "four_quads_uneven"
    assert sum(q.visible for q in app.scene.quads) == 4
    app.set_scenario("hover")
    app.advance(5)
    assert sum(q.visible for q in app.scene.quads) == 3


def test_burst_of_gui_events_from_three_threads(app):
    app.set_speed("max")
    app.start()
    c = app.controls
    errors, seen = [], []
    stop = threading.Event()

    def watch():
        while not stop.is_set():
            seen.append(app.state)
            time.sleep(0.002)

    def refused_or(fn):
        try:
            fn()
        except ValueError:  # an out-of-range value: refused before it is queued
            pass

    def fire(seed):
        rng = random.Random(seed)
        w = lambda: c.knob_widgets[rng.choice(list(c.knob_widgets))]  # noqa: E731
        actions = [
            lambda: setattr(c.mass, "value", rng.uniform(-5, 50)),  # slider positions out of range too
            lambda: setattr(c.dist, "value", rng.uniform(-1, 5)),
            lambda: setattr(rng.choice([c.d_force, c.d_moment, c.d_quads]), "value", rng.random() < 0.5),
            lambda: setattr(w().slider, "value", rng.uniform(-6, 3)),
            lambda: setattr(c.speed, "value", rng.choice(list(SPEEDS))),
            lambda: app.toggle_pause(),
            lambda: app.step_once(),
            lambda: refused_or(lambda: app.set_payload_mass(rng.uniform(0, 20))),
            lambda: app.submit(rng.choice(list(app.knobs)), rng.choice(["abc", "1e9", "-1", "0.5", "2"])),
        ]
        # The two built-in controllers share one set of tunables, so switching between them keeps every
        # widget; a controller of your own brings its own knobs and removes these, and a thread here
        # holding a removed handle would be this harness's artefact (a page never sends for one).
        builtin = list(BUILTIN)
        rare = [lambda: setattr(c.controller, "value", rng.choice(builtin)), lambda: app.reset(),
                lambda: setattr(c.scenario, "value", rng.choice(["paper_group_b", "hover", "circle"])),
                lambda: setattr(c.compare, "value", rng.choice(["none", *builtin]))]
        try:
            for _ in range(167):
                (rng.choice(rare) if rng.random() < 0.03 else rng.choice(actions))()
                time.sleep(rng.uniform(0, 0.004))
        except Exception as exc:  # pragma: no cover - the assertion below reports it
            errors.append(exc)

    watcher = threading.Thread(target=watch)
    watcher.start()
    threads = [threading.Thread(target=fire, args=(s,)) for s in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    app.resume()
    app.set_speed("x1")
    _wait(lambda: not app.state.paused and app.state.speed == 1.0)
    resumed = app.state
    _wait(lambda: app.state.status != "running" or app.state.epoch == resumed.epoch and app.state.t >= resumed.t + 0.2)
    stop.set()
    watcher.join()
    assert not errors, errors
    assert app.pacer.thread.is_alive(), "the simulation thread died"
    broken = [st.message for st in seen if st.message.startswith("internal error")]
    assert not broken, broken[0]
    for a, b in zip(seen, seen[1:]):
        assert (b.epoch, b.t) >= (a.epoch, a.t), "sim time went back without a rebuild"
    for st in seen:
        assert MASS_MIN_KG <= st.payload_mass <= 10.0
        assert st.controller in BUILTIN
    with app.session.lock:  # the applied values agree with the plant and the widgets
        st = app.state
        assert app.runner.plant.payload_mass == st.payload_mass == app.controls.mass.value
        assert app.runner.controller.name == st.controller
        assert 0.0 <= app.disturbance.amplitude <= DISTURBANCE_MAX
        for r in app.lanes:  # every event of the runs on screen is one the checks allowed
            for e in r.events:
                if e["kind"] == "payload_mass":
                    assert MASS_MIN_KG <= e["value"] <= 10.0


def test_simulation_package_does_not_import_web():
    code = ("import sys, sandbox.api, sandbox.run.runner, sandbox.cli, sandbox.run.assembly, sandbox.run.replay; "
            "sys.exit(any(m == 'web' or m.startswith('web.') for m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], cwd=REPO).returncode == 0


def _wait(cond, timeout=10.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return
        time.sleep(0.01)
    raise AssertionError("condition not reached in time")


def test_the_app_runs_on_the_analytic_plant_and_keeps_it_across_a_scenario_switch(tmp_path):
    """The session alone (no server): the plant the overrides chose, kept by a scenario switch."""
    from sandbox.plant.analytic import AnalyticPlant

    a = Session(GROUP_B, runs_dir=tmp_path / "runs", overrides={"plant.type": "analytic"})
    try:
        assert isinstance(a.runner.plant, AnalyticPlant)
        assert a.advance(5) == 5
        a.set_payload_mass(6.0)  # the mass command reaches the analytic plant as it does PyBullet
        a.advance(1)
        assert a.runner.plant.payload_mass == 6.0
        a.set_scenario("paper_group_a")
        a.advance(1)
        assert a.scenario_name == "paper_group_a"
        assert isinstance(a.runner.plant, AnalyticPlant)
        assert a.runner.plant.payload_mass == 1.0
    finally:
        a.close()


def test_a_broken_cable_disappears_from_the_scene(tmp_path):
    """Circle with cables that break at 4 N: all three break at 1.40-1.41 s. A broken cable must not
    be drawn between its quadrotor and the payload (its segment collapses to a point)."""
    a = App(REPO / "scenarios" / "circle.yaml", port=0, runs_dir=tmp_path / "runs",
            overrides={"cables.max_tension_N": 4.0})
    try:
        a.advance(650)  # 1.3 s: all intact, every segment as long as its cable
        a.scene.update(a.runner, StateView(a.runner.last_state, a.runner.n), with_path=False)
        lengths = np.linalg.norm(np.diff(np.asarray(a.scene.cables.points), axis=1)[:, 0], axis=1)
        assert lengths == pytest.approx([1.0] * 3, abs=1e-3)
        a.advance(60)  # past 1.41 s
        assert list(a.runner.plant.broken) == [1.0, 1.0, 1.0]
        a.scene.update(a.runner, StateView(a.runner.last_state, a.runner.n), with_path=False)
        lengths = np.linalg.norm(np.diff(np.asarray(a.scene.cables.points), axis=1)[:, 0], axis=1)
        assert lengths.max() == 0.0
    finally:
        a.stop()


def test_slack_cables_are_drawn_in_the_warning_colour():
    """A slack cable reads about 0 N of either sign; the scene must flag it by its taut flag."""
    from web.scene import SLACK, tension_colors

    colours = tension_colors(np.array([5.0, 3e-16, 5.0]), scale=10.0, taut=[1.0, 0.0, 1.0])
    assert (colours[1] == SLACK).all()
    assert not (colours[0] == SLACK).all() and not (colours[2] == SLACK).all()
    assert not (tension_colors(np.array([3e-16]), scale=10.0)[0] == SLACK).all()  # without the flag it is missed


def test_the_scene_draws_the_arm_length_of_the_scenarios_quadrotor_urdf(tmp_path):
    """Rotors sit on the body diagonals at arm_length from the centre: 0.25 m from a modified URDF,
    and the URDF's own 0.169 m again after a switch to a scenario with the shipped quadrotor."""
    from sandbox.plant.urdf_params import read_quadrotor, resolve_urdf

    long_arms = tmp_path / "quadrotor_long_arms.urdf"
    text = (REPO / "urdf" / "quadrotor.urdf").read_text()
    assert 'arm_length_m="0.169"' in text
    long_arms.write_text(text.replace('arm_length_m="0.169"', 'arm_length_m="0.25"'))
    (tmp_path / "long.yaml").write_text(f"name: long\nquadrotors: {{urdf: {long_arms}}}\n")
    (tmp_path / "shipped.yaml").write_text("name: shipped\nduration_s: 5\n")
    a = App(tmp_path / "long.yaml", port=0, runs_dir=tmp_path / "runs")
    try:
        def rotor_radii():
            return [float(np.hypot(*r.position[:2])) for rotors in a.scene.rotors for r in rotors]

        assert len(a.scene.rotors) == 3 and rotor_radii() == pytest.approx([0.25] * 12, abs=1e-6)
        a.set_scenario("shipped")
        a.advance(1)
        shipped = read_quadrotor(resolve_urdf("quadrotor.urdf")).arm_length
        assert a.runner.a.quad.arm_length == shipped
        assert rotor_radii() == pytest.approx([shipped] * 12, abs=1e-6)
    finally:
        a.stop()


def test_the_session_pacer_and_loop_import_no_viser():
    """The session side of the app is tested without a server: it must not pull Viser in."""
    code = ("import sys, web.session, web.pacer, web.loop, web.runs, web.commands; "
            "sys.exit(any(m == 'viser' or m.startswith('viser.') for m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], cwd=REPO).returncode == 0


def test_a_session_runs_in_its_own_thread_without_a_server_and_never_ahead_of_the_clock(tmp_path):
    """The frame loop with nothing to draw: at x1 simulated time may lag wall time but never lead it
    (by more than one chunk of steps); paused, it stands still; stop joins the thread."""
    from web.pacer import STEP_CHUNK, FrameLoop

    s = Session(GROUP_B, runs_dir=tmp_path / "runs")
    loop = FrameLoop(s)
    try:
        wall0 = time.perf_counter()
        loop.start()
        _wait(lambda: s.state.t > 0.1)
        assert s.state.t <= (time.perf_counter() - wall0) + STEP_CHUNK * s.runner.control_dt
        s.pause()
        _wait(lambda: s.state.paused)
        t = s.state.t
        time.sleep(0.2)
        assert s.state.t == t and s.runner.t == t
        s.step_once()
        _wait(lambda: s.state.t > t)
        assert s.state.t == pytest.approx(t + s.runner.control_dt)
    finally:
        loop.stop()
        s.close()
    assert not loop.thread.is_alive()


def test_a_page_drawing_the_last_scene_holds_the_next_one_but_not_the_steps(tmp_path):
    """With a page that has not acknowledged the last scene, the frame loop draws nothing more (on
    the acknowledgements' clock, which stands still here) while the runs step on; the page's answer
    lets the next scene go at once; WAIT_S without one lets one scene go."""
    from tests.unit.test_page_acks import Acks, FakePage
    from web.acks import WAIT_S
    from web.pacer import FrameLoop

    s = Session(HOVER, runs_dir=tmp_path / "runs")
    drawn: list[float] = []
    loop = FrameLoop(s, draw=lambda with_path, plots: drawn.append(s.clock_t()))
    acks, page = Acks(), FakePage(1)
    s.pace.acks = acks
    acks.add(page)

    def run(wall_s: float) -> None:
        end = time.perf_counter() + wall_s
        while time.perf_counter() < end:
            time.sleep(min(loop.tick(), 0.005))

    try:
        run(0.3)
        assert len(drawn) == 1 and page.asked.acquire(timeout=5.0)  # one scene, then held for the page
        t_held = s.state.t
        assert t_held > drawn[0]  # the steps went on while the scene was held
        page.answer()
        assert acks.answered.acquire(timeout=5.0)
        run(0.1)
        assert len(drawn) == 2 and page.asked.acquire(timeout=5.0)  # answered: the next scene went
        acks.clock_.t += WAIT_S
        run(0.1)
        assert len(drawn) == 3  # not answered within WAIT_S: one goes anyway, and the next waits WAIT_S again
    finally:
        page.answer()
        s.close()


def test_the_pace_drops_a_debt_it_cannot_catch_up():
    """Behind the speed's schedule by more than MAX_DEBT_WALL_S: measured from now on, not caught up
    in one burst; within it, the whole steps owed."""
    from web.pacer import MAX_DEBT_WALL_S, Pace

    dt = 0.002
    for speed in (0.25, 1.0, 4.0):
        pace = Pace(speed)
        pace.reanchor(0.01)
        wall0, _ = pace._anchor
        assert pace.steps_due(wall0 + 0.0205 / speed, 0.01, dt) == 10  # 10.25 steps owed
        assert pace.steps_due(wall0 + 0.0205 / speed, 0.02, dt) == 5  # 5 of them made
        late = wall0 + 2 * MAX_DEBT_WALL_S
        assert pace.steps_due(late, 0.01, dt) == 0
        assert pace._anchor == (late, 0.01)
        assert pace.steps_due(late + 0.0405 / speed, 0.01, dt) == 20


def test_the_background_loop_wakes_early_survives_an_error_and_stops_at_once():
    from web.loop import Loop

    calls, errors = [], []

    def tick():
        calls.append(time.perf_counter())
        if len(calls) == 2:
            raise RuntimeError("boom")
        return 30.0  # a long wait: only wake() or stop() cuts it short

    loop = Loop("test-loop", tick, on_error=lambda exc: errors.append(exc) or 30.0).start()
    _wait(lambda: len(calls) == 1)
    loop.wake()
    _wait(lambda: len(calls) == 2 and errors)
    assert isinstance(errors[0], RuntimeError) and loop.is_alive()
    loop.wake()
    _wait(lambda: len(calls) == 3)
    start = time.perf_counter()
    loop.stop()
    assert not loop.is_alive() and time.perf_counter() - start < 1.0
    assert len(calls) == 3


HOVER = REPO / "scenarios" / "hover.yaml"


def test_the_run_waits_for_its_first_page(tmp_path):
    """Served, the runs start when a page connects: a user who opens the URL late sees t = 0."""
    a = App(HOVER, port=0, runs_dir=tmp_path / "runs")
    try:
        for _ in range(5):
            a.pacer.tick()
            time.sleep(0.03)
        assert a.state.t == 0.0 and a.state.waiting
        a.controls.show_status(a.state)
        assert "waiting for this page to start" in a.controls.status.content
        a.page_opened()
        a.pacer.tick()
        time.sleep(0.05)
        a.pacer.tick()
        assert a.state.t > 0.0 and not a.state.waiting
        assert [e["kind"] for e in a.runner.events] == ["speed"]  # waiting is no event: nothing to replay
    finally:
        a.stop()


def test_a_diverged_run_says_why_and_offers_reset_not_pause(tmp_path):
    """9.5 kg set live on a 1 kg model: the banner says what crossed which limit, what the last seconds
    show (the live change among them), Pause and Single step are off, and both resets are offered."""
    a = App(HOVER, port=0, runs_dir=tmp_path / "runs", wait_for_page=False,
            overrides={"divergence.max_position_error_m": 0.3})
    try:
        a.advance(50)
        a.set_payload_mass(9.5)
        while a.advance(500):
            pass
        st = a.state
        assert st.status == "diverged"
        c = a.controls
        c.show_status(st)
        text = c.banner.content
        assert c.banner.visible and "divergence.max_position_error_m, is 0.3 m" in text, text
        assert "The payload was carried away" in text or "tipped over" in text, text
        assert "payload weighs 9.50 kg; the controller's model says 1.00 kg" in text, text
        assert "payload_mass was changed live to 9.5" in text, text
        assert "**Reset, keep settings**" in text
        assert c.pause.disabled and c.step.disabled and not c.reset.disabled and not c.reset_keep.disabled
        a.reset(keep=True)
        a.advance(1)
        assert a.state.status == "running" and a.state.payload_mass == 9.5
        c.show_status(a.state)
        assert not c.pause.disabled
        assert "kept: payload mass 9.5" in a.state.message
        a.reset()
        a.advance(1)
        assert a.state.payload_mass == 1.0 and a.state.message == ""
    finally:
        a.stop()


def test_a_menu_choice_restarts_the_run_and_keeps_what_was_typed(tmp_path):
    a = App(HOVER, port=0, runs_dir=tmp_path / "runs", wait_for_page=False)
    try:
        a.advance(5)
        a.set_payload_mass(2.5)
        a.set_tunable("h_x0", 2.0)
        a.advance(5)
        a.set_controller("adaptive_neuro")
        a.advance(1)
        assert a.state.controller == "adaptive_neuro" and a.state.t == a.runner.control_dt
        assert a.state.payload_mass == 2.5 and a.runner.controller.tunables.get("h_x0") == 2.0
        assert a.state.message.startswith("controller adaptive_neuro: the run restarted at t = 0; kept: ")
        kept = [(e["step"], e["kind"], e["name"], e["value"]) for e in a.runner.events if e["kind"] not in ("speed", "pause")]
        assert sorted(kept) == [(0, "payload_mass", "", 2.5), (0, "tunable", "h_x0", 2.0)]  # events at step 0: a save replays them
        assert a.controls.mass.value == 2.5
        a.set_compare("baseline")
        a.advance(1)
        assert [float(r.plant.payload_mass) for r in a.lanes] == [2.5, 2.5]
        a.set_scenario("circle")
        a.advance(1)
        assert a.state.payload_mass == 1.0 and "with the file's values" in a.state.message
    finally:
        a.stop()


def test_a_refused_or_unchanged_menu_choice_leaves_the_run_going(tmp_path):
    """Side by side with the controller already on screen is refused and the run goes on with what
    was typed; choosing the controller or the side-by-side one already on screen restarts nothing."""
    a = App(HOVER, "adaptive_neuro", port=0, runs_dir=tmp_path / "runs", wait_for_page=False)
    try:
        a.advance(5)
        a.set_payload_mass(2.5)
        a.advance(5)
        epoch, t = a.state.epoch, a.state.t
        a.set_compare("adaptive_neuro")
        a.advance(1)
        st = a.state
        assert st.message == "side by side: choose a controller other than adaptive_neuro"
        assert (st.epoch, st.t, st.compare, st.payload_mass) == (epoch, t + a.runner.control_dt, None, 2.5)
        assert a.controls.compare.value == "none"  # the menu shows what runs
        for choose in (lambda: a.set_controller("adaptive_neuro"), lambda: a.set_compare(None)):
            choose()
            a.advance(1)
            assert a.state.epoch == epoch and a.state.payload_mass == 2.5
        assert a.state.t == pytest.approx(t + 3 * a.runner.control_dt)
        a.set_compare("baseline")  # a real change restarts, keeping the typed mass
        a.advance(1)
        assert a.state.epoch == epoch + 1 and a.state.compare == "baseline" and a.state.payload_mass == 2.5
    finally:
        a.stop()
