"""The HAL's log: what MuJoCo measured, tick by tick, and every contact the
judge saw, written at exit as CSV plus a JSON summary.

Everything in ``hal_log.csv``, ``hal_contacts.csv``, ``hal_landings.csv``,
``hal_steps.csv`` and ``hal_summary.json`` is a function of the simulation alone (sim time, never the
wall clock), with floats written shortest-round-trip (``repr``): two lockstep
runs of the same scenario give byte-identical files. Wall-clock figures go to
``hal_timing.json``.
"""

import csv
import json
import math
import os

import numpy as np

from . import sim as sim_mod
from . import steps as steps_mod

LEGS = ("left", "right")
#: Fault flags that depend on the wall clock, not on the simulation: left out of
#: ``target_fault_flags`` so lockstep logs stay byte-identical on a loaded
#: machine (a DEADLINE_MISS there made two cross-legged runs differ by one
#: flag); they are counted in ``hal_timing.json`` instead.
WALL_CLOCK_FLAGS = 1 << 11  # DEADLINE_MISS (sidestep_msgs.FAULT_FLAGS)


def _num(x):
    return repr(float(x))


def percentile(values, p):
    """The p-th percentile (nearest rank) of a list; nan when empty."""
    if len(values) == 0:
        return float("nan")
    v = np.sort(np.asarray(values, dtype=float))
    k = min(len(v) - 1, max(0, int(math.ceil(p / 100.0 * len(v))) - 1))
    return float(v[k])


class HalLog:
    """Collects rows in memory (preallocated lists; nothing is written in the loop)."""

    def __init__(self, joints):
        self.joints = list(joints)
        self.rows = []
        self.contacts = []
        self.landings = []
        self.min_distance_m = {}
        self.contact_ticks = {}
        self.max_depth_m = {}
        self._swing = None
        #: The fall detector's first fall (a dict) or None; set by the HAL.
        self.fall = None
        #: The fall detector's settings (None: no detector, harness mode).
        self.fall_detector = None
        self.period_s = 0.005
        self._analysis = None

    def analysis(self):
        """Per-tick ZMP, per-step and whole-run metrics (``steps.analyse``), once."""
        if self._analysis is None:
            self._analysis = steps_mod.analyse(self.header(), self.rows, self.landings,
                                               self.period_s)
        return self._analysis

    def header(self):
        j = self.joints
        cols = ["tick", "time_s", "gait_time_s", "support", "step_index"]
        cols += [f"q_rad:{n}" for n in j]
        cols += [f"q_setpoint_rad:{n}" for n in j]
        cols += [f"q_target_rad:{n}" for n in j]
        cols += [f"qdot_target_rad_s:{n}" for n in j]
        for leg in LEGS:
            cols += [f"sole_{a}_m:{leg}" for a in "xyz"] + [f"sole_yaw_rad:{leg}"]
            cols += [f"ref_sole_{a}_m:{leg}" for a in "xyz"]
            cols += [f"force_n:{leg}:{a}" for a in "xyz"] + [f"torque_n_m:{leg}:{a}" for a in "xyz"]
            cols += [f"contact:{leg}"]
        cols += [f"pelvis_{a}_m" for a in "xyz"] + [f"ref_pelvis_{a}_m" for a in "xyz"]
        cols += [f"pelvis_q{a}" for a in "wxyz"] + [f"ref_pelvis_q{a}" for a in "wxyz"]
        cols += [f"harness_force_n:{a}" for a in "xyz"]
        cols += ["min_capsule_leg_leg_m", "min_capsule_leg_obstacle_m",
                 "min_mesh_leg_leg_m", "min_mesh_leg_obstacle_m",
                 "target_fault_flags", "target_solve_path"]
        cols += [f"servo_torque_n_m:{n}" for n in j]
        cols += ["measured_zmp_x_m", "measured_zmp_y_m"]
        return cols

    def record(self, tick, time_s, gait, meas, setpoint, target, ref_soles, ref_pelvis,
               harness_force, judge):
        """One tick: the state at ``time_s`` (published in snapshot ``tick``), the
        set point that drove the servos into it, the target computed from it.
        Arrays go in as Python floats (``tolist``: one call, not one numpy
        scalar per element); ``write`` prints both the same."""
        row = [tick, time_s, gait.time_s, int(gait.support), int(gait.step_index)]
        n = len(self.joints)
        row += meas.q_rad.tolist() + np.asarray(setpoint).tolist()
        if target is None:  # real time, no target yet
            row += [math.nan] * (2 * n)
        else:
            row += list(target.q_target_rad[:n]) + list(target.qdot_target_rad_s[:n])
        for i in range(2):
            row += meas.world_p_sole_m[i].tolist() + [float(meas.world_yaw_sole_rad[i])]
            row += np.asarray(ref_soles[i]).tolist()
            row += meas.sole_force_n[i].tolist() + meas.sole_torque_n_m[i].tolist()
            row += [int(meas.foot_contact[i])]
        row += meas.world_p_pelvis_m.tolist() + np.asarray(ref_pelvis.p).tolist()
        row += meas.world_q_pelvis.tolist() + np.asarray(ref_pelvis.q).tolist()
        row += list(harness_force)
        md = judge.min_distance_m
        row += [md[("capsule", "leg_leg")], md[("capsule", "leg_obstacle")],
                md[("mesh", "leg_leg")], md[("mesh", "leg_obstacle")],
                -1 if target is None else int(target.fault_flags) & ~WALL_CLOCK_FLAGS,
                -1 if target is None else int(target.solve_path)]
        row += meas.servo_torque_n_m.tolist()
        zmp = sim_mod.zmp_on_floor(meas.world_p_sole_m.tolist(), meas.sole_xmat.tolist(),
                                   meas.sole_force_n.tolist(), meas.sole_torque_n_m.tolist(),
                                   meas.foot_contact)
        row += [zmp[0], zmp[1]]
        self.rows.append(row)
        for key, dist in md.items():
            if dist < self.min_distance_m.get(key, float("inf")):
                self.min_distance_m[key] = dist
        seen = set()
        for c in judge.contacts:
            self.contacts.append((tick, time_s) + c)
            key = (c[0], c[1])
            self.max_depth_m[key] = max(self.max_depth_m.get(key, 0.0), -c[6])
            seen.add(key)
        for key in seen:
            self.contact_ticks[key] = self.contact_ticks.get(key, 0) + 1
        self._landing(tick, time_s, gait, meas)

    def _landing(self, tick, time_s, gait, meas):
        """A swing ends when the reference returns to double support: the swing
        sole then stands where it landed; compare it with the last planned
        (possibly shifted) landing point of that swing."""
        support = int(gait.support)
        if support in (1, 2):  # SUPPORT_LEFT / SUPPORT_RIGHT: the other leg swings
            swing_leg = 1 if support == 1 else 0
            self._swing = (int(gait.step_index), swing_leg, tuple(gait.world_landing_xy_m[:]))
        elif self._swing is not None:
            step, leg, planned = self._swing
            measured = meas.world_p_sole_m[leg][:2]
            err = float(np.hypot(measured[0] - planned[0], measured[1] - planned[1]))
            self.landings.append((step, LEGS[leg], tick, time_s, planned[0], planned[1],
                                  float(measured[0]), float(measured[1]), err))
            self._swing = None

    def tracking_error(self):
        """Per joint: |set point - measured| over the ticks after the first (rad)."""
        n = len(self.joints)
        out = {}
        if len(self.rows) < 2:
            return out
        a = np.array([r[5:5 + 2 * n] for r in self.rows[1:]], dtype=float)
        err = np.abs(a[:, n:2 * n] - a[:, :n])
        for j, name in enumerate(self.joints):
            out[name] = {"p50_rad": percentile(err[:, j], 50),
                         "p99_rad": percentile(err[:, j], 99),
                         "max_rad": float(np.max(err[:, j]))}
        return out

    def summary(self, extra):
        contacts = {f"{s}:{k}": {"ticks": self.contact_ticks.get((s, k), 0),
                                 "max_depth_m": self.max_depth_m.get((s, k), 0.0)}
                    for s in ("capsule", "mesh") for k in ("leg_leg", "leg_obstacle")}
        mind = {f"{s}:{k}": self.min_distance_m.get((s, k), float("inf"))
                for s in ("capsule", "mesh") for k in ("leg_leg", "leg_obstacle")}
        errs = [lnd[-1] for lnd in self.landings]
        _, steps, walk = self.analysis()
        return {
            **extra,
            "ticks": len(self.rows),
            "contacts": contacts,
            "contact_events": len(self.contacts),
            # +inf: no pair came within the judge's reporting margin
            "min_distance_m": {k: (v if math.isfinite(v) else None) for k, v in mind.items()},
            "tracking_error": self.tracking_error(),
            "landings": [dict(zip(("step_index", "leg", "tick", "time_s", "planned_x_m",
                                   "planned_y_m", "measured_x_m", "measured_y_m", "error_m"), lnd))
                         for lnd in self.landings],
            "max_landing_error_m": max(errs) if errs else None,
            "steps": steps,
            "walk": walk,
            # Free runs: the first fall ({time_s, tick, reason, pelvis_z_m,
            # tilt_deg}) or null; the detector's settings (null in the harness).
            "fall": self.fall,
            "fall_detector": self.fall_detector,
        }

    def write(self, out_dir, extra, timing):
        os.makedirs(out_dir, exist_ok=True)
        with open(os.path.join(out_dir, "hal_log.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(self.header() + ["zmp_margin_m"])
            margins = self.analysis()[0]
            for r, m in zip(self.rows, margins):
                w.writerow([v if isinstance(v, int) else _num(v) for v in r] + [_num(m)])
        with open(os.path.join(out_dir, "hal_contacts.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["tick", "time_s", "set", "kind", "geom1", "geom2", "body1", "body2",
                        "depth_m"])
            for c in self.contacts:
                w.writerow([c[0], _num(c[1]), *c[2:8], _num(-c[8])])
        with open(os.path.join(out_dir, "hal_landings.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["step_index", "leg", "tick", "time_s", "planned_x_m", "planned_y_m",
                        "measured_x_m", "measured_y_m", "error_m"])
            for lnd in self.landings:
                w.writerow([lnd[0], lnd[1], lnd[2]] + [_num(v) for v in lnd[3:]])
        summary = self.summary(extra)
        with open(os.path.join(out_dir, "hal_steps.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(steps_mod.STEP_COLUMNS)
            for st in summary["steps"]:
                w.writerow([_cell(st[k]) for k in steps_mod.STEP_COLUMNS])
        _write_json(os.path.join(out_dir, "hal_summary.json"), summary)
        _write_json(os.path.join(out_dir, "hal_timing.json"), timing)
        return summary


def _cell(v):
    """A CSV cell: ints and strings as they are, floats round-trip, None empty."""
    if v is None:
        return ""
    if isinstance(v, (int, str)):
        return v
    return _num(v)


def _write_json(path, value):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(value, f, indent=2, sort_keys=True, allow_nan=False,
                  default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o))
        f.write("\n")
    os.replace(tmp, path)
