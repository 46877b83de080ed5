"""Facts of the Booster T1 and K1 as RCSSServerMJ 0.2.1 models them, and our stand pose.

Order: the server's actuator order (= the order of the hinges in its robot.xml, of its
`HJ` perceptors and of every joint array here): he1, he2, lae1-4, rae1-4, [te1 on the T1],
lle1-6, rle1-6. Units: rad, N m, N m/rad, N m s/rad (the wire speaks degrees; the server
converts q and dq, not the gains). Every number below was read from the server's files
(envs/booster/data/<robot>/robot.xml) and is tested against them, except the stand pose
and the stand gains, which are ours (tests/test_booster_model.py shows they stand).
"""
from __future__ import annotations

import numpy as np

HEAD = ("he1", "he2")
LEFT_ARM = ("lae1", "lae2", "lae3", "lae4")  # shoulder pitch, shoulder roll, elbow pitch, elbow yaw
RIGHT_ARM = ("rae1", "rae2", "rae3", "rae4")
WAIST = ("te1",)  # T1 only
LEFT_LEG = ("lle1", "lle2", "lle3", "lle4", "lle5", "lle6")  # hip pitch, roll, yaw, knee, ankle pitch, roll
RIGHT_LEG = ("rle1", "rle2", "rle3", "rle4", "rle5", "rle6")

ACTUATORS = {
    "T1": HEAD + LEFT_ARM + RIGHT_ARM + WAIST + LEFT_LEG + RIGHT_LEG,  # 23
    "K1": HEAD + LEFT_ARM + RIGHT_ARM + LEFT_LEG + RIGHT_LEG,  # 22
}

_ARM = ("Shoulder_Pitch", "Shoulder_Roll", "Elbow_Pitch", "Elbow_Yaw")
_LEG = ("Hip_Pitch", "Hip_Roll", "Hip_Yaw", "Knee_Pitch", "Ankle_Pitch", "Ankle_Roll")


def _joints(shoulder_prefix: str, waist: bool) -> tuple:
    arms = tuple(
        (shoulder_prefix if j == "Shoulder_Pitch" else "") + f"{side}_{j}"
        for side in ("Left", "Right") for j in _ARM)
    legs = tuple(f"{side}_{j}" for side in ("Left", "Right") for j in _LEG)
    return ("AAHead_yaw", "Head_pitch") + arms + (("Waist",) if waist else ()) + legs


# MJCF hinge names, same order (the K1's shoulder pitches carry an extra leading "A")
JOINTS = {"T1": _joints("", True), "K1": _joints("A", False)}

# Joint ranges (rad), robot.xml `range`
_RANGES = {
    "T1": {
        "he1": (-1.57, 1.57), "he2": (-0.35, 1.22),
        "lae1": (-3.31, 1.22), "lae2": (-1.74, 1.57), "lae3": (-2.27, 2.27), "lae4": (-2.44, 0.0),
        "rae1": (-3.31, 1.22), "rae2": (-1.57, 1.74), "rae3": (-2.27, 2.27), "rae4": (0.0, 2.44),
        "te1": (-1.57, 1.57),
        "lle1": (-1.8, 1.57), "lle2": (-0.2, 1.57), "lle3": (-1.0, 1.0), "lle4": (0.0, 2.34),
        "lle5": (-0.87, 0.35), "lle6": (-0.44, 0.44),
        "rle1": (-1.8, 1.57), "rle2": (-1.57, 0.2), "rle3": (-1.0, 1.0), "rle4": (0.0, 2.34),
        "rle5": (-0.87, 0.35), "rle6": (-0.44, 0.44),
    },
    "K1": {
        "he1": (-1.0, 1.0), "he2": (-0.349, 0.855),
        "lae1": (-3.316, 1.22), "lae2": (-1.74, 1.57), "lae3": (-2.27, 2.27), "lae4": (-2.44, 0.0),
        "rae1": (-3.316, 1.22), "rae2": (-1.57, 1.74), "rae3": (-2.27, 2.27), "rae4": (0.0, 2.44),
        "lle1": (-3.0, 2.21), "lle2": (-0.4, 1.57), "lle3": (-1.0, 1.0), "lle4": (0.0, 2.23),
        "lle5": (-0.87, 0.345), "lle6": (-0.345, 0.345),
        "rle1": (-3.0, 2.21), "rle2": (-1.57, 0.4), "rle3": (-1.0, 1.0), "rle4": (0.0, 2.23),
        "rle5": (-0.87, 0.345), "rle6": (-0.345, 0.345),
    },
}

# Force limits (N m): each joint's `actuatorfrcrange`, which clamps the sum of the server's
# three actuators (tau + position + velocity) on that joint
_LIMITS = {
    "T1": {"he": 7.0, "ae": 18.0, "te1": 30.0,
           "le1": 45.0, "le2": 30.0, "le3": 30.0, "le4": 60.0, "le5": 20.0, "le6": 15.0},
    "K1": {"he": 6.0, "ae": 14.0,
           "le1": 30.0, "le2": 35.0, "le3": 20.0, "le4": 40.0, "le5": 20.0, "le6": 20.0},
}

# Reference totals (docs/../rcssservermj.md) that the model's numbers are tested against
REFERENCE = {"T1": {"mass": 31.61, "hinges": 23, "height": 1.18},
             "K1": {"mass": 19.67, "hinges": 22, "height": 0.95}}

# The server's own gains until a command sets them: every position actuator kp = 1 and
# velocity actuator kd = 1 (robot.xml defaults; reset to 1 whenever an agent joins or
# leaves), targets q = dq = tau = 0
SERVER_DEFAULT_KP = 1.0
SERVER_DEFAULT_KD = 1.0

# --- ours: a stand pose and the gains that hold it (rad; N m/rad; N m s/rad) ---
# Arms hang beside the trunk (shoulder roll), legs slightly bent with the soles flat:
# ankle pitch = -(hip pitch + knee).
_STAND = {
    "T1": {"lae2": -1.4, "rae2": 1.4, "lle1": -0.2, "lle4": 0.4, "lle5": -0.2,
           "rle1": -0.2, "rle4": 0.4, "rle5": -0.2},
    "K1": {"lae2": -1.3, "rae2": 1.3, "lle1": -0.2, "lle4": 0.4, "lle5": -0.2,
           "rle1": -0.2, "rle4": 0.4, "rle5": -0.2},
}
# by joint group; explicit (the server integrates its PD actuators explicitly): kd dt / I
# stays well below 2 for the lightest joint (T1 ankle roll, I ~ 0.013 kg m^2 with armature)
_STAND_GAINS = {
    "T1": {"he": (10.0, 0.5), "ae": (20.0, 1.0), "te1": (100.0, 2.0),
           "le1": (150.0, 3.0), "le2": (150.0, 3.0), "le3": (100.0, 2.0), "le4": (200.0, 4.0),
           "le5": (200.0, 2.0), "le6": (100.0, 1.5)},
    "K1": {"he": (5.0, 0.3), "ae": (15.0, 0.5),
           "le1": (100.0, 2.0), "le2": (100.0, 2.0), "le3": (60.0, 1.5), "le4": (150.0, 3.0),
           "le5": (120.0, 2.0), "le6": (80.0, 1.5)},
}


def _group(name: str, table: dict):
    """A joint's entry: by full name (te1), side-free name (le1) or group (ae, he)."""
    for key in (name, name[1:], name[1:3], name[:2]):
        if key in table:
            return table[key]
    raise KeyError(name)


def _check(robot: str) -> str:
    if robot not in ACTUATORS:
        raise ValueError(f"unknown robot {robot!r}: expected one of {', '.join(ACTUATORS)}")
    return robot


def actuators(robot: str) -> tuple:
    return ACTUATORS[_check(robot)]


def joints(robot: str) -> tuple:
    return JOINTS[_check(robot)]


def joint_ranges(robot: str) -> np.ndarray:
    """(H, 2) rad, actuator order."""
    return np.array([_RANGES[_check(robot)][a] for a in actuators(robot)])


def force_limits(robot: str) -> np.ndarray:
    """(H,) N m, actuator order."""
    return np.array([_group(a, _LIMITS[_check(robot)]) for a in actuators(robot)])


def stand_pose(robot: str) -> np.ndarray:
    """(H,) rad joint targets of our stand pose, actuator order."""
    pose = _STAND[_check(robot)]
    return np.array([pose.get(a, 0.0) for a in actuators(robot)])


def stand_gains(robot: str) -> tuple[np.ndarray, np.ndarray]:
    """(kp, kd), each (H,), that hold the stand pose (ours, not the server's)."""
    g = np.array([_group(a, _STAND_GAINS[_check(robot)]) for a in actuators(robot)])
    return g[:, 0], g[:, 1]
