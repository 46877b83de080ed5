"""Getup skills on body type 0 in MuJoCo C (envs.skills.sim): stand up within the 4 s window
from lying face down / up, and stay standing through a hold in the stand pose.

The pushed start is `sim.start_pushed`: the standing robot is tipped over the edge of its
soles (forward: lands face down; backward: face up) and comes to rest lying."""
import os

os.environ.setdefault("XLA_FLAGS", "--xla_cpu_enable_concurrency_optimized_scheduler=false")

import numpy as np
import pytest

from envs.skills import SKILL_PARAM_COUNTS
from envs.skills import compiler as C
from envs.skills import fall as F

FACE_DOWN = {"getup_front": True, "getup_back": False}


@pytest.fixture(scope="module")
def world():
    from envs.skills import sim as S

    return S.make_world(0, with_ball=True)


def push_over(world, face_down, speed=2.5):
    """Stand, get pushed over (`sim.start_pushed`), come to rest; returns the getup choice."""
    from envs.skills import sim as S

    S.start_pushed(world, face_down, speed=speed)
    return F.getup_choice(np.asarray(world.sim.obs.torso_quat))


def run(world, name, start="lying", hold=2.0):
    from envs.skills import sim as S

    skill = C.load_skill(name)
    if start == "lying":
        S.start_lying(world, FACE_DOWN[name])
    else:
        side = push_over(world, FACE_DOWN[name])
        assert side == (F.GETUP_FRONT if FACE_DOWN[name] else F.GETUP_BACK)
    n = int(round(skill.duration() / S.CYCLE))
    total = int(round((S.GETUP_WINDOW + hold) / S.CYCLE))
    tr = S.run_skill(world, skill, None, skill_cycles=n, hold_targets=S.stand_pose(0),
                     hold_cycles=max(total - n, 0))
    return S.getup_metrics(tr)


@pytest.mark.parametrize("name", ["getup_front", "getup_back"])
def test_getup_parameter_counts(name):
    assert C.load_skill(name).n_params == SKILL_PARAM_COUNTS[name]


def test_getup_front_stands_from_lying_and_stays_standing(world):
    met = run(world, "getup_front")
    assert met["standing_at_4s"] and met["standing_at_end"], met
    assert not met["fell_after_standing"] and met["time_not_standing"] < 2.0, met


def test_getup_back_stands_from_lying_and_stays_standing(world):
    # getup_back is on its feet at ~1.1 s; its deep squat (~1.5-1.9 s) takes the torso just
    # under the 0.25 m standing height, so `fell_after_standing` is set by that dip; after
    # the rise it stays standing.
    met = run(world, "getup_back")
    assert met["standing_at_4s"] and met["standing_at_end"], met
    assert met["time_to_stand"] < 1.5 and met["time_not_standing"] < 2.0, met


@pytest.mark.parametrize("speed", [2.5, 4.5, 6.0])
@pytest.mark.parametrize("name", ["getup_front", "getup_back"])
def test_pushed_start_falls_onto_the_right_side(world, name, speed):
    side = push_over(world, FACE_DOWN[name], speed=speed)
    obs = world.sim.obs
    assert F.fallen(np.asarray(obs.torso_quat), float(obs.torso_pos[2]))
    assert side == (F.GETUP_FRONT if FACE_DOWN[name] else F.GETUP_BACK)
    assert np.linalg.norm(world.sim.d.qvel[:6]) < 0.3  # came to rest


@pytest.mark.parametrize("name", ["getup_front", "getup_back"])
def test_getup_stands_after_being_pushed_over(world, name):
    met = run(world, name, start="pushed")
    assert met["standing_at_4s"] and met["standing_at_end"], met
    assert met["time_not_standing"] < 2.0, met
    if name == "getup_front":
        assert not met["fell_after_standing"], met
