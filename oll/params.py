"""Named, bounded parameter blocks laid out in one flat vector.

Every learnable number of every behaviour lives in one vector ``theta``. A ``ParamBlock`` names
a group of numbers (a walk set, a skill's ``$parameters``) with defaults, bounds and scales; a
``Registry`` lays blocks out end to end, gives index sets for masks, embeds optimiser
candidates into full vectors, and maps between optimiser units (``z``, dimensionless, one unit
= one ``scale``) and parameter units. Readable parameter files (``name<TAB>value`` lines,
later files overriding earlier ones) are the exchange format, as in the original team's
paramfiles.

Bounds are hard: values read or set outside them raise; the optimiser clips into them.
"""
from __future__ import annotations

import dataclasses
import math
import os
from typing import Iterable, Mapping, Sequence

import jax.numpy as jnp
import numpy as np


class ParamError(ValueError):
    """Bad parameter input: unknown name, wrong length, out-of-bounds value, duplicate block.

    Errors in a parameter file carry their place: ``file``, ``line`` and ``col`` (1-based;
    ``line`` 0 for the file as a whole) and the bare ``message``; ``str()`` reads
    ``file:line:col: message`` (or ``file: message``)."""

    def __init__(self, message: str, file=None, line: int = 0, col: int = 0):
        self.file, self.line, self.col, self.message = file, line, col, message
        if file is None:
            super().__init__(message)
        else:
            where = f"{file}:{line}:{col}" if line else f"{file}"
            super().__init__(f"{where}: {message}")


@dataclasses.dataclass(frozen=True)
class ParamBlock:
    """A named group of parameters.

    Attributes:
      name: block name; a parameter's full name is ``<block>.<param>``.
      names: the parameter names inside the block, unique.
      defaults, lower, upper, scales: one float per parameter. ``scales`` is the size of one
        optimiser unit (the initial search step) in parameter units.
    """

    name: str
    names: tuple
    defaults: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    scales: np.ndarray

    def __post_init__(self):
        n = len(self.names)
        if not self.name or "." in self.name or "\t" in self.name:
            raise ParamError(f"block name {self.name!r} must be non-empty, without '.' or tabs")
        if len(set(self.names)) != n:
            dup = sorted({x for x in self.names if list(self.names).count(x) > 1})
            raise ParamError(f"block {self.name!r}: duplicate parameter names {dup}")
        for field in ("defaults", "lower", "upper", "scales"):
            arr = np.asarray(getattr(self, field), dtype=np.float64).reshape(-1)
            if arr.shape != (n,):
                raise ParamError(
                    f"block {self.name!r}: {field} has {arr.size} values for {n} parameters"
                )
            object.__setattr__(self, field, arr)
        object.__setattr__(self, "names", tuple(str(x) for x in self.names))
        if np.any(self.lower > self.upper):
            bad = [self.names[i] for i in np.flatnonzero(self.lower > self.upper)]
            raise ParamError(f"block {self.name!r}: lower > upper for {bad}")
        if np.any(~(self.scales > 0)):
            bad = [self.names[i] for i in np.flatnonzero(~(self.scales > 0))]
            raise ParamError(f"block {self.name!r}: scales must be > 0 for {bad}")
        _check_bounds(self.name, self.names, self.defaults, self.lower, self.upper, "default")

    @property
    def size(self) -> int:
        return len(self.names)

    @classmethod
    def uniform(cls, name, size, default=0.0, lower=-1.0, upper=1.0, scale=0.1, prefix="p"):
        """A block of ``size`` anonymous parameters ``p0..p{size-1}`` with shared settings."""
        return cls(
            name,
            tuple(f"{prefix}{i}" for i in range(size)),
            np.full(size, default),
            np.full(size, lower),
            np.full(size, upper),
            np.full(size, scale),
        )

    @classmethod
    def from_dict(cls, name, spec: Mapping[str, Mapping[str, float]]):
        """Block from ``{param: {default, lower, upper, scale}}`` (insertion order kept)."""
        names = tuple(spec)
        try:
            cols = {k: [float(spec[p][k]) for p in names]
                    for k in ("default", "lower", "upper", "scale")}
        except KeyError as e:
            raise ParamError(f"block {name!r}: every parameter needs {e.args[0]!r}") from None
        return cls(name, names, cols["default"], cols["lower"], cols["upper"], cols["scale"])

    def with_defaults(self, values: Mapping[str, float]) -> "ParamBlock":
        """Copy with some defaults replaced (names checked, bounds checked)."""
        d = self.defaults.copy()
        for k, v in values.items():
            if k not in self.names:
                raise ParamError(f"block {self.name!r} has no parameter {k!r}")
            d[self.names.index(k)] = float(v)
        return dataclasses.replace(self, defaults=d)


def _check_bounds(block, names, values, lower, upper, what="value"):
    values = np.asarray(values, dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(values) | (values < lower) | (values > upper))
    if bad.size:
        i = bad[0]
        raise ParamError(
            f"{what} of {block}.{names[i]} = {values[i]!r} is outside its bounds "
            f"[{lower[i]}, {upper[i]}]" + (f" (and {bad.size - 1} more)" if bad.size > 1 else "")
        )


class Registry:
    """Flat layout of parameter blocks: ``theta = concat(block_0, block_1, ...)``.

    The registry is immutable once built; numpy arrays describe the layout, jnp functions do
    the per-candidate work so they can run inside ``jit``/``vmap``.
    """

    def __init__(self, blocks: Iterable[ParamBlock]):
        self.blocks: dict[str, ParamBlock] = {}
        self._offsets: dict[str, int] = {}
        offset = 0
        for b in blocks:
            if b.name in self.blocks:
                raise ParamError(f"duplicate block {b.name!r}")
            self.blocks[b.name] = b
            self._offsets[b.name] = offset
            offset += b.size
        self.size = offset
        cat = lambda f: (np.concatenate([getattr(b, f) for b in self.blocks.values()])
                         if self.blocks else np.zeros(0))
        self.defaults, self.lower, self.upper, self.scales = (
            cat("defaults"), cat("lower"), cat("upper"), cat("scales"))
        self.names = tuple(f"{b.name}.{n}" for b in self.blocks.values() for n in b.names)
        self._index = {n: i for i, n in enumerate(self.names)}

    def __contains__(self, name):
        return name in self.blocks or name in self._index

    def __repr__(self):
        return f"Registry({', '.join(f'{k}[{b.size}]' for k, b in self.blocks.items())})"

    # -- layout ------------------------------------------------------------------------------
    def block_slice(self, name: str) -> slice:
        if name not in self.blocks:
            raise ParamError(f"unknown block {name!r}; known: {sorted(self.blocks)}")
        o = self._offsets[name]
        return slice(o, o + self.blocks[name].size)

    def index(self, name: str) -> int:
        """Flat index of one parameter ``block.param``."""
        if name not in self._index:
            raise ParamError(f"unknown parameter {name!r}")
        return self._index[name]

    def indices(self, selection: str | Sequence[str]) -> np.ndarray:
        """Sorted flat indices of a selection.

        A selection item is a block name (``walk``), one parameter (``walk.phase_length``), a
        slice of a block by position (``kick[0:3]``), or a glob over full names
        (``kick.*_offset``). Unknown items raise.
        """
        items = [selection] if isinstance(selection, str) else list(selection)
        out: set[int] = set()
        for item in items:
            out.update(self._select(str(item)))
        return np.array(sorted(out), dtype=np.int32)

    def _select(self, item: str) -> list[int]:
        import fnmatch

        if item in self.blocks:
            return list(range(*self.block_slice(item).indices(self.size)))
        if item in self._index:
            return [self._index[item]]
        if "[" in item and item.endswith("]"):
            block, rng = item[:-1].split("[", 1)
            sl = self.block_slice(block)
            try:
                parts = [int(p) if p.strip() else None for p in rng.split(":")]
            except ValueError:
                raise ParamError(f"bad slice in selection {item!r}") from None
            local = range(self.blocks[block].size)[slice(*parts)] if len(parts) > 1 \
                else [range(self.blocks[block].size)[parts[0]]]
            return [sl.start + i for i in local]
        if any(c in item for c in "*?"):
            hits = [i for n, i in self._index.items() if fnmatch.fnmatchcase(n, item)]
            if hits:
                return hits
        raise ParamError(f"selection {item!r} matches no block or parameter")

    def mask(self, selection) -> np.ndarray:
        m = np.zeros(self.size, dtype=bool)
        m[self.indices(selection)] = True
        return m

    # -- values ------------------------------------------------------------------------------
    def view(self, theta, block: str) -> dict:
        """Typed view of one block of ``theta`` (works on numpy or traced jnp arrays)."""
        sl = self.block_slice(block)
        vals = theta[..., sl]
        return {n: vals[..., i] for i, n in enumerate(self.blocks[block].names)}

    def block_values(self, theta, block: str):
        return theta[..., self.block_slice(block)]

    def check(self, theta, what="theta") -> np.ndarray:
        theta = np.asarray(theta, dtype=np.float64)
        if theta.shape != (self.size,):
            raise ParamError(f"{what} has shape {theta.shape}, registry needs ({self.size},)")
        _check_bounds("theta", self.names, theta, self.lower, self.upper, what)
        return theta

    def near_bounds(self, idx, values, margin: float = 0.05) -> list[str]:
        """Names of the coordinates ``idx`` whose ``values`` lie within ``margin`` of their
        range (as a fraction of upper - lower) of a bound. A learned value there is a
        warning: the search wanted to go further than the box allows (or found a loophole
        at its edge)."""
        idx = np.asarray(idx, dtype=int)
        v = np.asarray(values, dtype=np.float64)
        lo, hi = self.lower[idx], self.upper[idx]
        edge = margin * (hi - lo)
        near = (v <= lo + edge) | (v >= hi - edge)
        return [self.names[i] for i, n in zip(idx, near) if n]

    @staticmethod
    def extract(theta, idx):
        """Values at an index set (``theta[..., idx]``)."""
        return theta[..., idx]

    @staticmethod
    def embed(base, idx, values):
        """Full vectors equal to ``base`` except at ``idx``; ``values`` may be batched."""
        base = jnp.asarray(base)
        values = jnp.asarray(values)
        full = jnp.broadcast_to(base, values.shape[:-1] + base.shape)
        return full.at[..., idx].set(values)

    def to_units(self, z, idx, center):
        """Optimiser units -> parameter units: ``center + z * scale``, clipped to bounds."""
        sc, lo, hi = (jnp.asarray(a[idx]) for a in (self.scales, self.lower, self.upper))
        return jnp.clip(jnp.asarray(center) + z * sc, lo, hi)

    def from_units(self, values, idx, center):
        """Parameter units -> optimiser units (inverse of ``to_units`` inside the bounds)."""
        return (jnp.asarray(values) - jnp.asarray(center)) / jnp.asarray(self.scales[idx])

    # -- parameter files ---------------------------------------------------------------------
    def to_dict(self, theta, selection=None) -> dict:
        theta = np.asarray(theta, dtype=np.float64)
        idx = range(self.size) if selection is None else self.indices(selection)
        return {self.names[i]: float(theta[i]) for i in idx}

    def write_param_file(self, path, theta, selection=None, header=None):
        """Write ``name<TAB>value`` lines (full precision) for a selection of ``theta``."""
        lines = [f"# {h}" for h in (header or "").splitlines() if h]
        lines += [f"{k}\t{v!r}" for k, v in self.to_dict(theta, selection).items()]
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")

    def read_param_files(self, paths, theta=None, strict=True) -> np.ndarray:
        """Apply parameter files in order (later override earlier) onto ``theta``/defaults.

        Unknown names raise when ``strict`` (the default), naming the closest known ones;
        values are bounds-checked; ``read_param_lines`` says what else is refused.
        """
        theta = np.array(self.defaults if theta is None else theta, dtype=np.float64)
        for path in [paths] if isinstance(paths, (str, os.PathLike)) else paths:
            for line in read_param_lines(path):
                name, value, where = line.name, line.value, line.where
                if name not in self._index:
                    if strict:
                        raise ParamError(f"unknown parameter {name!r}"
                                         f"{closest_names(name, self.names)}",
                                         line.file, line.line, line.col)
                    continue
                i = self._index[name]
                _check_bounds("theta", [name], np.array([value]), self.lower[i:i + 1],
                              self.upper[i:i + 1], f"{where}: value")
                theta[i] = value
        return theta


@dataclasses.dataclass(frozen=True)
class ParamLine:
    """One ``name value`` line of a parameter file and where it stands (``col``: the name's)."""

    name: str
    value: float
    file: str
    line: int
    col: int

    @property
    def where(self) -> str:
        return f"{self.file}:{self.line}"


def _text_of(path: str) -> str:
    """The file as text; unreadable, binary or non-UTF-8 files raise naming file:line:col."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise ParamError(f"cannot read the parameter file: {e.strerror or e}", path) from None

    def place(i):
        start = data.rfind(b"\n", 0, i) + 1
        return data.count(b"\n", 0, i) + 1, i - start + 1

    if b"\0" in data:
        raise ParamError("binary data (a NUL byte), not a parameter file", path,
                         *place(data.index(b"\0")))
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise ParamError(f"not UTF-8 text (byte 0x{data[e.start]:02x})", path,
                         *place(e.start)) from None


def read_param_lines(path) -> list[ParamLine]:
    """Parse a parameter file: the one reader of the format (the skills' defaults use it too).

    Format: one ``name<TAB>value`` (or whitespace-separated) pair per line; ``#`` starts a
    comment; blank lines are ignored; a leading ``$`` on a name (the skill language's sigil)
    is dropped. Each name appears once per file (a repeated line is a slip, not an
    override: files are layered by giving several), each value is a finite number. Anything
    else -- a missing, binary or non-UTF-8 file too -- raises ``ParamError`` naming
    file:line:col.
    """
    path = os.fspath(path)
    out, seen = [], {}
    for lineno, raw in enumerate(_text_of(path).split("\n"), 1):
        body = raw.rstrip("\r").split("#", 1)[0]
        stripped = body.strip()
        if not stripped:
            continue
        parts = [p for p in (stripped.split("\t") if "\t" in stripped else stripped.split())
                 if p.strip()]
        cols, at = [], 0
        for part in parts:
            at = body.index(part.strip(), at)
            cols.append(at + 1)
            at += len(part.strip())
        parts = [p.strip() for p in parts]

        def fail(msg, col, lineno=lineno):
            return ParamError(msg, path, lineno, col)

        if len(parts) == 1:
            raise fail(f"expected a value after parameter name '{parts[0]}' (expected "
                       "'name<TAB>value')", cols[0] + len(parts[0]))
        if len(parts) > 2:
            raise fail(f"expected 'name<TAB>value', got {stripped!r}", cols[2])
        name, text = parts[0].removeprefix("$"), parts[1]
        if not name:
            raise fail("expected a parameter name after '$'", cols[0] + 1)
        try:
            value = float(text)
        except ValueError:
            raise fail(f"expected a number for {name}, found {text!r}, which is not a number",
                       cols[1]) from None
        if not math.isfinite(value):
            raise fail(f"value {text!r} of {name} is not finite", cols[1])
        if name in seen:
            raise fail(f"parameter {name!r} is set twice (first at line {seen[name]}); a file "
                       "gives each name once", cols[0])
        seen[name] = lineno
        out.append(ParamLine(name, value, path, lineno, cols[0]))
    return out


def read_param_file(path) -> list[tuple[str, float, str]]:
    """``(name, value, "file:line")`` triples of a parameter file (see ``read_param_lines``)."""
    return [(p.name, p.value, p.where) for p in read_param_lines(path)]


def closest_names(name: str, known, n: int = 3) -> str:
    """``"; closest: 'a', 'b'"`` (difflib) to append to an unknown-name error, or ``""``."""
    import difflib

    close = difflib.get_close_matches(name, list(known), n=n, cutoff=0.6)
    return f"; closest: {', '.join(repr(c) for c in close)}" if close else ""
