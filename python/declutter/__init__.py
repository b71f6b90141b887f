"""declutter: retrieve a target from dense 2D clutter by relocating as few obstacles as possible.

The planners (MINREARRANGE, the distance-optimal baseline, the exact minimum-relocation
planner, the resilient planner), the Rapier tabletop simulator and sweeps over generated
scenes, from Python; and two Gymnasium environments, registered on import:
``declutter/Retrieval-v0`` (which object to relocate next) and
``declutter/RetrievalMotion-v0`` (drive the gripper).

>>> import declutter
>>> scene = declutter.generate(seed=1, obstacles=9)
>>> plan = declutter.plan(scene, "min-rearrange")
>>> episode = declutter.run(scene, "min-rearrange")
>>> episode.success
True

Everything long (planning, simulating, sweeps) runs in Rust with the GIL released. Bad
input raises ``ValueError`` with a one-line message naming the field or object.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _declutter

__version__: str = _declutter.__version__

#: Every planner, in the order the CLI's ``--planner all`` runs them.
PLANNERS: Tuple[str, ...] = ("min-rearrange", "baseline", "exact", "resilient")
#: The generator's presets.
PRESETS: Tuple[str, ...] = ("paper", "ring")
#: The generator's object shapes (``generate(shapes=...)``, the CLI's ``--shapes``).
SHAPES: Tuple[str, ...] = ("discs", "boxes", "polygons", "mixed")
#: How the gripper moves: routed in the perceived state, or the paper's polyline.
MOTIONS: Tuple[str, ...] = ("routed", "paper")

__all__ = [
    "Check",
    "Episode",
    "MOTIONS",
    "Objects",
    "PLANNERS",
    "PRESETS",
    "SHAPES",
    "Plan",
    "Scene",
    "experiment",
    "generate",
    "plan",
    "run",
    "sim_config",
]


@dataclass(frozen=True)
class Objects:
    """A scene's objects as columns, in scene order."""

    ids: List[str]
    """Unique ids."""
    centres: np.ndarray
    """Centres, ``(N, 2)`` float64, metres."""
    radii: np.ndarray
    """Radii, ``(N,)`` float64, metres."""
    target: np.ndarray
    """``(N,)`` bool, true for the one target."""

    def __len__(self) -> int:
        return len(self.ids)


class Scene:
    """A validated scene: a table (its closed sides walled), a gripper disc with its home,
    and disc objects, one of them the target. Immutable."""

    __slots__ = ("_core",)

    def __init__(self, core: "_declutter.Scene") -> None:
        self._core = core

    @classmethod
    def from_json(cls, text: str) -> "Scene":
        """Parse and validate a scene document (the CLI's scene JSON).

        Raises ``ValueError`` naming the bad field or object."""
        return cls(_declutter.Scene.from_json(text))

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> "Scene":
        """A scene from a document already parsed into a dict."""
        return cls.from_json(json.dumps(doc))

    @classmethod
    def from_file(cls, path: Union[str, "os.PathLike[str]"]) -> "Scene":
        """Read and validate a scene file (e.g. ``scenes/paper-fig2.json``)."""
        with open(path, encoding="utf-8") as f:
            return cls.from_json(f.read())

    def to_json(self) -> str:
        """The scene document as pretty JSON."""
        return self._core.to_json()

    def to_dict(self) -> Dict[str, Any]:
        """The scene document as a dict."""
        return json.loads(self.to_json())

    @property
    def name(self) -> str:
        """The scene's name."""
        return self._core.name

    @property
    def objects(self) -> Objects:
        """Ids, centres ``(N, 2)``, radii and the target flag, in scene order."""
        n = len(self._core)
        target = np.zeros(n, dtype=bool)
        target[self._core.target_index] = True
        return Objects(
            ids=list(self._core.ids),
            centres=np.asarray(self._core.centres, dtype=np.float64).reshape(n, 2),
            radii=np.asarray(self._core.radii, dtype=np.float64),
            target=target,
        )

    @property
    def target_index(self) -> int:
        """The target's index in scene order."""
        return self._core.target_index

    @property
    def target_id(self) -> str:
        """The target's id."""
        return self._core.ids[self._core.target_index]

    @property
    def table(self) -> Tuple[float, float]:
        """The table's ``(width, depth)``, m."""
        return self._core.table

    @property
    def gripper_radius(self) -> float:
        """The gripper disc's radius, m."""
        return self._core.gripper_radius

    @property
    def home(self) -> Tuple[float, float]:
        """Where the gripper starts and returns to, m."""
        return self._core.home

    @property
    def generated(self) -> Optional[Tuple[str, int]]:
        """``(preset, seed)`` for a generated scene, else ``None``."""
        return self._core.generated

    @property
    def has_shapes(self) -> bool:
        """Whether some object is a box or a polygon (``radii`` are then bounding radii)."""
        return self._core.has_shapes

    def __len__(self) -> int:
        return len(self._core)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scene) and self._core == other._core

    def __hash__(self) -> int:
        return hash(self.to_json())

    def __repr__(self) -> str:
        return repr(self._core)

    def __reduce__(self):
        return (Scene.from_json, (self.to_json(),))


SceneLike = Union[Scene, str, Mapping[str, Any], "os.PathLike[str]"]


def as_scene(scene: SceneLike) -> Scene:
    """A ``Scene`` from a scene, a JSON document string, a dict, or a path to a file."""
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, Mapping):
        return Scene.from_dict(scene)
    if isinstance(scene, os.PathLike):
        return Scene.from_file(scene)
    if isinstance(scene, str):
        if scene.lstrip().startswith("{"):
            return Scene.from_json(scene)
        return Scene.from_file(scene)
    raise TypeError(f"expected a Scene, a JSON string, a dict or a path, got {type(scene).__name__}")


def generate(
    seed: int,
    obstacles: int = 9,
    preset: str = "paper",
    table: Optional[str] = None,
    shapes: str = "discs",
) -> Scene:
    """The generator's scene for ``seed`` (the CLI's ``gen``): ``obstacles`` obstacles and a
    target, ``preset`` ``"paper"`` (the paper's density, target at the back) or ``"ring"``;
    ``table="auto"`` sizes a ring preset's table to the count (``--table auto``);
    ``shapes`` ``"discs"`` (the paper's), ``"boxes"``, ``"polygons"`` or ``"mixed"``
    (``--shapes``)."""
    return Scene(_declutter.generate(seed, obstacles, preset, table, shapes))


@dataclass(frozen=True)
class Check:
    """What replaying a plan with exact reachability finds."""

    feasible: bool
    """Every relocation and then the target can be touched in turn."""
    unreachable_steps: List[int]
    """Relocations (by position in the plan) not reachable at their turn."""
    target_reachable: bool
    """The target is reachable once every relocation is done."""


class Plan:
    """A planner's answer: the obstacles to relocate, in order, and the path. Analyses of
    it (predicted collisions, the feasibility replay) are computed on demand."""

    __slots__ = ("_core", "scene")

    def __init__(self, core: "_declutter.Plan", scene: Scene) -> None:
        self._core = core
        self.scene = scene
        """The scene planned."""

    @property
    def planner(self) -> str:
        """The planner's name."""
        return self._core.planner

    @property
    def relocations(self) -> List[str]:
        """Ids of the obstacles to relocate, in order."""
        return list(self._core.relocations)

    @property
    def relocation_indices(self) -> List[int]:
        """The same as indices in scene order."""
        return list(self._core.relocation_indices)

    @property
    def path(self) -> np.ndarray:
        """The path from home, ``(K, 2)`` float64, metres."""
        p = self._core.path
        return np.asarray(p, dtype=np.float64).reshape(len(p), 2)

    @property
    def hops(self) -> int:
        """Hops of the chain."""
        return self._core.hops

    @property
    def path_length(self) -> float:
        """Length of the path, m."""
        return self._core.path_length

    @property
    def clearance(self) -> float:
        """Clearance the approach keeps, m."""
        return self._core.clearance

    @property
    def repair(self) -> str:
        """How MINREARRANGE's chain was repaired: ``none``, ``unblocked +K``, ``replanned``,
        ``searched`` or ``failed``."""
        return self._core.repair

    @property
    def plan_time_us(self) -> float:
        """Wall-clock planning time, µs."""
        return self._core.plan_time_us

    def predict(self, motion: str = "routed") -> List[Dict[str, str]]:
        """The kept objects executing the plan with ``motion`` is expected to touch, as
        ``{"id", "stage"}`` in order of first contact (on a scene with boxes or polygons,
        each taken as its bounding disc: an over-prediction)."""
        return [{"id": i, "stage": s} for i, s in self._core.predict(motion)]

    def check(self) -> Check:
        """Replay the plan with exact reachability."""
        feasible, steps, target = self._core.check()
        return Check(feasible, list(steps), target)

    def to_dict(self, motion: str = "routed") -> Dict[str, Any]:
        """The plan as the CLI's ``plan --json`` prints it (without its times)."""
        return json.loads(self._core.to_json(motion))

    def __repr__(self) -> str:
        return repr(self._core)


def plan(scene: SceneLike, planner: str = "min-rearrange", clearance: Optional[float] = None) -> Plan:
    """Plan ``scene`` with ``planner`` (one of ``PLANNERS``); the approach keeps
    ``clearance`` m from every kept object (default 3 mm, relaxed only where no path has it)."""
    s = as_scene(scene)
    return Plan(_declutter.plan(s._core, planner, clearance), s)


@dataclass(frozen=True)
class Episode:
    """One simulated episode: its metrics (Table II's columns and more) and events."""

    metrics: Dict[str, Any]
    """A (``relocated``), B (``collisions``), ``a_plus_b``, ``task_time``, ``success``,
    ``failure``, ``steps``, ``penetration`` maxima, ``digest``, …"""
    events: List[Dict[str, Any]] = field(repr=False)
    """Every event, ``{"t", "kind", ...}`` in time order."""
    plan_time_us: Optional[float] = None
    """Planning time, µs (``None`` for an episode driven step by step)."""

    @property
    def success(self) -> bool:
        """Whether the target reached the bin."""
        return bool(self.metrics["success"])

    @property
    def digest(self) -> str:
        """The determinism digest: the same inputs give the same digest."""
        return self.metrics["digest"]


def sim_config(config: Union[None, str, Mapping[str, Any]] = None) -> Dict[str, Any]:
    """The simulation config, every field, with ``config``'s overrides applied (a dict or
    JSON, any subset of the fields); ``ValueError`` naming a bad field or value."""
    return json.loads(_declutter.sim_config(_config_json(config)))


def _config_json(config: Union[None, str, Mapping[str, Any]]) -> Optional[str]:
    if config is None or isinstance(config, str):
        return config
    return json.dumps(dict(config))


def run(
    scene: SceneLike,
    planner: str = "min-rearrange",
    motion: str = "routed",
    replan: bool = False,
    config: Union[None, str, Mapping[str, Any]] = None,
    mcap: Union[None, str, "os.PathLike[str]"] = None,
) -> Episode:
    """Plan ``scene`` with ``planner`` and execute the plan in the Rapier tabletop.

    ``motion``: ``"routed"`` (moves planned in the perceived state) or ``"paper"`` (the
    plan's polyline). ``replan``: plan again after each relocation. ``config``: simulation
    config overrides (a dict or JSON, any subset of the CLI's ``--config`` fields).
    ``mcap``: record the episode to this MCAP file (for Foxglove; written whole or not at
    all). Deterministic: the same arguments give the same episode, bit for bit."""
    s = as_scene(scene)
    path = None if mcap is None else os.fspath(mcap)
    text, us = _declutter.run(s._core, planner, motion, replan, _config_json(config), path)
    d = json.loads(text)
    return Episode(d["metrics"], d["events"], us)


def _seed_range(seeds: Union[int, range, Tuple[int, int], Sequence[int]]) -> Tuple[int, int]:
    if isinstance(seeds, int):
        return 0, seeds
    if isinstance(seeds, range):
        if seeds.step != 1:
            raise ValueError(f"seeds must be a contiguous range, got {seeds!r}")
        return seeds.start, seeds.stop
    s = list(seeds)
    if len(s) == 2 and isinstance(seeds, tuple):
        return int(s[0]), int(s[1])
    if s and s == list(range(s[0], s[0] + len(s))):
        return s[0], s[0] + len(s)
    raise ValueError(f"seeds must be a count, a range or (start, end), got {seeds!r}")


def experiment(
    preset: str = "paper",
    obstacles: int = 9,
    seeds: Union[int, range, Tuple[int, int], Sequence[int]] = 100,
    planners: Iterable[str] = ("min-rearrange", "baseline"),
    config: Union[None, str, Mapping[str, Any]] = None,
    jobs: Optional[int] = None,
    time_plans: bool = False,
    as_frame: Optional[bool] = None,
    shapes: str = "discs",
):
    """Every planner on every seed's generated scene, simulated, on the Rust thread pool
    (``jobs`` threads, default one per core): the CLI's ``experiment`` rows (the columns of
    ``episodes.csv``), in its order — the same rows for any ``jobs``.

    ``seeds``: a count (``100`` = seeds 0..99), a ``range`` or ``(start, end)``. Returns a
    pandas ``DataFrame`` when pandas is installed (``as_frame=None``) or asked for
    (``as_frame=True``), else a list of dicts. ``time_plans`` fills ``plan_time_us``
    (wall-clock, so not reproducible). ``shapes`` as for :func:`generate`."""
    start, end = _seed_range(seeds)
    if start < 0:
        raise ValueError(f"seeds must not be negative, got start {start}")
    lines = _declutter.experiment(
        preset,
        obstacles,
        start,
        end,
        list(planners),
        _config_json(config),
        jobs or 0,
        time_plans,
        shapes,
    )
    rows = [json.loads(line) for line in lines]
    if as_frame is False:
        return rows
    try:
        import pandas as pd
    except ImportError:
        if as_frame:
            raise
        return rows
    return pd.DataFrame.from_records(rows)


from . import envs as _envs  # noqa: E402  (registers the environments)
from . import policies  # noqa: E402,F401

_envs.register()
