"""Two policies on the Gymnasium environment (docs/guides/envs.md): a random residual and the zero
residual (the geometric controller alone), one episode each on a scenario, each saved as the
log.npz and metrics.json that `sandbox run` writes, so `sandbox plot DIR` and `sandbox render DIR`
read them.

    python examples/env_policies.py [SCENARIO] [--out runs/env_policies] [--seed 0] [--duration S]

The zero-residual episode is `sandbox run SCENARIO --seed SEED` to the last bit; the random one
shows what an untrained policy does with a quarter of the payload's weight to push with.
Needs the optional extra: pip install -e '.[rl]'.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

import sandbox.envs  # noqa: F401  (registers sandbox/CableTransport-v0)


def run_episode(env, policy, seed: int, out: Path) -> dict:
    obs, info = env.reset(seed=seed)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        steps += 1
        if terminated or truncated:
            break
    result = env.unwrapped.save(out)
    return {"steps": steps, "return": total, "status": info["status"], "reason": info["reason"],
            "pos_rms_m": result.metrics.get("pos_rms_m"), "out": out}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default="circle.yaml")
    parser.add_argument("--out", default="runs/env_policies")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    args = parser.parse_args()
    overrides = {} if args.duration is None else {"duration_s": args.duration}
    env = gym.make("sandbox/CableTransport-v0", scenario=args.scenario, overrides=overrides, record=True,
                   action="residual", action_repeat=10)  # the policy acts at 50 Hz over the 500 Hz loop
    rng = np.random.default_rng(args.seed)
    policies = {"random": lambda obs: rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32),
                "zero_residual": lambda obs: np.zeros(env.action_space.shape, dtype=np.float32)}
    for name, policy in policies.items():
        done = run_episode(env, policy, args.seed, Path(args.out) / name)
        pos = f"{done['pos_rms_m']:.4f} m" if done["pos_rms_m"] is not None else "n/a"
        print(f"{name:14s} {done['status']:9s} {done['steps']:5d} steps, return {done['return']:8.2f}, "
              f"pos_rms {pos} -> {done['out']}" + (f" ({done['reason']})" if done["reason"] else ""))
    env.close()


if __name__ == "__main__":
    main()
