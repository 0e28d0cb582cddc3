"""The repository's config files as the MuJoCo HAL needs them: the robot config
(``config/robots/coman.toml``: URDF path, leg joints, stance, the collision volumes) and a
scenario (``config/scenarios/*.toml``: period, obstacles).

Only what the HAL uses is read; the Rust loader stays the validator of record
(it refuses a bad file before any process starts). Needs the standard library
(``tomllib``, Python >= 3.11) or ``tomli`` on older Pythons.
"""

import math
import os
from dataclasses import dataclass

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib


@dataclass(frozen=True)
class Segment:
    """One swept-sphere volume of ``[[segments]]`` in its link's frame (m)."""

    name: str
    link: str
    kind: str  # "capsule" or "round_box"
    a_m: tuple = (0.0, 0.0, 0.0)
    b_m: tuple = (0.0, 0.0, 0.0)
    center_m: tuple = (0.0, 0.0, 0.0)
    half_extents_m: tuple = (0.0, 0.0, 0.0)
    radius_m: float = 0.0

    @property
    def leg(self):
        """"left" or "right" (the config names segments ``<leg>_<part>``)."""
        return self.name.split("_", 1)[0]

    @property
    def part(self):
        """thigh, calf, ankle or foot."""
        return self.name.split("_", 1)[1]


@dataclass(frozen=True)
class RobotConfig:
    """The parts of ``coman.toml`` the HAL uses."""

    path: str
    urdf_path: str
    period_s: float
    #: leg joint names in the controller's order (left leg, then right)
    joints: tuple
    sole_frames: tuple
    #: per-leg stance (rad), repeated for both legs
    stance_rad: tuple
    velocity_limit_rad_s: float
    segments: tuple
    d_s_m: float


@dataclass(frozen=True)
class ObstacleBox:
    """A scenario obstacle: a box standing in the world."""

    name: str
    center_m: tuple
    size_m: tuple
    yaw_rad: float

    @property
    def quat_wxyz(self):
        return (math.cos(self.yaw_rad / 2), 0.0, 0.0, math.sin(self.yaw_rad / 2))


@dataclass(frozen=True)
class Scenario:
    """The parts of a scenario file the HAL uses."""

    path: str
    name: str
    period_s: float
    obstacles: tuple


def _load(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def load_robot(path):
    """Reads ``coman.toml`` (paths inside are relative to it)."""
    doc = _load(path)
    base = os.path.dirname(os.path.abspath(path))
    legs = doc["robot"]["legs"]
    stance = tuple(doc["joints"]["stance_rad"])
    segments = []
    for s in doc["segments"]:
        common = dict(name=s["name"], link=s["link"], kind=s["kind"], radius_m=float(s["radius_m"]))
        if s["kind"] == "capsule":
            segments.append(Segment(a_m=tuple(s["a_m"]), b_m=tuple(s["b_m"]), **common))
        elif s["kind"] == "round_box":
            segments.append(Segment(center_m=tuple(s["center_m"]),
                                    half_extents_m=tuple(s["half_extents_m"]), **common))
        else:
            raise ValueError(f"{path}: segments {s['name']}: unknown kind {s['kind']!r}")
    return RobotConfig(
        path=os.path.abspath(path),
        urdf_path=os.path.join(base, doc["robot"]["urdf"]),
        period_s=float(doc["robot"]["period_s"]),
        joints=tuple(j for leg in legs for j in leg["joints"]),
        sole_frames=tuple(leg["sole_frame"] for leg in legs),
        stance_rad=stance * len(legs),
        velocity_limit_rad_s=float(doc["joints"]["velocity_limit_rad_s"]),
        segments=tuple(segments),
        d_s_m=float(doc["velocity_damper"]["d_s_m"]),
    )


def resolve_scenario(name_or_path, robot_config_path):
    """A scenario file: a path, or a name in ``scenarios/`` beside the robot config
    or beside its directory (the repository's ``config/robots/coman.toml`` and
    ``config/scenarios/``, as ``sidestep gait --scenario`` finds them)."""
    if os.path.isfile(name_or_path):
        return os.path.abspath(name_or_path)
    base = os.path.dirname(os.path.abspath(robot_config_path))
    candidates = [os.path.join(d, "scenarios", f"{name_or_path}.toml")
                  for d in (base, os.path.dirname(base))]
    for candidate in candidates:
        if os.path.isfile(candidate):
            return candidate
    raise FileNotFoundError(
        f"no scenario {name_or_path!r} (not a file, not {' nor '.join(candidates)})")


def load_scenario(path):
    """Reads a scenario file's name, period and obstacles."""
    doc = _load(path)
    obstacles = tuple(
        ObstacleBox(name=o["name"], center_m=tuple(o["center_m"]), size_m=tuple(o["size_m"]),
                    yaw_rad=float(o.get("yaw_rad", 0.0)))
        for o in doc.get("obstacles", []))
    return Scenario(path=os.path.abspath(path), name=doc["name"],
                    period_s=float(doc["timing"]["period_s"]), obstacles=obstacles)
