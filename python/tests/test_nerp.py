"""Tests of the Python module (run by ctest as python.pytest; PYTHONPATH=build/python).

A small generated dataset (nerp datagen through the built executable), the shipped models,
and closed loops through the public interface only: nerp.Env renders, nerp.Planner decides,
the env executes.
"""
import os
import subprocess

import numpy as np
import pytest

import nerp

ROOT = os.environ.get("NERP_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
EXE = os.environ.get("NERP_EXE", os.path.join(ROOT, "build", "tools", "nerp"))
MODEL = os.path.join(ROOT, "models", "default", "core")
COLLISION = os.path.join(ROOT, "models", "default", "collision")
CONFIG = os.path.join(ROOT, "configs", "plan", "nerp.yaml")


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    out = tmp_path_factory.mktemp("data") / "objects-3"
    subprocess.run([EXE, "datagen", "--config", os.path.join(ROOT, "configs", "datagen-val.yaml"),
                    "--out", str(out), "-q", "--problems", "3", "scene.num_objects=3"],
                   check=True, capture_output=True)
    return str(out)


@pytest.fixture(scope="module")
def planner():
    return nerp.Planner(MODEL, COLLISION, CONFIG)


def test_dataset_gives_scenes_views_and_clouds_as_arrays(data):
    d = nerp.Dataset(data)
    assert len(d) == 3
    p = d.problem(1)
    assert len(p["objects"]) == 3
    assert set(p["objects"][0]) >= {"family", "params", "initial", "target"}
    v = p["views"][0]
    assert v["kind"] == "initial" and v["camera_pose"].shape == (4, 4)
    assert len(v["clouds"]) == 3 and v["clouds"][0].shape[1] == 3
    assert v["clouds"][0].dtype == np.float32 and v["colours"][0].dtype == np.uint8
    with pytest.raises(nerp.Error, match="out of range"):
        d.problem(3)
    with pytest.raises(nerp.Error, match="no-such"):
        nerp.Dataset(data + "/no-such")


def run_loop(planner, data, problem, budget=12):
    env = nerp.Env(data, problem, config=CONFIG)
    t = env.target()
    session = planner.start(t["rgb"], t["depth"], t["camera"])
    last, actions = None, []
    for _ in range(budget):
        o = env.observe()
        a = session.step(o["rgb"], o["depth"], last_ok=last, camera=o["camera"])
        actions.append(a)
        if a["status"] == "stop":
            break
        last = env.execute(a) if a["status"] == "move" else None
    return env, session, actions


def test_closed_loop_through_the_public_interface_solves_problems(planner, data):
    solved = 0
    for problem in range(3):
        env, session, actions = run_loop(planner, data, problem)
        assert actions[-1]["status"] == "stop", actions[-1]
        ok = env.success()
        solved += ok["within"][0.01]
        assert session.state["decisions"] == len(actions)
        move = next(a for a in actions if a["status"] == "move")
        for frame in ("table", "camera", "base"):
            assert len(move["delta"][frame]) == 3
        assert move["move"] in ("goal", "storage")
    # The shipped nets solve 3-object problems (a broken net would not).
    assert solved >= 2, solved


def test_same_frames_and_seed_give_the_same_actions(planner, data):
    _, _, a = run_loop(planner, data, 0, budget=2)
    _, _, b = run_loop(planner, data, 0, budget=2)
    for x, y in zip(a, b):
        x.pop("timing_s"), y.pop("timing_s")
    assert a == b


def test_depth_as_uint16_with_a_depth_scale(planner, data):
    env = nerp.Env(data, 0, config=CONFIG)
    t, o = env.target(), env.observe()
    to16 = lambda d: np.round(d / 0.00025).astype(np.uint16)
    cam = dict(t["camera"], depth_scale=0.00025)
    s = planner.start(t["rgb"], to16(t["depth"]), cam)
    a = s.step(o["rgb"], to16(o["depth"]), camera=cam)
    assert a["status"] == "move"


def test_bad_arrays_and_reports_raise_nerp_errors(planner, data):
    env = nerp.Env(data, 0, config=CONFIG)
    t = env.target()
    with pytest.raises(nerp.Error, match="rgb"):
        planner.start(t["rgb"][:, :, :2], t["depth"], t["camera"])
    with pytest.raises(nerp.Error, match="depth is"):
        planner.start(t["rgb"], t["depth"][:10], t["camera"])
    with pytest.raises(nerp.Error, match="no reading"):
        planner.start(t["rgb"], np.zeros_like(t["depth"]), t["camera"])
    with pytest.raises(nerp.Error, match="T_base_camera"):
        planner.start(t["rgb"], t["depth"], dict(t["camera"], T_base_camera=np.eye(3)))
    with pytest.raises(nerp.Error, match="fx"):
        planner.start(t["rgb"], t["depth"], {k: v for k, v in t["camera"].items() if k != "fx"})
    s = planner.start(t["rgb"], t["depth"], t["camera"])
    o = env.observe()
    with pytest.raises(nerp.Error, match="no action is pending"):
        s.step(o["rgb"], o["depth"], last_ok=True)
    s.step(o["rgb"], o["depth"])
    with pytest.raises(nerp.Error, match="has no report"):
        s.step(o["rgb"], o["depth"])
    assert s.state["decisions"] == 1  # a refused step leaves the session as it was
    with pytest.raises(nerp.Error, match="collision="):
        nerp.Env(data, 0, executor="panda")
    with pytest.raises(nerp.Error, match="teleport or panda"):
        nerp.Env(data, 0, executor="robot")
    with pytest.raises(nerp.Error, match="not a move"):
        env.execute({"status": "stop"})


def test_planner_refuses_missing_models():
    with pytest.raises(nerp.Error, match="no-such-model"):
        nerp.Planner("/no-such-model", COLLISION, CONFIG)


def test_the_panda_carries_out_a_planned_move(planner, data):
    env = nerp.Env(data, 0, executor="panda", config=CONFIG, collision=COLLISION)
    t = env.target()
    s = planner.start(t["rgb"], t["depth"], t["camera"])
    o = env.observe()
    a = s.step(o["rgb"], o["depth"], camera=o["camera"])
    assert a["status"] == "move"
    with pytest.raises(nerp.Error, match="session="):
        env.execute(a)
    before = env.success()["mean_error"]
    ok = env.execute(a, session=s)
    if ok:  # the arm put it down near the planned destination: the scene changed
        assert env.last_failure == ""
        assert env.success()["mean_error"] != before
    else:  # a failure says why (no grasp, no ik, collision, timeout, placement)
        assert env.last_failure
    o = env.observe()
    b = s.step(o["rgb"], o["depth"], last_ok=ok, camera=o["camera"])
    with pytest.raises(nerp.Error, match="last decision"):
        env.execute(a, session=s)  # a stale action
    assert b["decision"] == 1
