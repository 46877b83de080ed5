"""Walk courses (the goToTarget obstacle course of the OLL article's Appendix C.1): the file
format, its padded arrays, and the score.

A course file is JSON, one leg or several::

    {"segments": [{"kind": "target", "x": 2.0, "y": 0.0, "seconds": 6.0},
                  {"kind": "stop", "seconds": 2.0}, ...]}
    {"legs": [{"name": "long_forward", "segments": [...]}, ...]}

Positions are metres relative to the robot's start pose (x forward, y left); a leg's
segments are active one after another, each for ``seconds`` (rounded to whole 20 ms agent
cycles). A ``stop`` segment asks the robot to stand where it is (``x``/``y`` are not used
and may be left out). Each leg is one trial from a fresh standing start; a task runs its
legs as scenarios, side by side.

Score (Appendix C.1), summed over a leg's segments, ``Fall`` = 5 if the robot fell during
the segment, else 0:

- target: ``d_target * t_total / t_taken - Fall``; ``d_target`` is the distance gained
  toward the target (distance at the segment's start minus distance when reached, or at its
  end; gains and losses count beyond ``STILL`` = 5 mm, so a standing robot's sway scores
  nothing), ``t_taken`` the time until the torso first came within ``reach`` of the target
  (``t_total`` if it never did), so reaching early extrapolates the distance it could have
  covered in the time left;
- stop: ``-d_moved - Fall``; ``d_moved`` is the torso's path length during the segment.

Standing still scores 0 (minus the path of a standing torso's sway over stop segments, well
under a millimetre).
"""
from __future__ import annotations

import dataclasses
import json
import math
import os

import jax.numpy as jnp
import numpy as np

CYCLE = 0.02
KINDS = ("target", "stop")
FALL_PENALTY = 5.0
REACH = 0.1  # m: a target counts as reached within this distance of the torso
STILL = 0.005  # m: distance gains toward a target count beyond this (a standing torso sways)
COURSE_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "configs",
                          "courses")


class CourseError(ValueError):
    """A malformed course file: the message names the file and the place in it."""


@dataclasses.dataclass(frozen=True)
class Segment:
    kind: str
    x: float = 0.0
    y: float = 0.0
    seconds: float = 1.0

    @property
    def cycles(self) -> int:
        return max(1, round(self.seconds / CYCLE))


@dataclasses.dataclass(frozen=True)
class Leg:
    name: str
    segments: tuple

    @property
    def cycles(self) -> int:
        return sum(s.cycles for s in self.segments)


@dataclasses.dataclass(frozen=True)
class Course:
    name: str
    legs: tuple

    @property
    def cycles(self) -> int:
        """Cycles of the longest leg (every leg of one program runs this long)."""
        return max(leg.cycles for leg in self.legs)

    @property
    def n_segments(self) -> int:
        return max(len(leg.segments) for leg in self.legs)

    def arrays(self) -> dict:
        """Padded per-leg arrays: ``kind`` (L, S) int32 (0 target, 1 stop, -1 padding),
        ``xy`` (L, S, 2) m in the start frame, ``start`` / ``end`` (L, S) int32 cycles."""
        L, S = len(self.legs), self.n_segments
        kind = np.full((L, S), -1, np.int32)
        xy = np.zeros((L, S, 2), np.float32)
        start = np.full((L, S), self.cycles, np.int32)
        end = np.full((L, S), self.cycles, np.int32)
        for i, leg in enumerate(self.legs):
            t = 0
            for j, s in enumerate(leg.segments):
                kind[i, j] = KINDS.index(s.kind)
                xy[i, j] = (s.x, s.y)
                start[i, j], end[i, j] = t, t + s.cycles
                t += s.cycles
        return {"kind": kind, "xy": xy, "start": start, "end": end}


def _number(v, where, name, positive=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise CourseError(f"{where}: {name} must be a finite number, got {v!r}")
    if positive and v <= 0:
        raise CourseError(f"{where}: {name} must be > 0, got {v!r}")
    return float(v)


def _segment(d, where) -> Segment:
    if not isinstance(d, dict):
        raise CourseError(f"{where}: a segment must be an object, got {type(d).__name__}")
    unknown = sorted(set(d) - {"kind", "x", "y", "seconds"})
    if unknown:
        raise CourseError(f"{where}: unknown key(s) {unknown}; known: kind, x, y, seconds")
    kind = d.get("kind")
    if kind not in KINDS:
        raise CourseError(f"{where}: kind must be one of {list(KINDS)}, got {kind!r}")
    if "seconds" not in d:
        raise CourseError(f"{where}: seconds missing")
    if kind == "target" and not {"x", "y"} <= set(d):
        raise CourseError(f"{where}: a target needs x and y")
    x, y = (_number(d.get(k, 0.0), where, k) for k in ("x", "y"))
    sec = _number(d["seconds"], where, "seconds", positive=True)
    if sec > 120:
        raise CourseError(f"{where}: seconds {sec} is longer than 120 s")
    return Segment(kind, x, y, sec)


def _leg(d, where, name) -> Leg:
    if not isinstance(d, dict):
        raise CourseError(f"{where}: a leg must be an object, got {type(d).__name__}")
    unknown = sorted(set(d) - {"name", "segments"})
    if unknown:
        raise CourseError(f"{where}: unknown key(s) {unknown}; known: name, segments")
    segs = d.get("segments")
    if not isinstance(segs, list) or not segs:
        raise CourseError(f"{where}: segments must be a non-empty list")
    return Leg(str(d.get("name", name)),
               tuple(_segment(s, f"{where}.segments[{i}]") for i, s in enumerate(segs)))


def parse_course(data, where: str = "course") -> Course:
    """A :class:`Course` from parsed JSON (``where`` names it in errors)."""
    if not isinstance(data, dict):
        raise CourseError(f"{where}: a course must be a JSON object")
    unknown = sorted(set(data) - {"name", "segments", "legs"})
    if unknown:
        raise CourseError(f"{where}: unknown key(s) {unknown}; known: name, segments, legs")
    if ("segments" in data) == ("legs" in data):
        raise CourseError(f"{where}: give either segments (one leg) or legs")
    name = str(data.get("name", os.path.splitext(os.path.basename(where))[0]))
    if "segments" in data:
        legs = (_leg({"segments": data["segments"]}, where, name),)
    else:
        if not isinstance(data["legs"], list) or not data["legs"]:
            raise CourseError(f"{where}: legs must be a non-empty list")
        legs = tuple(_leg(x, f"{where}: legs[{i}]", f"leg{i}")
                     for i, x in enumerate(data["legs"]))
    return Course(name, legs)


def course_path(name_or_path: str) -> str:
    """A file path as given, or a shipped course by name (``configs/courses/<name>.json``)."""
    if os.path.sep in name_or_path or name_or_path.endswith(".json"):
        return name_or_path
    return os.path.normpath(os.path.join(COURSE_DIR, f"{name_or_path}.json"))


def load_course(name_or_path: str) -> Course:
    """Read and check a course file; every problem is a :class:`CourseError` naming it."""
    path = course_path(name_or_path)
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except FileNotFoundError:
        raise CourseError(f"{path}: course file not found") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise CourseError(f"{path}: not valid JSON ({e})") from None
    return parse_course(data, path)


def course_digest(course: Course) -> str:
    """A short digest of a course's content (for a task's resolved config)."""
    import hashlib

    payload = json.dumps(dataclasses.asdict(course), sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:12]


# ----------------------------------------------------------------------------------------
# score (pure jnp over one leg's recorded trajectory)


def score_leg(pos0, pos, fell_now, kind, xy_world, start, end, reach: float = REACH):
    """Per-segment rewards of one leg and its metrics.

    pos0: (2,) torso xy when the leg begins; pos: (T, 2) torso xy at the end of each of its
    cycles; fell_now: (T,) bool, a fall began in that cycle; kind / xy_world / start / end:
    the leg's padded arrays (targets in the world frame). Returns (rewards (S,), metrics)."""
    import jax

    T = pos.shape[0]
    t = jnp.arange(T)
    p_prev = jnp.concatenate([pos0[None], pos[:-1]])  # position at each cycle's start
    step = jnp.linalg.norm(pos - p_prev, axis=-1)

    def one(k, g, s, e):
        inside = (t >= s) & (t < e)
        p0 = p_prev[jnp.clip(s, 0, T - 1)]  # where the segment begins
        dist = jnp.linalg.norm(pos - g, axis=-1)
        hit = inside & (dist < reach)
        reached = jnp.any(hit)
        first = jnp.argmax(hit)
        total = jnp.maximum(e - s, 1).astype(jnp.float32)
        taken = jnp.where(reached, first - s + 1, e - s).astype(jnp.float32)
        d_end = jnp.where(reached, dist[first], dist[jnp.clip(e - 1, 0, T - 1)])
        gain = jnp.linalg.norm(p0 - g) - d_end
        d_target = jnp.sign(gain) * jnp.maximum(jnp.abs(gain) - STILL, 0.0)
        r_target = d_target * total / jnp.maximum(taken, 1.0)
        moved = jnp.sum(jnp.where(inside, step, 0.0))
        fell = jnp.any(inside & fell_now)
        r = jnp.where(k == 0, r_target, -moved) - FALL_PENALTY * fell
        valid = k >= 0
        return (jnp.where(valid, r, 0.0), valid & (k == 0) & reached, valid & fell,
                jnp.where(valid & (k == 0), d_target, 0.0), jnp.where(valid & (k == 1), moved,
                                                                      0.0))

    r, reached, fell, d_t, moved = jax.vmap(one)(kind, xy_world, start, end)
    n_targets = jnp.sum(kind == 0)
    seconds = jnp.max(jnp.where(kind >= 0, end, 0)) * CYCLE
    path = jnp.sum(jnp.where(t < jnp.max(jnp.where(kind >= 0, end, 0)), step, 0.0))
    metrics = {"score": jnp.sum(r), "falls": jnp.sum(fell).astype(jnp.float32),
               "targets_reached": jnp.sum(reached).astype(jnp.float32),
               "targets": n_targets.astype(jnp.float32),
               "distance_to_targets": jnp.sum(d_t), "moved_on_stops": jnp.sum(moved),
               "seconds": seconds.astype(jnp.float32),
               "mean_speed": path / jnp.maximum(seconds, CYCLE)}
    return r, metrics


def to_world(xy, pose):
    """Course positions (..., 2) relative to the start pose (x, y, theta) in the field frame."""
    c, s = jnp.cos(pose[2]), jnp.sin(pose[2])
    return jnp.stack([pose[0] + c * xy[..., 0] - s * xy[..., 1],
                      pose[1] + s * xy[..., 0] + c * xy[..., 1]], -1)
