"""Simulate quadrotors carrying a cable-suspended payload: headless runs, controller comparisons, sweeps, plant cross-checks and a live web app.

Exit codes: 0 completed, 1 diverged, 2 bad input (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sandbox.control.registry import BUILTIN, controller_names, is_known
from sandbox.core.errors import ConfigError

EXIT_OK, EXIT_DIVERGED, EXIT_BAD_INPUT = 0, 1, 2
DEFAULT_WEB_SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "group_b_open_ended.yaml"


def _progress_bar(total: int, label: str):
    """A tqdm bar on a terminal; nothing when stderr is a pipe or a file (CI, batch runs)."""
    from tqdm import tqdm

    bar = tqdm(total=total, desc=label, unit="step", disable=None, leave=False, dynamic_ncols=True)

    def update(k: int, _total: int) -> None:
        bar.update(k - bar.n)

    return bar, update


def cmd_run(args) -> int:
    from sandbox.config.load import scenario_of
    from sandbox.report.style import parse_formats

    formats = parse_formats(args.format)  # refused before the run, not after it
    if args.replay_events is not None:
        return _replay_events(args, formats)
    if args.scenario is None:
        raise ConfigError("run", "give a scenario file, or --replay-events SAVED_DIR (see `sandbox run --help`)")
    overrides = dict(_parse_set(item) for item in args.set or [])
    files = _controller_files(args)
    controller = args.controller if args.controller is not None or not files else files[0]
    scenario = scenario_of(args.scenario, controller, args.duration, args.seed, overrides)
    from sandbox.api import make_runner  # the compiled stages: imported once the scenario is valid

    runner = make_runner(scenario)
    s = runner.scenario
    out = Path(args.out) if args.out else Path("runs") / f"{s.name}-{s.controller.name}"
    bar, update = _progress_bar(runner.total_steps, f"{s.name} [{s.controller.name}]")
    try:
        runner.run(progress=update)
    finally:
        bar.close()
        runner.close()
    result = runner.save(out)
    if args.plot or args.format:
        from sandbox.report.plots import write_run_plots  # matplotlib: about 0.4 s to import, only when plotting

        write_run_plots(out, formats)
    m = result.metrics
    print(f"{result.status.value}: t_end {result.t_end:.3f} s, pos_rms {m.get('pos_rms_m', float('nan')):.4f} m, "
          f"att_rms {m.get('att_rms_deg', float('nan')):.3f} deg, tension_min {m.get('tension_min_N', float('nan')):.2f} N, "
          f"realtime x{result.realtime_factor:.1f} -> {out}")
    if result.reason:
        print(f"reason: {result.reason}")
        from sandbox.report.diagnose import explain_run

        why = explain_run(runner)
        print(why.headline + "".join(f"\n  {c}" for c in why.causes))
    return EXIT_OK if result.status.value == "completed" else EXIT_DIVERGED


def _replay_events(args, formats) -> int:
    """`sandbox run --replay-events SAVED_DIR`: the saved run again, headless, checked bit for bit."""
    from sandbox.run.replay import replay_events
    from sandbox.run.runner import ExitStatus

    given = [flag for flag, value in (("SCENARIO", args.scenario), ("--controller", args.controller),
                                      ("--duration", args.duration), ("--seed", args.seed), ("--set", args.set))
             if value is not None]
    if given:
        raise ConfigError("--replay-events", f"replays the saved scenario, seed, controller and events as they were; "
                          f"drop {', '.join(given)}")
    _controller_files(args)  # a saved run of a controller from a file needs that file again
    saved = Path(args.replay_events)
    bar = update = None

    def progress(k: int, total: int) -> None:
        nonlocal bar, update
        if bar is None:
            bar, update = _progress_bar(total, f"replay {saved.name}")
        update(k, total)

    try:
        replay = replay_events(saved, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    runner = replay.runner
    s = runner.scenario
    out = Path(args.out) if args.out else Path("runs") / f"{saved.name}-replay"
    # A web run saved while it ran is replayed up to where it was saved: still running, as it was.
    status = ExitStatus.INTERACTIVE if runner.status is ExitStatus.RUNNING else None
    runner.save(out, status=status, extra_meta={"replay_of": str(saved.resolve())})
    if args.plot or args.format:
        from sandbox.report.plots import write_run_plots  # matplotlib, only when plotting

        write_run_plots(out, formats)
    print(f"replayed {saved} ({s.name}, {s.controller.name}, seed {s.seed}): {replay.events} events, "
          f"{runner.status.value} at t = {runner.t:.3f} s -> {out}")
    if replay.identical:
        print(f"bit for bit: the saved log's {replay.saved_rows} rows x {replay.channels} channels "
              f"(t = {replay.t_first:.3f} .. {replay.t_last:.3f} s) are reproduced exactly")
        return EXIT_OK
    print("the replay differs from the saved log:\n  " + "\n  ".join(replay.differences))
    return EXIT_DIVERGED


def cmd_plot(args) -> int:
    from sandbox.report.plots import write_run_plots
    from sandbox.report.style import parse_formats

    formats = parse_formats(args.format)
    run_dir = Path(args.run_dir)
    runs = sorted(p.parent.name for p in run_dir.glob("*/log.npz"))
    if not (run_dir / "log.npz").is_file() and not runs:
        raise ConfigError("run_dir", f"no log.npz in {run_dir} nor in its subfolders; give the folder a `sandbox run`, "
                          "`sandbox compare` or a side-by-side web save wrote")
    paths = []
    if (run_dir / "log.npz").is_file():
        paths += write_run_plots(run_dir, formats)
    else:  # one subfolder per controller: each run's figures, and the comparison's beside them
        from sandbox.report.compare import write_figures

        for name in runs:
            paths += write_run_plots(run_dir / name, formats)
        paths += write_figures(run_dir, runs, formats)
    for path in paths:
        print(path)
    return EXIT_OK


def cmd_render(args) -> int:
    from sandbox.report.render import RenderSpec, render

    width, height = _parse_size(args.size)
    out = Path(args.out) if args.out else Path(args.run_dir) / "run.mp4"
    spec = RenderSpec(fps=args.fps, width=width, height=height, t_start=args.start, t_end=args.end, speed=args.speed)
    bar = update = None
    try:
        def progress(k: int, total: int) -> None:  # the bar needs the frame count, known once the log is read
            nonlocal bar, update
            if bar is None:
                bar, update = _progress_bar(total, f"render {out.name}")
            update(k, total)

        done = render(args.run_dir, out, spec, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    print(f"{done['frames']} frames at {done['fps']} fps, {done['size'][0]}x{done['size'][1]}, "
          f"t {done['t_start']:.3f} -> {done['t_end']:.3f} s at x{done['speed']:g} -> {done['path']}")
    return EXIT_OK


def cmd_export(args) -> int:
    from sandbox.report.export import require_run_dir, write_csv

    run_dir = require_run_dir(args.run_dir)
    if not (args.csv or args.html):
        raise ConfigError("export", "give --csv, --html or both")
    if args.out and args.csv and args.html:
        raise ConfigError("--out", "names one file: give it with --csv or with --html, not both")
    if args.csv:
        print(write_csv(run_dir, args.out))
    if args.html:
        from web.export import write_html  # Viser lives with the web app; loaded only here

        print(write_html(run_dir, args.out, fps=args.fps))
    return EXIT_OK


def _parse_size(text: str) -> tuple[int, int]:
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise ConfigError("--size", f"expected WIDTHxHEIGHT in pixels, e.g. 1280x720; got '{text}'")
    return int(parts[0]), int(parts[1])


def cmd_bench(args) -> int:
    figures: dict | list[dict]  # the solver comparison is a list of rows
    if args.env:  # gymnasium is an optional extra ([rl]); loaded only here
        try:
            from sandbox.bench.envs import env_benchmark
        except ModuleNotFoundError as exc:
            raise ConfigError("--env", f"needs the optional extra rl ({exc.name} is missing): "
                              "pip install -e '.[rl]'") from None
        figures = env_benchmark(duration=10.0 if args.duration is None else args.duration)
    elif args.web:  # the web app lives in web/; loaded only here, as for `serve`
        from web.bench import run_web_benchmarks

        figures = run_web_benchmarks(duration=60.0 if args.duration is None else args.duration)
    else:
        from sandbox.bench.closed_loop import realistic_comparison, run_benchmark, scale_benchmark, solver_comparison

        if args.scale:
            print("scale: circle scenario, 1000 Hz physics, 500 Hz control, logging on")
            figures = scale_benchmark()
        elif args.solvers:
            print("constraint solvers, circle scenario, 5 s closed loop, 1 kHz physics:")
            figures = solver_comparison()
        else:
            figures = run_benchmark(duration=10.0 if args.duration is None else args.duration)
            figures["realistic"] = realistic_comparison(duration=10.0 if args.duration is None else args.duration)
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
    return EXIT_OK


def cmd_compare(args) -> int:
    from sandbox.report.compare import run_comparison
    from sandbox.report.style import parse_formats

    formats = parse_formats(args.format)
    overrides = dict(_parse_set(item) for item in args.set or [])
    if args.plant:
        overrides["plant.type"] = args.plant
    files = _controller_files(args)
    named = args.controllers if args.controllers is not None else ",".join([*BUILTIN, *files])
    controllers = [c.strip() for c in named.split(",") if c.strip()]
    allowed = ", ".join(controller_names())
    if not controllers:
        raise ConfigError("--controllers", f"name at least one controller; allowed: {allowed}")
    for name in controllers:
        if not is_known(name):
            raise ConfigError("--controllers", f"unknown controller '{name}'; allowed: {allowed}")
        if controllers.count(name) > 1:  # both runs would write DIR/<name>/
            raise ConfigError("--controllers", f"'{name}' is named twice; allowed: {allowed}")
    out = Path(args.out)
    summaries = run_comparison(args.scenario, controllers, out, overrides, progress_factory=_progress_bar,
                               formats=formats)
    for name, m in summaries.items():
        print(f"{name:15s} {m['status']:9s} pos_rms {m.get('pos_rms_m') or float('nan'):.4f} m  "
              f"att_rms {m.get('att_rms_deg') or float('nan'):.3f} deg  tension_min {m.get('tension_min_N') or float('nan'):.2f} N")
    print(f"report: {out / 'report.md'}")
    return EXIT_OK


def cmd_crosscheck(args) -> int:
    from sandbox.report.crosscheck import crosscheck, write_plot
    from sandbox.report.style import parse_formats

    formats = parse_formats(args.format)
    for flag, value in (("--open-loop", args.open_loop), ("--duration", args.duration)):
        if value is not None and not value > 0:
            raise ConfigError(flag, f"must be > 0 s; got {value}")
    overrides = dict(_parse_set(item) for item in args.set or [])
    figures, traces = crosscheck(args.scenario, open_loop_s=args.open_loop, closed_loop_s=args.duration,
                                 overrides=overrides)
    o, c = figures["open_loop"], figures["closed_loop"]
    print(f"open loop, {o['duration_s']:.1f} s (payload moved {o['payload_travel_max_m'] * 1e3:.1f} mm, turned "
          f"{o['payload_turn_max_deg']:.2f} deg): position difference max {o['pos_diff_max_m'] * 1e3:.3f} mm, "
          f"attitude difference max {o['att_diff_max_deg']:.4f} deg")
    print(f"closed loop, {c['duration_s']:.1f} s: position difference RMS {c['pos_diff_rms_m'] * 1e3:.3f} mm "
          f"(max {c['pos_diff_max_m'] * 1e3:.3f}), attitude difference RMS {c['att_diff_rms_deg']:.4f} deg "
          f"(max {c['att_diff_max_deg']:.4f})")
    for name, run in c["runs"].items():
        print(f"  {name:9s} {run['status']:9s} pos_rms {run['pos_rms_m']:.4f} m, att_rms {run['att_rms_deg']:.3f} deg, "
              f"wall {run['wall_s']:.1f} s" + (f" ({run['reason']})" if run["reason"] else ""))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    paths = write_plot(traces, out / "crosscheck", formats)
    print(f"plot: {', '.join(str(p) for p in paths)}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
    completed = all(run["status"] == "completed" for run in c["runs"].values())
    return EXIT_OK if completed else EXIT_DIVERGED


def cmd_sweep(args) -> int:
    from sandbox.report.style import parse_formats
    from sandbox.sweep import load_sweep, run_sweep

    formats = parse_formats(args.format)
    if args.workers is not None and args.workers < 1:
        raise ConfigError("--workers", f"must be at least 1; got {args.workers}")
    sweep = load_sweep(args.sweep)  # every generated scenario is validated before any run
    done = run_sweep(sweep, args.out, workers=args.workers, resume=args.resume, scheduler=args.scheduler,
                     formats=formats)
    counts = ", ".join(f"{n} {status}" for status, n in sorted(done["statuses"].items()))
    print(f"sweep {sweep.name}: {done['total']} runs ({done['ran']} run now, {done['skipped']} already done): {counts}")
    print(f"results: {done['results']}" + (f", summary: {done['summary']}" if done["summary"] else ""))
    return EXIT_OK


def cmd_atlas(args) -> int:
    from sandbox.atlas import load_atlas, run_atlas

    if args.workers is not None and args.workers < 1:
        raise ConfigError("--workers", f"must be at least 1; got {args.workers}")
    atlas = load_atlas(args.atlas)  # every generated scenario is validated before any run
    done = run_atlas(atlas, args.out, workers=args.workers, resume=args.resume, scheduler=args.scheduler)
    counts = ", ".join(f"{n} {status}" for status, n in sorted(done["statuses"].items()))
    plural = lambda k, word: f"{k} {word}" + ("s" if k != 1 else "")  # noqa: E731
    print(f"atlas {atlas.name}: {plural(done['n_cells'], 'cell')} x {plural(len(atlas.controllers), 'controller')} x "
          f"{plural(len(atlas.seeds), 'seed')} = {done['total']} runs ({done['ran']} run now, {done['skipped']} "
          f"already done): {counts}")
    for name, inside in done["regions"].items():
        print(f"  {name}: {inside} of {done['n_cells']} cells with at least half the seeds completed")
    cpu = done["cpu_s"]
    if cpu:
        total = sum(cpu)
        where = f"{done['workers']} local workers" if done["workers"] is not None else "the dask cluster"
        print(f"cost: {len(cpu)} runs x {total / len(cpu):.2f} CPU-s per run (mean; build and simulation, without "
              f"process start-up) = {total:.1f} CPU-s = {total / 3600:.3f} CPU-h; this execution: {done['ran']} runs "
              f"in {done['wall_s']:.1f} s wall on {where}")
    print(f"cells: {done['cells']}" + (f", maps: {', '.join(map(str, done['figures']))}" if done["figures"] else ""))
    return EXIT_OK


def cmd_serve(args) -> int:
    # The web app lives in web/ (the simulation package never imports it); loaded only for `serve`.
    if args.replay is not None:
        given = [flag for flag, value in (("SCENARIO", args.scenario), ("--controller", args.controller),
                                          ("--compare", args.compare), ("--atlas", args.atlas), ("--plant", args.plant),
                                          ("--set", args.set), ("--duration", args.duration),
                                          ("--controller-file", args.controller_file)) if value is not None]
        if given:
            raise ConfigError("--replay", f"plays a saved log as it was; drop {', '.join(given)}")
        from web.replay import serve_replay

        return serve_replay(args.replay, host=args.host, port=args.port)
    from web.app import WEB_DURATION_S, serve

    overrides = dict(_parse_set(item) for item in args.set or [])
    if args.plant:
        overrides["plant.type"] = args.plant
    duration = WEB_DURATION_S if args.duration is None else args.duration
    files = _controller_files(args)
    controller = args.controller if args.controller is not None or not files else files[0]
    return serve(args.scenario or str(DEFAULT_WEB_SCENARIO), host=args.host, port=args.port, controller=controller,
                 duration=duration, overrides=overrides, compare=args.compare, atlas=args.atlas)


def _controller_files(args) -> list[str]:
    """Register each --controller-file PATH.py:Class; the names they are registered under."""
    from sandbox.control.user_file import load_controller_file

    return [load_controller_file(spec) for spec in getattr(args, "controller_file", None) or []]


def _parse_set(item: str) -> tuple[str, object]:
    """FIELD=VALUE, the value read as a scenario file reads it (YAML 1.2's numbers: `1e-3`)."""
    import yaml

    from sandbox.config.yaml12 import safe_load

    if "=" not in item:
        raise ConfigError("--set", f"expected FIELD.PATH=VALUE, got '{item}'")
    key, value = item.split("=", 1)
    try:
        return key.strip(), safe_load(value)
    except yaml.YAMLError as exc:
        raise ConfigError(f"--set {key.strip()}", f"not a YAML value: {getattr(exc, 'problem', exc)}") from None


class _Parser(argparse.ArgumentParser):
    """argparse's own errors (a bad --plant choice, a missing argument) as one line, as for every
    other bad input; argparse would print the usage text first. Exit code 2 as argparse's."""

    def error(self, message: str):
        self.exit(EXIT_BAD_INPUT, f"error: {message} (see `{self.prog} --help`)\n")


SCENARIO_HELP = ("scenario file (YAML, docs/reference/scenarios.md); a name not found from here is looked up in the "
                 "repository, then in its scenarios/ folder, e.g. circle.yaml")
CONTROLLER_HELP = (f"controller: {', '.join(controller_names())}, or the import path of one of your own "
                   "(docs/guides/your-controller.md); default: the scenario's controller.name")

CONTROLLER_FILE_HELP = ("a controller of your own from a Python file, PATH.py:ClassName, without packaging it "
                        "(docs/guides/your-controller.md); it becomes the controller unless --controller names another. "
                        "Only the command line imports a file: a scenario never does")


def _many_runs_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of the commands that run many runs (sweep, atlas): where, on what, and resuming."""
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    parser.add_argument("--resume", action="store_true", help="run only the runs DIR does not hold yet")
    parser.add_argument("--scheduler", metavar="tcp://HOST:8786", help="run on this dask.distributed scheduler")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sandbox", description=__doc__.splitlines()[0],
                     epilog="`sandbox COMMAND --help` for each command's options. Exit codes: 0 completed, "
                            "1 diverged, 2 bad input.")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scenario headless (PyBullet DIRECT) and write log.npz + metrics.json")
    run.add_argument("scenario", nargs="?", help=SCENARIO_HELP)
    run.add_argument("--replay-events", metavar="SAVED_DIR",
                     help="re-run a saved run (e.g. the web app's Save) headless: its scenario, seed, controller and "
                     "live events at their steps; checks that the saved rows come back bit for bit (exit 1 if not)")
    run.add_argument("--controller", help=CONTROLLER_HELP)
    run.add_argument("--controller-file", action="append", metavar="PATH.py:Class", help=CONTROLLER_FILE_HELP)
    run.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    run.add_argument("--out", help="output folder (default: runs/<scenario>-<controller>)")
    run.add_argument("--seed", type=int, help="seed (default: the scenario's)")
    run.add_argument("--set", action="append", metavar="FIELD=VALUE",
                     help="override a scenario field by dotted path, e.g. --set payload.mass_kg=5")
    run.add_argument("--plot", action="store_true", help="also write the figures (PNG, 300 dpi)")
    run.add_argument("--format", metavar="png,pdf,svg", help="figure formats, comma-separated (implies --plot)")
    run.set_defaults(func=cmd_run)
    compare = sub.add_parser("compare", help="run several controllers on one scenario; report.md and paper-style figures")
    compare.add_argument("scenario", help=SCENARIO_HELP)
    compare.add_argument("--controllers",
                         help=f"comma-separated, from: {', '.join(controller_names())} or import paths of your own "
                              "(default: baseline,adaptive_neuro and each --controller-file's class)")
    compare.add_argument("--controller-file", action="append", metavar="PATH.py:Class",
                         help="a controller of your own from a Python file (PATH.py:ClassName), compared too")
    compare.add_argument("--out", required=True, help="output folder; one subfolder per controller")
    compare.add_argument("--plant", choices=["pybullet", "payload_only", "analytic"], help="override plant.type")
    compare.add_argument("--set", action="append", metavar="FIELD=VALUE", help="override a scenario field")
    compare.add_argument("--format", metavar="png,pdf,svg", help="figure formats, comma-separated (default png, 300 dpi)")
    compare.set_defaults(func=cmd_compare)
    check = sub.add_parser("crosscheck", help="the PyBullet plant against the analytic plant: open loop from "
                           "equilibrium and closed loop on the scenario")
    check.add_argument("scenario", help=SCENARIO_HELP)
    check.add_argument("--json", help="also write the differences to this JSON file")
    check.add_argument("--out", default="runs/crosscheck", help="folder for crosscheck.png (default runs/crosscheck)")
    check.add_argument("--open-loop", type=float, default=1.0, help="open-loop seconds (default 1)")
    check.add_argument("--duration", type=float, help="closed-loop seconds (default: the scenario's)")
    check.add_argument("--set", action="append", metavar="FIELD=VALUE", help="override a scenario field")
    check.add_argument("--format", metavar="png,pdf,svg", help="figure formats, comma-separated (default png, 300 dpi)")
    check.set_defaults(func=cmd_crosscheck)

    plot = sub.add_parser("plot", help="write the figures of a finished run (PNG at 300 dpi; PDF/SVG with --format)")
    plot.add_argument("run_dir", help="a folder `sandbox run` or the web app's Save wrote (log.npz, metrics.json), "
                      "or one with a subfolder per controller (`sandbox compare`, a side-by-side Save): each run's "
                      "figures and the comparison's; live events are marked")
    plot.add_argument("--format", metavar="png,pdf,svg", help="figure formats, comma-separated (default png, 300 dpi)")
    plot.set_defaults(func=cmd_plot)
    render = sub.add_parser("render", help="a finished run as a video (MP4 or GIF), drawn offscreen, the camera "
                            "following the payload")
    render.add_argument("run_dir", help="a folder with log.npz, as `sandbox run --out DIR` writes")
    render.add_argument("--out", help="run.mp4 or run.gif (default DIR/run.mp4)")
    render.add_argument("--fps", type=int, default=30, help="video frames per second (default 30)")
    render.add_argument("--size", default="1280x720", help="WIDTHxHEIGHT in pixels (default 1280x720; even for MP4)")
    render.add_argument("--start", type=float, help="first simulated second shown (default: the run's start)")
    render.add_argument("--end", type=float, help="simulated second where the video ends (default: the run's end)")
    render.add_argument("--speed", type=float, default=1.0,
                        help="simulated seconds per video second (default 1); frames = ceil((end - start) / speed * fps)")
    render.set_defaults(func=cmd_render)
    export = sub.add_parser("export", help="a finished run as CSV (one column per scalar) and/or a standalone HTML "
                            "page that replays it in a browser without Python")
    export.add_argument("run_dir", help="a folder with log.npz, as `sandbox run --out DIR` writes")
    export.add_argument("--csv", action="store_true", help="write the time series as CSV (default DIR/log.csv)")
    export.add_argument("--html", action="store_true",
                        help="write one self-contained HTML file with the 3D replay (default DIR/replay.html)")
    export.add_argument("--out", help="the file to write (with one of --csv, --html)")
    export.add_argument("--fps", type=int, default=20, help="scene updates per simulated second in the HTML (default 20)")
    export.set_defaults(func=cmd_export)
    bench = sub.add_parser("bench", help="closed-loop vs bare-physics speed, with a time split")
    bench.add_argument("--json", help="also write the figures to this JSON file")
    bench.add_argument("--duration", type=float, help="simulated seconds per measurement (default 10); with --web, "
                       "wall seconds of the measured window (default 60)")
    bench.add_argument("--scale", action="store_true",
                       help="real-time factor for n = 3, 6, 12 and sweep throughput on 1 core vs all cores")
    bench.add_argument("--solvers", action="store_true", help="compare the constraint solvers (stretch, cost)")
    bench.add_argument("--web", action="store_true", help="the web sandbox (group B, x1) with one headless Chromium "
                       "page, one run and then two controllers side by side: real-time factor, scene updates per "
                       "second (server and page), slider-to-plant latency")
    bench.add_argument("--env", action="store_true", help="the Gymnasium environment: env steps per "
                       "second for 1 env and for one per core (AsyncVectorEnv), against the bare Runner")
    bench.set_defaults(func=cmd_bench)
    sweep = sub.add_parser("sweep", help="a parameter sweep: the cartesian product of a sweep file's axes, "
                           "one process per run; DIR/results.csv, DIR/runs/<run_id>/, DIR/summary.png")
    sweep.add_argument("sweep", help="sweep file (docs/guides/sweeps.md)")
    _many_runs_arguments(sweep)
    sweep.add_argument("--format", metavar="png,pdf,svg", help="figure formats, comma-separated (default png, 300 dpi)")
    sweep.set_defaults(func=cmd_sweep)
    atlas = sub.add_parser("atlas", help="a robustness atlas: two scenario fields over a grid of cells, every "
                           "controller and seed per cell (metrics only); DIR/cells.csv, DIR/atlas.png and .pdf")
    atlas.add_argument("atlas", help="atlas file (docs/guides/atlas.md)")
    _many_runs_arguments(atlas)
    atlas.set_defaults(func=cmd_atlas)
    serve = sub.add_parser("serve", help="live-tuning web app (Viser): 3D scene, sliders, plots; prints its URL")
    serve.add_argument("scenario", nargs="?",
                       help="scenario file (default: scenarios/group_b_open_ended.yaml, group B's mass mismatch "
                       "with fixed-frequency disturbances, for sessions of any length); looked up as for `run`; its "
                       "folder fills the scenario menu")
    serve.add_argument("--host", default="127.0.0.1", help="interface to bind (default 127.0.0.1: this machine only)")
    serve.add_argument("--port", type=int, default=8080, help="port (0: any free port; the URL printed is the real one)")
    serve.add_argument("--controller", help=CONTROLLER_HELP)
    serve.add_argument("--controller-file", action="append", metavar="PATH.py:Class",
                       help=CONTROLLER_FILE_HELP + "; the Controller menu lists it")
    serve.add_argument("--duration", type=float, help="simulated seconds before the run ends (default 3600)")
    serve.add_argument("--compare", metavar="CONTROLLER",
                       help="run a second controller side by side on the same scenario, seed and disturbances")
    serve.add_argument("--replay", metavar="DIR", help="play a saved log (a run, compare, sweep or web-save folder) "
                       "with a time scrubber instead of simulating")
    serve.add_argument("--atlas", metavar="DIR", help="show the maps of a folder `sandbox atlas` wrote; a click on a "
                       "cell opens that scenario live with the cell's settings and seed")
    serve.add_argument("--plant", choices=["pybullet", "payload_only", "analytic"], help="override plant.type")
    serve.add_argument("--set", action="append", metavar="FIELD=VALUE", help="override a scenario field")
    serve.set_defaults(func=cmd_serve)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
