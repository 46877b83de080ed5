"""The skill description language: tokenizer, parser, syntax tree, printer and mirroring.

A skill file is a sequence of parameter declarations, skills and reflections, optionally
after a first line ``ROBOT NAO|T1|K1`` naming the robot whose effector names it uses (the
joint tables of envs.skills.tables; the default is the Nao, whose names are shown here)::

    # comments run to the end of the line
    PARAM $kick_knee lower -120 upper 0 scale 5     # bounds and search scale of a parameter

    STARTSKILL KICK_LEFT
      ballpose x -0.18 y -0.05 theta 0 end          # where to stand relative to the ball
      STARTSTATE                                    # one keyframe
        reset LEG_LEFT ARM_LEFT end                 # limb groups back to their initial pose
        settar EFF_LL3 30 EFF_LL4 $kick_knee end    # absolute targets (degrees)
        inctar EFF_LL5 -($kick_knee / 2) end        # relative to the running target
        setscale EFF_LL4 1.5 end                    # controller scaling (persists)
        wait 0.2 end                                # keyframe duration (seconds)
      ENDSTATE
    ENDSKILL

    REFLECTSKILL KICK_LEFT KICK_RIGHT               # mirror image, same parameters

Values are arithmetic expressions over numbers and ``$name`` parameters with ``+ - * /``,
unary minus and parentheses, with the usual precedence. Inside a macro an expression ends
at the first token that cannot continue it (a joint name, ``end``), so
``settar EFF_LA1 -90 EFF_RA1 -90 end`` is two values; statements that take several values
in a row (``PARAM``, ``ballpose``) label each one.

Expressions are parsed into a small tree (never ``eval``); ``compiler.py`` turns them into
array programs. Every error is a :class:`SkillSyntaxError` naming file, line, column and
what was expected.

Numbers are bounded: every literal, and every bound, scale, target and wait a skill
compiles to, lies within +-``MAX_MAGNITUDE`` (1e6). Degrees, seconds, metres and controller
scales never come near it, so anything beyond (``1e30``, ``1e400`` = inf) is a typo; float32,
the engine's precision, still holds every integer up to 1.6e7 exactly. Waits are never
negative (a constant one is refused here, one with parameters at its defaults when compiled).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Optional, Union

from .tables import NAO, NAO_JOINT_OF, JointTable, table_for

# ----------------------------------------------------------------------------------------
# Effectors, limb groups, mirroring
# ----------------------------------------------------------------------------------------

# The Nao's vocabulary (the default table; envs.skills.tables holds every robot's).
# Effector name -> perceptor / model joint name (envs.nao.constants order).
EFFECTORS = dict(NAO_JOINT_OF)
LIMB_GROUPS = dict(NAO.groups)


def mirror_effector(eff: str, table: Optional[JointTable] = None) -> tuple[str, bool]:
    """(mirrored effector name, whether its value changes sign) on the table's robot."""
    table = table or NAO
    return table.mirror.get(eff, eff), eff in table.negated


def mirror_group(group: str) -> str:
    if group.endswith("_LEFT"):
        return group[:-5] + "_RIGHT"
    if group.endswith("_RIGHT"):
        return group[:-6] + "_LEFT"
    return group


MAX_MAGNITUDE = 1e6  # bound on every number of a skill (see the module docstring)
_MAX_TEXT = f"+-{MAX_MAGNITUDE:.0e}".replace("e+0", "e")  # "+-1e6"

# ----------------------------------------------------------------------------------------
# Errors and source locations
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Loc:
    file: str
    line: int
    col: int

    def __str__(self):  # line 0: the file as a whole (it cannot be read, say)
        return f"{self.file}:{self.line}:{self.col}" if self.line else str(self.file)


class SkillSyntaxError(ValueError):
    """A malformed skill or parameter file; ``str()`` reads ``file:line:col: message``."""

    def __init__(self, loc: Loc, message: str):
        self.loc = loc
        self.file, self.line, self.col = loc.file, loc.line, loc.col
        self.message = message
        super().__init__(f"{loc}: {message}")


# ----------------------------------------------------------------------------------------
# Syntax tree (locations do not take part in equality, so printed-and-reparsed trees
# compare equal)
# ----------------------------------------------------------------------------------------

_noloc = dict(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Num:
    value: float
    loc: Optional[Loc] = field(**_noloc)


@dataclass(frozen=True)
class Param:
    name: str  # without the '$'
    loc: Optional[Loc] = field(**_noloc)


@dataclass(frozen=True)
class Neg:
    operand: "Expr"
    loc: Optional[Loc] = field(**_noloc)


@dataclass(frozen=True)
class BinOp:
    op: str  # one of + - * /
    left: "Expr"
    right: "Expr"
    loc: Optional[Loc] = field(**_noloc)


Expr = Union[Num, Param, Neg, BinOp]


@dataclass(frozen=True)
class SetTarget:
    pairs: tuple  # ((effector, Expr), ...)
    loc: Optional[Loc] = field(**_noloc)


@dataclass(frozen=True)
class IncTarget:
    pairs: tuple
    loc: Optional[Loc] = field(**_noloc)


@dataclass(frozen=True)
class SetScale:
    pairs: tuple
    loc: Optional[Loc] = field(**_noloc)


@dataclass(frozen=True)
class Reset:
    groups: tuple  # limb group names
    loc: Optional[Loc] = field(**_noloc)


@dataclass(frozen=True)
class Wait:
    seconds: Expr
    loc: Optional[Loc] = field(**_noloc)


Macro = Union[SetTarget, IncTarget, SetScale, Reset, Wait]


@dataclass(frozen=True)
class Keyframe:
    macros: tuple
    loc: Optional[Loc] = field(**_noloc)

    @property
    def wait(self) -> Expr:
        return next(m.seconds for m in self.macros if isinstance(m, Wait))


@dataclass(frozen=True)
class BallPose:
    """Where the robot stands relative to the ball before the skill: x, y (m), theta (deg)."""

    x: Expr
    y: Expr
    theta: Optional[Expr] = None
    loc: Optional[Loc] = field(**_noloc)


@dataclass(frozen=True)
class Skill:
    name: str
    keyframes: tuple
    ballpose: Optional[BallPose] = None
    mirrored_from: Optional[str] = None  # set on skills produced by REFLECTSKILL
    loc: Optional[Loc] = field(**_noloc)


@dataclass(frozen=True)
class Reflect:
    source: str
    target: str
    loc: Optional[Loc] = field(**_noloc)


@dataclass(frozen=True)
class ParamDecl:
    name: str
    lower: Expr
    upper: Expr
    scale: Expr
    loc: Optional[Loc] = field(**_noloc)


@dataclass(frozen=True)
class SkillFile:
    """A parsed file: its items in source order (ParamDecl, Skill, Reflect)."""

    items: tuple
    path: str = field(default="<string>", compare=False)
    table: Optional[JointTable] = field(default=None, compare=False, repr=False)  # None: NAO

    @property
    def params(self) -> dict:
        return {it.name: it for it in self.items if isinstance(it, ParamDecl)}

    def skills(self) -> dict:
        """Every skill by name, reflections resolved into mirrored skills."""
        out = {}
        for it in self.items:
            if isinstance(it, Skill):
                out[it.name] = it
            elif isinstance(it, Reflect):
                out[it.target] = mirror_skill(out[it.source], it.target, self.table)
        return out


# ----------------------------------------------------------------------------------------
# Tokenizer
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Token:
    kind: str  # 'word', 'num', 'param', 'op', 'eof'
    text: str
    loc: Loc

    def describe(self) -> str:
        if self.kind == "eof":
            return "end of file"
        return f"'{self.text}'"


_OPS = set("+-*/()")


def _is_word_start(c):
    return c.isalpha() or c == "_"


def _is_word_char(c):
    return c.isalnum() or c == "_"


def tokenize(text: str, path: str = "<string>") -> list:
    tokens = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        i, n = 0, len(line)
        while i < n:
            c = line[i]
            loc = Loc(path, lineno, i + 1)
            if c == "#":
                break
            if c.isspace():
                i += 1
                continue
            if c in _OPS:
                tokens.append(Token("op", c, loc))
                i += 1
                continue
            if c.isdigit() or (c == "." and i + 1 < n and line[i + 1].isdigit()):
                j = i
                while j < n and line[j].isdigit():
                    j += 1
                if j < n and line[j] == ".":
                    j += 1
                    while j < n and line[j].isdigit():
                        j += 1
                if j < n and line[j] in "eE":
                    k = j + 1
                    if k < n and line[k] in "+-":
                        k += 1
                    if k < n and line[k].isdigit():
                        while k < n and line[k].isdigit():
                            k += 1
                        j = k
                    else:
                        raise SkillSyntaxError(
                            Loc(path, lineno, j + 1), "expected digits after the exponent 'e'"
                        )
                if j < n and (_is_word_char(line[j]) or line[j] == "."):
                    raise SkillSyntaxError(
                        Loc(path, lineno, j + 1),
                        f"malformed number '{line[i:j + 1]}': expected an operator, space or "
                        "end of line after a number",
                    )
                tokens.append(Token("num", line[i:j], loc))
                i = j
                continue
            if c == "$":
                j = i + 1
                if j >= n or not _is_word_start(line[j]):
                    raise SkillSyntaxError(
                        Loc(path, lineno, j + 1), "expected a parameter name after '$'"
                    )
                while j < n and _is_word_char(line[j]):
                    j += 1
                tokens.append(Token("param", line[i + 1:j], loc))
                i = j
                continue
            if _is_word_start(c):
                j = i
                while j < n and _is_word_char(line[j]):
                    j += 1
                tokens.append(Token("word", line[i:j], loc))
                i = j
                continue
            raise SkillSyntaxError(loc, f"unexpected character '{c}'")
    nlines = len(text.splitlines())
    last_len = len(text.splitlines()[-1]) if nlines else 0
    tokens.append(Token("eof", "", Loc(path, max(nlines, 1), last_len + 1)))
    return tokens


# ----------------------------------------------------------------------------------------
# Parser
# ----------------------------------------------------------------------------------------

_MACROS = ("settar", "inctar", "setscale", "reset", "wait")
_UNSUPPORTED = {
    "stabilize": "balance macros are not part of this language",
    "setfoot": "IK foot targets are not part of this language",
    "STARTCURVE": "foot curves are not part of this language",
}


class _Parser:
    def __init__(self, tokens, table: Optional[JointTable] = None):
        self.toks = tokens
        self.i = 0
        self.table = table or NAO

    # -- helpers --
    @property
    def tok(self) -> Token:
        return self.toks[self.i]

    def advance(self) -> Token:
        t = self.toks[self.i]
        if t.kind != "eof":
            self.i += 1
        return t

    def error(self, expected: str, tok: Optional[Token] = None):
        tok = tok or self.tok
        raise SkillSyntaxError(tok.loc, f"expected {expected}, found {tok.describe()}")

    def is_word(self, *words) -> bool:
        return self.tok.kind == "word" and self.tok.text in words

    def expect_word(self, word: str, context: str = "") -> Token:
        if not self.is_word(word):
            self.error(f"'{word}'" + (f" {context}" if context else ""))
        return self.advance()

    def expect_name(self, what: str) -> Token:
        if self.tok.kind != "word":
            self.error(what)
        return self.advance()

    # -- expressions --
    def expr(self) -> Expr:
        left = self.term()
        while self.tok.kind == "op" and self.tok.text in "+-":
            op = self.advance()
            right = self.term()
            left = BinOp(op.text, left, right, loc=op.loc)
        return left

    def term(self) -> Expr:
        left = self.unary()
        while self.tok.kind == "op" and self.tok.text in "*/":
            op = self.advance()
            right = self.unary()
            left = BinOp(op.text, left, right, loc=op.loc)
        return left

    def unary(self) -> Expr:
        if self.tok.kind == "op" and self.tok.text in "+-":
            op = self.advance()
            operand = self.unary()
            if op.text == "+":
                return operand
            if isinstance(operand, Num):  # fold literal negatives: -90 is the number -90
                return Num(-operand.value, loc=op.loc)
            return Neg(operand, loc=op.loc)
        return self.atom()

    def atom(self) -> Expr:
        t = self.tok
        if t.kind == "num":
            self.advance()
            value = float(t.text)
            if not abs(value) <= MAX_MAGNITUDE:
                raise SkillSyntaxError(t.loc, f"number {t.text} is out of range: numbers in a "
                                       f"skill lie within {_MAX_TEXT}")
            return Num(value, loc=t.loc)
        if t.kind == "param":
            self.advance()
            return Param(t.text, loc=t.loc)
        if t.kind == "op" and t.text == "(":
            self.advance()
            e = self.expr()
            if not (self.tok.kind == "op" and self.tok.text == ")"):
                self.error(f"')' to close the '(' at line {t.loc.line}, column {t.loc.col}")
            self.advance()
            return e
        self.error("a number, a $parameter or '('")

    # -- statements --
    def file(self, path) -> SkillFile:
        items, names = [], {}
        params = {}
        if self.is_word("ROBOT"):  # optional first line: the robot whose effectors follow
            self.advance()
            t = self.expect_name("a robot name (NAO, T1, K1) after ROBOT")
            try:
                self.table = table_for(t.text)
            except ValueError:
                raise SkillSyntaxError(t.loc, f"unknown robot {t.text}: expected NAO, T1 or K1") from None
        while self.tok.kind != "eof":
            t = self.tok
            if self.is_word("PARAM"):
                d = self.param_decl()
                if d.name in params:
                    raise SkillSyntaxError(
                        d.loc, f"parameter ${d.name} already declared at {params[d.name].loc}"
                    )
                params[d.name] = d
                items.append(d)
            elif self.is_word("STARTSKILL"):
                s = self.skill()
                if s.name in names:
                    raise SkillSyntaxError(s.loc, f"skill {s.name} already defined at {names[s.name]}")
                names[s.name] = s.loc
                items.append(s)
            elif self.is_word("REFLECTSKILL"):
                self.advance()
                src = self.expect_name("the name of the skill to mirror")
                dst = self.expect_name("the name of the mirrored skill")
                if src.text not in names:
                    raise SkillSyntaxError(
                        src.loc, f"REFLECTSKILL of unknown skill {src.text}: define it above"
                    )
                if dst.text in names:
                    raise SkillSyntaxError(
                        dst.loc, f"skill {dst.text} already defined at {names[dst.text]}"
                    )
                names[dst.text] = dst.loc
                items.append(Reflect(src.text, dst.text, loc=t.loc))
            elif self.is_word("STARTSTATE"):
                raise SkillSyntaxError(t.loc, "STARTSTATE outside a skill: expected STARTSKILL first")
            elif self.is_word("ENDSKILL", "ENDSTATE"):
                raise SkillSyntaxError(t.loc, f"{t.text} without a matching start")
            elif self.is_word("ROBOT"):
                raise SkillSyntaxError(t.loc, "ROBOT must be the first statement of the file")
            else:
                self.error("PARAM, STARTSKILL or REFLECTSKILL")
        return SkillFile(tuple(items), path, None if self.table is NAO else self.table)

    def param_decl(self) -> ParamDecl:
        start = self.advance()
        if self.tok.kind != "param":
            self.error("a $parameter name after PARAM")
        name = self.advance()
        vals = []
        for label in ("lower", "upper", "scale"):
            self.expect_word(label, f"in the declaration of ${name.text}")
            vals.append(self.expr())
        return ParamDecl(name.text, *vals, loc=start.loc)

    def skill(self) -> Skill:
        start = self.advance()
        name = self.expect_name("a skill name after STARTSKILL")
        keyframes, ballpose = [], None
        while not self.is_word("ENDSKILL"):
            if self.is_word("STARTSTATE"):
                keyframes.append(self.keyframe())
            elif self.is_word("ballpose"):
                if ballpose is not None:
                    raise SkillSyntaxError(self.tok.loc, "a skill takes at most one ballpose")
                ballpose = self.ballpose()
            elif self.tok.kind == "eof":
                raise SkillSyntaxError(
                    self.tok.loc, f"expected ENDSKILL to close skill {name.text} "
                    f"(started at line {start.loc.line}), found end of file"
                )
            elif self.is_word("STARTSKILL"):
                self.error(f"ENDSKILL to close skill {name.text} before the next STARTSKILL")
            elif self.is_word(*_MACROS):
                self.error(f"STARTSTATE before '{self.tok.text}' (macros belong in a keyframe)")
            else:
                self.error("STARTSTATE, ballpose or ENDSKILL")
        self.advance()
        if not keyframes:
            raise SkillSyntaxError(start.loc, f"skill {name.text} has no keyframes")
        return Skill(name.text, tuple(keyframes), ballpose, loc=start.loc)

    def ballpose(self) -> BallPose:
        start = self.advance()
        self.expect_word("x", "in ballpose")
        x = self.expr()
        self.expect_word("y", "in ballpose")
        y = self.expr()
        theta = None
        if self.is_word("theta"):
            self.advance()
            theta = self.expr()
        self.expect_word("end", "to close ballpose")
        return BallPose(x, y, theta, loc=start.loc)

    def keyframe(self) -> Keyframe:
        start = self.advance()
        macros = []
        wait_seen = None
        while not self.is_word("ENDSTATE"):
            t = self.tok
            if t.kind == "eof":
                raise SkillSyntaxError(
                    t.loc, f"expected ENDSTATE to close the keyframe started at line "
                    f"{start.loc.line}, found end of file"
                )
            if self.is_word("STARTSTATE", "ENDSKILL", "STARTSKILL"):
                self.error(f"ENDSTATE to close the keyframe started at line {start.loc.line}")
            if t.kind == "word" and t.text in _UNSUPPORTED:
                raise SkillSyntaxError(t.loc, f"unsupported macro '{t.text}': {_UNSUPPORTED[t.text]}")
            if not self.is_word(*_MACROS):
                self.error("a macro (settar, inctar, setscale, reset, wait) or ENDSTATE")
            m = self.macro()
            if isinstance(m, Wait):
                if wait_seen is not None:
                    raise SkillSyntaxError(
                        m.loc, f"second wait in one keyframe (first at line {wait_seen.line})"
                    )
                wait_seen = m.loc
            macros.append(m)
        end = self.advance()
        if wait_seen is None:
            raise SkillSyntaxError(end.loc, "expected a 'wait' in this keyframe before ENDSTATE")
        return Keyframe(tuple(macros), loc=start.loc)

    def macro(self) -> Macro:
        kw = self.advance()
        name = kw.text
        if name == "wait":
            e = self.expr()
            if not expr_params(e):
                check_wait(e, evaluate(e))
            self.expect_word("end", "after the wait time")
            return Wait(e, loc=kw.loc)
        groups_known, effs, hint = self.table.groups, self.table.index, self.table.hint
        if name == "reset":
            groups = []
            while not self.is_word("end"):
                t = self.tok
                if t.kind == "word" and t.text in groups_known:
                    groups.append(self.advance().text)
                else:
                    self.error(
                        "a limb group (" + ", ".join(groups_known) + ")"
                        + (" or 'end'" if groups else "")
                    )
            if not groups:
                self.error("a limb group (" + ", ".join(groups_known) + ")")
            self.advance()
            return Reset(tuple(groups), loc=kw.loc)
        pairs = []
        while not self.is_word("end"):
            t = self.tok
            if t.kind == "word" and t.text in effs:
                self.advance()
                pairs.append((t.text, self.expr()))
            elif t.kind == "word" and _case_match(t.text, effs):
                raise SkillSyntaxError(t.loc, f"unknown joint '{t.text}' (did you mean "
                                       f"{_case_match(t.text, effs)}?)")
            else:
                self.error(f"a joint name ({hint})" + (" or 'end'" if pairs else ""))
        if not pairs:
            self.error(f"a joint name ({hint})")
        self.advance()
        cls = {"settar": SetTarget, "inctar": IncTarget, "setscale": SetScale}[name]
        return cls(tuple(pairs), loc=kw.loc)


def _case_match(word: str, names) -> Optional[str]:
    """The effector name that `word` spells in another case, if any."""
    low = word.lower()
    return next((n for n in names if n.lower() == low), None)


def parse(text: str, path: str = "<string>", table: Optional[JointTable] = None) -> SkillFile:
    """Parse skill-file text into a :class:`SkillFile`; effector names and limb groups are
    those of ``table`` (envs.skills.tables; None: the Nao's)."""
    return _Parser(tokenize(text, path), table).file(path)


def parse_file(path, table: Optional[JointTable] = None) -> SkillFile:
    with open(path, encoding="utf-8") as f:
        return parse(f.read(), str(path), table)


def parse_expression(text: str, path: str = "<expr>") -> Expr:
    """Parse one standalone expression (the whole string)."""
    p = _Parser(tokenize(text, path))
    e = p.expr()
    if p.tok.kind != "eof":
        p.error("an operator or the end of the expression")
    return e


# ----------------------------------------------------------------------------------------
# Expressions: parameters used, constant evaluation
# ----------------------------------------------------------------------------------------


def expr_params(e: Expr, out: Optional[list] = None) -> list:
    """Parameter names in order of first appearance."""
    out = [] if out is None else out
    if isinstance(e, Param):
        if e.name not in out:
            out.append(e.name)
    elif isinstance(e, Neg):
        expr_params(e.operand, out)
    elif isinstance(e, BinOp):
        expr_params(e.left, out)
        expr_params(e.right, out)
    return out


def evaluate(e: Expr, values: Optional[dict] = None) -> float:
    """Evaluate an expression with parameter values from a dict (plain floats)."""
    values = values or {}
    if isinstance(e, Num):
        return e.value
    if isinstance(e, Param):
        if e.name not in values:
            raise SkillSyntaxError(e.loc or Loc("<expr>", 0, 0), f"no value for ${e.name}")
        return float(values[e.name])
    if isinstance(e, Neg):
        return -evaluate(e.operand, values)
    a, b = evaluate(e.left, values), evaluate(e.right, values)
    if e.op == "+":
        return a + b
    if e.op == "-":
        return a - b
    if e.op == "*":
        return a * b
    if b == 0.0:
        raise SkillSyntaxError(e.loc or Loc("<expr>", 0, 0), "division by zero")
    return a / b


def check_value(e: Expr, value: float, what: str) -> float:
    """``value`` (what ``e`` evaluates to) if finite and within +-MAX_MAGNITUDE, else an error
    at ``e``'s place naming ``what`` it is."""
    if not abs(value) <= MAX_MAGNITUDE:
        raise SkillSyntaxError(e.loc or Loc("<expr>", 0, 0), f"{what} is {value:g}, out of "
                               f"range: values in a skill lie within {_MAX_TEXT}")
    return value


def check_wait(e: Expr, seconds: float, what: str = "wait time") -> float:
    """A keyframe's wait in seconds, refused when negative or out of range."""
    check_value(e, seconds, what)
    if seconds < 0:
        raise SkillSyntaxError(e.loc or Loc("<expr>", 0, 0),
                               f"{what} is {seconds:g} s: a keyframe cannot last less than 0 s")
    return seconds


def negate(e: Expr) -> Expr:
    """-e, without stacking double negations (so mirroring twice is the identity)."""
    if isinstance(e, Num):
        return Num(-e.value, loc=e.loc)
    if isinstance(e, Neg):
        return e.operand
    return Neg(e, loc=e.loc)


# ----------------------------------------------------------------------------------------
# Mirroring
# ----------------------------------------------------------------------------------------


def _mirror_pairs(pairs, negate_values=True, table=None):
    out = []
    for eff, e in pairs:
        other, neg = mirror_effector(eff, table)
        out.append((other, negate(e) if (neg and negate_values) else e))
    return tuple(out)


def mirror_macro(m: Macro, table: Optional[JointTable] = None) -> Macro:
    if isinstance(m, (SetTarget, IncTarget)):
        return dataclasses.replace(m, pairs=_mirror_pairs(m.pairs, table=table))
    if isinstance(m, SetScale):  # scales are magnitudes: swap sides, keep the sign
        return dataclasses.replace(m, pairs=_mirror_pairs(m.pairs, False, table))
    if isinstance(m, Reset):
        return dataclasses.replace(m, groups=tuple(mirror_group(g) for g in m.groups))
    return m


def mirror_skill(skill: Skill, name: str, table: Optional[JointTable] = None) -> Skill:
    """The left/right mirror image of a skill, under a new name, with the same parameters
    (effectors mirrored by the table's rule; None: the Nao's)."""
    kfs = tuple(
        dataclasses.replace(k, macros=tuple(mirror_macro(m, table) for m in k.macros))
        for k in skill.keyframes
    )
    bp = skill.ballpose
    if bp is not None:
        bp = dataclasses.replace(
            bp, y=negate(bp.y), theta=None if bp.theta is None else negate(bp.theta)
        )
    return Skill(name, kfs, bp, mirrored_from=skill.name, loc=skill.loc)


# ----------------------------------------------------------------------------------------
# Printer (format(parse(text)) reparses to an equal tree)
# ----------------------------------------------------------------------------------------

_PREC = {"+": 1, "-": 1, "*": 2, "/": 2}


def _fmt_num(v: float) -> str:
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return repr(float(v))


def format_expr(e: Expr, parent_prec: int = 0, right_side: bool = False) -> str:
    if isinstance(e, Num):
        s = _fmt_num(e.value)
        # a negative literal as a right operand or under a binary operator needs brackets
        return f"({s})" if (e.value < 0 and parent_prec > 0) else s
    if isinstance(e, Param):
        return "$" + e.name
    if isinstance(e, Neg):
        inner = format_expr(e.operand, 3)
        s = "-" + inner
        return f"({s})" if parent_prec > 0 else s
    p = _PREC[e.op]
    s = f"{format_expr(e.left, p)} {e.op} {format_expr(e.right, p, True)}"
    if p < parent_prec or (p == parent_prec and right_side):
        s = f"({s})"
    return s


def _fmt_pairs(kw, pairs):
    return kw + " " + " ".join(f"{j} {format_expr(e)}" for j, e in pairs) + " end"


def format_macro(m: Macro) -> str:
    if isinstance(m, SetTarget):
        return _fmt_pairs("settar", m.pairs)
    if isinstance(m, IncTarget):
        return _fmt_pairs("inctar", m.pairs)
    if isinstance(m, SetScale):
        return _fmt_pairs("setscale", m.pairs)
    if isinstance(m, Reset):
        return "reset " + " ".join(m.groups) + " end"
    return f"wait {format_expr(m.seconds)} end"


def format_skill(s: Skill) -> str:
    lines = [f"STARTSKILL {s.name}"]
    if s.ballpose is not None:
        bp = s.ballpose
        t = "" if bp.theta is None else f" theta {format_expr(bp.theta)}"
        lines.append(f"  ballpose x {format_expr(bp.x)} y {format_expr(bp.y)}{t} end")
    for k in s.keyframes:
        lines.append("  STARTSTATE")
        lines.extend("    " + format_macro(m) for m in k.macros)
        lines.append("  ENDSTATE")
    lines.append("ENDSKILL")
    return "\n".join(lines)


def format_file(f: SkillFile) -> str:
    out = [] if f.table is None else [f"ROBOT {f.table.name}"]
    for it in f.items:
        if isinstance(it, ParamDecl):
            out.append(
                f"PARAM ${it.name} lower {format_expr(it.lower)} upper {format_expr(it.upper)} "
                f"scale {format_expr(it.scale)}"
            )
        elif isinstance(it, Skill):
            out.append(format_skill(it))
        else:
            out.append(f"REFLECTSKILL {it.source} {it.target}")
    return "\n".join(out) + "\n"
