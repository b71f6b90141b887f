"""The Gymnasium environments: Gymnasium's checker, rollouts, the planner policy against
``declutter.run``, seeding, vector environments."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import declutter
from declutter.envs import OBJECT_FEATURES

ENVS = ["declutter/Retrieval-v0", "declutter/RetrievalMotion-v0"]


def rollout(env, policy, seed, options=None, limit=100_000):
    obs, info = env.reset(seed=seed, options=options)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(env, info))
        assert env.observation_space.contains(obs)
        total += reward
        steps += 1
        if terminated or truncated or steps >= limit:
            return total, steps, terminated, truncated, info


@pytest.mark.parametrize("env_id", ENVS)
@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
def test_gymnasiums_checker_passes(env_id, render_mode):
    env = gym.make(env_id, render_mode=render_mode)
    check_env(env.unwrapped, skip_render_check=render_mode is None)


@pytest.mark.parametrize("env_id", ENVS)
def test_a_random_rollout_ends_and_reports_metrics(env_id):
    env = gym.make(env_id, max_steps=40 if "Motion" in env_id else None)
    total, steps, terminated, truncated, info = rollout(env, declutter.policies.random(0), seed=1)
    assert terminated or truncated
    assert total < 0.0
    m = info["metrics"]
    assert m["relocated"] == info["relocated"] and m["collisions"] == info["collisions"]
    assert m["success"] == info["success"]
    if not info["success"]:
        assert m["failure"]


def test_invalid_actions_move_nothing_and_cost_the_penalty():
    env = gym.make("declutter/Retrieval-v0", invalid_action_penalty=2.5)
    obs, info = env.reset(seed=4)
    blocked = [k for k in range(env.action_space.n) if not info["action_mask"][k]]
    assert blocked and info["action_mask"].sum() > 0
    for a in (blocked[0], env.action_space.n - 1):
        obs2, reward, terminated, truncated, info2 = env.step(a)
        assert reward == -2.5 and info2["invalid_action"]
        assert np.array_equal(obs, obs2) and info2["time"] == 0.0
        assert not terminated and not truncated


@pytest.mark.parametrize("seed", range(8))
def test_the_planner_policy_runs_declutters_episode(seed):
    env = gym.make("declutter/Retrieval-v0")
    for name in ("min-rearrange", "baseline"):
        total, steps, terminated, _, info = rollout(env, declutter.policies.planner(name), seed=seed)
        episode = declutter.run(env.unwrapped.scene, name)
        m, want = info["metrics"], episode.metrics
        assert (m["relocated"], m["collisions"], m["task_time"]) == (
            want["relocated"],
            want["collisions"],
            want["task_time"],
        ), f"seed {seed} {name}"
        assert m["digest"] == want["digest"]
        assert terminated == want["success"]
        # The return ranks as A+B and time do: minus the time, minus 28 s per collision.
        assert total == pytest.approx(-(want["task_time"] + 28.0 * want["collisions"]), rel=1e-9)


def test_the_planner_policy_drives_the_motion_env_to_success():
    env = gym.make("declutter/RetrievalMotion-v0")
    successes = 0
    for seed in range(4):
        total, steps, terminated, truncated, info = rollout(env, declutter.policies.planner(), seed=seed)
        successes += info["success"]
        assert info["metrics"]["relocated"] == info["relocated"]
        assert steps > 100  # a relocation cycle is tens of control steps
    assert successes >= 3


@pytest.mark.parametrize("env_id", ENVS)
def test_a_seed_gives_the_same_episode(env_id):
    runs = []
    for _ in range(2):
        env = gym.make(env_id)
        env.action_space.seed(7)
        obs, info = env.reset(seed=11)
        trace = [obs]
        for _ in range(6):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            trace.append((obs, reward, terminated, truncated))
            if terminated or truncated:
                break
        runs.append(trace)
    assert repr(runs[0]) == repr(runs[1])
    other = gym.make(env_id).reset(seed=12)[0]
    assert repr(other) != repr(runs[0][0])


def test_a_given_scene_is_used():
    scene = declutter.Scene.from_file(declutter_scene("paper-fig2.json"))
    env = gym.make("declutter/Retrieval-v0", max_objects=32)
    obs, info = env.reset(options={"scene": scene})
    k = OBJECT_FEATURES.index
    assert obs[:, k("present")].sum() == len(scene)
    assert np.allclose(obs[: len(scene), : 2], scene.objects.centres.astype(np.float32))
    assert obs[scene.target_index, k("is_target")] == 1.0
    with pytest.raises(ValueError, match="max_objects"):
        gym.make("declutter/Retrieval-v0").reset(options={"scene": scene})


def test_render_draws_the_state():
    env = gym.make("declutter/Retrieval-v0", render_mode="rgb_array", render_size=(200, 160))
    env.reset(seed=2)
    before = env.render()
    assert before.shape == (160, 200, 3) and before.dtype == np.uint8
    env.step(declutter.policies.planner()(env))
    after = env.render()
    assert (before != after).any()  # an obstacle left the table


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_vector_environments(mode):
    envs = gym.make_vec("declutter/Retrieval-v0", num_envs=2, vectorization_mode=mode)
    obs, info = envs.reset(seed=[1, 2])
    assert obs.shape == (2, 16, len(OBJECT_FEATURES))
    actions = np.array([int(np.flatnonzero(m)[0]) for m in info["action_mask"]])
    obs, reward, terminated, truncated, info = envs.step(actions)
    assert reward.shape == (2,) and (reward < 0).all()
    envs.close()


def declutter_scene(name):
    from conftest import SCENES

    return SCENES / name


@pytest.mark.parametrize("shapes", ["boxes", "polygons", "mixed"])
def test_boxes_and_polygons_fit_the_same_observation(shapes):
    env = gym.make("declutter/Retrieval-v0", shapes=shapes, render_mode="rgb_array")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=2)
    k = OBJECT_FEATURES.index
    present = obs[:, k("present")] == 1.0
    kinds = set(obs[present, k("shape_kind")].tolist())
    assert kinds - {0.0}, kinds  # some object is a box or a polygon
    assert np.allclose(obs[present, k("cos")] ** 2 + obs[present, k("sin")] ** 2, 1.0, atol=1e-5)
    boxes = present & (obs[:, k("shape_kind")] == 1.0)
    assert (obs[boxes, k("extent_a")] <= obs[boxes, k("radius")]).all()
    assert info["action_mask"].sum() > 0  # the frontier of the real shapes
    before = env.render()
    total, steps, terminated, truncated, info = rollout(env, declutter.policies.planner(), seed=2)
    # The planner policy's episode is declutter.run's.
    episode = declutter.run(declutter.generate(2, 9, shapes=shapes))
    assert terminated and info["success"] and episode.metrics["success"], info
    assert (info["relocated"], info["collisions"]) == (
        episode.metrics["relocated"],
        episode.metrics["collisions"],
    )
    assert (env.render() != before).any()
    rows = declutter.experiment(seeds=2, shapes=shapes, as_frame=False)
    assert len(rows) == 4
    with pytest.raises(ValueError, match="unknown shapes"):
        gym.make("declutter/Retrieval-v0", shapes="ellipses")
