"""What a walking engineer asks of a run, from the physics alone (MuJoCo's
poses, contacts and the F/T wrenches the HAL publishes; nothing from the
controller): per tick the measured ZMP and its margin to the support polygon,
per planned step the landing, its timing, its impact, the ZMP margin, the
heading and the tilt, and the whole run's worst of each.

Computed once after the run from the log's rows (``analyse``), so the 1 kHz
loop pays nothing for it.

Definitions:

- measured ZMP: logged each tick by the HAL (``sim.zmp_on_floor``: the wrenches
  of the feet in contact and pushed on, in the world, the point of the floor
  where their moment has no horizontal part; nan when they carry less than
  ``sim.ZMP_MIN_FORCE_N``).
- support polygon: the convex hull of the foot rectangles (the physics model's
  foot boxes, 0.14 x 0.09 m, x -0.06 .. 0.08 m about the sole, turned by the
  sole's yaw) of those feet; margin: the ZMP's signed distance to it (+ inside).
  A foot rolling on its edge puts the ZMP on the polygon's edge; a tilted foot
  or one standing on an obstacle can put it a little outside.
- a step: one swing of the reference (single support, one step index), from its
  first single-support tick to the next swing's first (or the run's end), so it
  holds the swing and the double support after it. Planned touchdown: the
  reference's return to double support. Measured touchdown: the first tick
  after the swing foot left the floor at which it touches again (contact flag);
  negative ``touchdown_delay_s`` is an early landing.
- landing impact: the largest vertical force on the landing foot within
  ``IMPACT_WINDOW_S`` after its measured touchdown.
- heading: the pelvis yaw; drift = measured - planned (the reference's pelvis).
"""

import math

from . import model as model_mod
from . import sim as sim_mod
from .fall import tilt_deg, yaw_rad

LEGS = ("left", "right")
#: The landing impact's window after the measured touchdown: an impact peak
#: lasts tens of ms; the weight shifting onto the foot afterwards is slower.
IMPACT_WINDOW_S = 0.1
#: The foot rectangle's corners in the sole frame (m).
FOOT_CORNERS_M = [(x, y) for x in model_mod.FOOT_BOX_X_M
                  for y in (-model_mod.FOOT_BOX_HALF_Y_M, model_mod.FOOT_BOX_HALF_Y_M)]


def wrap(a):
    """An angle wrapped into [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def convex_hull(points):
    """Counter-clockwise convex hull (Andrew's monotone chain) of (x, y) tuples."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0.0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0.0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def signed_distance(hull, p):
    """Distance (m) of ``p`` to the boundary of the convex CCW polygon ``hull``:
    positive inside, negative outside."""
    n = len(hull)
    if n < 3:
        return -math.inf
    inside = True
    best = math.inf
    for i in range(n):
        a, b = hull[i], hull[(i + 1) % n]
        ex, ey = b[0] - a[0], b[1] - a[1]
        px, py = p[0] - a[0], p[1] - a[1]
        length2 = ex * ex + ey * ey
        if ex * py - ey * px < 0.0:
            inside = False
        t = max(0.0, min(1.0, (px * ex + py * ey) / length2)) if length2 > 0.0 else 0.0
        dx, dy = px - t * ex, py - t * ey
        best = min(best, math.sqrt(dx * dx + dy * dy))
    return best if inside else -best


def foot_rectangle(x, y, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * u - s * v, y + s * u + c * v) for u, v in FOOT_CORNERS_M]


class _Cols:
    """Column indices of the log's rows by name."""

    def __init__(self, header):
        self.i = {name: k for k, name in enumerate(header)}

    def __getitem__(self, name):
        return self.i[name]


def tick_margin(row, c):
    """The logged ZMP's margin (m) to the support polygon of one row; nan without
    a ZMP."""
    zx, zy = row[c["measured_zmp_x_m"]], row[c["measured_zmp_y_m"]]
    if not (math.isfinite(zx) and math.isfinite(zy)):
        return math.nan
    rects = []
    for leg in LEGS:
        # The feet the ZMP was taken over (in contact, pushed on).
        if row[c[f"contact:{leg}"]] and row[c[f"force_n:{leg}:z"]] > 0.0:
            rects += foot_rectangle(row[c[f"sole_x_m:{leg}"]], row[c[f"sole_y_m:{leg}"]],
                                    row[c[f"sole_yaw_rad:{leg}"]])
    if not rects:
        return math.nan
    return signed_distance(convex_hull(rects), (zx, zy))


def _swings(rows, c):
    """[(step_index, swing leg, first tick row, end row or None)] of the reference's
    single-support phases (SUPPORT_LEFT = 1: the right leg swings)."""
    out = []
    current = None
    for k, row in enumerate(rows):
        support = row[c["support"]]
        if support in (1, 2):
            key = (row[c["step_index"]], 1 if support == 1 else 0)
            if current is None or current[:2] != key:
                if current is not None:
                    out.append(current + (k,))
                current = key + (k,)
        elif current is not None:
            out.append(current + (k,))
            current = None
    if current is not None:
        out.append(current + (None,))
    return out


def _num(v):
    """JSON-safe float (None for nan/inf)."""
    return float(v) if v is not None and math.isfinite(v) else None


def _min(values):
    finite = [v for v in values if math.isfinite(v)]
    return min(finite) if finite else math.nan


def _max(values):
    finite = [v for v in values if math.isfinite(v)]
    return max(finite) if finite else math.nan


def analyse(header, rows, landings, period_s):
    """Per tick: the ZMP margin (m); per step: a list of dicts; the whole run: a
    dict (see the module doc). ``landings`` are HalLog's tuples."""
    c = _Cols(header)
    margin = [tick_margin(r, c) for r in rows]
    tilt = [tilt_deg(r[c["pelvis_qw"]], r[c["pelvis_qx"]], r[c["pelvis_qy"]], r[c["pelvis_qz"]])
            for r in rows]
    heading = [wrap(yaw_rad(r[c["pelvis_qw"]], r[c["pelvis_qx"]], r[c["pelvis_qy"]],
                            r[c["pelvis_qz"]])
                    - yaw_rad(r[c["ref_pelvis_qw"]], r[c["ref_pelvis_qx"]],
                              r[c["ref_pelvis_qy"]], r[c["ref_pelvis_qz"]]))
               for r in rows]
    by_step = {lnd[0]: lnd for lnd in landings}
    swings = _swings(rows, c)
    impact_ticks = int(round(IMPACT_WINDOW_S / period_s))
    steps = []
    for n, (step, leg, start, end) in enumerate(swings):
        name = LEGS[leg]
        stop = swings[n + 1][2] if n + 1 < len(swings) else len(rows)
        contact = c[f"contact:{name}"]
        lifted = next((k for k in range(start, end if end is not None else stop)
                       if not rows[k][contact]), None)
        touchdown = (None if lifted is None else
                     next((k for k in range(lifted, stop) if rows[k][contact]), None))
        landing = by_step.get(step)
        planned_k = end  # the reference back in double support
        fz = c[f"force_n:{name}:z"]
        peak = (_max([rows[k][fz] for k in range(touchdown, min(stop, touchdown + impact_ticks + 1))])
                if touchdown is not None else math.nan)
        window = range(start, stop)
        steps.append({
            "step_index": int(step),
            "leg": name,
            "swing_start_s": rows[start][c["time_s"]],
            "touchdown_planned_s": _num(rows[planned_k][c["time_s"]]) if planned_k is not None else None,
            "touchdown_measured_s": _num(rows[touchdown][c["time_s"]]) if touchdown is not None else None,
            "touchdown_delay_s": (_num(rows[touchdown][c["time_s"]] - rows[planned_k][c["time_s"]])
                                  if touchdown is not None and planned_k is not None else None),
            "landing_error_m": _num(landing[-1]) if landing else None,
            "planned_x_m": _num(landing[4]) if landing else None,
            "planned_y_m": _num(landing[5]) if landing else None,
            "measured_x_m": _num(landing[6]) if landing else None,
            "measured_y_m": _num(landing[7]) if landing else None,
            "peak_vertical_force_n": _num(peak),
            "min_zmp_margin_m": _num(_min([margin[k] for k in window])),
            "heading_drift_at_landing_rad": (_num(heading[planned_k]) if planned_k is not None
                                             else None),
            "max_tilt_deg": _num(_max([tilt[k] for k in window])),
        })
    final = None
    if rows:
        last = rows[-1]
        final = {}
        for name in LEGS:
            mx, my = last[c[f"sole_x_m:{name}"]], last[c[f"sole_y_m:{name}"]]
            px, py = last[c[f"ref_sole_x_m:{name}"]], last[c[f"ref_sole_y_m:{name}"]]
            final[name] = {"measured_x_m": mx, "measured_y_m": my, "planned_x_m": px,
                           "planned_y_m": py, "error_m": math.hypot(mx - px, my - py)}
    worst_heading = max(heading, key=abs) if heading else math.nan
    whole = {
        "max_heading_drift_rad": _num(worst_heading),
        "final_heading_drift_rad": _num(heading[-1]) if heading else None,
        "max_tilt_deg": _num(_max(tilt)),
        "min_zmp_margin_m": _num(_min(margin)),
        "zmp_valid_ticks": sum(1 for m in margin if math.isfinite(m)),
        "peak_vertical_force_n": _num(_max([s["peak_vertical_force_n"] or math.nan
                                            for s in steps])),
        "max_abs_touchdown_delay_s": _num(_max([abs(s["touchdown_delay_s"]) for s in steps
                                                if s["touchdown_delay_s"] is not None])),
        "final_footprints": final,
        "definitions": {"min_zmp_force_n": sim_mod.ZMP_MIN_FORCE_N,
                        "impact_window_s": IMPACT_WINDOW_S,
                        "foot_rectangle_x_m": list(model_mod.FOOT_BOX_X_M),
                        "foot_rectangle_half_y_m": model_mod.FOOT_BOX_HALF_Y_M},
    }
    return margin, steps, whole


STEP_COLUMNS = ("step_index", "leg", "swing_start_s", "touchdown_planned_s",
                "touchdown_measured_s", "touchdown_delay_s", "landing_error_m", "planned_x_m",
                "planned_y_m", "measured_x_m", "measured_y_m", "peak_vertical_force_n",
                "min_zmp_margin_m", "heading_drift_at_landing_rad", "max_tilt_deg")
