"""The fall detector of a free run (no harness): the robot has fallen when its
pelvis is too low or too tilted, and a run that fell ends there.

Why these defaults (COMAN, pelvis 0.477 m above the soles at the stance):

- pelvis z below 0.30 m: 177 mm lower than the stance, beyond any knee bend
  the gait asks for (the plan keeps the pelvis at 0.477 m; the controller moves
  it by millimetres), so only a collapse or a topple gets there;
- tilt above 30 deg (the pelvis z axis from the world's vertical): the walks
  measured free tilt by 2 deg at most, and at 30 deg the centre of mass is
  ~0.26 m beside the feet, far outside the 0.09 m wide soles: no recovery.

Plain floats: ``check`` runs once per 5 ms tick in Python.
"""

import math

#: Defaults (see the module doc).
MIN_PELVIS_Z_M = 0.30
MAX_TILT_DEG = 30.0


def tilt_deg(qw, qx, qy, qz):
    """Angle (deg) between the pelvis z axis and the world's vertical, from the
    pelvis orientation quaternion [w, x, y, z]: R_zz = 1 - 2 (qx^2 + qy^2)."""
    n = qw * qw + qx * qx + qy * qy + qz * qz
    c = 1.0 - 2.0 * (qx * qx + qy * qy) / n if n > 0.0 else 1.0
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def yaw_rad(qw, qx, qy, qz):
    """Heading (rad) of a frame's x axis about the world z axis."""
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


class FallDetector:
    """Watches the pelvis each tick; ``fall`` holds the first fall (or None)."""

    def __init__(self, min_pelvis_z_m=MIN_PELVIS_Z_M, max_tilt_deg=MAX_TILT_DEG,
                 enabled=True):
        self.min_pelvis_z_m = float(min_pelvis_z_m)
        self.max_tilt_deg = float(max_tilt_deg)
        self.enabled = enabled
        self.fall = None

    def settings(self):
        return {"enabled": self.enabled, "min_pelvis_z_m": self.min_pelvis_z_m,
                "max_tilt_deg": self.max_tilt_deg}

    def check(self, tick, time_s, pelvis_p, pelvis_q):
        """True (and ``fall`` set) when the pelvis at ``pelvis_p`` (world, m) with
        orientation ``pelvis_q`` [w, x, y, z] counts as fallen."""
        if not self.enabled or self.fall is not None:
            return self.fall is not None
        z = float(pelvis_p[2])
        tilt = tilt_deg(*[float(v) for v in pelvis_q])
        reasons = []
        if z < self.min_pelvis_z_m:
            reasons.append(f"pelvis z {z:.4f} m < {self.min_pelvis_z_m:.4f} m")
        if tilt > self.max_tilt_deg:
            reasons.append(f"pelvis tilt {tilt:.2f} deg > {self.max_tilt_deg:.2f} deg")
        if not reasons:
            return False
        self.fall = {"time_s": float(time_s), "tick": int(tick), "reason": "; ".join(reasons),
                     "pelvis_z_m": z, "tilt_deg": tilt}
        return True
