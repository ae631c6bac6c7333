"""Cost per control-step call of the actuation and aerodynamics stages, on their own.

    python -m sandbox.bench.stages [--quads N] [--calls K]

Each figure is the best of five runs of K calls (the machine is shared; the best run is the one
least disturbed), in microseconds per call, compiled kernels warm.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sandbox.actuation import build_actuator, read_rotor_layout
from sandbox.aero import build_aerodynamics
from sandbox.config.load import load_scenario
from sandbox.plant.urdf_params import URDF_DIR


def best_us(call, calls: int) -> float:
    call()
    runs = []
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(calls):
            call()
        runs.append((time.perf_counter() - start) / calls * 1e6)
    return min(runs)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m sandbox.bench.stages")
    parser.add_argument("--quads", type=int, default=3)
    parser.add_argument("--calls", type=int, default=20000)
    args = parser.parse_args(argv)
    n, urdf = args.quads, URDF_DIR / "quadrotor.urdf"
    hubs = read_rotor_layout(urdf).positions
    rng = np.random.default_rng(0)

    def actuator(model, **rotors):
        s = load_scenario({"actuation": {"model": model, "rotors": rotors}})
        return build_actuator(s.actuation, n=n, substeps=2, physics_dt=1e-3, thrust_min=0.0, thrust_max=40.0,
                              moment_max=(6.0, 6.0, 1.5), urdf=urdf)

    hover_f, hover_M = np.full(n, 20.0), rng.uniform(-0.2, 0.2, (n, 3))
    hard_f, hard_M = np.full(n, 38.0), np.tile([1.0, 0.5, 0.3], (n, 1))  # every quadrotor saturates
    rows = []
    wrench = actuator("wrench")
    rows.append(("actuation wrench", best_us(lambda: wrench.step(hover_f, hover_M), args.calls)))
    for order in ("tilt_first", "thrust_first"):
        rot = actuator("rotors", desaturation=order, time_constant_up_s=0.04, time_constant_down_s=0.04)
        rows.append((f"actuation rotors, inside the limits ({order})",
                     best_us(lambda: rot.step(hover_f, hover_M), args.calls)))
        rows.append((f"actuation rotors, all saturated ({order})",
                     best_us(lambda: rot.step(hard_f, hard_M), args.calls)))

    x0, v0, R0 = np.array([0.0, 0.0, 1.0]), np.zeros(3), np.eye(3)
    angle = 2 * np.pi * np.arange(n) / n
    x = np.column_stack([np.cos(angle), np.sin(angle), np.full(n, 1.87)])
    v, Omega = rng.normal(0, 0.3, (n, 3)), rng.normal(0, 0.3, (n, 3))
    R = np.repeat(np.eye(3)[None], n, axis=0)
    thrust, speeds = np.full(n, 15.0), np.full((n, 4), 820.0)
    for label, aero, wind in (
            ("aerodynamics, drag in still air", {}, {}),
            ("aerodynamics, drag + light Dryden + gust", {},
             {"mean_mps": [3, 1, 0], "turbulence": {"intensity": "light"},
              "gusts": [{"start_s": 0, "duration_s": 1e5, "velocity_mps": [0, 1, 0]}]}),
            ("aerodynamics, as above + downwash", {"downwash": {"enabled": True}},
             {"mean_mps": [3, 1, 0], "turbulence": {"intensity": "light"}})):
        s = load_scenario({"aerodynamics": {"enabled": True, **aero}, "wind": wind})
        model = build_aerodynamics(s.aerodynamics, s.wind, seed=0, n=n, control_hz=500, hubs=hubs, k_f=5.57e-6)
        assert model is not None  # aerodynamics.enabled
        clock = iter(range(10 ** 9))
        rows.append((label, best_us(lambda: model.step(next(clock) * 2e-3, x0, v0, R0, x, v, R, Omega, thrust,
                                                        speeds), args.calls)))
    print(f"{n} quadrotors, 2 physics steps per control step; us per control-step call (best of 5 x {args.calls})")
    for label, us in rows:
        print(f"  {label:<52} {us:8.2f}")


if __name__ == "__main__":
    main()
