"""Shared fixtures: the repository's committed scenes and its CLI binary."""

from __future__ import annotations

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENES = ROOT / "scenes"


def committed_scenes():
    """Every committed scene file (not the schema)."""
    return sorted(p for p in SCENES.glob("*.json") if p.name != "scene.schema.json")


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    """The `declutter` CLI: $DECLUTTER_CLI, or the workspace's release build (built if
    missing, as the README's main job builds it)."""
    given = os.environ.get("DECLUTTER_CLI")
    if given:
        return pathlib.Path(given)
    path = ROOT / "target" / "release" / "declutter"
    if not path.exists():
        subprocess.run(["cargo", "build", "--release", "--locked", "-q"], cwd=ROOT, check=True)
    return path
