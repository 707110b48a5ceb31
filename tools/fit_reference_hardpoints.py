"""Choose the reference hardpoints of the built-in suspensions (docs/suspension.md).

Usage::

    python tools/fit_reference_hardpoints.py          # print the fit and the differences
    python tools/fit_reference_hardpoints.py --write  # also rewrite the plugin modules
    python tools/fit_reference_hardpoints.py --compliance  # also fit the compliances
    python tools/fit_reference_hardpoints.py --joint  # joint fit with packaging constraints
    python tools/fit_reference_hardpoints.py --joint --write  # ... and adopt it where it
                                                              # meets Table 10 within 5 %

Procedure
---------
1. Start from a textbook layout of each type for the Table 7 coupe (half track 749.5 mm,
   wheel centre 318 mm above ground, Reimpell ch. 1-3 proportions). Its points are the
   ``START`` dictionaries below.
2. Front (double wishbone): put both ball joints on the steer axis that gives Table 10's
   kingpin inclination, caster, scrub radius and mechanical trail exactly (the axis meets
   the ground ``scrub`` inboard and ``trail`` ahead of the contact centre); the joints'
   heights stay those of the start layout.
3. Fit the heights (z) of the inner pivots and of the tie-rod/toe-link inner joint by
   least squares so that roll camber, roll steer, roll-centre height and the anti-dive
   (front) or anti-squat (rear) angle equal Table 10's values; a weak penalty
   (1e-3 per 10 mm) keeps the points near the start layout where the targets leave
   freedom.
4. Optionally (``--compliance``, printed only, not written) also fit longitudinal and
   lateral coordinates (``EXTRA``) to Table 10's three compliances with the bushings of
   Tables 11 and 20: this shows that the component level can reach them, at the price of
   a less conventional layout (moves of up to ~140 mm from the start layout).
5. ``--joint`` (``tools/joint_reference_fit.py``): hardpoints AND bushings together, from
   the kinematic reference, to Table 10's kinematics (held exactly) and its three AXLE
   compliances, with every point in its packaging box, the body-side points within
   ±30 mm, no joint inside the 205/45 R17 wheel and tyre, bushings within [0.2, 4] x
   the reference and the tie rod rigid. Then the smallest change from the reference that
   keeps each compliance within max(1 %, best + 0.25 %). An axle is written (points,
   spring, bushings) only with ``--write`` and only if every coefficient is within
   :data:`ADOPT_TOLERANCE` of Table 10.
6. Main-spring stiffness along its line: Table 10's wheel rate divided by the squared
   installation ratio (spring length change per wheel travel, from the bump twist), so
   that the spring gives the catalogue wheel rate.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from components.geometry import plucker_lines
from components.suspension_compliance import AXLE_LOAD_SHARE, analyze_compliance
from components.suspension_kinematics import analyze_kinematics
from components.suspension_linkage import bump_twist
from mdo_handling.variables import DESIGN_VARIABLES as DV
from plugins.suspensions.double_wishbone import DoubleWishbone
from plugins.suspensions.five_link import FiveLink

try:  # run as a script (tools/ on sys.path) or imported as tools.fit_reference_hardpoints
    from joint_reference_fit import FEASIBLE, KINEMATIC_TOLERANCE, RIGID_LINK, JointFit
except ModuleNotFoundError:
    from tools.joint_reference_fit import FEASIBLE, KINEMATIC_TOLERANCE, RIGID_LINK, JointFit

ROOT = Path(__file__).resolve().parents[1]
TRAVEL = np.linspace(-0.08, 0.08, 17)
FIT_TRAVEL = np.array([0.0])  # coefficients need no curves; TRAVEL is checked at the end

START = {
    "double_wishbone": {
        "lower_front_inner": (200.0, 330.0, 110.0),
        "lower_rear_inner": (-200.0, 350.0, 130.0),
        "lower_outer": (0.0, 690.0, 120.0),
        "upper_front_inner": (150.0, 420.0, 500.0),
        "upper_rear_inner": (-150.0, 430.0, 470.0),
        "upper_outer": (0.0, 610.0, 480.0),
        "tie_rod_inner": (140.0, 350.0, 170.0),
        "tie_rod_outer": (130.0, 660.0, 160.0),
        "spring_body": (-10.0, 560.0, 650.0),
        "spring_carrier": (0.0, 640.0, 200.0),
        "wheel_center": (0.0, 749.5, 318.0),
    },
    "five_link": {
        "lower_front_inner": (300.0, 350.0, 170.0),
        "lower_front_outer": (60.0, 700.0, 130.0),
        "lower_rear_inner": (-100.0, 330.0, 150.0),
        "lower_rear_outer": (-60.0, 710.0, 120.0),
        "upper_front_inner": (150.0, 420.0, 470.0),
        "upper_front_outer": (40.0, 640.0, 480.0),
        "upper_rear_inner": (-200.0, 430.0, 460.0),
        "upper_rear_outer": (-40.0, 640.0, 470.0),
        "toe_link_inner": (-250.0, 380.0, 220.0),
        "toe_link_outer": (-140.0, 690.0, 220.0),
        "spring_body": (-60.0, 560.0, 650.0),
        "spring_carrier": (-60.0, 660.0, 220.0),
        "wheel_center": (0.0, 749.5, 318.0),
    },
}

FREE_Z = {
    "double_wishbone": ("lower_front_inner", "lower_rear_inner", "upper_front_inner",
                        "upper_rear_inner", "tie_rod_inner"),
    "five_link": ("lower_front_inner", "lower_rear_inner", "upper_front_inner",
                  "upper_rear_inner", "toe_link_inner"),
}

EXTRA = {
    "double_wishbone": (("lower_front_inner", 0), ("lower_rear_inner", 0),
                        ("upper_front_inner", 0), ("upper_rear_inner", 0),
                        ("tie_rod_inner", 0), ("tie_rod_outer", 0), ("tie_rod_outer", 1),
                        ("lower_front_inner", 1), ("upper_rear_inner", 1)),
    "five_link": (("lower_front_inner", 0), ("lower_rear_inner", 0), ("upper_front_inner", 0),
                  ("upper_rear_inner", 0), ("toe_link_inner", 0), ("toe_link_outer", 0),
                  ("toe_link_inner", 1), ("lower_front_outer", 0), ("lower_rear_outer", 0),
                  ("upper_front_outer", 0), ("upper_rear_outer", 0)),
}
COMPLIANCES = ("lat_force_compliance_steer", "lat_force_camber_compliance",
               "aligning_torque_compliance_steer")

# (result key, catalogue id, scale of the residual)
TARGETS = {
    "double_wishbone": [
        ("roll_camber", "roll_camber_front", 0.01),
        ("roll_steer", "roll_steer_front", 0.001),
        ("roll_center_height", "roll_center_height_front", 1e-3),
        ("anti_pitch_angle", "anti_dive_angle_front", np.deg2rad(0.1)),
    ],
    "five_link": [
        ("roll_camber", "roll_camber_rear", 0.01),
        ("roll_steer", "roll_steer_rear", 0.001),
        ("roll_center_height", "roll_center_height_rear", 1e-3),
        ("anti_pitch_angle", "anti_squat_angle_rear", np.deg2rad(0.1)),
    ],
}
STEERING = [("kingpin_inclination", "kingpin_inclination"), ("caster_angle", "caster_angle"),
            ("scrub_radius", "scrub_radius"), ("mechanical_trail", "mechanical_trail")]
WHEEL_RATE = {"double_wishbone": "wheel_rate_front", "five_link": "wheel_rate_rear"}
ADOPT_TOLERANCE = 0.05
"""A joint fit is adopted as the reference only if every coefficient is this close."""
EXACT = 1e-5
"""Relative band of the kinematic coefficients in the joint fit ("exact")."""
CHANGE_MARGIN = 0.0025
"""Compliance band of the smallest-change step above the best fit's residual."""


def si(var_id: str) -> float:
    """Return a catalogue default in SI (rad, m)."""
    v = DV[var_id]
    factor = {"deg": np.pi / 180.0, "mm": 1e-3}.get(v.units, 1.0)
    return v.default * factor


def place_ball_joints(points: dict) -> dict:
    """Put the ball joints on the Table 10 steer axis at their start heights (step 2)."""
    wc = np.array(points["wheel_center"])
    ground = np.array([wc[0] + DV["mechanical_trail"].default,
                       wc[1] - DV["scrub_radius"].default, 0.0])
    d = np.array([-np.tan(si("caster_angle")), -np.tan(si("kingpin_inclination")), 1.0])
    out = dict(points)
    for name in ("lower_outer", "upper_outer"):
        out[name] = tuple(ground + d * points[name][2])
    return out


def compliances(susp, P: np.ndarray) -> tuple[np.ndarray, int]:
    """Return the three AXLE compliances (catalogue units) and the status of hardpoints P.

    One wheel's response times :data:`AXLE_LOAD_SHARE` (components/suspension_compliance.py),
    the convention of Table 10's subsystem level.
    """
    links, spring, tire = susp.reference_stiffness()
    vals, status, _ = analyze_compliance(susp, P[None], links[None] * 1e3,
                                         np.array([spring * 1e3]), np.array([tire * 1e3]))
    return np.array([np.rad2deg(vals[k][0]) * AXLE_LOAD_SHARE for k in COMPLIANCES]), \
        int(status[0])


def fit(susp, with_compliance: bool = False) -> tuple[dict, dict]:
    """Return the fitted points (mm) and the results for one suspension type."""
    start = START[susp.id]
    if susp.id == "double_wishbone":
        start = place_ball_joints(start)
    names = susp.point_names
    base = np.array([start[p] for p in names]) * 1e-3
    free = [(names.index(p), 2) for p in FREE_Z[susp.id]]
    if with_compliance:
        free += [(names.index(p), c) for p, c in EXTRA[susp.id]]
    x0 = np.array([base[i, c] for i, c in free])
    targets = TARGETS[susp.id]
    c_ids = [f"{k}_{susp.axle}" for k in COMPLIANCES]
    c_ref = np.array([DV[c].default for c in c_ids])

    def points(x):
        P = base.copy()
        for (i, c), v in zip(free, x, strict=True):
            P[i, c] = v
        return P

    def residual(x):
        P = points(x)
        res = analyze_kinematics(susp, P[None], FIT_TRAVEL)
        r = [(res.values[k][0] - si(cid)) / s for k, cid, s in targets]
        if with_compliance:
            r += list((compliances(susp, P)[0] - c_ref) / (0.01 * np.abs(c_ref)))
        return np.concatenate([r, 1e-3 * (x - x0) / 0.01])

    sol = least_squares(residual, x0, x_scale=0.01, xtol=1e-14, ftol=1e-14)
    P = points(sol.x)
    res = analyze_kinematics(susp, P[None], TRAVEL)
    if res.status[0] != 0:
        raise RuntimeError(f"{susp.id}: fitted geometry is infeasible: {res.reasons[0]}")
    pts = susp.linkage_points(P[None])
    twist = bump_twist(pts)
    sb, sc = (P[None, susp.point_index(p)] for p in susp.spring)
    spring_line = plucker_lines(sb[:, None], sc[:, None], pts.wheel_center)[:, 0]
    ratio = float(np.sum(spring_line * twist, axis=-1)[0])
    k_spring = DV[WHEEL_RATE[susp.id]].default / ratio**2
    fitted = {p: tuple(float(x) for x in np.round(P[i] * 1e3, 3)) for i, p in enumerate(names)}
    moved = np.max(np.abs(sol.x - x0)) * 1e3
    return fitted, {"result": res, "spring": round(k_spring, 2), "ratio": ratio,
                    "compliance": compliances(susp, P)[0], "compliance_ids": c_ids,
                    "largest_move_mm": moved}


def report(susp, out) -> list[str]:
    """Return lines comparing the fitted kinematics with Table 10."""
    res = out["result"]
    rows = [(k, cid) for k, cid, _ in TARGETS[susp.id]]
    if susp.axle == "front":
        rows += STEERING
    lines = [f"{susp.id}: installation ratio {out['ratio']:.4f}, spring {out['spring']} N/mm"]
    for key, cid in rows:
        v = DV[cid]
        factor = {"deg": 180.0 / np.pi, "mm": 1e3}.get(v.units, 1.0)
        val = res.values[key][0] * factor
        lines.append(f"  {cid:28s} {val:10.4f}  Table 10 {v.default:10.4f} {v.units or ''}")
    for cid, val in zip(out["compliance_ids"], out["compliance"], strict=True):
        v = DV[cid]
        lines.append(f"  {cid:28s} {val:10.3e}  Table 10 {v.default:10.3e} {v.units}")
    lines.append(f"  largest move from the start layout: {out['largest_move_mm']:.1f} mm")
    return lines


def write(susp, points: dict, spring: float, links: dict | None = None,
          links_comment: str = "") -> None:
    """Rewrite the marked block of the plugin module (and its link stiffness, if given)."""
    path = ROOT / "plugins" / "suspensions" / f"{susp.id}.py"
    text = path.read_text()
    body = ["    reference_points_mm = {"]
    body += [f'        "{p}": ({x[0]}, {x[1]}, {x[2]}),' for p, x in points.items()]
    body += ["    }", f"    reference_spring_stiffness = {spring}"]
    pattern = r"(# REFERENCE-POINTS-BEGIN[^\n]*\n).*?(\n    # REFERENCE-POINTS-END)"
    text = re.sub(pattern, lambda m: m.group(1) + "\n".join(body) + m.group(2), text,
                  flags=re.S)
    if links is not None:
        block = [f"    # {line}" for line in links_comment.splitlines()]
        block += ["    reference_link_stiffness = {"]
        block += [f'        "{n}": {k:.1e},' if k >= RIGID_LINK else f'        "{n}": {k!r},'
                  for n, k in links.items()]
        block += ["    }"]
        # The comment lines right above the dict (not the REFERENCE-POINTS-END marker).
        pattern = (r"(    # (?!REFERENCE-POINTS)[^\n]*\n)+"
                   r"    reference_link_stiffness = \{.*?\n    \}")
        text, count = re.subn(pattern, lambda m: "\n".join(block), text, count=1, flags=re.S)
        if count != 1:
            raise RuntimeError(f"{path}: no commented reference_link_stiffness block found")
    path.write_text(text)


def joint_problem(susp) -> JointFit:
    """Return the joint fit problem of a built-in type (its Table 10 kinematic targets)."""
    kin = [(k, cid) for k, cid, _ in TARGETS[susp.id]]
    if susp.axle == "front":
        kin += STEERING
    return JointFit(susp, kin, WHEEL_RATE[susp.id])


def joint_fit(susp, n_random: int, seed: int) -> dict:
    """Run the joint fit of one type: best fit, smallest change, reach of missed values."""
    jf = joint_problem(susp)
    best = jf.best(jf.fit_objective, n_random, seed, EXACT)
    residual = jf.relative_residual(best.values)
    band = np.maximum(0.01, np.abs(residual) + CHANGE_MARGIN)
    adopted = jf.solve(jf.change_objective, best.x, EXACT, band)
    if adopted.violation > FEASIBLE:
        adopted = best
    reach = {}  # the missed values: how far towards Table 10 can each go alone?
    for j in np.flatnonzero(np.abs(residual) > 0.01):
        reach[jf.comp_ids[j]] = jf.best(jf.reach_objective(j), n_random, seed,
                                        KINEMATIC_TOLERANCE)
    P, _ = jf.design(adopted.x[None])
    kin = analyze_kinematics(susp, P, TRAVEL)
    return {"problem": jf, "best": best, "adopted": adopted, "reach": reach, "band": band,
            "assembles": int(kin.status[0]) == 0, "reasons": kin.reasons[0]}


def catalogue_units(cid: str) -> float:
    """Return the factor from SI (rad, m) to the catalogue units of ``cid``."""
    return {"deg": 180.0 / np.pi, "mm": 1e3}.get(DV[cid].units, 1.0)


def percent(value: float, target: float) -> float:
    """Return the relative residual in %."""
    return (value - target) / abs(target) * 100.0


def joint_report(susp, out: dict) -> tuple[list[str], bool]:
    """Return the report lines of a joint fit and whether it may be adopted."""
    jf, best, adopted = out["problem"], out["best"], out["adopted"]
    ref = jf.value_and_jacobian(np.zeros_like(jf.lower))[0]
    lines = [f"{susp.id} ({susp.axle}) joint fit; compliances: one wheel's response (wheel) "
             f"and the cascaded AXLE coefficient = wheel x {AXLE_LOAD_SHARE}",
             f"  {'coefficient':38s} {'Table 10':>10s} {'ref wheel':>10s} {'ref axle':>10s} "
             f"{'ref %':>7s} {'fit wheel':>10s} {'fit axle':>10s} {'fit %':>7s}"]
    for j, (_, cid) in enumerate(jf.kin):
        f = catalogue_units(cid)
        t, r0, r1 = (v * f for v in (jf.kin_target[j], ref["kin"][j], adopted.values["kin"][j]))
        lines.append(f"  {cid:38s} {t:10.4g} {'':10s} {r0:10.4g} {percent(r0, t):+7.2f} "
                     f"{'':10s} {r1:10.4g} {percent(r1, t):+7.2f}")
    for j, cid in enumerate(jf.comp_ids):
        t, w0, a0 = jf.comp_target[j], ref["wheel"][j], ref["axle"][j]
        w1, a1 = adopted.values["wheel"][j], adopted.values["axle"][j]
        lines.append(f"  {cid:38s} {t:10.3e} {w0:10.3e} {a0:10.3e} {percent(a0, t):+7.1f} "
                     f"{w1:10.3e} {a1:10.3e} {percent(a1, t):+7.1f}")
    d = jf.describe(adopted)
    best_r = jf.relative_residual(best.values) * 100
    lines += [
        f"  best fit (kinematics to {EXACT:.0e}): compliance residuals "
        f"{np.array2string(best_r, precision=2)} %; 'fit' = the smallest change within "
        f"{np.array2string(out['band'] * 100, precision=2)} %",
        f"  largest point move {d['largest_move_mm']:.1f} mm ({d['largest_move_point']}); "
        f"spring {d['spring']:.2f} N/mm; smallest wheel-envelope clearance "
        f"{np.min(adopted.values['margin']) * 1e3:.1f} mm; assembles over travel and roll: "
        f"{out['assembles']} {out['reasons']}",
        "  bushings N/mm (ratio): " + ", ".join(
            f"{n} {k:.0f} ({r:.2f})"
            for n, k, r in zip(susp.link_names(), d["links"], d["ratios"], strict=True)),
        "  active constraints: " + "; ".join(adopted.active),
    ]
    for cid, sol in out["reach"].items():
        j = jf.comp_ids.index(cid)
        v, t = sol.values["axle"][j], jf.comp_target[j]
        found = "" if sol.violation <= FEASIBLE else " (no feasible optimum found)"
        lines.append(f"  reach of {cid} alone (kinematics within {KINEMATIC_TOLERANCE:.0%}): "
                     f"{v:.3e} vs Table 10 {t:.3e} ({percent(v, t):+.1f} %){found}; active: "
                     + "; ".join(sol.active))
    worst = max(np.max(np.abs(jf.kin_relative(adopted.values))),
                np.max(np.abs(jf.relative_residual(adopted.values))))
    ok = bool(worst <= ADOPT_TOLERANCE and adopted.violation <= FEASIBLE and out["assembles"])
    verdict = "adoptable" if ok else f"NOT adoptable (> {ADOPT_TOLERANCE:.0%} or infeasible)"
    lines.append(f"  worst coefficient {worst * 100:.2f} % -> {verdict}")
    return lines, ok


def write_joint(susp, out: dict) -> None:
    """Write an adopted joint fit: points (0.001 mm), spring, bushings (1 N/mm)."""
    d = out["problem"].describe(out["adopted"])
    points = {p: tuple(float(x) for x in np.round(d["points_mm"][i], 3))
              for i, p in enumerate(susp.point_names)}
    rigid = d["links"] >= RIGID_LINK
    links = {n: float(k if r else np.round(k))
             for n, k, r in zip(susp.link_names(), d["links"], rigid, strict=True)}
    source = {"front": "Table 11 (reference vehicle)", "rear": "Table 20 (Vehicle B)"}[susp.axle]
    ratios = ", ".join(f"{n} {r:.2f}" for n, r, rig in
                       zip(susp.link_names(), d["ratios"], rigid, strict=True) if not rig)
    comment = (f"Joint fit (tools/fit_reference_hardpoints.py --joint), N/mm: {source}\n"
               f"times {ratios}")
    if rigid.any():
        comment += ";\nthe tie rod is rigid (1.0E+09)"
    write(susp, points, round(d["spring"], 2), links, comment + ".")


def main() -> None:
    """Fit both built-in types, print the comparison, optionally write the modules."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="rewrite the plugin modules")
    parser.add_argument("--compliance", action="store_true",
                        help="also fit the three compliances (printed, never written)")
    parser.add_argument("--joint", action="store_true",
                        help="joint fit of hardpoints and bushings under packaging "
                             "constraints; with --write, adopt an axle within 5 %%")
    parser.add_argument("--starts", type=int, default=2,
                        help="random starts of the joint fit besides the reference")
    parser.add_argument("--seed", type=int, default=1, help="seed of the random starts")
    parser.add_argument("--axle", choices=("front", "rear"), default=None,
                        help="joint fit of one axle only")
    args = parser.parse_args()
    if args.joint:
        for susp in (DoubleWishbone(), FiveLink()):
            if args.axle not in (None, susp.axle):
                continue
            out = joint_fit(susp, args.starts, args.seed)
            lines, ok = joint_report(susp, out)
            print("\n".join(lines), flush=True)
            if args.write and ok:
                write_joint(susp, out)
                print(f"  written: plugins/suspensions/{susp.id}.py")
        return
    for susp in (DoubleWishbone(), FiveLink()):
        points, out = fit(susp, args.compliance)
        print("\n".join(report(susp, out)))
        for p, x in points.items():
            print(f"    {p:20s} {x}")
        if args.write and not args.compliance:
            write(susp, points, out["spring"])


if __name__ == "__main__":
    main()
