"""Gymnasium environments of the retrieval task, registered on ``import declutter``.

``declutter/Retrieval-v0`` — the paper's decision, one relocation per step: the action is the
object to relocate next (or the target, to fetch it); the step executes that relocation
cycle in the Rapier tabletop with routed motion (approach, grasp, carry out to the bin,
release, return home) in the same executor as :func:`declutter.run`.

Reward: ``-(simulated seconds of the step) - collision_penalty * (collisions of the step)``,
``collision_penalty`` 28 s by default (about one relocation cycle), so an episode's return
ranks episodes as the paper's A+B and task time do. An action outside
``info["action_mask"]`` (an object the gripper cannot reach now, one already gone, a padding
slot) moves nothing, costs ``invalid_action_penalty`` and sets ``info["invalid_action"]``.

Ends: terminated when the target is in the bin (``info["success"]``) or a cycle failed in a
way time does not mend (jammed, no wall-free way, …: ``info["failure"]``); truncated after
``max_steps`` steps (default 3 × the number of objects) or at the simulator's time limit.
At the end ``info["metrics"]`` holds the episode's metrics as :func:`declutter.run` gives them.
"""

from __future__ import annotations

import importlib.util
import json
from typing import Any, Dict, Optional, Tuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _declutter

#: Per-object features of the observations, in order: x, y (m), radius (m), on_table (in
#: the world: not yet in the bin, not pushed off), is_target, reachable (the gripper can reach
#: it now from home: exact reachability in the perceived state, on the real shapes), held,
#: present (a real object, not padding), and the shape features: shape_kind (0 disc, 1 box,
#: 2 polygon), extent_a, extent_b (a disc's radius twice; a box's half sizes along its own
#: axes; a polygon's half sizes of its bounding box along the axes it was placed with), cos,
#: sin (orientation: a box's angle, a polygon's turn since placed; 1, 0 for a disc). The
#: radius of a box or a polygon is its bounding radius.
OBJECT_FEATURES: Tuple[str, ...] = tuple(_declutter.OBJECT_FEATURES)
_F = {name: k for k, name in enumerate(OBJECT_FEATURES)}

#: The bound of the coordinate and size features, m: far beyond any generated table (an
#: N = 10⁶ ring's is about 30 m a side); finite, as Gymnasium's checker asks.
COORDINATE_BOUND = 1000.0

#: ``render_mode="human"`` draws with matplotlib, so it is offered only where matplotlib
#: is installed; ``"rgb_array"`` needs nothing.
RENDER_MODES = ["rgb_array"] + (["human"] if importlib.util.find_spec("matplotlib") else [])

#: The default collision penalty, s: about one relocation cycle of the paper's presets.
COLLISION_PENALTY = 28.0


def _scene_from_option(scene: Any):
    from . import Scene, as_scene

    s = as_scene(scene)
    assert isinstance(s, Scene)
    return s


def _object_bounds(max_objects: int) -> Tuple[np.ndarray, np.ndarray]:
    low = np.zeros((max_objects, len(OBJECT_FEATURES)), dtype=np.float32)
    high = np.ones((max_objects, len(OBJECT_FEATURES)), dtype=np.float32)
    for name in ("x", "y"):
        low[:, _F[name]] = -COORDINATE_BOUND
        high[:, _F[name]] = COORDINATE_BOUND
    for name in ("radius", "extent_a", "extent_b"):
        high[:, _F[name]] = COORDINATE_BOUND
    low[:, _F["shape_kind"]] = 0.0
    high[:, _F["shape_kind"]] = 2.0
    low[:, _F["cos"]] = -1.0
    low[:, _F["sin"]] = -1.0
    return low, high


def _command(action) -> Tuple[float, float, float]:
    """A motion action's three channels as floats clipped to [-1, 1] (NaN as 0): plain
    Python, since NumPy's per-call cost on three numbers is most of a step's."""
    try:
        x, y, g = action
    except (TypeError, ValueError) as e:
        raise ValueError(f"a RetrievalMotion action has 3 channels (dx, dy, grasp), got {action!r}") from e

    def clip(v) -> float:
        v = float(v)
        return 0.0 if v != v else (-1.0 if v < -1.0 else (1.0 if v > 1.0 else v))

    return clip(x), clip(y), clip(g)


def _status_info(core) -> Dict[str, Any]:
    t, limit, a, b, _ = core.status()
    return {"time": t, "time_limit": limit, "relocated": a, "collisions": b}


class _TabletopEnv(gym.Env):
    """What both environments share: scenes, rendering, the episode's end."""

    metadata = {"render_modes": RENDER_MODES, "render_fps": 4}

    def __init__(
        self,
        max_objects: int = 16,
        preset: str = "paper",
        obstacles: int = 9,
        collision_penalty: float = COLLISION_PENALTY,
        invalid_action_penalty: float = 1.0,
        max_steps: Optional[int] = None,
        config: Optional[Dict[str, Any]] = None,
        render_mode: Optional[str] = None,
        render_size: Tuple[int, int] = (480, 480),
        shapes: str = "discs",
    ) -> None:
        from . import PRESETS, SHAPES

        if max_objects < 1:
            raise ValueError(f"max_objects must be >= 1, got {max_objects}")
        if preset not in PRESETS:
            raise ValueError(f"unknown preset '{preset}' (expected one of: {', '.join(PRESETS)})")
        if shapes not in SHAPES:
            raise ValueError(f"unknown shapes '{shapes}' (expected one of: {', '.join(SHAPES)})")
        if obstacles + 1 > max_objects:
            raise ValueError(
                f"obstacles {obstacles} + the target do not fit max_objects {max_objects}"
            )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"unknown render_mode '{render_mode}' (expected one of: "
                f"{', '.join(self.metadata['render_modes'])}; human needs matplotlib)"
            )
        self.max_objects = int(max_objects)
        self.preset = preset
        self.shapes = shapes
        self.obstacles = int(obstacles)
        self.collision_penalty = float(collision_penalty)
        self.invalid_action_penalty = float(invalid_action_penalty)
        self.max_steps_option = max_steps
        self.config = dict(config or {})
        self._config_json = json.dumps(self.config) if self.config else None
        # Validate the config now (ValueError naming the field), not at the first reset.
        _declutter.sim_config(self._config_json)
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        # Set by reset(): the episode's Scene and its Rust core (TaskCore).
        self.scene: Any = None
        self._core: Any = None
        self._steps = 0
        self.max_steps: Optional[int] = None
        self._mask = np.zeros(self.max_objects, dtype=np.int8)
        self._metrics: Optional[Dict[str, Any]] = None
        self._figure: Any = None
        self._image: Any = None

    # -- scenes ---------------------------------------------------------------------------

    def _draw_scene(self, seed: Optional[int], options: Optional[Dict[str, Any]]):
        from . import Scene

        options = dict(options or {})
        if "scene" in options:
            scene = _scene_from_option(options["scene"])
        else:
            preset = options.get("preset", self.preset)
            obstacles = int(options.get("obstacles", self.obstacles))
            shapes = options.get("shapes", self.shapes)
            # reset(seed=s) is the generator's scene s (the CLI's `gen --seed s`, the row of
            # seed s in an experiment); a reset without a seed draws the next scene's seed
            # from the environment's generator.
            if seed is None:
                seed = int(self.np_random.integers(0, 2**63 - 1))
            scene = Scene(_declutter.generate(seed, obstacles, preset, None, shapes))
        if len(scene) > self.max_objects:
            raise ValueError(
                f"scene '{scene.name}' has {len(scene)} objects, more than max_objects "
                f"{self.max_objects}"
            )
        return scene

    def _start(self, seed: Optional[int], options: Optional[Dict[str, Any]]) -> None:
        super().reset(seed=seed)
        if self._core is not None and self._metrics is None:
            self._core.finish()
        self.scene = self._draw_scene(seed, options)
        self._core = _declutter.TaskCore(self.scene._core, self._config_json)
        self._steps = 0
        self._metrics = None
        n = len(self.scene)
        self.max_steps = int(self.max_steps_option) if self.max_steps_option else 3 * n

    def _check_running(self) -> None:
        if self._core is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        if self._metrics is not None:
            raise gym.error.ResetNeeded("the episode is over: call reset()")

    def _close_step(self, info, kind, failure_kind, failure, ended: bool) -> None:
        """What both steps add to ``info`` (success, the failure, the metrics at the end)
        and the human rendering."""
        info["success"] = kind == "retrieved"
        if failure is not None:
            info["failure"] = failure
            info["failure_kind"] = failure_kind
        if ended:
            info["metrics"] = self._end()
        if self.render_mode == "human":
            self.render()

    def _end(self) -> Dict[str, Any]:
        if self._metrics is None:
            episode = json.loads(self._core.finish())
            self._metrics = episode["metrics"]
        return self._metrics

    # -- observations ---------------------------------------------------------------------

    def _observe(self, reachable: bool = True):
        """The objects block ``(max_objects, F)`` float32, the gripper ``(x, y, holds)``
        and the action mask (int8 per slot)."""
        rows, gripper, mask = self._core.observe(self.max_objects, reachable)
        objects = np.frombuffer(rows, dtype=np.float32).reshape(self.max_objects, len(OBJECT_FEATURES))
        return objects.copy(), gripper, np.frombuffer(mask, dtype=np.int8).copy()

    def _object_features(self) -> Tuple[np.ndarray, np.ndarray]:
        """The per-object feature block and the reachable mask (padded); the mask is kept
        for the next step's check."""
        objects, _, mask = self._observe()
        self._mask = mask
        return objects, mask

    def perceived_scene(self):
        """The scene as perceived now (relocated and pushed-off objects gone, pushed ones
        where they are) and, per perceived object, its index in ``self.scene``; ``None``
        once the target is off the table. What a policy that plans afresh plans on."""
        from . import Scene

        text = self._core.perceived_json()
        if text is None:
            return None
        return Scene.from_json(text), list(self._core.perceived_indices())

    # -- rendering ------------------------------------------------------------------------

    def render(self):
        if self.render_mode is None or self._core is None:
            return None
        w, h = self.render_size
        frame = np.frombuffer(self._core.render(w, h), dtype=np.uint8).reshape(h, w, 3)
        if self.render_mode == "rgb_array":
            return frame.copy()
        self._show(frame)
        return None

    def _show(self, frame: np.ndarray) -> None:
        try:
            import matplotlib.pyplot as plt
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise gym.error.DependencyNotInstalled(
                'render_mode="human" needs matplotlib: pip install matplotlib'
            ) from e
        if self._figure is None:
            plt.ion()
            self._figure = plt.figure("declutter")
            self._image = self._figure.gca().imshow(frame)
            self._figure.gca().set_axis_off()
        else:
            self._image.set_data(frame)
        self._figure.canvas.draw_idle()
        plt.pause(1.0 / self.metadata["render_fps"])

    def close(self) -> None:
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None
        if self._core is not None and self._metrics is None:
            self._core.finish()
            self._metrics = {}
        super().close()


class RetrievalEnv(_TabletopEnv):
    """``declutter/Retrieval-v0``: choose the object to relocate next (see the module doc).

    Observation: ``(max_objects, 13)`` float32, one row per object in scene order (features
    :data:`OBJECT_FEATURES`), zero rows for padding. Action: ``Discrete(max_objects)``,
    the object's index. ``info["action_mask"]``: int8 per slot, 1 where the gripper can reach
    the object now (exact reachability in the perceived state).

    ``reset(seed=s, options=...)``: the generator's scene for seed ``s`` (the CLI's ``gen
    --seed s``, so seed ``s`` here is seed ``s`` of an experiment; a reset without a seed
    draws the next scene's seed from the environment's generator), with ``preset`` and
    ``obstacles`` in ``options`` overriding the constructor's; or ``options={"scene": s}``
    for a given one (a :class:`declutter.Scene`, a dict, JSON or a path).
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        low, high = _object_bounds(self.max_objects)
        self.observation_space = spaces.Box(low=low, high=high, dtype=np.float32)
        self.action_space = spaces.Discrete(self.max_objects)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        self._start(seed, options)
        obs, mask = self._object_features()
        return obs, self._info(mask, invalid=False)

    def _info(self, mask: np.ndarray, invalid: bool) -> Dict[str, Any]:
        return {"action_mask": mask, "invalid_action": invalid, **_status_info(self._core)}

    def step(self, action):
        self._check_running()
        a = int(action)
        self._steps += 1
        t0, _, _, b0, _ = self._core.status()
        outcome = None
        if 0 <= a < len(self.scene) and self._mask[a]:
            outcome = self._core.retrieve(a)
        if outcome is None:
            reward = -self.invalid_action_penalty
            invalid = True
            kind = failure_kind = failure = None
        else:
            invalid = False
            kind, failure_kind, failure = outcome
            t1, _, _, b1, _ = self._core.status()
            reward = -(t1 - t0) - self.collision_penalty * (b1 - b0)
        obs, mask = self._object_features()
        info = self._info(mask, invalid)
        terminated = kind == "retrieved" or (kind == "failed" and failure_kind != "time_limit")
        truncated = not terminated and (kind == "failed" or self._steps >= self.max_steps)
        self._close_step(info, kind, failure_kind, failure, terminated or truncated)
        return obs, float(reward), terminated, truncated, info


class RetrievalMotionEnv(_TabletopEnv):
    """``declutter/RetrievalMotion-v0``: drive the gripper (like KinDER's
    ClutteredRetrieval2D), the same task, rewards and metrics as ``Retrieval-v0``.

    Action: ``Box(-1, 1, (3,))`` float32 — ``dx, dy`` the velocity as a fraction of the
    gripper's speed (so a step moves at most speed / ``control_hz``), held for one control
    period (``1 / control_hz`` s, whole physics steps of 1/60 s); and a grasp channel:
    ``> 0.5`` grasps the object the gripper touches (within 1 cm; the grasp dwell, 2 s by
    default, is that step's duration), ``< -0.5`` releases the held object — into the bin
    when the gripper is over the bin's 8 cm square (one relocation; the target: success),
    else down on the table where it is.

    Observation: a dict — ``"gripper"``: ``(x, y, holds)`` float32; ``"objects"``:
    ``(max_objects, 13)`` as in ``Retrieval-v0`` (``reachable`` too, so a policy can tell
    what it can reach; ``reachability=False`` skips computing it: that column is then 0).

    Reward: ``-(simulated seconds of the step) - collision_penalty * (collisions)``.
    Terminated when the target is in the bin; truncated at the simulator's time limit for
    the scene or after ``max_steps`` steps (default: none but the time limit). Walls and
    jams do not end the episode: the gripper stays where they keep it.
    """

    def __init__(self, control_hz: float = 10.0, reachability: bool = True, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        if not (control_hz > 0.0 and np.isfinite(control_hz)):
            raise ValueError(f"control_hz must be > 0, got {control_hz}")
        self.control_hz = float(control_hz)
        self.period = 1.0 / self.control_hz
        self.reachability = bool(reachability)
        self.speed = float(json.loads(_declutter.sim_config(self._config_json))["gripper_speed"])
        low, high = _object_bounds(self.max_objects)
        self.observation_space = spaces.Dict(
            {
                "gripper": spaces.Box(
                    low=np.array([-COORDINATE_BOUND, -COORDINATE_BOUND, 0.0], dtype=np.float32),
                    high=np.array([COORDINATE_BOUND, COORDINATE_BOUND, 1.0], dtype=np.float32),
                    dtype=np.float32,
                ),
                "objects": spaces.Box(low=low, high=high, dtype=np.float32),
            }
        )
        self.action_space = spaces.Box(low=-1.0, high=1.0, shape=(3,), dtype=np.float32)

    def _obs(self):
        objects, (gx, gy, holds), _ = self._observe(self.reachability)
        gripper = np.array([gx, gy, 1.0 if holds else 0.0], dtype=np.float32)
        return {"gripper": gripper, "objects": objects}

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        self._start(seed, options)
        if self.max_steps_option is None:
            self.max_steps = None
        return self._obs(), {"held": None, **_status_info(self._core)}

    def step(self, action):
        self._check_running()
        dx, dy, g = _command(action)
        grip = 1 if g > 0.5 else (-1 if g < -0.5 else 0)
        self._steps += 1
        t0, _, _, b0, _ = self._core.status()
        kind, obj, failure_kind, failure = self._core.control(
            dx * self.speed, dy * self.speed, grip, self.period
        )
        info = _status_info(self._core)
        reward = -(info["time"] - t0) - self.collision_penalty * (info["collisions"] - b0)
        info["event"] = kind
        info["object"] = obj
        terminated = kind == "retrieved"
        truncated = kind == "failed" or (self.max_steps is not None and self._steps >= self.max_steps)
        self._close_step(info, kind, failure_kind, failure, terminated or truncated)
        return self._obs(), float(reward), terminated, truncated, info


def register() -> None:
    """Register the environments with Gymnasium (done on ``import declutter``)."""
    for env_id, entry in (
        ("declutter/Retrieval-v0", "declutter.envs:RetrievalEnv"),
        ("declutter/RetrievalMotion-v0", "declutter.envs:RetrievalMotionEnv"),
    ):
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry)
