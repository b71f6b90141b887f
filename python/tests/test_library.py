"""The library: scenes, plans, episodes, experiments — against the CLI and the Rust core."""

from __future__ import annotations

import json
import subprocess
import threading

import numpy as np
import pytest

import declutter

from conftest import ROOT, committed_scenes


def test_generate_gives_the_clis_scene(cli):
    scene = declutter.generate(seed=3, obstacles=9)
    out = subprocess.run(
        [cli, "gen", "--preset", "paper", "--seed", "3", "--obstacles", "9"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    assert scene == declutter.Scene.from_json(out)
    assert scene.generated == ("paper", 3)


def test_scene_columns_and_round_trips():
    scene = declutter.Scene.from_file(ROOT / "scenes" / "paper-fig2.json")
    objs = scene.objects
    assert len(objs) == len(scene) == 29
    assert objs.centres.shape == (29, 2) and objs.centres.dtype == np.float64
    assert objs.radii.shape == (29,)
    assert objs.target.sum() == 1 and objs.ids[int(np.argmax(objs.target))] == scene.target_id
    assert declutter.Scene.from_json(scene.to_json()) == scene
    assert declutter.Scene.from_dict(scene.to_dict()) == scene
    import pickle

    assert pickle.loads(pickle.dumps(scene)) == scene


@pytest.mark.parametrize(
    "mutate, names",
    [
        (lambda d: d["objects"][0].update(radius=-0.01), "radius"),
        (lambda d: d["objects"][1].update(id=d["objects"][0]["id"]), "id"),
        (lambda d: d["table"].update(width="wide"), "width"),
        (lambda d: d.update(colour="red"), "colour"),
        (lambda d: d["objects"][0].update(pos=[5.0, 5.0]), None),
    ],
)
def test_a_bad_scene_is_a_value_error_naming_what_is_wrong(mutate, names):
    doc = declutter.generate(seed=1, obstacles=9).to_dict()
    first = doc["objects"][0]["id"]
    mutate(doc)
    with pytest.raises(ValueError) as e:
        declutter.Scene.from_dict(doc)
    message = str(e.value)
    assert "\n" not in message.strip()
    assert (names or first) in message, message


def test_bad_arguments_are_value_errors():
    scene = declutter.generate(seed=1, obstacles=9)
    with pytest.raises(ValueError, match="unknown planner 'fastest'"):
        declutter.plan(scene, "fastest")
    with pytest.raises(ValueError, match="motion"):
        declutter.run(scene, motion="teleport")
    with pytest.raises(ValueError, match="grasp_time"):
        declutter.run(scene, config={"grasp_time": -1.0})
    with pytest.raises(ValueError, match="unknown field"):
        declutter.sim_config({"grasp_tme": 1.0})
    with pytest.raises(ValueError, match="preset"):
        declutter.generate(seed=1, obstacles=9, preset="lattice")


@pytest.mark.parametrize("path", committed_scenes(), ids=lambda p: p.stem)
def test_plan_agrees_with_the_clis_json(cli, path):
    out = subprocess.run(
        [cli, "plan", path, "--planner", "all", "--json"], check=True, capture_output=True, text=True
    ).stdout
    want = json.loads(out)
    scene = declutter.Scene.from_file(path)
    assert [w["planner"] for w in want] == list(declutter.PLANNERS)
    for w in want:
        p = declutter.plan(scene, w["planner"])
        got = p.to_dict()
        for key in ("plan_time_us", "analysis_time_us"):
            w.pop(key)
        assert got == w, w["planner"]
        assert p.relocations == w["relocations"]
        assert np.array_equal(p.path, np.array(w["path"]).reshape(-1, 2))
        assert p.hops == w["hops"] and p.check().feasible == w["feasible"]
        # Left out on boxes and polygons, where the predictions take bounding discs.
        if scene.has_shapes:
            assert "predicted_collisions" not in w
        else:
            assert p.predict() == w["predicted_collisions"]


def test_run_is_deterministic_and_matches_the_cli(cli, tmp_path):
    scene_path = ROOT / "scenes" / "paper-fig2.json"
    out = subprocess.run(
        [cli, "run", scene_path, "--planner", "min-rearrange", "--json"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    want = json.loads(out)
    want = want[0] if isinstance(want, list) else want
    e = declutter.run(scene_path, "min-rearrange", mcap=tmp_path / "run.mcap")
    again = declutter.run(str(scene_path), "min-rearrange")
    assert e.metrics == again.metrics and e.events == again.events
    assert e.metrics == want["metrics"] and e.events == want["events"]
    assert e.success and e.digest == want["metrics"]["digest"]
    assert (tmp_path / "run.mcap").stat().st_size > 10_000


def test_a_recording_to_a_missing_directory_fails_cleanly(tmp_path):
    with pytest.raises(RuntimeError):
        declutter.run(declutter.generate(1, 9), mcap=tmp_path / "no" / "such" / "dir" / "x.mcap")
    assert not (tmp_path / "no").exists()


def test_experiment_rows_are_the_clis_rows(cli, tmp_path):
    rows = declutter.experiment("paper", 9, seeds=range(0, 6), planners=["min-rearrange", "baseline"], as_frame=False)
    subprocess.run(
        [cli, "experiment", "--preset", "paper", "--seeds", "0..6", "--planners", "min-rearrange,baseline",
         "--out", tmp_path / "exp"],
        check=True,
        capture_output=True,
    )
    want = [json.loads(line) for line in (tmp_path / "exp" / "episodes.jsonl").read_text().splitlines()]
    assert rows == want
    one_job = declutter.experiment("paper", 9, seeds=(0, 6), planners=["min-rearrange", "baseline"], jobs=1, as_frame=False)
    assert one_job == rows


def test_experiment_gives_a_dataframe_when_pandas_is_there():
    pd = pytest.importorskip("pandas")
    df = declutter.experiment(seeds=3, planners=declutter.PLANNERS)
    assert isinstance(df, pd.DataFrame) and len(df) == 12
    assert {"seed", "planner", "a", "b", "a_plus_b", "task_time", "success"} <= set(df.columns)


def test_the_gil_is_released_while_simulating():
    ticks = [0]
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks[0] += 1

    t = threading.Thread(target=tick)
    t.start()
    try:
        before = ticks[0]
        declutter.experiment(seeds=20, planners=["baseline"], jobs=1, as_frame=False)
        during = ticks[0] - before
    finally:
        stop.set()
        t.join()
    # Holding the GIL, the sweep (~0.1 s) would let the other thread count only at the
    # call's edges; released, it counts all along.
    assert during > 10_000, during
