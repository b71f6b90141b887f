"""Evaluate the four planners and a random policy in ``declutter/Retrieval-v0``.

    python python/examples/compare_policies.py [--seeds 100]

Each policy plays the same generated scenes (one per seed, the paper's density); the table
gives the means of A (obstacles relocated), B (collisions), task time and return, and the
success rate — the planners' rows are the paper's Table II measured through the
environment.
"""

from __future__ import annotations

import argparse
import statistics

import gymnasium as gym

import declutter


def evaluate(make_policy, seeds):
    env = gym.make("declutter/Retrieval-v0")
    rows = []
    for seed in seeds:
        policy = make_policy(seed)
        obs, info = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(policy(env, info))
            total += reward
            done = terminated or truncated
        m = info["metrics"]
        rows.append((m["relocated"], m["collisions"], m["task_time"], total, info["success"]))
    env.close()
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=100)
    args = ap.parse_args()
    seeds = range(args.seeds)
    policies = {name: (lambda seed, n=name: declutter.policies.planner(n)) for name in declutter.PLANNERS}
    policies["random"] = lambda seed: declutter.policies.random(seed)
    print(f"{'policy':<14} {'A':>5} {'B':>5} {'time (s)':>9} {'return':>8} {'success':>8}")
    for name, make in policies.items():
        rows = evaluate(make, seeds)
        a, b, t, r, ok = zip(*rows)
        print(
            f"{name:<14} {statistics.mean(a):5.2f} {statistics.mean(b):5.2f} "
            f"{statistics.mean(t):9.1f} {statistics.mean(r):8.1f} {100 * sum(ok) / len(ok):7.1f}%"
        )


if __name__ == "__main__":
    main()
