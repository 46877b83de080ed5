"""Parameter files of the skills: one ``name<TAB>value`` per line; later files override
earlier ones.

The format is the project's (``oll.params.read_param_lines``: comments, a leading ``$``
dropped, one line per name, finite values, UTF-8); this module adds the skill language's
rule that names are identifiers, and reports every error as a :class:`SkillSyntaxError`
naming file:line:col, like the skill files themselves.
"""
from __future__ import annotations

import re

from oll.params import ParamError, read_param_lines

from .language import Loc, SkillSyntaxError

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def read_param_file_locs(path) -> dict:
    """{name: (value, Loc)} of one parameter file."""
    try:
        lines = read_param_lines(path)
    except ParamError as e:
        raise SkillSyntaxError(Loc(str(e.file), e.line, e.col), e.message) from None
    out = {}
    for p in lines:
        if not _NAME.fullmatch(p.name):
            raise SkillSyntaxError(Loc(p.file, p.line, p.col), f"invalid parameter name '{p.name}'")
        out[p.name] = (p.value, Loc(p.file, p.line, p.col))
    return out


def read_param_file(path) -> dict:
    """{name: float} of one parameter file."""
    return {k: v for k, (v, _) in read_param_file_locs(path).items()}


def read_param_files_locs(paths) -> dict:
    """{name: (value, Loc)} merged over several files, later ones overriding earlier ones.
    Every file must exist: a missing one is an error, never skipped (optional per-body-type
    files are picked by ``compiler.library_files``)."""
    out = {}
    for p in paths:
        out.update(read_param_file_locs(p))
    return out


def read_param_files(paths) -> dict:
    """{name: float} merged over several files, later ones overriding earlier ones."""
    return {k: v for k, (v, _) in read_param_files_locs(paths).items()}


def write_param_file(path, values: dict, header: str = ""):
    with open(path, "w", encoding="utf-8") as f:
        if header:
            for line in header.splitlines():
                f.write(f"# {line}\n")
        for k, v in values.items():
            f.write(f"{k}\t{float(v):.6g}\n")
