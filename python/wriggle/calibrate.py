"""Calibration of the wing aerodynamics: hinge stiffness, hover amplitude Phi_0, and the
eq. (6) constants and body-motion derivatives of the stroke-averaged model, all from
WingAeroQuasiSteady.

    wriggle calibrate [--out results/calibration] [--write-source fmus/wing_aero]

1. Hinge: the flexure stiffness k_h is tuned so that the peak passive pitch at hover is
   52.5 deg, the middle of the 45-60 deg that PHYSICS.md section 5 asks for.
2. Hover: Phi_0 is the stroke amplitude at which the cycle-averaged lift of both wings equals
   the weight m g (RigidBody's m and g) at 120 Hz, flat kinematics.
3. Eq. (6): the quasi-steady model is run over the grid Phi = Phi_0 + {-7.5..7.5} deg,
   Phi_delta, Phi_m in {-10..10} deg (5 x 5 x 5 points) and alpha_l, beta_l, alpha_1, beta_1,
   alpha_2, beta_2 fitted by linear least squares (the paper's "numerical linearisation"),
   the lift line constrained through the hover point (f_l(Phi_0) = m g).
4. Convergence of the quasi-steady model in strip count and internal step at Phi_0.

It writes calibration.hpp (the C++ defaults of both FMUs and of Phi_0) and calibration.md (the
report) into --out; with --write-source, also into the wing_aero source folder, where the
build compiles the header (rebuild to take effect). Takes about a minute.
"""
from __future__ import annotations

import argparse
import datetime
import math
import sys
from pathlib import Path

import numpy as np

from . import wingbeat
from wriggle.orchestrator.files import write_text
from wriggle.orchestrator.units import RAD_PER_DEG
from .signals import harmonic

PSI_PEAK_TARGET = 52.5 * RAD_PER_DEG
PHI_SPAN = 7.5 * RAD_PER_DEG     # Phi = Phi_0 +- 7.5 deg: lift from about 0.55 to 1.5 m g
CONTROL_SPAN = 10.0 * RAD_PER_DEG  # Phi_delta, Phi_m in +- 10 deg: torques up to about 2 uN m
GRID_POINTS = 5


def weight():
    """The robot's weight m g (N), from RigidBody's start values."""
    from ._models import RigidBody

    start = {v["name"]: v["start"] for v in RigidBody.variables()}
    return start["m"] * start["g"]


def solve(f, a, b, tol=1e-10, maxiter=100):
    """Root of f in [a, b] (f(a), f(b) of opposite signs): Illinois regula falsi."""
    fa, fb = f(a), f(b)
    if fa * fb > 0:
        raise ValueError(f"no sign change on [{a}, {b}]: f = {fa}, {fb}")
    side = 0
    for _ in range(maxiter):
        c = (a * fb - b * fa) / (fb - fa)
        fc = f(c)
        if abs(b - a) < tol * max(1.0, abs(c)) or fc == 0.0:
            return c
        if fc * fb > 0:
            b, fb = c, fc
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb *= 0.5
            side = 1
    return c


def hover(k_h, mg=None, **kw):
    """(Phi_0, Wingbeat at Phi_0) for hinge stiffness k_h."""
    mg = weight() if mg is None else mg
    params = dict(kw.pop("parameters", {}), hinge_stiffness=k_h)
    lift = lambda Phi: wingbeat.run(Phi, parameters=params, **kw).mean("force_z") - mg  # noqa: E731
    # the lowest amplitude that carries the weight: scan up in 5 deg steps, then refine
    lo, f_lo = 10 * RAD_PER_DEG, lift(10 * RAD_PER_DEG)
    for hi in np.arange(15, 91, 5) * RAD_PER_DEG:
        f_hi = lift(hi)
        if f_lo < 0 <= f_hi:
            break
        lo, f_lo = hi, f_hi
    else:
        raise ValueError(f"no stroke amplitude up to 90 deg carries the weight with k_h = {k_h:.3e} N m/rad")
    Phi0 = solve(lift, lo, hi, tol=1e-9)
    return Phi0, wingbeat.run(Phi0, parameters=params, **kw)


def tune_hinge(target=PSI_PEAK_TARGET, progress=print, parameters=None, bracket=(2e-6, 1.5e-5)):
    """The hinge stiffness (N m/rad) at which the peak wing pitch is target (rad) at hover."""
    parameters = dict(parameters or {})

    def err(log_k):
        try:
            Phi0, b = hover(math.exp(log_k), parameters=parameters)
        except ValueError as e:  # a hinge too soft for any hover: the pitch runs away
            if progress:
                progress(f"  k_h = {math.exp(log_k):.4e} N m/rad: {e}")
            return math.pi
        psi = max(b.peak("psi_left"), b.peak("psi_right"))
        if progress:
            progress(f"  k_h = {math.exp(log_k):.4e} N m/rad: Phi_0 = {Phi0 / RAD_PER_DEG:.3f} deg, "
                     f"peak pitch {psi / RAD_PER_DEG:.3f} deg")
        return psi - target

    # the default bracket is the hinge's estimated range (the parameter's documentation)
    k_h = math.exp(solve(err, math.log(bracket[0]), math.log(bracket[1]), tol=1e-7))
    Phi0, beat = hover(k_h, parameters=parameters)
    return k_h, Phi0, beat


def pitch_lead(beat, Phi):
    """Phase (deg) by which the first harmonic of the left wing's passive pitch leads that of
    its stroke speed, phi = Phi cos(w t) (0: the pitch peaks with the stroke speed, symmetric
    rotation; > 0: advanced)."""
    t = beat.time[beat.window]
    w = 2 * math.pi * beat.f
    hp = harmonic(t, beat.series["psi_left"][beat.window], beat.f)
    hv = harmonic(t, -Phi * w * np.sin(w * t), beat.f)
    d = math.degrees(np.angle(hp) - np.angle(hv))
    # psi swings the other way on the back stroke: compare modulo 180 deg
    return (d + 90.0) % 180.0 - 90.0


def mid_stroke_angle_of_attack(beat, Phi):
    """The angle of attack (rad) at peak stroke speed of a flat wingbeat phi = Phi cos(w t): 90 deg
    less the left wing's |passive pitch| at mid-stroke (w t = pi/2 and 3 pi/2), averaged over
    the beat's window, the pitch interpolated between samples."""
    t = beat.time[beat.window]
    w = 2 * math.pi * beat.f
    k = np.arange(math.ceil(2 * t[0] * beat.f - 0.5), math.floor(2 * t[-1] * beat.f - 0.5) + 1)
    mids = (k + 0.5) * math.pi / w
    psi = np.interp(mids, t, beat.series["psi_left"][beat.window])
    if len(mids) == 0 or Phi <= 0:
        raise ValueError("the wingbeat's window holds no mid-stroke")
    return math.pi / 2 - float(np.mean(np.abs(psi)))


def flapping_counter_torque_reference(Phi0, beat, f=wingbeat.FLAPPING_FREQUENCY):
    """The flapping counter-torque model's yaw damping (Hedrick, Cheng & Deng 2009, Science 324:
    252), written for this wing: a body yaw rate W adds W rho_r to the speed of a strip at
    distance rho_r = r + root_offset from the yaw axis, against the stroke on one half-stroke
    and with it on the other; the drag 1/2 rho C_D c (u|u|) dr then changes on average by
    rho C_D <|u|> c W rho_r dr, with u = r dphi/dt and <|dphi/dt|> = 4 f Phi. Two wings:
    c = 2 rho C_D 4 f Phi int c r (r + root_offset)^2 dr, with C_D at the angle of attack the
    wing has at peak stroke speed in the hover wingbeat ``beat`` (mid_stroke_angle_of_attack;
    the drag matters most where the wing moves fastest) and the pitch held still, over the
    default wing's strips. Returns (c in N m s/rad, C_D, that angle of attack in rad)."""
    from . import _models

    m = _models.WingAeroQuasiSteady()
    m.initialize()
    geo = m.wing_geometry()
    r, c = np.array(geo["r"]), np.array(geo["c"])
    p = {k: m.get(k) for k in ("root_offset", "rho", "CD_0", "CD_90")}
    alpha = mid_stroke_angle_of_attack(beat, Phi0)
    C_D = 0.5 * (p["CD_90"] + p["CD_0"]) - 0.5 * (p["CD_90"] - p["CD_0"]) * math.cos(2 * alpha)
    integral = float(np.sum(c * r * (r + p["root_offset"]) ** 2) * geo["dr"])
    return 2 * p["rho"] * C_D * 4 * f * Phi0 * integral, C_D, alpha


INERTIA_VARIANTS = [(form, spar) for form in (1, 2) for spar in (0.0, 0.5, 0.8)]
ADDED_MASS_FORMS = {1: "impulse", 2: "normal-only"}


def inertia_study(progress=print):
    """The wing's mass distribution and added-mass form against hover: for each variant the
    hinge re-tuned to the 52.5 deg peak pitch, then Phi_0, the pitch's phase lead, and (the two
    forms share the pitch dynamics exactly: the impulse's extra, in-plane force has no moment
    about the pitch axis) the normal-only form's mean added-mass lift at the impulse form's
    hover, lift(normal) - lift(impulse) with everything else equal."""
    rows = []
    for form, spar in INERTIA_VARIANTS:
        params = {"added_mass_form": form, "wing_spar_fraction": spar}
        k_h, Phi0, beat = tune_hinge(progress=None, parameters=params, bracket=(1e-6, 3e-5))
        other = wingbeat.run(Phi0, parameters=dict(params, hinge_stiffness=k_h, added_mass_form=3 - form))
        share = (other.mean("force_z") - beat.mean("force_z")) * (1 if form == 1 else -1)
        rows.append(dict(form=form, spar=spar, k_h=k_h, Phi0=Phi0, lead=pitch_lead(beat, Phi0),
                         lift=beat.mean("force_z"), peak_lift=float(np.max(beat.series["force_z"][beat.window])),
                         normal_mean=share))
        if progress:
            r = rows[-1]
            progress(f"   {ADDED_MASS_FORMS[form]:11s} spar {spar:.1f}: k_h {k_h:.3e} N m/rad, Phi_0 "
                     f"{Phi0 / RAD_PER_DEG:.2f} deg, pitch lead {r['lead']:.1f} deg, normal-only mean added-mass lift "
                     f"{share * 1e3:.3f} mN")
    return rows


def grid_points(Phi0, n=GRID_POINTS):
    """The (Phi, Phi_delta, Phi_m) grid around the hover amplitude Phi0 for the eq. (6) fit."""
    amp = Phi0 + np.linspace(-PHI_SPAN, PHI_SPAN, n)
    ctl = np.linspace(-CONTROL_SPAN, CONTROL_SPAN, n)
    return [(a, d, m) for a in amp for d in ctl for m in ctl]


def cycle_averages(points, k_h, progress=None):
    """Stroke-averaged lift, roll and pitch torque of the quasi-steady wings at each grid point."""
    rows = []
    for i, (P, d, m) in enumerate(points):
        b = wingbeat.run(P, d, m, parameters={"hinge_stiffness": k_h})
        rows.append((P, d, m, b.mean("force_z"), b.mean("torque_x"), b.mean("torque_y")))
        if progress and (i + 1) % 25 == 0:
            progress(f"  grid {i + 1}/{len(points)}")
    return np.array(rows)


def fit_eq6(rows, Phi0, mg):
    """Least-squares constants of eq. (6) and the quality of the fit. The lift line is
    constrained through the hover point, f_l(Phi_0) = m g, so that the stroke-averaged model
    hovers at the same Phi_0 as the quasi-steady one."""
    P, d, m, fl, t1, t2 = rows.T
    x = P - Phi0
    al = float(np.sum(x * (fl - mg)) / np.sum(x * x))
    bl = al * Phi0 - mg
    (a1, b1), *_ = np.linalg.lstsq(np.c_[P * d, -d], t1, rcond=None)
    (a2, b2), *_ = np.linalg.lstsq(np.c_[P * m, -m], t2, rcond=None)
    const = dict(alpha_l=al, beta_l=bl, alpha_1=a1, beta_1=b1, alpha_2=a2, beta_2=b2)
    pred = eq6(const, P, d, m)
    quality = {}
    for name, y, yh in (("lift", fl, pred[0]), ("roll", t1, pred[1]), ("pitch", t2, pred[2])):
        res = y - yh
        quality[name] = dict(
            r2=1.0 - np.sum(res ** 2) / np.sum((y - y.mean()) ** 2),
            max_abs=float(np.max(np.abs(res))),
            max_rel_to_range=float(np.max(np.abs(res)) / np.max(np.abs(y))),
        )
    return const, quality


def eq6(c, Phi, Phi_delta, Phi_m):
    """Eq. (6) of the paper with the constants c: (lift, roll torque, pitch torque)."""
    return (c["alpha_l"] * Phi - c["beta_l"],
            (c["alpha_1"] * Phi - c["beta_1"]) * Phi_delta,
            (c["alpha_2"] * Phi - c["beta_2"]) * Phi_m)


def convergence(Phi0, k_h):
    """Mean lift at Phi_0 against strip count and internal step (relative to the default)."""
    rows = []
    base = None
    for n_strips, max_step in ((20, 1e-4), (10, 1e-4), (40, 1e-4), (80, 1e-4), (20, 5e-5), (20, 2.5e-5)):
        b = wingbeat.run(Phi0, parameters={"hinge_stiffness": k_h, "n_strips": n_strips, "max_step": max_step})
        lift = b.mean("force_z")
        base = lift if base is None else base
        rows.append((n_strips, max_step, lift, lift / base - 1.0, max(b.peak("psi_left"), b.peak("psi_right"))))
    return rows


# The body-motion derivatives of the cycle-mean wing loads that WingAeroStrokeAveraged carries:
# (parameter, load, motion, unit). By the wings' mirror symmetry the others vanish at hover
# (fore-aft and pitch couple with vel_x and omega_y, side and roll with vel_y and omega_x).
DAMPING = (
    ("dfx_dvx", "force_x", "vel_x", "N s/m"), ("dfx_dwy", "force_x", "omega_y", "N s/rad"),
    ("dty_dvx", "torque_y", "vel_x", "N s"), ("dty_dwy", "torque_y", "omega_y", "N m s/rad"),
    ("dfy_dvy", "force_y", "vel_y", "N s/m"), ("dfy_dwx", "force_y", "omega_x", "N s/rad"),
    ("dtx_dvy", "torque_x", "vel_y", "N s"), ("dtx_dwx", "torque_x", "omega_x", "N m s/rad"),
    ("dfz_dvz", "force_z", "vel_z", "N s/m"), ("dtz_dwz", "torque_z", "omega_z", "N m s/rad"),
)
DAMPING_STEP = {"omega_x": 0.5, "omega_y": 0.5, "omega_z": 0.5, "vel_x": 0.02, "vel_y": 0.02, "vel_z": 0.02}


def body_damping(Phi0, k_h, scale=1.0):
    """The cycle-mean loads' derivatives with respect to the body's motion at hover, by central
    differences of +-scale * DAMPING_STEP, the quasi-steady wings feeling the body's rates and
    velocity (WingAeroQuasiSteady's body-motion inputs). Returns {motion: {load: derivative}}."""
    out = {}
    for motion, d in DAMPING_STEP.items():
        d *= scale
        p = wingbeat.run(Phi0, parameters={"hinge_stiffness": k_h}, body={motion: d})
        m = wingbeat.run(Phi0, parameters={"hinge_stiffness": k_h}, body={motion: -d})
        out[motion] = {load: (p.mean(load) - m.mean(load)) / (2 * d) for load in wingbeat.LOADS}
    return out


def damping_fit(Phi0, k_h):
    """The ten derivatives, their linearity (the same derivative from 4x larger motions) and how
    small the neglected entries are (the largest of them against the kept entry of its load)."""
    small, large = body_damping(Phi0, k_h), body_damping(Phi0, k_h, scale=4.0)
    kept = {(load, motion) for _, load, motion, _ in DAMPING}
    coef = {name: small[motion][load] for name, load, motion, _ in DAMPING}
    linearity = {name: large[motion][load] / small[motion][load] - 1.0 for name, load, motion, _ in DAMPING}
    # each neglected entry, as the load it would add at the step against the kept loads there
    neglected = 0.0
    for motion, d in DAMPING_STEP.items():
        for load in wingbeat.LOADS:
            if (load, motion) in kept:
                continue
            ref = max(abs(small[mo][load]) * DAMPING_STEP[mo] for _, lo, mo, _ in DAMPING if lo == load)
            neglected = max(neglected, abs(small[motion][load]) * d / ref)
    return coef, linearity, neglected


def yaw_damping(Phi0, k_h):
    """The flapping counter-torque: -d(mean torque_z)/d(omega_z) at hover (N m s/rad)."""
    return -body_damping(Phi0, k_h)["omega_z"]["torque_z"]


def write_header(path, k_h, Phi0, const, command, c_yaw, damping):
    """Writes fmus/wing_aero/calibration.hpp with the calibrated constants."""
    lines = [
        "// Written by `" + command + "` (python/wriggle/calibrate.py); do not edit by hand.",
        "// The calibration of the wing aerodynamics: report in calibration.md next to this file.",
        "#pragma once",
        "namespace wriggle {",
        "// flexure hinge stiffness: peak passive pitch at hover = 52.5 deg (N m/rad)",
        f"constexpr double kHingeStiffnessDefault = {float(k_h)!r};",
        "// hover stroke amplitude at 120 Hz: cycle-averaged lift = m g (rad)",
        f"constexpr double kPhi0 = {float(Phi0)!r};",
        "// eq. (6) constants fitted to the quasi-steady model (N/rad, N, N m/rad^2, N m/rad)",
    ]
    for key, name in (("alpha_l", "kAlphaL"), ("beta_l", "kBetaL"), ("alpha_1", "kAlpha1"), ("beta_1", "kBeta1"),
                      ("alpha_2", "kAlpha2"), ("beta_2", "kBeta2")):
        lines.append(f"constexpr double {name} = {float(const[key])!r};")
    lines.append("// flapping counter-torque at hover: yaw damping of the quasi-steady wings (N m s/rad); an")
    lines.append("// estimate for RigidBody.yaw_damping, which is 0 in the paper's model")
    lines.append(f"constexpr double kYawDampingFlapping = {float(c_yaw)!r};")
    lines.append("// body-motion derivatives of the cycle-mean wing loads at hover, the quasi-steady wings feeling")
    lines.append("// the body (WingAeroStrokeAveraged's damping; load += derivative * motion)")
    for name, load, motion, unit in DAMPING:
        lines.append(f"constexpr double kD_{name} = {float(damping[name])!r};  // d {load} / d {motion}, {unit}")
    lines.append("}  // namespace wriggle")
    write_text(path, "\n".join(lines) + "\n")


def write_report(path, k_h, Phi0, beat, const, quality, rows, conv, command, seconds, c_yaw, damping=None,
                 inertia=None):
    """Writes calibration.md: the calibration's numbers, fits and their quality."""
    mg = weight()
    c_ref, C_D_ref, alpha_ref = flapping_counter_torque_reference(Phi0, beat)
    out = [
        "# Wing aerodynamics calibration",
        "",
        f"Written by `{command}` on {datetime.date.today().isoformat()} in {seconds:.0f} s; "
        "the numbers below are that run's. The constants are the wing and controller FMUs' default parameter values.",
        "",
        "## Hinge and hover (120 Hz, flat kinematics)",
        "",
        "| quantity | value |",
        "|---|---|",
        f"| weight m g (RigidBody defaults) | {mg * 1e3:.4f} mN |",
        f"| hinge stiffness k_h (peak pitch 52.5 deg) | {k_h:.4e} N m/rad |",
        f"| hover stroke amplitude Phi_0 | {Phi0 / RAD_PER_DEG:.3f} deg ({Phi0:.5f} rad) |",
        f"| cycle-averaged lift at Phi_0 | {beat.mean('force_z') * 1e3:.4f} mN |",
        f"| peak passive pitch at Phi_0 | {max(beat.peak('psi_left'), beat.peak('psi_right')) / RAD_PER_DEG:.2f} deg |",
        f"| peak instantaneous lift at Phi_0 | {np.max(beat.series['force_z'][beat.window]) * 1e3:.3f} mN |",
        f"| flapping counter-torque (yaw damping) at Phi_0 | {c_yaw:.4e} N m s/rad (time constant J3 / c = "
        f"{0.45e-9 / c_yaw * 1e3:.1f} ms) |",
        "| the flapping counter-torque model for this wing (Hedrick, Cheng & Deng 2009; "
        f"C_D = {C_D_ref:.2f} at the angle of attack of peak stroke speed, {math.degrees(alpha_ref):.1f} deg; pitch "
        f"held still) | {c_ref:.4e} N m s/rad "
        f"({(c_ref / c_yaw - 1) * 100:+.0f} %) |",
        "",
        "## Eq. (6) fit",
        "",
        "Linear least squares; the lift line is constrained through the hover point f_l(Phi_0) = m g.",
        "",
        f"Grid (the calibrated range): Phi = Phi_0 + [-7.5, 7.5] deg, Phi_delta and Phi_m in [-10, 10] deg, "
        f"{GRID_POINTS} points each "
        f"({len(rows)} quasi-steady runs, 9 settling cycles, averages over 3 cycles).",
        "",
        "| constant | value | unit |",
        "|---|---|---|",
    ]
    units = dict(alpha_l="N/rad", beta_l="N", alpha_1="N m/rad^2", beta_1="N m/rad", alpha_2="N m/rad^2",
                 beta_2="N m/rad")
    for k, v in const.items():
        out.append(f"| {k} | {v:.6e} | {units[k]} |")
    out += ["", "| output | R^2 | largest residual | largest residual / largest value |", "|---|---|---|---|"]
    for name, q in quality.items():
        unit = "mN" if name == "lift" else "uN m"
        scale = 1e3 if name == "lift" else 1e6
        out.append(f"| {name} | {q['r2']:.5f} | {q['max_abs'] * scale:.4f} {unit} | {q['max_rel_to_range'] * 100:.2f} % |")
    droll = (const["alpha_1"] * Phi0 - const["beta_1"]) * 10 * RAD_PER_DEG
    dpitch = (const["alpha_2"] * Phi0 - const["beta_2"]) * 10 * RAD_PER_DEG
    out += [
        "",
        f"At Phi_0, Phi_delta = 10 deg gives a roll torque of {droll * 1e6:.3f} uN m and Phi_m = 10 deg a pitch "
        f"torque of {dpitch * 1e6:.3f} uN m.",
        "",
        "## Convergence of the quasi-steady model at Phi_0",
        "",
        "| strips | internal step (s) | mean lift (mN) | change from default | peak pitch (deg) |",
        "|---|---|---|---|---|",
    ]
    for n, h, lift, rel, psi in conv:
        out.append(f"| {n} | {h:g} | {lift * 1e3:.5f} | {rel * 100:+.3f} % | {psi / RAD_PER_DEG:.3f} |")
    out += ["", "Defaults: 20 strips, 0.1 ms internal step (doubling the strips or halving the step changes "
            "the mean lift by the amounts above)."]
    if damping:
        coef, lin, neglected = damping
        out += ["", "## Body-motion damping (the wings feeling the body)", "",
                "Cycle-mean load derivatives at hover (Phi_0, 9 settling and 3 averaged wingbeats), the quasi-steady "
                "wings driven with a constant body angular velocity or CM velocity (their `omega_*`, `vel_*` inputs), "
                "central differences of +-0.5 rad/s and +-0.02 m/s. They are WingAeroStrokeAveraged's defaults "
                "(load += derivative x motion). Linearity: the same derivative from motions 4x larger "
                "(+-2 rad/s, +-0.08 m/s).", "",
                "| derivative | value | unit | change at 4x the motion |", "|---|---|---|---|"]
        for name, load, motion, unit in DAMPING:
            out.append(f"| d {load} / d {motion} (`{name}`) | {coef[name]:.4e} | {unit} | {lin[name] * 100:+.2f} % |")
        out += ["", f"The other 26 entries of the 6 x 6 derivative matrix, which the stroke-averaged model leaves out, "
                f"add at most {neglected * 100:.2g} % of a kept entry's load at the same motion (the wings' mirror "
                f"symmetry zeroes them at hover)."]
    if inertia:
        out += ["", "## Wing inertia and added mass", "",
                "Each row re-tunes the hinge to the 52.5 deg peak pitch and finds the hover amplitude again. `spar`: "
                "the fraction of `wing_mass` on the leading-edge spar (`wing_spar_fraction`; 0 is a uniform plate). "
                "Pitch lead: the passive pitch's first harmonic ahead of the stroke speed's. The last column is the "
                "mean lift of the normal-only added-mass force, -m_a dW/dt n, at that row's hover: the impulse "
                "form -d(m_a W n)/dt averages to zero, and the difference between the forms is exactly this mean "
                "(their pitch dynamics are identical).", "",
                "| added mass | spar | k_h (N m/rad) | Phi_0 (deg) | pitch lead (deg) | peak lift (mN) | "
                "normal-only mean added-mass lift (mN, share of m g) |", "|---|---|---|---|---|---|---|"]
        for r in inertia:
            out.append(f"| {ADDED_MASS_FORMS[r['form']]} | {r['spar']:.1f} | {r['k_h']:.3e} | {r['Phi0'] / RAD_PER_DEG:.2f} "
                       f"| {r['lead']:.1f} | {r['peak_lift'] * 1e3:.3f} | {r['normal_mean'] * 1e3:.3f} "
                       f"({r['normal_mean'] / mg * 100:.0f} %) |")
    write_text(path, "\n".join(out) + "\n")


def main(argv=None):
    """wriggle calibrate: hinge stiffness, Phi_0, the eq. (6) fit and yaw damping, written out."""
    import time

    ap = argparse.ArgumentParser(prog="wriggle calibrate", description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="results/calibration", help="folder to write calibration.hpp/.md into")
    ap.add_argument("--write-source", metavar="FOLDER", help="also write them into the wing_aero source folder")
    args = ap.parse_args(argv)
    targets = [Path(args.out)]
    if args.write_source:
        src = Path(args.write_source)
        if not (src / "quasi_steady.hpp").is_file():
            raise SystemExit(f"wriggle calibrate: --write-source {src} is not the wing_aero source folder "
                             "(fmus/wing_aero of a checkout)")
        targets.append(src)
    command = "wriggle calibrate --write-source fmus/wing_aero"
    t0 = time.perf_counter()
    print("1. hinge stiffness for a peak passive pitch of 52.5 deg at hover")
    k_h, Phi0, beat = tune_hinge()
    print(f"   k_h = {k_h:.5e} N m/rad, Phi_0 = {Phi0 / RAD_PER_DEG:.4f} deg")
    print("2. eq. (6) over the grid")
    rows = cycle_averages(grid_points(Phi0), k_h, progress=print)
    const, quality = fit_eq6(rows, Phi0, weight())
    for k, v in const.items():
        print(f"   {k} = {v:.6e}")
    for name, q in quality.items():
        print(f"   {name}: R^2 = {q['r2']:.5f}, largest residual {q['max_rel_to_range'] * 100:.2f} % of the largest value")
    coef, lin, neglected = damping_fit(Phi0, k_h)
    c_yaw = -coef["dtz_dwz"]
    print(f"   flapping counter-torque (yaw damping) at hover: {c_yaw:.4e} N m s/rad")
    for name, load, motion, unit in DAMPING:
        print(f"   d {load} / d {motion} = {coef[name]:+.4e} {unit} (at 4x the motion: {lin[name] * 100:+.2f} %)")
    print(f"   neglected entries: at most {neglected * 100:.2g} % of a kept one's load")
    print("3. convergence at Phi_0")
    conv = convergence(Phi0, k_h)
    for n, h, lift, rel, psi in conv:
        print(f"   strips {n:3d}, step {h:g} s: lift {lift * 1e3:.5f} mN ({rel * 100:+.3f} %)")
    print("4. wing inertia and added-mass form (each re-tuned)")
    inertia = inertia_study()
    seconds = time.perf_counter() - t0
    for folder in targets:
        write_header(folder / "calibration.hpp", k_h, Phi0, const, command, c_yaw, coef)
        write_report(folder / "calibration.md", k_h, Phi0, beat, const, quality, rows, conv, command, seconds, c_yaw,
                     (coef, lin, neglected), inertia)
    print(f"wrote {', '.join(f'{f}/calibration.hpp and .md' for f in targets)} ({seconds:.0f} s)"
          + ("; rebuild to use them" if args.write_source else "; --write-source fmus/wing_aero puts them in the "
             "source tree"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
