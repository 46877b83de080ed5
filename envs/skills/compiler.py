"""Compile parsed skills into array programs over a parameter vector.

A :class:`CompiledSkill` holds, for K keyframes and the 24 effectors (22 hinges + 2 toes):

- ``abs_mask`` (K, J) bool: the keyframe sets this joint's target absolutely (``settar`` or
  ``reset``, possibly followed by ``inctar``); elsewhere its value is added to the running
  target (``inctar``; zero for joints the keyframe does not touch);
- ``scale_mask`` (K, J) bool: the keyframe sets this joint's controller scale;
- ``tables(theta)`` -> :class:`SkillTables` (targets in rad, scales, waits in s), a jittable
  and vmappable function of the skill's own parameter vector ``theta`` (shape (P,));
- ``ball_offset(theta)`` -> (x m, y m, theta rad) of the robot relative to the ball;
- the parameter declaration ``param_names``, ``defaults``, ``lower``, ``upper``, ``scales``
  (numpy), ready to become a registry block (:meth:`CompiledSkill.to_block`).

Every value expression becomes one entry of a flat vector. Affine entries (the usual case:
numbers, ``$p``, ``2 * $p - 10``) are evaluated as ``const + scatter_add(coef * theta[col])``;
the rare non-affine ones (``$a * $b``, ``1 / $p``) as small jnp closures built once here.
The parameters of a skill are those its text references, in the order of their ``PARAM``
declarations (bounds, scale) in the file: keyframe parameters first, then the standing
offsets (parameters only its ``ballpose`` uses). Each needs a default in the parameter files.
A mirrored skill has its source's parameters, in the same order.
"""
from __future__ import annotations

import difflib
import math
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple, Optional

import numpy as np

from . import language as L
from .paramfile import read_param_files_locs
from .tables import NAO, JointTable, table_for

if TYPE_CHECKING:
    import jax

try:  # the fixed joint order lives with the robot model
    from envs.nao.constants import JOINT_NAMES_TOES
except ImportError:  # pragma: no cover
    JOINT_NAMES_TOES = None

# The Nao's table (the default) under the names the Nao code uses.
EFFECTOR_ORDER = NAO.effectors
JOINTS = NAO.joints
if JOINT_NAMES_TOES is not None:
    assert JOINTS == tuple(JOINT_NAMES_TOES), "effector order must match envs.nao.constants"
EFF_INDEX = NAO.index
N_JOINTS = NAO.n  # 24
INITIAL_POSE_DEG = NAO.initial_deg  # the pose `reset` returns a limb group to (degrees)
INITIAL_POSE = NAO.initial_pose()

_DEG = math.pi / 180.0


class SkillTables(NamedTuple):
    targets: "jax.Array"  # (K, J) rad: absolute targets where abs_mask, else deltas
    scales: "jax.Array"  # (K, J): controller scale where scale_mask
    waits: "jax.Array"  # (K,) s


# ----------------------------------------------------------------------------------------
# Expression programs
# ----------------------------------------------------------------------------------------


def _affine(e: L.Expr, index: dict):
    """(const, {col: coef}) if e is affine in the parameters, else None."""
    if isinstance(e, L.Num):
        return e.value, {}
    if isinstance(e, L.Param):
        return 0.0, {index[e.name]: 1.0}
    if isinstance(e, L.Neg):
        a = _affine(e.operand, index)
        return None if a is None else (-a[0], {k: -v for k, v in a[1].items()})
    a, b = _affine(e.left, index), _affine(e.right, index)
    if a is None or b is None:
        return None
    if e.op in "+-":
        s = 1.0 if e.op == "+" else -1.0
        coefs = dict(a[1])
        for k, v in b[1].items():
            coefs[k] = coefs.get(k, 0.0) + s * v
        return a[0] + s * b[0], coefs
    if e.op == "*":
        if not a[1]:
            return a[0] * b[0], {k: a[0] * v for k, v in b[1].items()}
        if not b[1]:
            return a[0] * b[0], {k: b[0] * v for k, v in a[1].items()}
        return None
    # division
    if b[1]:
        return None
    if b[0] == 0.0:
        raise L.SkillSyntaxError(e.loc or L.Loc("<expr>", 0, 0), "division by zero")
    return a[0] / b[0], {k: v / b[0] for k, v in a[1].items()}


def _closure(e: L.Expr, index: dict):
    """A jnp function theta -> scalar for any expression."""
    if isinstance(e, L.Num):
        v = float(e.value)
        return lambda th: v
    if isinstance(e, L.Param):
        i = index[e.name]
        return lambda th: th[i]
    if isinstance(e, L.Neg):
        f = _closure(e.operand, index)
        return lambda th: -f(th)
    fa, fb = _closure(e.left, index), _closure(e.right, index)
    if e.op == "+":
        return lambda th: fa(th) + fb(th)
    if e.op == "-":
        return lambda th: fa(th) - fb(th)
    if e.op == "*":
        return lambda th: fa(th) * fb(th)
    return lambda th: fa(th) / fb(th)


class ExprProgram:
    """A vector of expressions over theta, evaluated as one small jnp program."""

    def __init__(self, exprs, index: dict, unit: np.ndarray):
        n = len(exprs)
        const = np.zeros(n)
        rows, cols, coefs, self._nonaffine = [], [], [], []
        for r, e in enumerate(exprs):
            a = _affine(e, index)
            if a is None:
                self._nonaffine.append((r, _closure(e, index), unit[r]))
                continue
            const[r] = a[0] * unit[r]
            for c, v in a[1].items():
                if v != 0.0:
                    rows.append(r)
                    cols.append(c)
                    coefs.append(v * unit[r])
        self.const = const.astype(np.float32)
        self.rows = np.array(rows, np.int32)
        self.cols = np.array(cols, np.int32)
        self.coefs = np.array(coefs, np.float32)
        self.n = n

    @property
    def is_affine(self) -> bool:
        return not self._nonaffine

    def __call__(self, theta):
        import jax.numpy as jnp

        theta = jnp.asarray(theta, jnp.float32)
        v = jnp.asarray(self.const)
        if len(self.rows):
            v = v.at[self.rows].add(self.coefs * theta[self.cols])
        if self._nonaffine:
            idx = np.array([r for r, _, _ in self._nonaffine], np.int32)
            vals = jnp.stack([jnp.asarray(f(theta), jnp.float32) * u for _, f, u in self._nonaffine])
            v = v.at[idx].set(vals)
        return v

    def numpy(self, theta) -> np.ndarray:
        theta = np.asarray(theta, np.float64)
        v = self.const.astype(np.float64).copy()
        if len(self.rows):
            np.add.at(v, self.rows, self.coefs * theta[self.cols])
        for r, f, u in self._nonaffine:
            v[r] = float(f(theta)) * u
        return v


# ----------------------------------------------------------------------------------------
# Compiled skill
# ----------------------------------------------------------------------------------------


@dataclass(eq=False)
class CompiledSkill:
    name: str
    param_names: tuple
    defaults: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    scales: np.ndarray
    abs_mask: np.ndarray  # (K, J) bool
    scale_mask: np.ndarray  # (K, J) bool
    program: ExprProgram
    has_ballpose: bool = False
    n_offsets: int = 0  # the last n_offsets parameters are the standing offsets from the ball
    offset_labels: Optional[dict] = None  # param name -> x_offset / y_offset / theta_offset
    library_name: Optional[str] = None  # e.g. 'kick_long' for skills of library/kick_long.skl
    mirrored_from: Optional[str] = None
    source: Optional[L.Loc] = None
    ast: Optional[L.Skill] = None
    table: JointTable = NAO  # the robot whose effectors the columns are

    @property
    def joint_names(self) -> tuple:
        return self.table.joints

    @property
    def effector_names(self) -> tuple:
        return self.table.effectors

    @property
    def n_keyframes(self) -> int:
        return self.abs_mask.shape[0]

    @property
    def n_params(self) -> int:
        return len(self.param_names)

    def param_index(self, name: str) -> int:
        return self.param_names.index(name)

    def default_dict(self) -> dict:
        return dict(zip(self.param_names, self.defaults.tolist()))

    def theta(self, values: Optional[dict] = None) -> np.ndarray:
        """The skill's parameter vector: defaults overridden by `values` (name -> value)."""
        th = self.defaults.copy()
        for k, v in (values or {}).items():
            if k in self.param_names:
                th[self.param_names.index(k)] = v
        return th

    # -- the jittable part --
    def _split(self, v):
        K, J = self.abs_mask.shape
        t = v[: K * J].reshape(K, J)
        s = v[K * J: 2 * K * J].reshape(K, J)
        w = v[2 * K * J: 2 * K * J + K]
        b = v[2 * K * J + K:]
        return t, s, w, b

    def tables(self, theta=None) -> SkillTables:
        """Keyframe tables as jnp arrays; jit/vmap over theta (shape (P,))."""
        t, s, w, _ = self._split(self.program(self.defaults if theta is None else theta))
        return SkillTables(t, s, w)

    def ball_offset(self, theta=None):
        """(x m, y m, theta rad): where the robot stands relative to the ball (zeros if the
        skill has no ballpose)."""
        return self._split(self.program(self.defaults if theta is None else theta))[3]

    def tables_numpy(self, theta=None):
        v = self.program.numpy(self.defaults if theta is None else theta)
        t, s, w, b = self._split(v)
        return SkillTables(t, s, w), b

    def duration(self, theta=None, dt: float = 0.02) -> float:
        """Nominal run time (s) at agent cycle dt: each keyframe lasts whole cycles."""
        w = self.tables_numpy(theta)[0].waits
        cycles = [max(1, math.ceil((x - 1e-4) / dt - 1e-9)) for x in w]
        return float(sum(cycles) * dt)

    @property
    def n_pose_params(self) -> int:
        """Keyframe parameters (the first ones); the standing offsets follow."""
        return self.n_params - self.n_offsets

    @property
    def pose_names(self) -> tuple:
        return self.param_names[: self.n_pose_params]

    @property
    def offset_names(self) -> tuple:
        return self.param_names[self.n_pose_params:]

    def block_spec(self, name: Optional[str] = None) -> dict:
        """{block name: dict(names, defaults, lower, upper, scales)}: the keyframe parameters
        as ``<name>`` and the standing offsets (if any) as ``<name>_pos`` with names
        x_offset / y_offset / theta_offset, the layout of configs/curriculum/oll2014.yaml."""
        name = name or self.library_name or self.name.lower()
        p = self.n_pose_params
        sl = {name: slice(0, p)}
        if self.n_offsets:
            sl[f"{name}_pos"] = slice(p, self.n_params)
        labels = self.offset_labels or {}
        out = {}
        for bname, s in sl.items():
            names = tuple(self.param_names[s])
            if bname.endswith("_pos"):
                names = tuple(labels.get(n, n) for n in names)
            out[bname] = dict(names=names, defaults=self.defaults[s].copy(),
                              lower=self.lower[s].copy(), upper=self.upper[s].copy(),
                              scales=self.scales[s].copy())
        return out

    def to_blocks(self, name: Optional[str] = None) -> list:
        """This skill's parameters as ``oll.params.ParamBlock`` s (see :meth:`block_spec`)."""
        from oll.params import ParamBlock  # noqa: WPS433

        return [ParamBlock(name=b, **spec) for b, spec in self.block_spec(name).items()]

    def theta_from_blocks(self, values: dict, name: Optional[str] = None) -> np.ndarray:
        """Inverse of :meth:`block_spec`: {block: vector} -> this skill's theta."""
        spec = self.block_spec(name)
        return np.concatenate([np.asarray(values[b], np.float64).reshape(-1) for b in spec])


# ----------------------------------------------------------------------------------------
# Compilation
# ----------------------------------------------------------------------------------------


def skill_params(skill: L.Skill) -> list:
    """Parameter names of a skill in order of first use (keyframes, then ballpose), with the
    location of each first use."""
    order, where = [], {}

    def visit(e):
        for n in L.expr_params(e):
            if n not in where:
                order.append(n)
                where[n] = _first_loc(e, n)

    for k in skill.keyframes:
        for m in k.macros:
            if isinstance(m, (L.SetTarget, L.IncTarget, L.SetScale)):
                for _, e in m.pairs:
                    visit(e)
            elif isinstance(m, L.Wait):
                visit(m.seconds)
    bp = skill.ballpose
    if bp is not None:
        for e in (bp.x, bp.y, bp.theta):
            if e is not None:
                visit(e)
    return [(n, where[n]) for n in order]


def _ballpose_only(skill: L.Skill) -> list:
    """Parameters referenced by the ballpose and by no keyframe (the standing offsets)."""
    if skill.ballpose is None:
        return []
    in_kf = set()
    for k in skill.keyframes:
        for m in k.macros:
            if isinstance(m, (L.SetTarget, L.IncTarget, L.SetScale)):
                for _, e in m.pairs:
                    in_kf.update(L.expr_params(e))
            elif isinstance(m, L.Wait):
                in_kf.update(L.expr_params(m.seconds))
    out = []
    bp = skill.ballpose
    for e in (bp.x, bp.y, bp.theta):
        if e is not None:
            out.extend(n for n in L.expr_params(e) if n not in in_kf and n not in out)
    return out


def _offset_labels(skill: L.Skill, offsets: list) -> dict:
    """name -> x_offset / y_offset / theta_offset where a ballpose coordinate is exactly $name."""
    bp, out = skill.ballpose, {}
    if bp is None:
        return out
    for label, e in (("x_offset", bp.x), ("y_offset", bp.y), ("theta_offset", bp.theta)):
        if isinstance(e, L.Param) and e.name in offsets and e.name not in out:
            out[e.name] = label
    return out


def _first_loc(e, name):
    if isinstance(e, L.Param):
        return e.loc if e.name == name else None
    if isinstance(e, L.Neg):
        return _first_loc(e.operand, name)
    if isinstance(e, L.BinOp):
        return _first_loc(e.left, name) or _first_loc(e.right, name)
    return None


def _const(e: L.Expr, what: str) -> float:
    ps = L.expr_params(e)
    if ps:
        raise L.SkillSyntaxError(e.loc, f"{what} must be a constant, found ${ps[0]}")
    return L.check_value(e, L.evaluate(e), what)


def _check_at_defaults(skill: L.Skill, values: dict):
    """Targets, scales, waits and the ballpose evaluated at the defaults: finite, within
    +-MAX_MAGNITUDE, waits >= 0 (a constant is checked when parsed; this catches parameters
    and constant arithmetic such as ``1e5 * 1e5``)."""
    for kf in skill.keyframes:
        for m in kf.macros:
            if isinstance(m, L.Wait):
                L.check_wait(m.seconds, L.evaluate(m.seconds, values),
                             "wait time at the defaults")
            elif isinstance(m, (L.SetTarget, L.IncTarget, L.SetScale)):
                what = "scale" if isinstance(m, L.SetScale) else "target"
                for eff, e in m.pairs:
                    L.check_value(e, L.evaluate(e, values), f"{what} of {eff}")
    bp = skill.ballpose
    for label, e in (() if bp is None else (("x", bp.x), ("y", bp.y), ("theta", bp.theta))):
        if e is not None:
            L.check_value(e, L.evaluate(e, values), f"ballpose {label}")


def _check_division(e: L.Expr):
    """Reject a division by a constant zero anywhere in an expression."""
    if isinstance(e, L.Neg):
        _check_division(e.operand)
    elif isinstance(e, L.BinOp):
        _check_division(e.left)
        _check_division(e.right)
        if e.op == "/" and not L.expr_params(e.right) and L.evaluate(e.right) == 0.0:
            raise L.SkillSyntaxError(e.loc, "division by zero")


def _add(a: Optional[L.Expr], b: L.Expr) -> L.Expr:
    return b if a is None else L.BinOp("+", a, b, loc=b.loc)


def compile_skill(
    skill: L.Skill,
    decls: dict,
    values: dict,
    *,
    param_order: Optional[list] = None,
    initial_pose_deg: Optional[dict] = None,
    param_files: tuple = (),
    table: Optional[JointTable] = None,
) -> CompiledSkill:
    """Compile one skill.

    decls: {name: ParamDecl}; values: {name: (value, Loc)} from the parameter files.
    param_order: force a parameter order (a mirrored skill shares its source's).
    table: the robot's joint table (envs.skills.tables; None: the Nao's): the columns of
    the keyframe tables and the pose ``reset`` returns to.
    """
    table = table or NAO
    init = dict(table.initial_deg)
    init.update(initial_pose_deg or {})
    used = skill_params(skill)
    first = dict(used)
    for n, loc in used:
        if n not in decls:
            raise L.SkillSyntaxError(
                loc or skill.loc, f"parameter ${n} has no declaration: expected 'PARAM ${n} "
                "lower .. upper .. scale ..' in the skill file"
            )
    offsets = _ballpose_only(skill)
    if param_order is not None:
        names = list(param_order)
    else:  # keyframe parameters, then the standing offsets; each in declaration order
        rank = {n: i for i, n in enumerate(decls)}
        names = sorted((n for n, _ in used if n not in offsets), key=rank.__getitem__)
        names += sorted(offsets, key=rank.__getitem__)
    index = {n: i for i, n in enumerate(names)}
    files = ", ".join(str(p) for p in param_files) or "the parameter files"

    lower, upper, scales, defaults = [], [], [], []
    for n in names:
        loc = first.get(n) or skill.loc
        d = decls[n]
        lo = _const(d.lower, f"lower bound of ${n}")
        hi = _const(d.upper, f"upper bound of ${n}")
        sc = _const(d.scale, f"scale of ${n}")
        if not lo < hi:
            raise L.SkillSyntaxError(d.loc, f"lower bound of ${n} ({lo:g}) must be below its upper bound ({hi:g})")
        if not sc > 0:
            raise L.SkillSyntaxError(d.loc, f"scale of ${n} must be positive, found {sc:g}")
        if n not in values:
            raise L.SkillSyntaxError(loc, f"parameter ${n} has no default value in {files}")
        v, vloc = values[n]
        if not lo <= v <= hi:
            raise L.SkillSyntaxError(
                vloc, f"default of ${n} ({v:g}) lies outside its bounds [{lo:g}, {hi:g}] "
                f"declared at {d.loc}"
            )
        lower.append(lo)
        upper.append(hi)
        scales.append(sc)
        defaults.append(v)

    K, J = len(skill.keyframes), table.n
    eff_index = table.index
    abs_mask = np.zeros((K, J), bool)
    scale_mask = np.zeros((K, J), bool)
    tgt = [[None] * J for _ in range(K)]
    scl = [[None] * J for _ in range(K)]
    waits = []
    for k, kf in enumerate(skill.keyframes):
        for m in kf.macros:
            if isinstance(m, L.SetTarget):
                for eff, e in m.pairs:
                    j = eff_index[eff]
                    abs_mask[k, j], tgt[k][j] = True, e
            elif isinstance(m, L.IncTarget):
                for eff, e in m.pairs:
                    j = eff_index[eff]
                    tgt[k][j] = _add(tgt[k][j], e)
            elif isinstance(m, L.Reset):
                for g in m.groups:
                    for eff in table.groups[g]:
                        j = eff_index[eff]
                        abs_mask[k, j], tgt[k][j] = True, L.Num(init[eff])
            elif isinstance(m, L.SetScale):
                for eff, e in m.pairs:
                    j = eff_index[eff]
                    scale_mask[k, j], scl[k][j] = True, e
            elif isinstance(m, L.Wait):
                waits.append(m.seconds)
    zero, one = L.Num(0.0), L.Num(1.0)
    exprs, unit = [], []
    for k in range(K):
        for j in range(J):
            exprs.append(tgt[k][j] or zero)
            unit.append(_DEG)
    for k in range(K):
        for j in range(J):
            exprs.append(scl[k][j] or one)
            unit.append(1.0)
    exprs.extend(waits)
    unit.extend([1.0] * K)
    bp = skill.ballpose
    if bp is not None:
        exprs.extend([bp.x, bp.y, bp.theta or zero])
    else:
        exprs.extend([zero, zero, zero])
    unit.extend([1.0, 1.0, _DEG])
    for e in exprs:
        _check_division(e)
    _check_at_defaults(skill, dict(zip(names, defaults)))
    program = ExprProgram(exprs, index, np.array(unit))
    return CompiledSkill(
        name=skill.name,
        param_names=tuple(names),
        defaults=np.array(defaults, np.float64),
        lower=np.array(lower, np.float64),
        upper=np.array(upper, np.float64),
        scales=np.array(scales, np.float64),
        abs_mask=abs_mask,
        scale_mask=scale_mask,
        program=program,
        has_ballpose=bp is not None,
        n_offsets=len([n for n in names if n in offsets]),
        offset_labels=_offset_labels(skill, offsets),
        mirrored_from=skill.mirrored_from,
        source=skill.loc,
        ast=skill,
        table=table,
    )


def compile_file(skill_file: L.SkillFile, param_files=(), **kw) -> dict:
    """{skill name: CompiledSkill} for every skill of a parsed file (reflections included);
    parameter files are merged in order, later ones overriding earlier ones. A name in a
    parameter file that the skill file does not declare is an error (a misspelt name would
    otherwise be ignored and the default used)."""
    values = read_param_files_locs(param_files)
    decls = skill_file.params
    for name, (_, loc) in values.items():
        if name not in decls:
            close = difflib.get_close_matches(name, list(decls), n=3)
            hint = f"; closest: {', '.join('$' + c for c in close)}" if close else ""
            raise L.SkillSyntaxError(loc, f"unknown parameter {name}: {skill_file.path} "
                                     f"declares no PARAM ${name}{hint}")
    out = {}
    kw.setdefault("table", skill_file.table)
    for name, sk in skill_file.skills().items():
        order = None
        if sk.mirrored_from is not None:
            order = list(out[sk.mirrored_from].param_names)
        out[name] = compile_skill(
            sk, decls, values, param_order=order, param_files=tuple(param_files), **kw
        )
    return out


def compile_text(text: str, param_values: Optional[dict] = None, path: str = "<string>",
                 table: Optional[JointTable] = None, **kw) -> dict:
    """Convenience: compile skill text with defaults given as a dict {name: value}, on the
    robot of ``table`` (None: the Nao)."""
    f = L.parse(text, path, table)
    kw["table"] = table
    values = {k: (float(v), L.Loc("<values>", 0, 0)) for k, v in (param_values or {}).items()}
    out = {}
    for name, sk in f.skills().items():
        order = list(out[sk.mirrored_from].param_names) if sk.mirrored_from else None
        out[name] = compile_skill(sk, f.params, values, param_order=order, **kw)
    return out


def concat_skills(name: str, skills) -> CompiledSkill:
    """One skill that runs the given skills back to back (running targets carry over).
    Parameters are the union of theirs, by name, in order of first appearance."""
    skills = list(skills)
    if any(s.table is not skills[0].table for s in skills):
        raise ValueError(f"concat_skills {name}: the skills are for different robots "
                         f"({', '.join(s.table.name for s in skills)})")
    names, lo, hi, sc, de = [], [], [], [], []
    for s in skills:
        for i, n in enumerate(s.param_names):
            if n in names:
                continue
            names.append(n)
            lo.append(s.lower[i]), hi.append(s.upper[i]), sc.append(s.scales[i]), de.append(s.defaults[i])
    maps = [np.array([names.index(n) for n in s.param_names], np.int32) for s in skills]

    class _Concat:
        is_affine = all(s.program.is_affine for s in skills)

        def __call__(self, theta):
            import jax.numpy as jnp

            parts = [s.tables(jnp.asarray(theta)[m]) for s, m in zip(skills, maps)]
            t = jnp.concatenate([p.targets for p in parts])
            c = jnp.concatenate([p.scales for p in parts])
            w = jnp.concatenate([p.waits for p in parts])
            b = jnp.zeros(3, jnp.float32)
            return jnp.concatenate([t.ravel(), c.ravel(), w, b])

        def numpy(self, theta):
            theta = np.asarray(theta)
            parts = [s.tables_numpy(theta[m]) for s, m in zip(skills, maps)]
            t = np.concatenate([p[0].targets for p in parts])
            c = np.concatenate([p[0].scales for p in parts])
            w = np.concatenate([p[0].waits for p in parts])
            return np.concatenate([t.ravel(), c.ravel(), w, np.zeros(3)])

    return CompiledSkill(
        name=name,
        param_names=tuple(names),
        defaults=np.array(de),
        lower=np.array(lo),
        upper=np.array(hi),
        scales=np.array(sc),
        abs_mask=np.concatenate([s.abs_mask for s in skills]),
        scale_mask=np.concatenate([s.scale_mask for s in skills]),
        program=_Concat(),
        has_ballpose=False,
        table=skills[0].table,
    )


# ----------------------------------------------------------------------------------------
# The library of hand-written skills
# ----------------------------------------------------------------------------------------

LIBRARY_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "library")


def library_files(name: str, body_type: int = 0):
    """(skill file, [parameter files]) of a library skill: ``<name>.skl`` with defaults in
    ``<name>.params`` overridden by ``<name>.t<N>.params`` when that exists."""
    skl = os.path.join(LIBRARY_DIR, f"{name}.skl")
    if not os.path.exists(skl):
        raise FileNotFoundError(f"no skill file {skl}")
    params = [os.path.join(LIBRARY_DIR, f"{name}.params")]
    per_type = os.path.join(LIBRARY_DIR, f"{name}.t{body_type}.params")
    if os.path.exists(per_type):
        params.append(per_type)
    return skl, params


def library_robot(name: str) -> Optional[str]:
    """The robot a library file is written for: ``t1_*`` the T1, ``k1_*`` the K1, else the
    Nao (None)."""
    head = name.split("_", 1)[0].upper()
    return head if head in ("T1", "K1") else None


def load_library(name: str, body_type: int = 0, extra_param_files=(),
                 robot: Optional[str] = None) -> dict:
    """All skills of a library file, e.g. ``load_library('kick_long')`` ->
    {'KICK_LONG_LEFT': ..., 'KICK_LONG_RIGHT': ...}. ``robot`` picks the joint table
    ("NAO", "T1", "K1"); None: from the file name (:func:`library_robot`)."""
    skl, params = library_files(name, body_type)
    table = table_for(robot if robot is not None else library_robot(name))
    out = compile_file(L.parse_file(skl, table), list(params) + list(extra_param_files))
    for s in out.values():
        s.library_name = name
    return out


def load_skill(name: str, body_type: int = 0, which: Optional[str] = None, extra_param_files=(),
               robot: Optional[str] = None):
    """The first (or the named) skill of a library file as a CompiledSkill."""
    skills = load_library(name, body_type, extra_param_files, robot)
    if which is None:
        return next(iter(skills.values()))
    return skills[which]
