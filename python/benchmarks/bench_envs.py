"""Speed of the Python package (issue: Python bindings), one core, release build.

    taskset -c 0 python python/benchmarks/bench_envs.py [--seconds S]

Measures, each through the public API (the environments through ``gymnasium.make`` with
its default wrappers):

- ``declutter.plan`` on N = 9 (paper preset) against the Rust planner's own time for the
  same call (``Plan.plan_time_us``, measured inside Rust): the binding's overhead;
- ``declutter/Retrieval-v0``: relocation steps per second (masked random actions, so every
  step is a relocation cycle simulated in the Rapier tabletop);
- ``declutter/RetrievalMotion-v0`` at ``control_hz`` 10: steps per second with random
  actions (physics sub-steps included);
- KinDER's ``kinder/ClutteredRetrieval2D-o10-v0`` (and ``-o1-``) with random actions, in
  the same run, when ``kinder`` is importable (``pip install kindergarden``).

Random actions are drawn before the timed loop, for every environment alike, so the
figures are the environments' steps, not Gymnasium's sampling.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import declutter


def plan_overhead(reps: int) -> dict:
    scenes = [declutter.generate(seed=s, obstacles=9) for s in range(20)]
    walls, inner = [], []
    for _ in range(reps):
        for s in scenes:
            t0 = time.perf_counter()
            p = declutter.plan(s, "min-rearrange")
            walls.append((time.perf_counter() - t0) * 1e6)
            inner.append(p.plan_time_us)
    py, rust = statistics.median(walls), statistics.median(inner)
    return {"python_us": py, "rust_us": rust, "ratio": py / rust}


def steps_per_second(env_id: str, seconds: float, policy=None, **kwargs) -> float:
    env = gym.make(env_id, **kwargs)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(4096)]
    obs, info = env.reset(seed=0)
    steps, k, seed = 0, 0, 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        a = policy(env, info) if policy else actions[k % len(actions)]
        k += 1
        obs, reward, terminated, truncated, info = env.step(a)
        steps += 1
        if terminated or truncated:
            seed += 1
            obs, info = env.reset(seed=seed)
    rate = steps / (time.perf_counter() - start)
    env.close()
    return rate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=5.0, help="time per environment")
    args = ap.parse_args()
    p = plan_overhead(reps=25)
    print(
        f"declutter.plan N=9 min-rearrange: {p['python_us']:.1f} us from Python, "
        f"{p['rust_us']:.1f} us in Rust ({p['ratio']:.2f}x)"
    )
    task = steps_per_second(
        "declutter/Retrieval-v0", args.seconds, policy=declutter.policies.random(0)
    )
    print(f"declutter/Retrieval-v0 N=9: {task:,.0f} relocation steps/s (masked random)")
    motion = steps_per_second("declutter/RetrievalMotion-v0", args.seconds, control_hz=10.0)
    print(f"declutter/RetrievalMotion-v0 N=9 control_hz=10: {motion:,.0f} steps/s (random)")
    try:
        import kinder
    except ImportError:
        print("KinDER not importable (pip install kindergarden): not measured")
        return
    kinder.register_all_environments()
    for env_id in ("kinder/ClutteredRetrieval2D-o10-v0", "kinder/ClutteredRetrieval2D-o1-v0"):
        rate = steps_per_second(env_id, args.seconds)
        print(f"{env_id}: {rate:,.0f} steps/s (random)")


if __name__ == "__main__":
    main()
