"""Skill description language: parser, printer round trip, mirroring, expressions, errors."""
import math

import numpy as np
import pytest

from envs.skills import language as L
from envs.skills import compiler as C
from envs.skills.paramfile import read_param_file, read_param_file_locs

SAMPLE = """\
# a two-keyframe sample
PARAM $knee lower -120 upper 0 scale 5
PARAM $t lower 0.02 upper 1 scale 0.02
PARAM $x lower -0.3 upper 0 scale 0.01
PARAM $y lower -0.2 upper 0.2 scale 0.01

STARTSKILL KICK_LEFT
  STARTSTATE
    reset LEG_LEFT ARM_RIGHT end
    settar EFF_LL4 $knee EFF_LL3 -$knee / 2 + 5 EFF_LA2 30 EFF_LL2 4 end
    inctar EFF_LL5 ($knee + 10) * 0.5 EFF_LL6 -3 end
    setscale EFF_LL4 1.5 EFF_RA4 0.5 end
    wait $t end
  ENDSTATE
  STARTSTATE
    inctar EFF_LL4 10 EFF_LA4 -20 EFF_LA3 12 EFF_H1 5 end
    wait 2 * $t end
  ENDSTATE
  ballpose x $x y $y theta 10 end
ENDSKILL

REFLECTSKILL KICK_LEFT KICK_RIGHT
"""
VALUES = {"knee": -60.0, "t": 0.1, "x": -0.2, "y": 0.05}


def test_round_trip_sample():
    f = L.parse(SAMPLE, "sample.skl")
    text = L.format_file(f)
    g = L.parse(text, "printed.skl")
    assert g == f
    assert L.format_file(g) == text  # printing is a fixed point


def test_round_trip_expressions():
    cases = ["1 + 2 * 3", "(1 + 2) * 3", "1 - (2 - 3)", "1 - 2 - 3", "8 / (4 / 2)", "8 / 4 / 2",
             "-$a * 2", "-($a * 2)", "$a - -3", "--$a", "2 * -(3 + $b)", "1e-3 * $a", ".5 + $a"]
    for c in cases:
        e = L.parse_expression(c)
        printed = L.format_expr(e)
        assert L.parse_expression(printed) == e, (c, printed)
        vals = {"a": 3.0, "b": -2.0}
        assert L.evaluate(L.parse_expression(printed), vals) == pytest.approx(L.evaluate(e, vals))


def test_round_trip_library_files():
    import glob
    import os

    files = sorted(glob.glob(os.path.join(C.LIBRARY_DIR, "*.skl")))
    assert files, "the library has skill files"
    for path in files:
        f = L.parse_file(path)
        assert L.parse(L.format_file(f)) == f, path


@pytest.mark.parametrize(
    "text,value",
    [
        ("1 + 2 * 3", 7), ("(1 + 2) * 3", 9), ("2 - 3 - 4", -5), ("2 - (3 - 4)", 3),
        ("8 / 4 / 2", 1), ("8 / (4 / 2)", 4), ("-2 * 3", -6), ("-(2 + 3) * 2", -10),
        ("2 * -3", -6), ("2 - -3", 5), ("1 + 2 * 3 - 4 / 2", 5), ("((7))", 7),
        ("2*$a+1", 7), ("$a * $b - $a / $b", 3 * -2 - 3 / -2), ("-$a - -$b", -5),
        ("+$a", 3), ("1.5e1 / 3", 5), ("6/2*3", 9),
    ],
)
def test_expression_precedence(text, value):
    assert L.evaluate(L.parse_expression(text), {"a": 3, "b": -2}) == pytest.approx(value)


def test_compiled_expressions_match_tree_evaluation():
    """Affine entries (scatter-add) and non-affine ones (closures) agree with evaluate()."""
    import jax

    text = """
PARAM $a lower -10 upper 10 scale 1
PARAM $b lower -10 upper 10 scale 1
STARTSKILL S
STARTSTATE
  settar EFF_LL3 2*$a+1 EFF_LL4 $a*$b - $a/$b EFF_LL5 -($a - 3*$b)/4 EFF_LL2 7 end
  wait 0.04 end
ENDSTATE
ENDSKILL
"""
    s = C.compile_text(text, {"a": 3, "b": -2})["S"]
    assert not s.program.is_affine
    th = np.array([1.5, -4.0])
    want = {"EFF_LL3": 4.0, "EFF_LL4": 1.5 * -4.0 - 1.5 / -4.0, "EFF_LL5": -(1.5 + 12) / 4,
            "EFF_LL2": 7.0}
    t_np = s.tables_numpy(th)[0].targets
    t_jx = np.asarray(jax.jit(s.tables)(th).targets)
    for eff, v in want.items():
        j = C.EFF_INDEX[eff]
        assert math.degrees(t_np[0, j]) == pytest.approx(v, rel=1e-6)
        assert math.degrees(t_jx[0, j]) == pytest.approx(v, rel=1e-5)


def test_literal_negative_and_implicit_value_boundaries():
    f = L.parse("STARTSKILL A\nSTARTSTATE\nsettar EFF_LA1 -90 EFF_RA1 -90 end\nwait .1 end\n"
                "ENDSTATE\nENDSKILL\n")
    kf = f.skills()["A"].keyframes[0]
    assert kf.macros[0].pairs == (("EFF_LA1", L.Num(-90.0)), ("EFF_RA1", L.Num(-90.0)))
    assert kf.wait == L.Num(0.1)


# ----------------------------------------------------------------------------------------
# Mirroring
# ----------------------------------------------------------------------------------------


def _targets_deg(skill, k):
    t = skill.tables_numpy()[0].targets
    return {e: math.degrees(t[k, i]) for i, e in enumerate(C.EFFECTOR_ORDER)}


def test_mirror_swaps_sides_and_flips_signs():
    sk = C.compile_text(SAMPLE, VALUES)
    left, right = sk["KICK_LEFT"], sk["KICK_RIGHT"]
    assert right.mirrored_from == "KICK_LEFT"
    assert right.param_names == left.param_names
    negated = {"LA2", "LA3", "LA4", "LL2", "LL6"}
    for k in range(left.n_keyframes):
        lt, rt = _targets_deg(left, k), _targets_deg(right, k)
        for eff, v in lt.items():
            if eff.startswith("EFF_L"):
                other = "EFF_R" + eff[5:]
                sign = -1.0 if eff[4:] in negated else 1.0
                assert rt[other] == pytest.approx(sign * v, abs=1e-4), (k, eff)
        assert rt["EFF_H1"] == pytest.approx(lt["EFF_H1"])  # head untouched
    np.testing.assert_array_equal(right.abs_mask[:, C.EFF_INDEX["EFF_RL4"]],
                                  left.abs_mask[:, C.EFF_INDEX["EFF_LL4"]])
    # setscale swaps side but keeps its value; reset swaps groups
    ls, rs = left.tables_numpy()[0].scales, right.tables_numpy()[0].scales
    assert rs[0, C.EFF_INDEX["EFF_RL4"]] == pytest.approx(ls[0, C.EFF_INDEX["EFF_LL4"]])
    assert rs[0, C.EFF_INDEX["EFF_LA4"]] == pytest.approx(ls[0, C.EFF_INDEX["EFF_RA4"]])
    assert right.ast.keyframes[0].macros[0].groups == ("LEG_RIGHT", "ARM_LEFT")
    # the ballpose mirrors y and theta
    bl, br = np.asarray(left.ball_offset()), np.asarray(right.ball_offset())
    np.testing.assert_allclose(br, bl * np.array([1, -1, -1]), atol=1e-6)


def test_mirror_twice_is_identity():
    f = L.parse(SAMPLE)
    s = f.skills()["KICK_LEFT"]
    twice = L.mirror_skill(L.mirror_skill(s, "X"), "KICK_LEFT")
    assert twice.keyframes == s.keyframes and twice.ballpose == s.ballpose


def test_mirror_effector_table():
    assert L.mirror_effector("EFF_LL2") == ("EFF_RL2", True)
    assert L.mirror_effector("EFF_RL6") == ("EFF_LL6", True)
    assert L.mirror_effector("EFF_LL1") == ("EFF_RL1", False)  # hip yaw-pitch axes mirror
    assert L.mirror_effector("EFF_LA1") == ("EFF_RA1", False)
    assert L.mirror_effector("EFF_RA3") == ("EFF_LA3", True)
    assert L.mirror_effector("EFF_LL7") == ("EFF_RL7", False)
    assert L.mirror_effector("EFF_H2") == ("EFF_H2", False)


# ----------------------------------------------------------------------------------------
# Compilation: parameter declaration
# ----------------------------------------------------------------------------------------


def test_parameter_order_defaults_bounds():
    s = C.compile_text(SAMPLE, VALUES)["KICK_LEFT"]
    assert s.param_names == ("knee", "t", "x", "y")  # declaration order, offsets last
    assert s.n_offsets == 2 and s.pose_names == ("knee", "t")
    np.testing.assert_allclose(s.defaults, [-60, 0.1, -0.2, 0.05])
    np.testing.assert_allclose(s.lower, [-120, 0.02, -0.3, -0.2])
    np.testing.assert_allclose(s.upper, [0, 1, 0, 0.2])
    np.testing.assert_allclose(s.scales, [5, 0.02, 0.01, 0.01])
    spec = s.block_spec("kick")
    assert list(spec) == ["kick", "kick_pos"]
    assert spec["kick_pos"]["names"] == ("x_offset", "y_offset")
    np.testing.assert_allclose(s.theta_from_blocks({b: v["defaults"] for b, v in spec.items()},
                                                   "kick"), s.defaults)


def test_to_blocks_with_registry():
    from oll import params
    s = C.compile_text(SAMPLE, VALUES)["KICK_LEFT"]
    blocks = s.to_blocks("kick")
    assert all(isinstance(b, params.ParamBlock) for b in blocks)
    assert [b.size for b in blocks] == [2, 2]


def test_keyframe_semantics_compile():
    s = C.compile_text(SAMPLE, VALUES)["KICK_LEFT"]
    t0 = _targets_deg(s, 0)
    assert t0["EFF_LL4"] == pytest.approx(-60)
    assert t0["EFF_LL3"] == pytest.approx(35)
    assert t0["EFF_LL1"] == pytest.approx(C.INITIAL_POSE_DEG["EFF_LL1"])  # reset
    assert t0["EFF_RA1"] == pytest.approx(C.INITIAL_POSE_DEG["EFF_RA1"])
    assert t0["EFF_LL5"] == pytest.approx(-7)  # reset then inctar: 18 + (-60 + 10) / 2
    assert t0["EFF_LL6"] == pytest.approx(-9)  # reset -6, then -3
    j = C.EFF_INDEX
    assert s.abs_mask[0, j["EFF_LL5"]] and not s.abs_mask[1, j["EFF_LL4"]]
    assert s.scale_mask[0, j["EFF_LL4"]] and not s.scale_mask[1, j["EFF_LL4"]]
    np.testing.assert_allclose(s.tables_numpy()[0].waits, [0.1, 0.2])
    assert s.duration() == pytest.approx(0.3)


# ----------------------------------------------------------------------------------------
# Error paths: every one names file, line and column
# ----------------------------------------------------------------------------------------

KF = "STARTSKILL A\nSTARTSTATE\n{}\nwait 0.1 end\nENDSTATE\nENDSKILL\n"
ONE = "STARTSKILL A\nSTARTSTATE\nwait 1 end\nENDSTATE\nENDSKILL\n"

SYNTAX_ERRORS = [
    # (text, line, col, fragment of the message)
    ("STARTSKILL A\nSTARTSTATE\nsettar EFF_LA1 3 @ end\n", 3, 18, "unexpected character '@'"),
    (KF.format("settar EFF_LA1 1.5.2 end"), 3, 19, "malformed number"),
    (KF.format("settar EFF_LA1 2e end"), 3, 17, "exponent"),
    (KF.format("settar EFF_LA1 12abc end"), 3, 18, "malformed number"),
    (KF.format("settar EFF_LA1 $ end"), 3, 17, "parameter name after '$'"),
    (KF.format("settar EFF_LA1 end"), 3, 16, "expected a number, a $parameter or '('"),
    (KF.format("settar EFF_LA1 (1 + 2 end"), 3, 23, "expected ')' to close the '(' at line 3, column 16"),
    (KF.format("settar EFF_LA1 1 + end"), 3, 20, "expected a number"),
    (KF.format("settar EFF_LA1 1 * * 2 end"), 3, 20, "expected a number"),
    (KF.format("settar EFF_XX1 10 end"), 3, 8, "expected a joint name"),
    (KF.format("settar eff_la1 10 end"), 3, 8, "did you mean EFF_LA1"),
    (KF.format("settar end"), 3, 8, "expected a joint name"),
    (KF.format("settar EFF_LA1 10 EFF_LA2 5"), 4, 1, "or 'end'"),
    (KF.format("inctar EFF_LA1 10 ) end"), 3, 19, "expected a joint name"),
    (KF.format("setscale EFF_LA1 end"), 3, 18, "expected a number"),
    (KF.format("reset end"), 3, 7, "expected a limb group"),
    (KF.format("reset LEG_MIDDLE end"), 3, 7, "expected a limb group"),
    (KF.format("jump EFF_LA1 3 end"), 3, 1, "expected a macro"),
    (KF.format("stabilize LEG_LEFT 0 0 end"), 3, 1, "unsupported macro 'stabilize'"),
    (KF.format("wait 0.2 end"), 4, 1, "second wait in one keyframe (first at line 3)"),
    (KF.format("wait 0.2"), 4, 1, "expected 'end' after the wait time"),
    ("STARTSKILL A\nSTARTSTATE\nsettar EFF_LA1 1 end\nENDSTATE\nENDSKILL\n", 4, 1,
     "expected a 'wait' in this keyframe"),
    ("STARTSKILL A\nSTARTSTATE\nwait 1 end\n", 3, 11, "found end of file"),
    ("STARTSKILL A\nSTARTSTATE\nwait 1 end\nENDSKILL\n", 4, 1,
     "expected ENDSTATE to close the keyframe started at line 2"),
    ("STARTSKILL A\nSTARTSTATE\nwait 1 end\nENDSTATE\n", 4, 9, "expected ENDSKILL to close skill A"),
    ("STARTSKILL A\nwait 1 end\nENDSKILL\n", 2, 1, "STARTSTATE before 'wait'"),
    ("STARTSKILL A\nhello\nENDSKILL\n", 2, 1, "expected STARTSTATE, ballpose or ENDSKILL"),
    ("STARTSKILL A\nENDSKILL\n", 1, 1, "skill A has no keyframes"),
    ("STARTSKILL\n", 1, 11, "expected a skill name"),
    ("STARTSKILL A\nSTARTSTATE\nwait 1 end\nENDSTATE\nSTARTSKILL B\n", 5, 1,
     "expected ENDSKILL to close skill A before the next STARTSKILL"),
    ("STARTSTATE\n", 1, 1, "STARTSTATE outside a skill"),
    ("\n  ENDSKILL\n", 2, 3, "ENDSKILL without a matching start"),
    ("hello\n", 1, 1, "expected PARAM, STARTSKILL or REFLECTSKILL"),
    ("REFLECTSKILL A B\n", 1, 14, "REFLECTSKILL of unknown skill A"),
    ("REFLECTSKILL\n", 1, 13, "expected the name of the skill to mirror"),
    (ONE * 2, 6, 1, "skill A already defined at <string>:1:1"),
    (ONE + "REFLECTSKILL A A\n", 6, 16, "skill A already defined"),
    ("PARAM knee lower 0 upper 1 scale 1\n", 1, 7, "expected a $parameter name after PARAM"),
    ("PARAM $k lower 0 upper 1\n", 1, 25, "expected 'scale' in the declaration of $k"),
    ("PARAM $k lower 0 scale 1 upper 1\n", 1, 18, "expected 'upper'"),
    ("PARAM $k lower 0 upper 1 scale 1\nPARAM $k lower 0 upper 1 scale 1\n", 2, 1,
     "parameter $k already declared at <string>:1:1"),
    ("STARTSKILL A\nballpose y 1 x 2 end\n", 2, 10, "expected 'x' in ballpose"),
    ("STARTSKILL A\nballpose x 1 y 2 theta 3\n", 2, 25, "expected 'end' to close ballpose"),
    ("STARTSKILL A\nballpose x 1 y 2 end\nballpose x 1 y 2 end\n", 3, 1, "at most one ballpose"),
]


@pytest.mark.parametrize("text,line,col,fragment", SYNTAX_ERRORS)
def test_syntax_errors_name_file_line_column(text, line, col, fragment):
    with pytest.raises(L.SkillSyntaxError) as ei:
        L.parse(text, "bad.skl")
    err = ei.value
    assert fragment.replace("<string>", "bad.skl") in err.message, err.message
    assert (err.file, err.line, err.col) == ("bad.skl", line, col), str(err)
    assert str(err).startswith(f"bad.skl:{line}:{col}: ")


def _one(body, decls="PARAM $p lower -10 upper 10 scale 1\n"):
    return decls + KF.format(body)


COMPILE_ERRORS = [
    # (text, defaults, line, col, fragment)
    (_one("settar EFF_LA1 $q end"), {"p": 0}, 4, 16, "parameter $q has no declaration"),
    (_one("settar EFF_LA1 $p end"), {}, 4, 16, "parameter $p has no default value"),
    (_one("settar EFF_LA1 $p end"), {"p": 11}, 0, 0, "default of $p (11) lies outside its bounds [-10, 10]"),
    (_one("settar EFF_LA1 $p end", "PARAM $p lower 1 upper 1 scale 1\n"), {"p": 1}, 1, 1,
     "lower bound of $p (1) must be below its upper bound (1)"),
    (_one("settar EFF_LA1 $p end", "PARAM $p lower 0 upper 1 scale 0\n"), {"p": 1}, 1, 1,
     "scale of $p must be positive"),
    (_one("settar EFF_LA1 $p end", "PARAM $r lower 0 upper 1 scale 1\n"
          "PARAM $p lower $r upper 1 scale 1\n"), {"p": 1, "r": 0}, 2, 16,
     "lower bound of $p must be a constant, found $r"),
    (_one("settar EFF_LA1 $p / (2 - 2) end"), {"p": 1}, 4, 19, "division by zero"),
    (_one("settar EFF_LA1 $p * $p / 0 end"), {"p": 1}, 4, 24, "division by zero"),
]


@pytest.mark.parametrize("text,defaults,line,col,fragment", COMPILE_ERRORS)
def test_compile_errors_name_file_line_column(text, defaults, line, col, fragment):
    with pytest.raises(L.SkillSyntaxError) as ei:
        C.compile_text(text, defaults, path="bad.skl")
    err = ei.value
    assert fragment in err.message, err.message
    if line:
        assert (err.file, err.line, err.col) == ("bad.skl", line, col), str(err)


def test_default_out_of_bounds_points_at_param_file(tmp_path):
    skl = tmp_path / "s.skl"
    skl.write_text(_one("settar EFF_LA1 $p end"))
    pf = tmp_path / "s.params"
    pf.write_text("# defaults\n\np\t3\n")
    over = tmp_path / "s.t1.params"
    over.write_text("p\t42\n")
    ok = C.compile_file(L.parse_file(str(skl)), [str(pf)])["A"]
    assert ok.defaults.tolist() == [3.0]
    with pytest.raises(L.SkillSyntaxError) as ei:
        C.compile_file(L.parse_file(str(skl)), [str(pf), str(over)])
    assert (ei.value.file, ei.value.line, ei.value.col) == (str(over), 1, 1)
    assert "outside its bounds" in ei.value.message


@pytest.mark.parametrize(
    "content,line,col,fragment",
    [
        ("a\t1\nb\n", 2, 2, "expected a value after parameter name 'b'"),
        ("a\t1\n  b\tx1\n", 2, 5, "expected a number for b, found 'x1'"),
        ("1a\t3\n", 1, 1, "invalid parameter name '1a'"),
        ("a\tnan\n", 1, 3, "not finite"),
    ],
)
def test_param_file_errors(tmp_path, content, line, col, fragment):
    p = tmp_path / "bad.params"
    p.write_text(content)
    with pytest.raises(L.SkillSyntaxError) as ei:
        read_param_file_locs(str(p))
    assert fragment in ei.value.message
    assert (ei.value.line, ei.value.col) == (line, col)


def test_param_file_reading(tmp_path):
    p = tmp_path / "ok.params"
    p.write_text("# comment\n$a\t1.5\nb 2   # trailing\n\n")
    assert {k: v for k, (v, _) in read_param_file_locs(str(p)).items()} == {"a": 1.5, "b": 2.0}
    assert read_param_file(str(p)) == {"a": 1.5, "b": 2.0}
