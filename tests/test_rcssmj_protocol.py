"""The RCSSServerMJ client's protocol layer, offline: framing, parsing, effectors, monitor.

The recorded streams in tests/data were captured from rcssservermj 0.2.1 (``--no-render
--sequential``, one T1 ``(init T1 Rec 1)`` holding the stand pose; see tests/data/README.md).
"""
import math
import os
import socket
import threading

import mujoco
import numpy as np
import pytest

from envs.agents.rcssmj import (
    AgentClient,
    FrameDecoder,
    JointCommand,
    ProtocolError,
    SceneTracker,
    effector_message,
    encode,
    init_message,
    is_lying,
    parse_perception,
    robot_spec,
    sexp,
)
from envs.agents.rcssmj.effectors import beam_message
from envs.agents.rcssmj.framing import recv_message, send_message
from envs.agents.rcssmj.perception import Perception
from envs.agents.rcssmj.policies import Player, face_down, load_policy, stand_policy
from envs.agents.rcssmj.robots import sensor_of

DATA = os.path.join(os.path.dirname(__file__), "data")


def _read(name):
    with open(os.path.join(DATA, name), "rb") as f:
        return f.read()


def _perceptions():
    return FrameDecoder().feed(_read("rcssmj_T1_perceptions.bin"))


# -- framing -----------------------------------------------------------------------------
def test_framing_round_trip_and_split_packets():
    msgs = ["(time (now 1.0))", "", "(x ü)", "(" + "a " * 5000 + ")"]
    stream = b"".join(encode(m) for m in msgs)
    assert stream[:4] == len(msgs[0]).to_bytes(4, "big")
    want = [m.encode() for m in msgs]
    for step in (1, 2, 3, 5, 7, 1000, len(stream)):  # every split, byte by byte included
        dec, got = FrameDecoder(), []
        for i in range(0, len(stream), step):
            got += dec.feed(stream[i:i + step])
        assert got == want and dec.pending == 0


def test_framing_recorded_stream_byte_by_byte():
    raw = _read("rcssmj_T1_perceptions.bin")
    dec, got = FrameDecoder(), []
    for i in range(len(raw)):
        got += dec.feed(raw[i:i + 1])
    assert got == _perceptions() and len(got) == 4


def test_framing_over_a_socket_pair():
    a, b = socket.socketpair()
    try:
        payload = "(" + "x " * 40000 + ")"
        t = threading.Thread(target=send_message, args=(a, payload))
        t.start()
        assert recv_message(b) == payload.encode()
        t.join()
        a.sendall(encode("(ok)")[:3])
        a.close()
        with pytest.raises(ConnectionError, match="closed"):
            recv_message(b)
    finally:
        b.close()


def test_framing_refuses_absurd_length():
    with pytest.raises(ProtocolError, match="not a framed stream") as e:
        FrameDecoder().feed(b"(ini")  # text sent without a prefix
    assert "\n" not in str(e.value)


# -- s-expressions and perceptions -------------------------------------------------------
def test_sexp_parse():
    assert sexp.parse("(a 1 (b 2))(c)") == [["a", "1", ["b", "2"]], ["c"]]
    assert sexp.parse(b"") == []


@pytest.mark.parametrize("text,match", [
    ("(a (b 1)", "never closed"),
    ("(a))", "unexpected '\\)'"),
    ("junk (a)", "outside any expression"),
    (b"(a \xff)", "not UTF-8"),
])
def test_sexp_malformed_one_line(text, match):
    with pytest.raises(ProtocolError, match=match) as e:
        sexp.parse(text)
    assert "\n" not in str(e.value)


def test_parse_recorded_perception():
    first, second = (parse_perception(m) for m in _perceptions()[:2])
    assert first.time == pytest.approx(2.21) and first.game_time == 0.0
    assert first.play_mode == "BeforeKickOff" and first.team_left == "Rec"
    assert first.team_right is None and (first.score_left, first.score_right) == (0, 0)
    assert first.torso_pos == (-3.0, 21.0, 0.673)
    assert len(first.torso_quat) == 4 and first.up_z == pytest.approx(1.0, abs=1e-3)
    t1 = robot_spec("T1")
    assert set(first.joint_pos) == set(t1.sensors.values()) == set(first.joint_vel)
    assert first.seen is None and second.seen is not None  # vision every 2nd cycle
    ball = second.seen["B"]
    assert ball.distance == pytest.approx(21.11, abs=0.05)
    assert abs(ball.azimuth) < math.radians(60)  # the camera's cone, now in rad
    assert first.unknown == () and not is_lying(first)
    # units: the wire's degrees come back as radians
    raw = _perceptions()[3].decode()
    deg = float(raw.split("(n q_llj4)(ax ")[1].split(")")[0])
    assert parse_perception(raw).joint_pos["q_llj4"] == pytest.approx(math.radians(deg))
    angles = t1.joint_angles(parse_perception(raw))
    assert angles["lle4"] == pytest.approx(math.radians(deg))


def test_parse_recorded_seen_player():
    (msg,) = FrameDecoder().feed(_read("rcssmj_T1_seen_player.bin"))
    p = parse_perception(msg)
    (pl,) = p.players
    assert (pl.team, pl.unum) == ("Opp", 2) and set(pl.parts) == {"head", "lfoot", "rfoot"}
    assert pl.parts["head"].distance == pytest.approx(1.8, abs=0.01)  # placed 2 m ahead
    assert pl.parts["head"].azimuth == pytest.approx(math.radians(6.37))
    assert (p.team_left, p.team_right) == ("Rec", "Opp") and "B" in p.seen


def test_parse_seen_players_and_lying():
    msg = ("(time (now 3.5))(quat (n torso_quat) (q 0.7071 0 0.7071 0))"
           "(pos (n torso_pos) (p 1 2 0.14))"
           "(See (B (pol 2.0 10 -5))(P (team Opp)(id 7)(head (pol 3 20 1))(lfoot (pol 3.1 21 -9))))"
           "(MIC hear_a (30 aGk=))(NEW (x 1))")
    p = parse_perception(msg)
    assert p.seen["B"].azimuth == pytest.approx(math.radians(10))
    (pl,) = p.players
    assert (pl.team, pl.unum) == ("Opp", 7) and set(pl.parts) == {"head", "lfoot"}
    assert p.heard and p.unknown == ("NEW",)  # unknown tags are kept, not fatal
    assert p.up_z == pytest.approx(0.0, abs=1e-3) and is_lying(p)


@pytest.mark.parametrize("msg,match", [
    ("", "empty perception"),
    ("(GS (t 0)(pm PlayOn))", "without \\(time"),
    ("(time (now abc))", "not a number"),
    ("(time (now 1))(pos (n torso_pos) (p 1 2))", "expected 3 numbers"),
    ("(time (now 1))(HJ (ax 1)(vx 0))", "\\(n <name>\\) missing"),
    ("(time (now 1))(quat (n q) (q 1 0 0 nan))", "non-finite"),
    ("(time (now 1))(GS (sl x))", "not an integer"),
    ("(error)", "failed to encode"),
    ("(time (now 1)", "never closed"),
])
def test_malformed_perceptions_one_line(msg, match):
    with pytest.raises(ProtocolError, match=match) as e:
        parse_perception(msg)
    assert "\n" not in str(e.value)


# -- effectors ---------------------------------------------------------------------------
def test_effector_message_units_and_order():
    t1 = robot_spec("T1")
    cmds = {a: JointCommand(0.0, 1.0, 0.1) for a in t1.actuators}
    cmds["lle4"] = JointCommand(math.pi / 2, 200.0, 5.0, dq=math.radians(-30), tau=1.5)
    msg = effector_message(cmds, t1.actuators)
    exprs = sexp.parse(msg)
    assert [e[0] for e in exprs] == list(t1.actuators) and len(exprs) == 23
    assert ["lle4", "90", "-30", "200", "5", "1.5"] in exprs
    assert all(len(e) == 6 for e in exprs)


def test_effector_validation():
    t1 = robot_spec("T1")
    ok = {a: JointCommand(0.0, 1.0, 0.1) for a in t1.actuators}
    with pytest.raises(ValueError, match="unknown actuator 'lle7'.*closest: lle") as e:
        effector_message({**ok, "lle7": JointCommand(0, 1, 0)}, t1.actuators)
    assert "\n" not in str(e.value)
    with pytest.raises(ValueError, match="unknown actuator 'te1'"):  # T1 only, not K1
        effector_message({"te1": JointCommand(0, 1, 0)}, robot_spec("K1").actuators,
                         require_all=False)
    with pytest.raises(ValueError, match="no command for actuators he1"):
        effector_message({a: c for a, c in ok.items() if a != "he1"}, t1.actuators)
    with pytest.raises(ValueError, match="lae1: q=nan"):
        effector_message({**ok, "lae1": JointCommand(float("nan"), 1, 0)}, t1.actuators)
    with pytest.raises(ValueError, match="gains must be >= 0"):
        effector_message({**ok, "lae1": JointCommand(0, -1, 0)}, t1.actuators)


def test_init_and_beam_messages():
    assert init_message("T1", "oll", 3) == "(init T1 oll 3)"
    for bad in [("T1", "two words", 1), ("T1", "a)", 1), ("T1", "oll", 0), ("T1", "oll", 1.5)]:
        with pytest.raises(ValueError):
            init_message(*bad)
    assert beam_message(-3.0, 1.0, math.pi / 2) == "(beam -3 1 90)"


def test_robot_tables():
    t1, k1 = robot_spec("T1"), robot_spec("K1")
    assert len(t1.actuators) == 23 and len(k1.actuators) == 22
    assert sensor_of("lle4") == "q_llj4" and sensor_of("he1") == "q_hj1" and t1.sensors["te1"] == "q_tj1"
    assert all(abs(t1.stand[a]) < 1.6 for a in t1.actuators)
    with pytest.raises(ValueError, match="unknown robot 'NAO'"):
        robot_spec("NAO")


def test_client_fills_full_set_and_refuses_unknown_names():
    t1 = robot_spec("T1")
    c = AgentClient(t1, port=1)  # never connected
    full = c.commands({"lle4": 0.5})
    assert list(full) == list(t1.actuators)
    assert full["lle4"].q == 0.5 and full["he1"].q == t1.stand["he1"]
    assert full["lle4"].kp == t1.kp["lle4"]
    with pytest.raises(ValueError, match="unknown actuator 'knee'"):
        c.commands({"knee": 0.1})
    with pytest.raises(ValueError, match="team name"):
        AgentClient(t1, team="has space")


def test_load_policy_default_and_missing_dir(tmp_path):
    t1 = robot_spec("T1")
    pol = load_policy(t1, str(tmp_path))  # no T1_stand.txt: the built-in stand
    assert pol.source.startswith("built-in") and pol(None) == stand_policy(t1).commands
    with pytest.raises(FileNotFoundError, match="not a directory"):
        load_policy(t1, str(tmp_path / "nope"))


def test_load_policy_from_param_file(tmp_path):
    pytest.importorskip("jax")  # oll.params (the one reader of the format) imports jax
    from oll.params import ParamError

    t1 = robot_spec("T1")
    (tmp_path / "T1_stand.txt").write_text("lle4\t0.5\nkp.lle4\t150\n")
    pol = load_policy(t1, str(tmp_path))
    assert pol.commands["lle4"] == JointCommand(0.5, 150.0, t1.kd["lle4"])
    (tmp_path / "T1_stand.txt").write_text("knee\t0.5\n")
    with pytest.raises(ParamError, match="knee"):
        load_policy(t1, str(tmp_path))


# -- monitor stream ----------------------------------------------------------------------
def test_scene_tracker_recorded_stream():
    msgs = FrameDecoder().feed(_read("rcssmj_monitor.bin"))
    tr = SceneTracker()
    balls = []
    for m in msgs:
        tr.feed(m)
        balls.append(tr.state.ball.pos)
    st = tr.state
    assert st.full_graphs == 1 and st.messages == len(msgs) == 17
    assert st.play_mode == "BeforeKickOff" and st.time == pytest.approx(2.88)
    assert balls[0] == pytest.approx((0.0, 0.0, 0.11), abs=0.01)  # kick-off spot
    assert balls[-1] == pytest.approx((1.0, 2.0, 0.11), abs=0.01)  # after (ball (pos 1 2 0.11))
    body = st.agents[("Rec", 1)]
    assert body.pos[2] > 0.6 and body.up_z > 0.99  # the T1 standing, as in its perceptions


@pytest.mark.parametrize("msg,match", [
    ("(hello)", "not an RSMP message"),
    ("((RSMP 1 0)((sg 1 0)half(nd)))", "neither full nor diff"),
    ("((RSMP 1 0)((sg 1 0)full(nd TRF(SLT 1 2)(nd DSC(ball)(nd TRF(SLT 1 2 3))))))", "SLT with 3"),
])
def test_scene_tracker_malformed(msg, match):
    with pytest.raises(ProtocolError, match=match):
        SceneTracker().feed(msg)


# -- the loops against a fake server replaying the recordings ----------------------------
class _FakeServer:
    """One TCP connection on a free loopback port: sends ``frames`` (one per received
    message after the first, like --sequential), records what the client sends."""

    def __init__(self, frames, reply=True):
        self.frames, self.reply, self.got = list(frames), reply, []
        self.lsock = socket.create_server(("127.0.0.1", 0))
        self.port = self.lsock.getsockname()[1]
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        conn, _ = self.lsock.accept()
        with conn:
            try:
                if self.reply:
                    self.got.append(recv_message(conn))  # init
                for f in self.frames:
                    conn.sendall(encode(f))
                    if self.reply:
                        self.got.append(recv_message(conn))
            except (ConnectionError, OSError):
                pass
        self.lsock.close()


def _free_port():
    with socket.create_server(("127.0.0.1", 0)) as s:
        return s.getsockname()[1]


def test_agent_loop_sends_the_full_set_per_perception():
    t1 = robot_spec("T1")
    srv = _FakeServer(_perceptions())
    seen = []
    with AgentClient(t1, port=srv.port, team="Rec", unum=1) as agent:
        first = agent.wait_first_perception()
        stats = agent.run(lambda p: seen.append(p.time) or {"lle4": 0.5}, cycles=3)
    srv.thread.join(5)
    assert first.time == pytest.approx(2.21) and stats.cycles == 3
    assert seen == pytest.approx([2.21, 2.23, 2.25])  # the policy saw every perception
    assert srv.got[0] == b"(init T1 Rec 1)"
    for msg in srv.got[1:4]:
        exprs = sexp.parse(msg)
        assert [e[0] for e in exprs] == list(t1.actuators)  # all 23, every cycle
        assert exprs[t1.actuators.index("lle4")][:3] == ["lle4", "28.6479", "0"]  # 0.5 rad


def test_agent_loop_until_the_server_closes():
    srv = _FakeServer(_perceptions())
    with AgentClient(robot_spec("T1"), port=srv.port) as agent:
        stats = agent.run(stand_policy(robot_spec("T1")))  # cycles=None: until closed
    assert stats.cycles == 3  # 4 perceptions: the first, then one per command


def test_agent_refused_init_is_one_line():
    srv = _FakeServer([], reply=False)  # closes without a perception
    with AgentClient(robot_spec("T1"), port=srv.port) as agent, \
            pytest.raises(ConnectionError, match="after \\(init T1 oll 1\\)") as e:
        agent.wait_first_perception()
    assert "\n" not in str(e.value)


def test_monitor_client_tracks_a_stream():
    from envs.agents.rcssmj import MonitorClient

    srv = _FakeServer(FrameDecoder().feed(_read("rcssmj_monitor.bin")), reply=False)
    with MonitorClient(port=srv.port) as mon:
        st = mon.wait_for(lambda s: s.messages == 17, timeout=10)
        assert st.ball.pos == pytest.approx((1.0, 2.0, 0.11), abs=0.01)
        with pytest.raises(ValueError, match="non-finite"):
            mon.place_ball(float("nan"), 0, 0)
        with pytest.raises(ProtocolError):
            mon.send("(agent (unum 1)")  # malformed: refused before sending


def test_play_cli_errors_are_one_line(capsys):
    from envs.agents.rcssmj.play import main

    for port in (_FakeServer([], reply=False).port, _free_port()):  # refused init; nobody
        assert main(["--port", str(port), "--cycles", "1", "--no-getup"]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("play.py: error:") and "\n" not in err
    assert main(["--params", "/nonexistent/dir", "--port", "1"]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_play_cli_parser_skills():
    from envs.agents.rcssmj.play import parser

    a = parser().parse_args(["--skill", "walk", "--walk", "0.2", "0", "-0.1"])
    assert a.skill == "walk" and a.walk == [0.2, 0.0, -0.1] and not a.no_getup
    a = parser().parse_args([])
    assert a.skill == "stand" and tuple(a.walk) == (0.3, 0.0, 0.0) and a.kick_foot == "left"
    with pytest.raises(SystemExit):
        parser().parse_args(["--skill", "dance"])


# -- the player's policies (offline) ---------------------------------------------------------
def _quat_pitch(angle):
    return (math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0)


def test_face_down_and_lying_from_the_quaternion():
    up = Perception(time=0.0, torso_quat=(1.0, 0.0, 0.0, 0.0), torso_pos=(0, 0, 0.65))
    front = Perception(time=0.0, torso_quat=_quat_pitch(math.pi / 2), torso_pos=(0, 0, 0.13))
    back = Perception(time=0.0, torso_quat=_quat_pitch(-math.pi / 2), torso_pos=(0, 0, 0.01))
    assert not is_lying(up) and is_lying(front) and is_lying(back)
    assert face_down(front) and not face_down(back)


class _Stub:
    """A policy that counts its calls and resets; ``cycles`` long when it is a skill."""

    def __init__(self, name, cycles=None):
        self.name, self.cycles, self.resets, self.k = name, cycles, 0, 0

    def reset(self):
        self.resets += 1
        self.k = 0

    @property
    def done(self):
        return self.cycles is not None and self.k >= self.cycles

    def __call__(self, p):
        self.k += 1
        return self.name


def test_player_gets_up_for_its_side_then_resumes():
    up = Perception(time=0.0, torso_quat=(1.0, 0.0, 0.0, 0.0))
    front = Perception(time=0.0, torso_quat=_quat_pitch(math.pi / 2))
    main, gf, gb = _Stub("walk"), _Stub("front", cycles=4), _Stub("back", cycles=4)
    pl = Player(robot_spec("T1"), main, {True: gf, False: gb}, lying_cycles=3)
    assert [pl(up) for _ in range(2)] == ["walk", "walk"] and main.resets == 1
    # lying face down: main until it has lied 3 cycles, then the front getup
    assert [pl(front) for _ in range(3)] == ["walk", "walk", "front"]
    assert pl.log == [(5, "getup front")] and pl.getup_count == 1
    # the skill's 4 cycles, then 3 cycles after it (its stand), then it decides
    assert [pl(up) for _ in range(6)] == ["front"] * 6
    assert pl(up) == "walk" and main.resets == 2  # the walk again, from its start
    assert pl.log[-1] == (12, "up")
    # still lying after a getup: the getup again
    for _ in range(3 + 7):
        pl(front)
    assert [e for _, e in pl.log] == ["getup front", "up", "getup front", "getup front again"]


def test_player_after_a_one_shot_skill_resumes_with_what_follows_it():
    up = Perception(time=0.0, torso_quat=(1.0, 0.0, 0.0, 0.0))
    back = Perception(time=0.0, torso_quat=_quat_pitch(-math.pi / 2))
    kick = _Stub("kick", cycles=2)
    kick.after = _Stub("stand")
    gb = _Stub("back", cycles=1)
    pl = Player(robot_spec("T1"), kick, {True: _Stub("front", 1), False: gb}, lying_cycles=1)
    assert [pl(up), pl(back), pl(up), pl(up)] == ["kick", "back", "back", "stand"]
    assert pl.log == [(2, "getup back"), (4, "up")] and kick.resets == 1  # no second kick


def test_walk_params_from_a_file(tmp_path):
    pytest.importorskip("jax")
    from envs.agents.rcssmj.policies import walk_params
    from envs.walk import param_file, walk_param_dict
    from oll.params import ParamError

    base, src = walk_params("T1")
    assert src == param_file("T1")
    assert float(base.step_height) == walk_param_dict("T1")["step_height"]
    f = tmp_path / "T1_walk.txt"
    f.write_text("utwalk_step_height\t40\nphase_length\t0.2\nsprint_step_height\t99\n")
    p, src = walk_params("T1", str(f))
    assert src == str(f) and float(p.step_height) == 40.0 and float(p.phase_length) == pytest.approx(0.2)
    assert float(p.walk_height) == float(base.walk_height)  # the rest: the built-in set
    f.write_text("utwalk_step_hieght\t40\n")
    with pytest.raises(ParamError, match="step_hieght"):
        walk_params("T1", str(f))
    # a training run's file of the T1 curriculum (its walk block is t1_walk) reads as well
    f.write_text("# layer T1_Walk_ToTarget\nt1_walk.step_height\t35\nt1_kick.kk4_w\t0.5\n")
    with pytest.raises(ParamError, match="t1_kick.kk4_w"):
        walk_params("T1", str(f))
    f.write_text("# layer T1_Walk_ToTarget\nt1_walk.step_height\t35\n")
    assert float(walk_params("T1", str(f))[0].step_height) == 35.0


def test_skill_policy_reads_the_params_folder(tmp_path):
    pytest.importorskip("jax")
    from envs.agents.rcssmj.policies import load_player, load_skill_policy
    from envs.skills.language import SkillSyntaxError

    t1 = robot_spec("T1")
    (tmp_path / "t1_kick.params").write_text("kk4_w\t0.5\n")
    kick = load_skill_policy(t1, "kick", str(tmp_path), which="T1_KICK_LEFT")
    assert str(tmp_path / "t1_kick.params") in kick.source
    assert kick.theta[kick.skill.param_index("kk4_w")] == 0.5
    # from the perceived pose: commands for every actuator with the stand gains
    p = Perception(time=0.0, joint_pos={s: 0.0 for s in t1.sensors.values()})
    cmds = kick(p)
    assert set(cmds) == set(t1.actuators) and cmds["lle4"].kp == t1.kp["lle4"]
    assert kick.cycles == round(kick.skill.duration(kick.theta) / 0.02)
    while not kick.done:
        kick(p)
    assert kick(p) == stand_policy(t1).commands  # then the stand
    (tmp_path / "t1_kick.params").write_text("kk9_w\t0.5\n")
    with pytest.raises(SkillSyntaxError, match="t1_kick.params:1.*kk9_w"):
        load_skill_policy(t1, "kick", str(tmp_path))
    with pytest.raises(ValueError, match="unknown skill 'dance'"):
        load_player(t1, None, "dance")


def test_stand_first_holds_the_stand_before_the_skill(t1):
    """``play.py --stand-first N``: N cycles of the stand pose, then the skill; the delayed
    kick resumes with the stand after a getup, as the kick itself does; negative N refused."""
    from envs.agents.rcssmj.play import main, parser
    from envs.agents.rcssmj.policies import load_player

    assert parser().parse_args(["--stand-first", "50"]).stand_first == 50
    with pytest.raises(SystemExit):
        main(["--stand-first", "-1"])
    t1 = robot_spec("T1")
    p = Perception(time=0.0, joint_pos={s: 0.0 for s in t1.sensors.values()})
    stand = stand_policy(t1).commands
    plain = load_player(t1, None, "kick", getups=False)
    delayed = load_player(t1, None, "kick", getups=False, stand_first=3)
    first = plain(p)
    assert first != stand  # the kick moves at once ...
    assert [delayed(p) for _ in range(3)] == [stand] * 3  # ... after 3 cycles of stand here
    assert delayed(p) == first
    assert delayed.resume is delayed.main.after  # after a getup: the stand, not the kick
    from envs.agents.rcssmj.policies import Delayed

    assert isinstance(delayed.main, Delayed)
    assert not isinstance(load_player(t1, None, "stand", stand_first=3).main, Delayed)


# -- the after-getup stand -------------------------------------------------------------------
def test_after_getup_stand_crouches_and_leans_the_ankles_against_the_torso(t1):
    """The getup tasks' after-skill stand from a perception: upright and still, the stand
    crouched (hip and ankle pitch -c, knee +2c); a forward lean and pitch rate move only the
    ankle pitch targets, by lean_gain rad per rad and rate_gain per rad/s; all gains zero,
    the stand itself; bad gains, a K1 or a perception without gyro are refused."""
    from envs.agents.rcssmj.errors import ProtocolError
    from envs.agents.rcssmj.policies import AfterGetupStand

    t1 = robot_spec("T1")
    a = AfterGetupStand(t1)
    assert (a.crouch_deg, a.lean_gain, a.rate_gain) == (20.0, 1.0, 0.05)
    i = {n: t1.actuators.index(n) for n in t1.actuators}
    still = Perception(time=0.0, torso_quat=(1.0, 0.0, 0.0, 0.0), gyro=(0.0, 0.0, 0.0))
    d = a.targets(still) - a.stand_q
    c = math.radians(20.0)
    for side in "lr":
        assert d[[i[side + "le1"], i[side + "le4"], i[side + "le5"]]] == pytest.approx(
            [-c, 2 * c, -c])
    others = [k for k in range(len(d)) if t1.actuators[k][1:] not in ("le1", "le4", "le5")]
    assert np.all(d[others] == 0.0)
    lean = 0.1  # rad, forward: the torso's z axis tipped towards its heading (+x)
    tilted = Perception(time=0.0, torso_quat=_quat_pitch(lean), gyro=(0.0, 0.3, 0.0))
    e = a.targets(tilted) - a.targets(still)
    ankles = [i["lle5"], i["rle5"]]
    assert e[ankles] == pytest.approx([lean + 0.05 * 0.3] * 2, abs=1e-9)
    assert np.all(np.delete(e, ankles) == 0.0)
    cmd = a(tilted)
    assert cmd["lle5"].kp == t1.kp["lle5"] and cmd["lle5"].kd == t1.kd["lle5"]
    assert np.all(AfterGetupStand(t1, None, 0, 0, 0).targets(tilted) == a.stand_q)
    with pytest.raises(ValueError, match="after_crouch_deg must be in"):
        AfterGetupStand(t1, crouch_deg=45)
    with pytest.raises(ValueError, match="K1 has no getup"):
        AfterGetupStand(robot_spec("K1"))
    with pytest.raises(ProtocolError, match="gyro"):
        a.targets(Perception(time=0.0, torso_quat=(1.0, 0.0, 0.0, 0.0)))


def test_after_getup_stand_reads_the_perception_as_the_c_replay_reads_the_state(t1):
    """The agent's targets from the server's sensors (the torso site's framequat and gyro in
    a perception) equal the MuJoCo C replays' from the state (torso xmat, the free joint's
    body-frame rate): one convention for lean and pitch rate in every place."""
    from envs.agents.rcssmj.policies import AfterGetupStand
    from envs.booster.model import build_model
    from envs.booster.sim import CSim
    from envs.booster.tasks import common

    sim = CSim(build_model("T1"), "T1")
    q = sim.d.qpos.copy()
    root = int(sim.m.jnt_qposadr[sim.m.body(sim.torso).jntadr[0]])
    root_v = int(sim.m.jnt_dofadr[sim.m.body(sim.torso).jntadr[0]])
    q[root + 3:root + 7] = (0.95, 0.08, 0.28, 0.1) / np.linalg.norm((0.95, 0.08, 0.28, 0.1))
    sim.reset(q)
    sim.d.qvel[root_v + 3:root_v + 6] = (0.4, -1.3, 0.7)
    mujoco.mj_forward(sim.m, sim.d)
    quat = sim.d.sensor("torso_quat").data.copy()
    gyro = sim.d.sensor("torso_gyro").data.copy()
    spec = robot_spec("T1")
    p = Perception(time=0.0, torso_quat=tuple(quat), gyro=tuple(gyro))
    want = common.after_skill_command_c(sim, 20.0, 1.0, 0.05).q
    got = AfterGetupStand(spec).targets(p)
    order = [list(spec.actuators).index(a) for a in common.BC.actuators("T1")]
    assert got[order] == pytest.approx(np.asarray(want), abs=1e-9)
    assert common.forward_tilt(sim.d.xmat[sim.torso].reshape(3, 3)) > 0.3  # a real lean


def test_player_holds_the_after_getup_stand_for_the_tasks_window(t1):
    """``load_player``: the T1's getups end with the after-getup stand, held to 6 s (300
    cycles) from a getup's start and released over 1 s, and the Player decides then
    (``getup_stand='task'``, the default), or with the stand 0.5 s after the skill
    (``plain``); a Player with ``settle_cycles`` waits."""
    from envs.agents.rcssmj.play import parser
    from envs.agents.rcssmj.policies import AfterGetupStand, HoldPose, load_player

    t1 = robot_spec("T1")
    task = load_player(t1, None, "getup")
    assert task.settle_cycles == 300 + 50  # the window, then 1 s of release
    for g in task.getups.values():
        assert isinstance(g.after, AfterGetupStand) and g.after.release_cycles == 50
        assert g.after.hold_cycles == 300 - g.n_cycles  # to the window's end
    assert "crouched 20 deg" in task.source
    plain = load_player(t1, None, "getup", getup_stand="plain")
    assert plain.settle_cycles == 0
    assert all(isinstance(g.after, HoldPose) for g in plain.getups.values())
    with pytest.raises(ValueError, match="unknown getup stand 'lean'"):
        load_player(t1, None, "getup", getup_stand="lean")
    assert load_player(robot_spec("K1"), None, "stand").getups == {}  # no K1 getups
    assert parser().parse_args([]).getup_stand == "task"
    assert parser().parse_args(["--getup-stand", "plain"]).getup_stand == "plain"
    # the decision waits for settle_cycles from the getup's start
    up = Perception(time=0.0, torso_quat=(1.0, 0.0, 0.0, 0.0))
    front = Perception(time=0.0, torso_quat=_quat_pitch(math.pi / 2))
    main, gf = _Stub("walk"), _Stub("front", cycles=4)
    pl = Player(t1, main, {True: gf, False: _Stub("back", 4)}, lying_cycles=1,
                settle_cycles=10)
    assert pl(front) == "front" and pl.log == [(1, "getup front")]
    assert [pl(up) for _ in range(9)] == ["front"] * 9  # 4 skill + after, to 10 from start
    assert pl(up) == "walk" and pl.log[-1] == (11, "up")


def test_after_getup_stand_releases_into_the_stand(t1):
    """``hold_cycles`` calls of the full crouch and gains, then ``release_cycles`` of a
    linear ramp down, then the stand exactly; ``reset`` holds again; negative counts refused."""
    from envs.agents.rcssmj.policies import AfterGetupStand

    t1 = robot_spec("T1")
    a = AfterGetupStand(t1, hold_cycles=2, release_cycles=4)
    p = Perception(time=0.0, torso_quat=_quat_pitch(0.1), gyro=(0.0, 0.2, 0.0))
    full = a.targets(p) - a.stand_q
    i = t1.actuators.index("lle1")
    got = [a(p)["lle1"].q - a.stand_q[i] for _ in range(8)]
    assert got == pytest.approx([full[i] * f for f in (1, 1, 0.75, 0.5, 0.25, 0, 0, 0)])
    assert a(p) == {n: JointCommand(float(a.stand_q[k]), t1.kp[n], t1.kd[n])
                    for k, n in enumerate(t1.actuators)}
    a.reset()
    assert a(p)["lle1"].q - a.stand_q[i] == pytest.approx(full[i])
    assert AfterGetupStand(t1).share() == 1.0  # no hold_cycles: for ever
    with pytest.raises(ValueError, match="must be >= 0"):
        AfterGetupStand(t1, hold_cycles=-1)
