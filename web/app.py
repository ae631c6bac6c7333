"""The App: a Viser server showing a live session (web/session.py) — its scene, plots, controls and,
with --atlas, the atlas maps — and the simulation thread (web/pacer.py) that runs it.

Threads: Viser runs its own (asyncio) thread and calls GUI callbacks on a pool; those only check a
value and queue a command on the session. The simulation thread is the only one that touches the
runners, the plants (PyBullet) and the scene (a test calling `advance` with no thread running takes
its place). Everything the session offers (its setters, `state`, `advance`, `save_run`, `runner`,
`lanes`, ...) reads through the App: `app.set_speed("x2")` is `app.session.set_speed("x2")`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from sandbox.config.load import find_scenario
from sandbox.core.errors import ConfigError
from sandbox.core.state import StateView
from web.acks import PageAcks
from web.loop import run_until_interrupted
from web.notices import Notices
from web.pacer import FrameLoop
from web.runs import WEB_DURATION_S
from web.session import DEFAULT_SCENARIO, Session
from web.settings import check_controller

# The ghost (second run) is redrawn every this many frames, and at every path or plot refresh: a
# scene update costs about 4 ms of Viser bookkeeping, and two at full rate take the time the steps need.
GHOST_EVERY = 2

if TYPE_CHECKING:  # annotations only: without a server the app imports neither Viser nor the GUI modules
    import viser

    from web.atlas import AtlasView
    from web.controls import Controls
    from web.plots import Plots
    from web.scene import Scene


class App:
    def __init__(self, scenario: str | Path = DEFAULT_SCENARIO, controller: str | None = None,
                 host: str = "127.0.0.1", port: int = 8080, duration: float = WEB_DURATION_S, server: bool = True,
                 runs_dir: str | Path = "runs", overrides: dict | None = None, compare: str | None = None,
                 seed: int | None = None, atlas: str | Path | None = None, wait_for_page: bool = True):
        """The session's arguments (web/session.py), and where to serve. server=False: no Viser at
        all (the session and its thread only). atlas: a folder `sandbox atlas` wrote, whose maps the
        page shows; a click on a cell opens it live. wait_for_page (with a server): the runs start
        when the first page connects, so a user who opens the URL late still sees the run begin."""
        self.host = host
        self.server: viser.ViserServer | None = None
        if server:
            import viser

            self.server = viser.ViserServer(host=host, port=port, verbose=False)
            self.server.gui.configure_theme(control_width="large")
        try:
            self.session = Session(scenario, controller, duration=duration, runs_dir=runs_dir, overrides=overrides,
                                   compare=compare, seed=seed, notices=Notices(self.server),
                                   wait_for_page=server and wait_for_page)
        except BaseException:
            if self.server is not None:
                self.server.stop()
            raise
        # The GUI: made with the server, and only then drawn (`_on_rebuild` and `render` run with it alone).
        self.scene: Scene | None = None
        self.side_scene: Scene | None = None
        self.plots: Plots | None = None
        self.controls: Controls | None = None
        self.atlas: AtlasView | None = None
        self._frames = 0
        if self.server is not None:
            from web.controls import Controls
            from web.plots import Plots
            from web.scene import Scene

            self.scene = Scene(self.server)
            self.controls = controls = Controls(self.session, self.server)
            self.plots = Plots(self.server)
            if atlas is not None:
                from web.atlas import AtlasView

                self.atlas = AtlasView(self.session, self.server, atlas)
            # Each scene waits for every page's acknowledgement of the last (web/acks.py).
            self.session.pace.acks = acks = PageAcks()

            @self.server.on_client_connect
            def _(client) -> None:
                acks.add(client)
                self.session.page_opened()

            self.server.on_client_disconnect(lambda client: acks.remove(client.client_id))
            self.session.on_rebuild = self._on_rebuild
            self.session.on_applied = lambda: controls.sync(self.session)
            self._on_rebuild()
        self.pacer = FrameLoop(self.session, draw=self.render if server else None,
                               show_status=self.controls.show_status if self.controls is not None else None)
        if self.session.pace.acks is not None:
            self.session.pace.acks.on_ack = self.pacer.thread.wake  # a page's answer: the held scene may go now
        self.session.publish()

    def __getattr__(self, name: str):
        """The session's public commands and values (see the module docstring)."""
        if name.startswith("_") or name == "session":
            raise AttributeError(name)
        return getattr(self.session, name)

    @property
    def url(self) -> str:
        host = "127.0.0.1" if self.host in ("0.0.0.0", "::", "") else self.host
        return f"http://{host}:{self.server.get_port()}" if self.server else ""

    # ------------------------------------------------------------------ the simulating thread
    def _gui(self) -> tuple[viser.ViserServer, Scene, Plots, Controls]:
        """The server and the GUI made with it: what drawing needs (an app without a server draws nothing)."""
        if self.server is None or self.scene is None or self.plots is None or self.controls is None:
            raise RuntimeError("this app has no server (server=False): nothing to draw")
        return self.server, self.scene, self.plots, self.controls

    def _on_rebuild(self) -> None:
        """New runs: the scenes, plots and controls made for them, and drawn once."""
        from web.scene import Scene

        server, scene, plots, controls = self._gui()
        lanes = self.session.lanes
        scene.rebuild(lanes[0])
        if len(lanes) > 1:
            if self.side_scene is None:
                self.side_scene = Scene(server, prefix="/side", ghost=True)
            self.side_scene.rebuild(lanes[1])
        elif self.side_scene is not None:
            self.side_scene.hide()
        plots.rebuild(lanes)
        controls.rebuild(self.session)
        self.render(with_path=True, plots=True)
        self.session.pace.frame_drawn()  # the new scene is acknowledged like any frame (web/acks.py)

    def render(self, with_path: bool, plots: bool) -> None:
        """Draw the runs' latest states (the path too, and the plots, when asked)."""
        _, scene, charts, _ = self._gui()
        self._frames += 1
        lanes = self.session.lanes
        scenes = [scene] + ([self.side_scene] if len(lanes) > 1 and self.side_scene is not None else [])
        for i, (lane_scene, r) in enumerate(zip(scenes, lanes)):
            if i == 0 or with_path or plots or self._frames % GHOST_EVERY == 0:
                lane_scene.update(r, StateView(r.plant.truth if r.k else r.plant.read(), r.n), with_path)
        if plots:
            charts.update_live(lanes)

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> "App":
        self.pacer.start()
        return self

    def stop(self) -> None:
        self.pacer.stop()
        self.session.close()
        if self.server is not None:
            self.server.stop()


def serve(scenario, host: str = "127.0.0.1", port: int = 8080, controller: str | None = None,
          duration: float = WEB_DURATION_S, overrides: dict | None = None, compare: str | None = None,
          atlas: str | Path | None = None) -> int:
    """`sandbox serve`: run until Ctrl-C. Prints the URL (first line, flushed) for people and tests."""
    # Looked up as every command does (from here, then the repository, then scenarios/), before the
    # App lists the file's folder for its scenario menu.
    scenario = find_scenario(scenario)
    if atlas is not None:
        from web.atlas import check_atlas_dir

        check_atlas_dir(atlas)
    if compare is not None:
        check_controller_flag("--compare", compare)
    try:
        app = App(scenario, controller=controller, host=host, port=port, duration=duration, overrides=overrides,
                  compare=compare, atlas=atlas).start()
    except ConfigError:
        raise
    except ValueError as exc:  # the pair named twice
        raise ConfigError("--compare", str(exc)) from None
    names = app.controller_name + (f" vs {app.compare_name}" if app.compare_name else "")
    print(f"sandbox serve: {app.url}  ({app.scenario_name}, {names}; Ctrl-C to stop)", flush=True)
    return run_until_interrupted(app, _event_lines(app.session))


def check_controller_flag(flag: str, name: str) -> None:
    try:
        check_controller(name)
    except ValueError as exc:
        raise ConfigError(flag, str(exc)) from None


def _event_lines(session: Session):
    """The server log: a line per live event of every run on screen (what `sandbox plot` marks), a
    line per new set of runs (reset, controller, scenario, ...), and the plant-mass changes' queue
    -> plant latency."""
    from sandbox.report.labels import event_label

    seen_epoch, seen_latencies = [session.epoch], [0]
    counts: list[int] = [0] * len(session.lanes)  # events already printed, per run

    def poll() -> None:
        with session.lock:
            lanes = list(session.lanes)
            epoch, message = session.epoch, session.notices.message
            events = [list(r.events) for r in lanes]
            latencies = list(session.mass_latency_s), list(session.mass_latency_steps)
        if epoch != seen_epoch[0]:
            names = " vs ".join(r.scenario.controller.name for r in lanes)
            print(f"new run: {session.scenario_name} [{names}]" + (f" ({message})" if message else ""), flush=True)
            seen_epoch[0] = epoch
            counts[:] = [0] * len(lanes)
        for i, (r, evs) in enumerate(zip(lanes, events)):
            who = f" [{r.scenario.controller.name}]" if len(lanes) > 1 else ""
            for e in evs[counts[i]:]:
                if e["step"] == 0 and e["kind"] in ("speed", "pause"):
                    continue  # the run's starting pace
                lat = ""
                if e["kind"] == "payload_mass" and i == 0 and len(latencies[0]) > seen_latencies[0]:
                    lat = (f" (queued -> applied {latencies[0][-1] * 1e3:.1f} ms, "
                           f"{latencies[1][-1]} control steps)")
                    seen_latencies[0] = len(latencies[0])
                print(f"event at t = {e['t']:.3f} s{who}: {event_label(e)}{lat}", flush=True)
            counts[i] = len(evs)

    return poll
