"""The client against a live rcssservermj 0.2.1 (``--no-render --sequential``): slow tests.

    python -m pytest -m slow tests/test_rcssmj_live.py

The first run builds the server's own venv (``python -m venv`` + ``pip install
rcsssmj==0.2.1``; it pins mujoco 3.5.0, so never into the project's environment) under
pytest's cache folder, or at ``$RCSSMJ_VENV`` if set; later runs reuse it. Every test starts
its own server on free loopback ports. Checks read the server's own state: the ground-truth
torso pose in the perceptions and the monitor stream's robot and ball positions.

The agent's T1 behaviours (envs.agents.rcssmj.policies) against the numbers of our MuJoCo C
model (docs/league.md): the walk engine at a 0.3 m/s request (1.21 m in 10 s in MuJoCo C),
the getups from lying (they must get up: strict xfail while the library's do not), and the
kick of a placed ball (10.9 m in MuJoCo C). Policies are built (jit-compiled) in
session fixtures before any agent connects: a sequential server drops an agent that is
silent for 5 s. Each test prints what it measured.
"""
import contextlib
import json
import math
import os
import shutil
import sys
import time
import types

import pytest

from envs.agents.rcssmj import AgentClient, JointCommand, MonitorClient, is_lying, robot_spec
from envs.agents.rcssmj.policies import (
    HoldPose,
    Player,
    face_down,
    load_skill_policy,
    load_walk,
    stand_policy,
)
from envs.agents.rcssmj.server import ServerProcess, ensure_server_venv

pytestmark = pytest.mark.slow

TEAM = "oll"
# m: the torso origin stands at about 0.656 (T1) / 0.542 (K1) in the stand pose
STAND_MIN_Z = {"T1": 0.55, "K1": 0.45}
SETTLE = 25  # cycles (0.5 s) to go from the spawn's zero pose to the stand pose


@pytest.fixture(scope="session")
def server_exe(request):
    venv = os.environ.get("RCSSMJ_VENV")
    if not venv:
        cache = getattr(request.config, "cache", None)
        base = (str(cache.mkdir("rcssmj")) if cache is not None
                else os.path.join(os.path.expanduser("~"), ".cache", "oll-rcssmj"))
        venv = os.path.join(base, "rcsssmj-0.2.1-venv")
    return ensure_server_venv(venv, python=sys.executable)


@pytest.fixture
def server(server_exe):
    srv = ServerProcess(server_exe, mode="--sequential").start()
    yield srv
    srv.stop()


@pytest.fixture
def t1(server):
    robot = robot_spec("T1")
    mon = MonitorClient(server.host, server.mport).connect()
    agent = AgentClient(robot, server.host, server.aport, team=TEAM, unum=1).connect()
    agent.wait_first_perception()
    yield types.SimpleNamespace(robot=robot, agent=agent, mon=mon, server=server)
    agent.close()
    mon.close()
    assert server.alive(), f"server died:\n{server.log()}"


def _trace(agent, policy, cycles):
    zs = []
    stats = agent.run(policy, cycles=cycles,
                      on_cycle=lambda k, p: zs.append((p.torso_pos[2], p.up_z)))
    return stats, zs


@pytest.mark.parametrize("model,mode", [("T1", "--sequential"), ("K1", "--sequential"),
                                        ("T1", "")], ids=["T1-sequential", "K1-sequential",
                                                          "T1-realtime"])
def test_stands(server_exe, model, mode):
    robot = robot_spec(model)
    with ServerProcess(server_exe, mode=mode) as srv, \
            MonitorClient(srv.host, srv.mport) as mon, \
            AgentClient(robot, srv.host, srv.aport, team=TEAM, unum=1) as agent:
        agent.wait_first_perception()
        stats, zs = _trace(agent, stand_policy(robot), 250)  # 5 s of simulated time
        assert stats.cycles == 250
        # one perception per 20 ms cycle: none skipped, in real time too
        assert stats.sim_end - stats.sim_start == pytest.approx(250 * 0.02, abs=0.03)
        after = zs[SETTLE:]
        low, up = min(z for z, _ in after), min(u for _, u in after)
        print(f"\n{model} stand ({mode or 'real-time'}): {stats.cycles_per_s:.1f} cycles/s, "
              f"torso z min {low:.3f} / last {zs[-1][0]:.3f} m, up_z min {up:.4f}")
        assert low > STAND_MIN_Z[model] and up > 0.95
        assert not is_lying(agent.last, min_height=robot.lying_height)
        # the monitor stream (the server's scene graph) agrees with the perceptions
        st = mon.wait_for(lambda s: (TEAM, 1) in s.agents, timeout=5)
        body = st.agents[(TEAM, 1)]
        assert body.pos[2] == pytest.approx(agent.last.torso_pos[2], abs=0.02)
        assert body.pos[:2] == pytest.approx(agent.last.torso_pos[:2], abs=0.02)
        assert srv.alive(), srv.log()


def test_t1_placed_lying_is_detected_then_stands_again(t1):
    robot, agent, mon = t1.robot, t1.agent, t1.mon
    _trace(agent, stand_policy(robot), 50)
    assert not is_lying(agent.last, min_height=robot.lying_height)
    # on its back: the torso pitched -90 deg about y (move3d, quaternion w x y z)
    back = (math.cos(-math.pi / 4), 0.0, math.sin(-math.pi / 4), 0.0)
    mon.move_agent(1, TEAM, -3.0, 0.0, 0.25, quat=back)
    _, zs = _trace(agent, stand_policy(robot), 100)
    p = agent.last
    print(f"\nT1 placed lying: torso z {p.torso_pos[2]:.3f} m, up_z {p.up_z:.3f}")
    assert p.torso_pos[:2] == pytest.approx((-3.0, 0.0), abs=0.5)  # the move took effect
    assert is_lying(p) and p.torso_pos[2] < robot.lying_height
    st = mon.wait_for(lambda s: s.agents.get((TEAM, 1)) and s.agents[(TEAM, 1)].up_z < 0.5,
                      timeout=5)
    assert st.agents[(TEAM, 1)].pos[2] < robot.lying_height
    # placed upright again (the move zeroes the joints), the stand holds it
    mon.move_agent(1, "Left", -3.0, 0.0, 0.70, yaw=0.0)
    _, zs = _trace(agent, stand_policy(robot), 150)
    assert min(z for z, _ in zs[SETTLE:]) > STAND_MIN_Z["T1"]
    assert not is_lying(agent.last, min_height=robot.lying_height)


def test_ball_placement_on_the_monitor_stream(t1):
    robot, agent, mon = t1.robot, t1.agent, t1.mon
    _trace(agent, stand_policy(robot), 10)
    assert mon.state.ball.pos == pytest.approx((0.0, 0.0, 0.11), abs=0.02)  # kick-off spot
    mon.place_ball(1.0, -2.0, 0.11)
    _trace(agent, stand_policy(robot), 10)  # sequential: the server steps on our commands
    st = mon.wait_for(lambda s: s.ball and abs(s.ball.pos[0] - 1.0) < 0.02, timeout=5)
    assert st.ball.pos == pytest.approx((1.0, -2.0, 0.11), abs=0.02)
    assert st.play_mode == "BeforeKickOff"


def test_unknown_actuator_refused_before_the_server_sees_it(t1):
    robot, agent = t1.robot, t1.agent
    with pytest.raises(ValueError, match="unknown actuator 'lle9'"):
        agent.step({"lle9": 0.0})
    _trace(agent, stand_policy(robot), 5)  # the connection and the server carry on
    assert t1.server.alive()


def test_play_cli_holds_the_stand(server, capsys):
    from envs.agents.rcssmj.play import main

    rc = main(["--robot", "T1", "--port", str(server.aport), "--cycles", "100", "--json"])
    out = capsys.readouterr().out
    assert rc == 0, out
    import json

    res = json.loads(out)
    assert res["cycles"] == 100 and res["lying"] is False
    assert res["torso_pos"][2] > STAND_MIN_Z["T1"] and res["policy"].startswith("built-in")


# -- the T1's behaviours -------------------------------------------------------------------
FIELD_START = (-5.0, 0.0)  # m: own half, clear of the centre circle and the goals
UPRIGHT_Z = 0.68  # m: torso height for `move` upright (joints zeroed, soles just above)


@pytest.fixture(scope="session")
def t1_walk():
    return load_walk(robot_spec("T1"), None, (0.3, 0.0, 0.0))


@pytest.fixture(scope="session")
def t1_kick():
    return load_skill_policy(robot_spec("T1"), "kick", which="T1_KICK_LEFT")


@pytest.fixture(scope="session")
def t1_getups():
    t1 = robot_spec("T1")
    return {True: load_skill_policy(t1, "getup_front"), False: load_skill_policy(t1, "getup_back")}


def test_t1_walks_forward(t1_walk, t1):
    """0.3 m/s forward for 500 cycles (10 s) after the ramp and 25 cycles standing: the
    walk_in_c measurement of docs/league.md (1.21 m in MuJoCo C, our model)."""
    robot, agent, mon, walk = t1.robot, t1.agent, t1.mon, t1_walk
    mon.move_agent(1, TEAM, *FIELD_START, UPRIGHT_Z)
    _trace(agent, stand_policy(robot), 5)
    walk.reset()
    n = walk.ramp + walk.settle + 500
    trace = []
    stats = agent.run(walk, cycles=n, on_cycle=lambda k, p: trace.append(
        (p.torso_pos, p.up_z, walk.walking)))
    start = trace[walk.ramp + walk.settle - 1][0]  # the last cycle before the request
    end = trace[-1][0]
    dx, dy = end[0] - start[0], end[1] - start[1]
    z_min = min(p[2] for p, _, w in trace if w)
    up_min = min(u for _, u, _ in trace)
    w, x, y, z = agent.last.torso_quat
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    print(f"\nT1 walk 0.3 m/s, {n - walk.ramp - walk.settle} cycles: dx {dx:.3f} m, "
          f"dy {dy:.3f} m, yaw at the end {yaw:.3f} rad, torso z min {z_min:.3f} m, up_z min "
          f"{up_min:.3f}; {stats.cycles} cycles in {stats.wall_s:.1f} s "
          f"({stats.cycles_per_s:.1f}/s)")
    assert stats.cycles == n
    assert start[0] == pytest.approx(FIELD_START[0], abs=0.2)  # the move took effect
    assert dx > 1.0  # MuJoCo C: 1.21 m
    assert abs(dy) < 0.4
    assert z_min > 0.5 and up_min > 0.9  # never fell or stumbled
    st = mon.wait_for(lambda s: s.agents.get((TEAM, 1)) is not None, timeout=5)
    assert st.agents[(TEAM, 1)].pos[0] == pytest.approx(end[0], abs=0.05)  # monitor agrees


def test_t1_kicks_a_placed_ball(t1_kick, t1):
    """Stand at the kick's ballpose (the torso behind and right of the ball), place the
    ball there (monitor), run T1_KICK_LEFT and 2 s of stand: the window of
    envs.booster.skills.measure_kick, run here too on our model in MuJoCo C (10.95 m
    forward with the skill of docs/league.md); then follow the ball until it stops."""
    robot, agent, mon, kick = t1.robot, t1.agent, t1.mon, t1_kick
    ox, oy, oyaw = (float(v) for v in kick.skill.tables_numpy(kick.theta)[1])
    mon.move_agent(1, TEAM, -8.0 + ox, oy, UPRIGHT_Z, yaw=oyaw)
    _trace(agent, stand_policy(robot), 50)
    tx, ty, _ = agent.last.torso_pos
    assert not is_lying(agent.last)
    ball0 = (tx - ox, ty - oy, 0.11)  # the ballpose from where the robot stands
    mon.place_ball(*ball0)
    _trace(agent, stand_policy(robot), 10)
    b0 = mon.wait_for(lambda s: s.ball and abs(s.ball.pos[0] - ball0[0]) < 0.02
                      and abs(s.ball.pos[1] - ball0[1]) < 0.02, timeout=5).ball.pos
    kick.reset()
    t0 = time.perf_counter()
    stats = agent.run(kick, cycles=kick.n_cycles + 100)
    wall = time.perf_counter() - t0
    assert kick.done
    b1 = mon.wait_for(lambda s: s.time is not None, timeout=5).ball.pos
    fallen = is_lying(agent.last)
    _trace(agent, stand_policy(robot), 250)  # 5 s more: the ball comes to rest
    b2 = mon.state.ball.pos
    print(f"\nT1 kick (left): ball {b1[0] - b0[0]:.2f} m forward, {b1[1] - b0[1]:.2f} m left "
          f"after the skill ({kick.cycles} cycles) + 2 s; at rest {b2[0] - b0[0]:.2f} / "
          f"{b2[1] - b0[1]:.2f} m; robot {'fell' if fallen else 'standing'}; "
          f"{stats.cycles} cycles in {wall:.1f} s")
    from envs.booster.skills import measure_kick

    c = measure_kick("T1", "t1_kick", theta=kick.theta, which="T1_KICK_LEFT")
    print(f"MuJoCo C, our model: ball {c['x']:.2f} m forward, {c['y']:.2f} m left; robot "
          f"{'standing' if c['standing_at_end'] else 'fell'}")
    assert b1[0] - b0[0] > 3.0  # the MuJoCo C test's floor
    assert b1[0] - b0[0] == pytest.approx(c["x"], rel=0.25)  # the server agrees with C
    assert abs(b1[1] - b0[1]) < 0.3 * (b1[0] - b0[0])
    assert b2[0] >= b1[0] - 0.05 and b2[2] == pytest.approx(0.11, abs=0.02)
    assert mon.state.play_mode == "BeforeKickOff"  # still on the field, no goal


# A getup counts as in envs.booster.skills: the torso's z axis within 30 deg of vertical and
# its origin above 85 % of the stand height (0.666 m on our model), for 1 s without a
# break, within 6 s of the getup's start.
GETUP_UP_DEG, GETUP_HEIGHT, GETUP_STAY, GETUP_WINDOW = 30.0, 0.85 * 0.666, 1.0, 6.0
LIMP = 150  # cycles (3 s) lying under a limp stand, as lie_down settles in MuJoCo C


def _lying_quat(down: bool):
    """Torso pitched +-90 deg about y: face down (its x axis pointing down) or face up."""
    h = (math.pi if down else -math.pi) / 4
    return (math.cos(h), 0.0, math.sin(h), 0.0)


@contextlib.contextmanager
def _t1_session(server_exe):
    """(monitor, agent): a fresh ``--sequential`` server with one T1 connected; checks that
    the server is still alive at the end."""
    robot = robot_spec("T1")
    with ServerProcess(server_exe, mode="--sequential") as srv, \
            MonitorClient(srv.host, srv.mport) as mon, \
            AgentClient(robot, srv.host, srv.aport, team=TEAM, unum=1) as agent:
        agent.wait_first_perception()
        yield mon, agent
        assert srv.alive(), srv.log()


def _place_lying(robot, mon, agent, down: bool):
    """Place the robot lying (``move3d``) and hold the limp stand ``LIMP`` cycles; the last
    perception."""
    limp = HoldPose({a: JointCommand(robot.stand[a], robot.kp[a] * 0.2, robot.kd[a] * 0.5)
                     for a in robot.actuators}, "limp stand")
    mon.move_agent(1, TEAM, *FIELD_START, 0.25, quat=_lying_quat(down))
    _trace(agent, limp, LIMP)
    return agent.last


@pytest.fixture(scope="module")
def getup_runs(server_exe, t1_getups):
    """Each side once on one server: placed lying (``move3d``), 3 s limp, then the Player
    (stand + getups) for 7 s; per cycle torso z and up_z, and the Player's log."""
    robot = robot_spec("T1")
    out = {}
    with _t1_session(server_exe) as (mon, agent):
        for down in (True, False):
            lying = _place_lying(robot, mon, agent, down)
            player = Player(robot, stand_policy(robot), t1_getups, lying_cycles=5)
            t0 = time.perf_counter()
            stats, zs = _trace(agent, player, 5 + round((GETUP_WINDOW + GETUP_STAY) / 0.02))
            out[down] = types.SimpleNamespace(
                lying=lying, zs=zs[5:], log=list(player.log), stats=stats,
                wall=time.perf_counter() - t0, skill_cycles=t1_getups[down].cycles)
    return out


def _getup_time(zs):
    ok = [u >= math.cos(math.radians(GETUP_UP_DEG)) and z >= GETUP_HEIGHT for z, u in zs]
    n = round(GETUP_STAY / 0.02)
    for k in range(len(ok) - n + 1):
        if all(ok[k:k + n]):
            return (k + 1) * 0.02
    return None


@pytest.mark.parametrize("down", [True, False], ids=["front", "back"])
def test_t1_placed_lying_runs_the_getup_for_its_side(getup_runs, down):
    run = getup_runs[down]
    z_max = max(z for z, _ in run.zs)
    print(f"\nT1 getup {'front' if down else 'back'}: lying torso z {run.lying.torso_pos[2]:.3f}"
          f" m, up_z {run.lying.up_z:.3f}; skill {run.skill_cycles} cycles; torso z max "
          f"{z_max:.3f} m; getup time {_getup_time(run.zs)}; log {run.log}; "
          f"{run.stats.cycles} cycles in {run.wall:.1f} s")
    assert is_lying(run.lying) and face_down(run.lying) == down
    # the Player saw it lying after 5 cycles and started the getup for that side at once
    assert run.log[0] == (5, f"getup {'front' if down else 'back'}")
    assert run.skill_cycles > 50


@pytest.mark.xfail(strict=True, reason="the library's t1_getup_front / t1_getup_back do not "
                   "get up yet (docs/league.md; not in MuJoCo C either): on the server the "
                   "torso never stays upright above 85 % of the stand height for 1 s")
@pytest.mark.parametrize("down", [True, False], ids=["front", "back"])
def test_t1_gets_up_after_being_placed_lying(getup_runs, down):
    """What the getup must do: upright (30 deg) above 85 % of the stand height for 1 s,
    within 6 s of its start."""
    run = getup_runs[down]
    t = _getup_time(run.zs)
    assert t is not None and t <= GETUP_WINDOW, (
        f"not standing for {GETUP_STAY} s within {GETUP_WINDOW} s; torso z max "
        f"{max(z for z, _ in run.zs):.3f} m")


def test_play_cli_walks_from_a_params_folder(server, tmp_path, capsys):
    """play.py --skill walk with --params holding T1_walk.txt (the built-in set copied): the
    walk reads the folder's file and the robot walks from where the server spawned it."""
    from envs.agents.rcssmj.play import main
    from envs.walk import param_file

    shutil.copy(param_file("T1"), tmp_path / "T1_walk.txt")
    rc = main(["--robot", "T1", "--params", str(tmp_path), "--port", str(server.aport),
               "--skill", "walk", "--walk", "0.3", "0", "0", "--cycles", "400", "--json"])
    out = capsys.readouterr().out
    assert rc == 0, out
    res = json.loads(out.strip().splitlines()[-1])
    print(f"\nplay.py --skill walk, 400 cycles: moved {res['moved_m']} m at "
          f"{res['cycles_per_s']} cycles/s, getups {res['getups']}")
    assert str(tmp_path / "T1_walk.txt") in res["policy"]
    assert res["cycles"] == 400 and res["lying"] is False and res["getups"] == 0
    assert res["moved_m"] > 0.4  # 325 cycles of walking at ~0.12 m/s


LEARNED_BACK = "results/t1_gap_2026-12-25/params_back_best"  # the GPU run's g90 best
LEARNED_SECONDS = 9.0  # s from the getup's start: its window, the 1 s release, 2 s standing


@pytest.fixture(scope="module")
def learned_back_getup(server_exe, t1_tasks):
    """The player of ``play.py --skill getup --params LEARNED_BACK`` (the task's after-skill
    stand, the default) and with ``--getup-stand plain``, each placed lying on its back on
    one server (3 s limp, as ``getup_runs``), then the player: 0.5 s lying, the getup and
    ``LEARNED_SECONDS`` from its start; per cycle from the getup's start torso z and up_z."""
    from envs.agents.rcssmj.policies import load_player

    robot = robot_spec("T1")
    players = {s: load_player(robot, LEARNED_BACK, "getup", getup_stand=s)
               for s in ("task", "plain")}
    out = {}
    with _t1_session(server_exe) as (mon, agent):
        for stand, player in players.items():
            _place_lying(robot, mon, agent, False)
            player.reset()
            n = player.lying_cycles  # lying that long (0.5 s), the getup starts
            _, zs = _trace(agent, player, n + round(LEARNED_SECONDS / 0.02))
            out[stand] = types.SimpleNamespace(zs=zs[n:], log=list(player.log))
    return out


def test_the_learned_back_getup_gets_up_on_the_server_with_the_tasks_stand(
        learned_back_getup):
    """The GPU-learned back getup played by the agent (``scripts/play.py --skill getup``):
    with the getup task's after-skill stand, released into the stand at the window's end,
    it is up within 6 s of its start, the Player resumes its stand 7 s after the start, and
    the robot still stands 2 s later; with the plain stand it rises and topples (never 1 s
    upright)."""
    task, plain = learned_back_getup["task"], learned_back_getup["plain"]
    z_max = max(z for z, _ in task.zs)
    print(f"\nlearned back getup, task stand: getup time {_getup_time(task.zs)}, torso z "
          f"max {z_max:.3f} m, log {task.log}; plain stand: {_getup_time(plain.zs)}, "
          f"log {plain.log}")
    assert task.log == [(25, "getup back"), (25 + 350, "up")]
    assert plain.log[0] == (25, "getup back")
    t = _getup_time(task.zs)
    assert t is not None and t <= GETUP_WINDOW
    z, up = task.zs[-1]
    assert z >= GETUP_HEIGHT and up >= math.cos(math.radians(GETUP_UP_DEG))
    assert _getup_time(plain.zs) is None
