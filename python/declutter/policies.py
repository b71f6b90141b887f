"""Policies for the environments: the planners as baselines, and a masked random policy.

A policy is called with the environment (wrapped or not; it reads ``env.unwrapped``) and
the last ``info``, and returns an action:

>>> import gymnasium as gym, declutter
>>> env = gym.make("declutter/Retrieval-v0")
>>> act = declutter.policies.planner("min-rearrange")
>>> obs, info = env.reset(seed=0)
>>> obs, reward, terminated, truncated, info = env.step(act(env, info))
"""

from __future__ import annotations

import math
from typing import Any, List, Optional, Tuple

import numpy as np

__all__ = ["PlannerPolicy", "RandomPolicy", "planner", "random"]

#: How close (m) a route-following gripper gets to a waypoint before heading for the next.
WAYPOINT_REACH = 1e-4


class PlannerPolicy:
    """Acts by a planner's plan.

    In ``declutter/Retrieval-v0``: at an episode's first step it plans the scene, then
    relocates the plan's obstacles in order, then fetches the target; where the next
    planned object is not in the action mask (it was pushed, or fell off) it plans again on
    the perceived state and goes on with that plan. On every scene the executor runs without
    reaching its limits, the episode is the one :func:`declutter.run` runs for the same
    planner (A, B, task time): the same executor, the same routed motion.

    In ``declutter/RetrievalMotion-v0`` it drives the gripper through the same plan: for
    each object, the approach route the routed executor would take (from where the gripper
    is, in the perceived state), a grasp, the carry-out route to the bin, a release — each
    route followed waypoint by waypoint at full speed. This is a baseline for motion-level
    policies, not the executor: no acceleration profile, no closed-loop corrections beyond
    planning each route afresh, no extraction before a carry-out."""

    def __init__(self, name: str = "min-rearrange") -> None:
        from . import PLANNERS

        if name not in PLANNERS:
            raise ValueError(f"unknown planner '{name}' (expected one of: {', '.join(PLANNERS)})")
        self.name = name
        self._queue: List[int] = []
        self._core: Any = None
        self._route: List[Tuple[float, float]] = []
        self._routed_for: Optional[Tuple[str, int]] = None
        self.replans = 0
        """How often the policy planned again on the perceived state."""

    def _plan(self, env: Any) -> None:
        from . import plan

        perceived = env.perceived_scene()
        if perceived is None:
            self._queue = []
            return
        scene, original = perceived
        p = plan(scene, self.name)
        self._queue = [original[i] for i in p.relocation_indices] + [original[scene.target_index]]

    def __call__(self, env: Any, info: Optional[dict] = None):
        from .envs import RetrievalMotionEnv

        env = env.unwrapped
        if env._core is not self._core:
            self._core = env._core
            self._route, self._routed_for = [], None
            self._plan(env)
        if isinstance(env, RetrievalMotionEnv):
            return self._drive(env)
        mask = env._mask
        if not self._queue or not mask[self._queue[0]]:
            self.replans += 1
            self._plan(env)
        return self._queue.pop(0) if self._queue else 0

    # -- the motion-level environment -----------------------------------------------------

    def _drive(self, env: Any) -> np.ndarray:
        core = env._core
        held = core.held()
        if held is None:
            if not self._queue:
                self.replans += 1
                self._plan(env)
                if not self._queue:
                    return np.zeros(3, dtype=np.float32)
            o = self._queue[0]
            if self._routed_for != ("approach", o):
                route = core.approach_route(o)
                if route is None:
                    # Off the table, or no way to it: drop it; the next call plans afresh
                    # once the queue is empty.
                    self._queue.pop(0)
                    return np.zeros(3, dtype=np.float32)
                self._route, self._routed_for = list(route[1:]), ("approach", o)
            if not self._route:
                self._routed_for = None  # a missed grasp routes again
                return np.array([0.0, 0.0, 1.0], dtype=np.float32)
        else:
            if self._queue and self._queue[0] == held:
                self._queue.pop(0)
            if self._routed_for != ("carry", held):
                route = core.carry_route()
                self._route = list(route[1:]) if route else [core.bin()]
                self._routed_for = ("carry", held)
            if not self._route:
                self._routed_for = None
                return np.array([0.0, 0.0, -1.0], dtype=np.float32)
        return self._towards(env)

    def _towards(self, env: Any) -> np.ndarray:
        gx, gy = env._core.gripper()
        step = env.speed * env.period
        while self._route:
            wx, wy = self._route[0]
            dx, dy = wx - gx, wy - gy
            d = math.hypot(dx, dy)
            if d <= WAYPOINT_REACH:
                self._route.pop(0)
                continue
            f = min(1.0, d / step) / d
            return np.array([dx * f, dy * f, 0.0], dtype=np.float32)
        return np.zeros(3, dtype=np.float32)


def planner(name: str = "min-rearrange") -> PlannerPolicy:
    """The policy that follows ``name``'s plan (see :class:`PlannerPolicy`)."""
    return PlannerPolicy(name)


class RandomPolicy:
    """``Retrieval-v0``: uniform over the actions the mask allows (any action when none is).
    ``RetrievalMotion-v0``: a uniform sample of the action box."""

    def __init__(self, seed: Optional[int] = None) -> None:
        self.rng = np.random.default_rng(seed)

    def __call__(self, env: Any, info: Optional[dict] = None):
        from .envs import RetrievalMotionEnv

        env = env.unwrapped
        if isinstance(env, RetrievalMotionEnv):
            return self.rng.uniform(-1.0, 1.0, size=3).astype(np.float32)
        if info is not None and "action_mask" in info:
            mask = np.asarray(info["action_mask"])
        else:
            mask = env._mask
        allowed = np.flatnonzero(mask)
        if len(allowed) == 0:
            return int(self.rng.integers(env.action_space.n))
        return int(self.rng.choice(allowed))


def random(seed: Optional[int] = None) -> RandomPolicy:
    """A random policy with its own generator (masked in ``Retrieval-v0``)."""
    return RandomPolicy(seed)
