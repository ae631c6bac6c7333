"""The GUI panel. Callbacks run on Viser's thread pool: they check a value and queue a command on the
session (web/session.py), never touching a runner or PyBullet. `sync` (simulation thread) moves
widgets to the applied values, with the callbacks muted for that thread so a sync never queues a
command.

Each live control is a slider (logarithmic for gains) and a box beside it that shows and takes the
value itself: type a number and press Enter. A value out of range, or text that is not a number, is
refused with a message under the box, and the box goes back to the value in force. Viser's own small
number box beside each slider (which would clamp silently, and for a log slider holds the exponent)
is hidden by the page's style sheet, so the only box is the one that says what it takes.
"""

from __future__ import annotations

import threading
from dataclasses import replace

from sandbox.control.registry import controller_names
from web.settings import AMPLITUDE, SPEEDS, knob_value

# The page's own frame rate, counted with requestAnimationFrame in the browser and written into the
# span (an <img> that fails to load runs the counter: Viser's HTML element takes no <script>). Also
# the style that hides the slider's companion number box (see the module docstring).
FRAME_COUNTER_JS = " ".join("""
if (!window.__sandboxFps) {
  const F = window.__sandboxFps = {n: 0, t: performance.now()};
  const tick = () => { F.n++; requestAnimationFrame(tick); };
  requestAnimationFrame(tick);
  setInterval(() => {
    const now = performance.now();
    F.fps = F.n * 1000 / (now - F.t); F.n = 0; F.t = now;
    const e = document.getElementById('sandbox-page-fps');
    if (e) e.textContent = F.fps.toFixed(1);
  }, 1000);
}""".split())
PAGE_HTML = f"""<div style="font-size:0.8em;padding:0 0.75em 0.4em 0.75em;opacity:0.85">
page (this browser): drawn <b id="sandbox-page-fps">&hellip;</b> frames/s
<img alt="" src="data:," style="display:none" onerror="{FRAME_COUNTER_JS}">
<style>.mantine-Slider-root + .mantine-NumberInput-root{{display:none !important}}</style></div>"""
COMPARE_NONE = "none"
OFF = " (not used by the controllers shown)"
# Panel order: folders made again at a rebuild keep their place (Viser orders by creation otherwise).
ORDER = {"status": 0, "page": 1, "banner": 2, "atlas": 5, "run": 10, "plant": 20, "stages": 30, "gains": 40,
         "plots": 100}


def fmt(value: float | None) -> str:
    return "" if value is None else f"{value:.6g}"


class KnobWidget:
    """A slider, the box with the value itself (a one-field form: Enter submits it), and the line
    for a refusal under the box."""

    def __init__(self, controls, gui, knob, value: float | None):
        self.knob, self.controls = knob, controls
        lo, hi = knob.slider_range()
        unit = f" [{knob.unit}]" if knob.unit else ""
        off = "" if knob.enabled else OFF
        self.slider = gui.add_slider(f"{knob.label}{' (log)' if knob.tunable.log else unit}", lo, hi,
                                     0.01 if knob.tunable.log else knob.step,
                                     knob.to_slider(value if value is not None else knob.tunable.slider_range()[0]),
                                     marks=knob.slider_marks() or None, hint=knob.hint + off, disabled=not knob.enabled)
        with gui.add_form(None) as self.form:
            self.box = gui.add_text(f"{knob.label} ={unit}", fmt(value), disabled=not knob.enabled,
                                    hint=f"type a value, then Enter; allowed: {knob.allowed()}{off}")
        self.message = gui.add_markdown("", visible=False)
        self.shown = value

    def set_knob(self, knob) -> None:
        """The same control with another `enabled` (the controllers shown changed)."""
        if knob.enabled != self.knob.enabled:
            self.slider.disabled = self.box.disabled = not knob.enabled
            off = "" if knob.enabled else OFF
            self.slider.hint = knob.hint + off
            self.box.hint = f"type a value, then Enter; allowed: {knob.allowed()}{off}"
        self.knob = knob

    def show_error(self, text: str | None) -> None:
        content = f"<span style='color:#c92a2a'>{text}</span>" if text else ""
        if self.message.content != content:
            self.message.content = content
        if self.message.visible != bool(text):
            self.message.visible = bool(text)

    def sync(self, value: float | None, error: str | None) -> None:
        if value != self.shown and value is not None:
            self.slider.value = self.knob.to_slider(value)
            self.box.value = fmt(value)
            self.shown = value
        self.show_error(error)


class Controls:
    def __init__(self, session, server):
        self.session = session
        self.gui = gui = server.gui
        self._local = threading.local()
        self.status = gui.add_markdown("starting...", order=ORDER["status"])
        self.page = gui.add_html(PAGE_HTML, order=ORDER["page"])
        self.banner = gui.add_markdown("", visible=False, order=ORDER["banner"])
        with gui.add_folder("Run", order=ORDER["run"]):
            self.pause = gui.add_button("Pause", icon=None)
            self.step = gui.add_button("Single step")
            self.reset = gui.add_button("Reset", hint="a new run from t = 0 with the scenario file's values")
            self.reset_keep = gui.add_button("Reset, keep settings",
                                             hint="a new run from t = 0 with the values changed here kept")
            self.speed = gui.add_dropdown("Speed", tuple(SPEEDS), initial_value="x1")
            self.controller = gui.add_dropdown("Controller", tuple(controller_names()), initial_value=session.controller_name,
                                               hint="restarts the run at t = 0; the values changed here are kept "
                                                    "where the new controller uses them")
            self.compare = gui.add_dropdown("Side by side", (COMPARE_NONE, *controller_names()),
                                            initial_value=session.compare_name or COMPARE_NONE,
                                            hint="a second controller on the same scenario, seed and disturbances, "
                                                 "stepped together: ghosted in the scene, dashed in the plots; "
                                                 "restarts both at t = 0, keeping the values changed here")
            self.scenario = gui.add_dropdown("Scenario", tuple(session.scenarios), initial_value=session.scenario_name,
                                             hint="restarts at t = 0 with the new file's values")
            self.save = gui.add_button("Save run")
            self.saved = gui.add_markdown("")
        self.knob_widgets: dict[str, KnobWidget] = {}
        self._folders: dict = {}  # group -> its folder
        self._signatures: dict = {}  # group -> the knobs it was made for
        self.dist = self.d_force = self.d_moment = self.d_quads = None
        self._wire()
        self.rebuild(session)

    # ---------------------------------------------------------------- callbacks (Viser's pool)
    def _muted(self) -> bool:
        return getattr(self._local, "syncing", False)

    def _on(self, handle, fn):
        @handle.on_update
        def _(_event):
            if not self._muted():
                try:
                    fn(handle.value)
                except ValueError as exc:  # a stale choice (e.g. a removed scenario): say so, the sync shows the truth
                    self.saved.content = str(exc)

    def _wire(self) -> None:
        session = self.session
        self.pause.on_click(lambda _e: session.toggle_pause())
        self.step.on_click(lambda _e: session.step_once())
        self.reset.on_click(lambda _e: session.reset())
        self.reset_keep.on_click(lambda _e: session.reset(keep=True))
        self.save.on_click(lambda _e: session.save_run())
        self._on(self.speed, session.set_speed)
        self._on(self.controller, session.set_controller)
        self._on(self.compare, session.set_compare)
        self._on(self.scenario, session.set_scenario)

    def _wire_knob(self, w: KnobWidget) -> None:
        session, key = self.session, w.knob.key
        self._on(w.slider, lambda pos: session.set_knob(key, w.knob.from_slider(pos)) if key != "disturbance"
                 else session.set_disturbance(amplitude=w.knob.from_slider(pos)))

        @w.form.on_submit
        def _(_event):
            text = w.box.value
            if key == "disturbance":
                try:
                    session.set_disturbance(amplitude=AMPLITUDE.check(text))
                    error = None
                except ValueError as exc:
                    error = str(exc)
                    session.notices.error(key, error)
                else:
                    session.notices.clear_error(key)
            else:
                error = session.submit(key, text)
            w.show_error(error)
            if error is not None:  # the box shows the value in force again
                self._local.syncing = True
                try:
                    w.box.value = fmt(w.shown)
                finally:
                    self._local.syncing = False

    # ---------------------------------------------------------------- simulation thread
    def rebuild(self, session) -> None:
        """The live controls of the runs now on screen. A folder is made again only when its
        controls changed (another scenario's stages or ranges); a control that only became
        (un)usable is switched in place, so widgets a page is using survive a reset."""
        knobs = session.knobs
        stages = [knobs[k] for k in ("noise_scale", "wind_speed", "turbulence", "motor_tau") if k in knobs]
        groups = {"plant": ("Plant and disturbances", [knobs["payload_mass"], AMPLITUDE], True),
                  "stages": ("Sensing, wind and motors", stages, True),
                  "gains": ("Controller gains", [k for k in knobs.values() if k.kind == "tunable"], False)}
        widgets = dict(self.knob_widgets)  # swapped in whole: readers see the old set or the new one
        for group, (title, group_knobs, expand) in groups.items():
            # whether a tunable applies only switches its control on or off, in place
            signature = tuple(replace(k, enabled=True, tunable=replace(k.tunable, applies=True)) for k in group_knobs)
            if signature == self._signatures.get(group):
                for k in group_knobs:
                    widgets[k.key].set_knob(k)
                continue
            if group in self._folders:
                self._folders.pop(group).remove()  # with its widgets
                for k in self._signatures.pop(group):
                    widgets.pop(k.key, None)
            if group_knobs:
                with self.gui.add_folder(title, expand_by_default=expand, order=ORDER[group]) as folder:
                    self._folders[group] = folder
                    for k in group_knobs:
                        widgets[k.key] = self._add(k, self._value(session, k))
                    if group == "plant":
                        self._add_switches(session)
                self._signatures[group] = signature
        self.knob_widgets = widgets
        self.dist = widgets["disturbance"].slider
        self.sync(session)

    def _add_switches(self, session) -> None:
        d, gui = session.disturbance, self.gui
        self.d_force = gui.add_checkbox("Payload force", d.payload_force)
        self.d_moment = gui.add_checkbox("Payload moment", d.payload_moment)
        self.d_quads = gui.add_checkbox("Quadrotors (force + moment)", d.quads)
        self._on(self.d_force, lambda v: self.session.set_disturbance(payload_force=v))
        self._on(self.d_moment, lambda v: self.session.set_disturbance(payload_moment=v))
        self._on(self.d_quads, lambda v: self.session.set_disturbance(quads=v))

    def _add(self, knob, value) -> KnobWidget:
        w = KnobWidget(self, self.gui, knob, value)
        self._wire_knob(w)
        return w

    def _value(self, session, knob):
        if knob.key == "disturbance":
            return session.disturbance.amplitude
        if knob.kind == "tunable":
            return self._tunable_value(session, knob)
        return knob_value(session.runner, knob)

    @staticmethod
    def _tunable_value(session, knob):
        values = [knob_value(r, knob) for r in session.lanes]
        return next((v for v in values if v is not None), None)

    @property
    def mass(self):
        return self.knob_widgets["payload_mass"].slider

    def sync(self, session) -> None:
        """Widgets to the applied values and the notices of this run."""
        self._local.syncing = True
        try:
            errors = session.notices.snapshot()
            for key, w in self.knob_widgets.items():
                w.sync(self._value(session, w.knob), errors.get(key))
            d = session.disturbance
            pairs = [(self.d_force, d.payload_force), (self.d_moment, d.payload_moment), (self.d_quads, d.quads),
                     (self.controller, session.controller_name), (self.compare, session.compare_name or COMPARE_NONE),
                     (self.scenario, session.scenario_name)]
            for handle, value in pairs:
                if handle.value != value:
                    if handle is self.scenario and value not in handle.options:
                        handle.options = tuple(session.scenarios)
                    handle.value = value
            label = "Resume" if session.paused else "Pause"
            if self.pause.label != label:
                self.pause.label = label
            if self.saved.content != session.notices.message:
                self.saved.content = session.notices.message
        finally:
            self._local.syncing = False

    def show_status(self, st) -> None:
        rtf = "max" if st.speed is None else f"x{st.speed:g}"
        names = st.controller + (f" vs {st.compare} (ghosted)" if st.compare else "")
        where = f"atlas cell {st.cell}" if st.cell else st.scenario
        running = any(status == "running" for _, status, _ in st.runs)
        for button in (self.pause, self.step):  # once every run has ended there is nothing to pause or step
            if button.disabled == running:
                button.disabled = not running
        state = ("waiting for this page to start" if st.waiting else
                 "paused" if st.paused and running else ("running" if running else st.status))
        self.status.content = (f"**t = {st.t:.2f} s** | RTF {st.rtf:.2f} (speed {rtf}) | {names} | "
                               f"{where} | **{state}**  \n"
                               f"plant payload mass: {st.payload_mass:.2f} kg | server: "
                               f"{st.updates_per_s:.0f} scene updates/s"
                               + ("" if st.page_round_trip_s is None else
                                  f", each when the page has drawn the last ({st.page_round_trip_s * 1e3:.0f} ms)")
                               + (f"  \nmixer saturated, gave up: {st.mixer}" if st.mixer else ""))
        lines = []
        for (c, s, r), why in zip(st.runs, st.explanations or ("",) * len(st.runs)):
            if s not in ("diverged", "stopped", "completed"):  # stopped: a cable broke and on_break is "stop"
                continue
            who = f" [{c}]" if len(st.runs) > 1 else ""
            if s == "completed":
                lines.append(f"### Run completed{who} at t = {st.t:.1f} s")
            else:
                lines.append(f"### {s.capitalize()}{who}\n{why or r}")
        if lines:
            self.banner.content = ("\n\n".join(lines) + "\n\n**Reset** starts again with the scenario's values; "
                                   "**Reset, keep settings** with the values changed here.")
        elif st.message.startswith("internal error"):
            self.banner.content = f"### {st.message}"
        show = bool(lines) or st.message.startswith("internal error")
        if self.banner.visible != show:
            self.banner.visible = show
