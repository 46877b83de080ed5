"""The client against a live rcssservermj 0.2.1 (``--no-render --sequential``): slow tests.

    python -m pytest -m slow tests/test_rcssmj_live.py

The first run builds the server's own venv (``python -m venv`` + ``pip install
rcsssmj==0.2.1``; it pins mujoco 3.5.0, so never into the project's environment) under
pytest's cache folder, or at ``$RCSSMJ_VENV`` if set; later runs reuse it. Every test starts
its own server on free loopback ports. Checks read the server's own state: the ground-truth
torso pose in the perceptions and the monitor stream's robot and ball positions.

Missing: walk, getup and kick checks for T1 -- no T1 walk, getup or kick exists in this
repository yet (see docs/league.md); the tests below are what the stand allows.
"""
import math
import os
import sys
import types

import pytest

from envs.agents.rcssmj import AgentClient, MonitorClient, is_lying, robot_spec
from envs.agents.rcssmj.policies import stand_policy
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
