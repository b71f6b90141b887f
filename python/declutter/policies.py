"""Policies for the environments: the planners as baselines, and a masked random policy.

A policy is called with the environment (wrapped or not) and returns an action:

>>> import gymnasium as gym, declutter
>>> env = gym.make("declutter/Retrieval-v0")
>>> act = declutter.policies.planner("min-rearrange")
>>> obs, info = env.reset(seed=0)
>>> obs, reward, terminated, truncated, info = env.step(act(env))
"""

from __future__ import annotations

from typing import Any, List, Optional

import numpy as np

__all__ = ["planner", "random"]


class PlannerPolicy:
    """Acts by a planner's plan (``declutter/Retrieval-v0``): at an episode's first step it
    plans the scene and then relocates the plan's obstacles in order, then fetches the
    target. Where the next planned object is not in the action mask (it was pushed, or
    fell off) it plans again on the perceived state and goes on with that plan.

    On a scene the plan frees, the episode is the one :func:`declutter.run` runs for the
    same planner (A, B, task time): the same executor and motion."""

    def __init__(self, name: str = "min-rearrange") -> None:
        from . import PLANNERS

        if name not in PLANNERS:
            raise ValueError(f"unknown planner '{name}' (expected one of: {', '.join(PLANNERS)})")
        self.name = name
        self._queue: List[int] = []
        self._core: Any = None
        self.replans = 0
        """How often the policy planned again on the perceived state."""

    def _plan(self, env: Any) -> None:
        from . import plan

        scene, original = env.perceived_scene()
        p = plan(scene, self.name)
        self._queue = [original[i] for i in p.relocation_indices] + [original[scene.target_index]]

    def __call__(self, env: Any, info: Optional[dict] = None) -> int:
        env = env.unwrapped
        if env._core is not self._core:
            self._core = env._core
            self._plan(env)
        mask = env._mask
        if not self._queue or not mask[self._queue[0]]:
            self.replans += 1
            self._plan(env)
        return self._queue.pop(0)


def planner(name: str = "min-rearrange") -> PlannerPolicy:
    """The policy that follows ``name``'s plan (see :class:`PlannerPolicy`)."""
    return PlannerPolicy(name)


class RandomPolicy:
    """Uniform over the actions the mask allows (any action when none is allowed)."""

    def __init__(self, seed: Optional[int] = None) -> None:
        self.rng = np.random.default_rng(seed)

    def __call__(self, env: Any, info: Optional[dict] = None) -> int:
        env = env.unwrapped
        if info is not None and "action_mask" in info:
            mask = np.asarray(info["action_mask"])
        else:
            mask = env._mask
        allowed = np.flatnonzero(mask)
        if len(allowed) == 0:
            return int(env.action_space.sample())
        return int(self.rng.choice(allowed))


def random(seed: Optional[int] = None) -> RandomPolicy:
    """A masked random policy with its own generator."""
    return RandomPolicy(seed)
