"""Manoeuvre speed: the compiled fixed-step RK4 loop against scipy's adaptive RK45 at matched accuracy.

Vessel: the Lagrangian container model identified from datasets/container_son_nomoto (rudder thrust
terms linked by momentum theory), propeller at its approach rate.  Manoeuvres: a 10/10 zigzag (to
the 5th execute, 460 s) and a 35° turning circle (to 360° of heading change).

The problem is the continuous-time manoeuvre: the rudder ramps at 2.5°/s towards its order and the
zigzag's order switches the instant the heading passes 10°.  The adaptive solver integrates exactly
that (the switch is an event of ``integrate_adaptive``, the ramp a function of time); the compiled
loop samples the rudder logic at its step (zero-order hold, switch decided at the step), which is
part of its error (the compiled loop integrates the rudder's ramp exactly within a step and
interpolates the switching instant, so that error is O(dt²)).  The reference is RK45 at rtol = atol
= 1e-12.  Error = the largest distance between the track and the reference track (m), and the error
of the manoeuvre's metrics.  Matched accuracy, both ways: the loosest RK45 rtol (1e-2 ... 1e-10)
whose track error is no larger than the compiled loop's at dt = 0.1 s, and the largest compiled
step (0.1 ... 2 s) whose error is no larger than RK45's at rtol = 1e-6 (scipy's usual setting).
Times are the best of --repeat; the compiled loop's one-off build (casadi function + mapaccum) is
reported on its own (it is paid once per vessel and step, and reused by every manoeuvre).
Usage: python benchmarks/bench_manoeuvres.py [--repeat 3] [--dt 0.1]
The main figures go to benchmarks/results.json (``record("manoeuvres", ...)``, see results.py).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from shipid.data import read_campaign  # noqa: E402
from shipid.identify import fit_model  # noqa: E402
from shipid.identify.propeller import rudder_slipstream_links  # noqa: E402
from shipid.models import model_for_campaign  # noqa: E402
from shipid.simulate import ManoeuvreSimulator, Plant, approach_propulsion, integrate_adaptive  # noqa: E402
from shipid.simulate.manoeuvre_metrics import turning_metrics, zigzag_metrics  # noqa: E402
from shipid.simulate.propulsion import steering_sign  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from results import record  # noqa: E402

RATE = np.deg2rad(2.5)


def best_of(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def adaptive(plant, vessel, prop, kind, delta_max, psi_sw, t_end, rtol, atol, grid):
    """The continuous-time manoeuvre with RK45: segments between rudder switches (events)."""
    steer = steering_sign(vessel, prop)
    rho = vessel.particulars.rho
    i_psi = plant.index("psi")
    x = plant.state(u=prop.U)
    t_s, d_s, side = 0.0, 0.0, 1.0
    pieces, evaluations = [], 0
    while t_s < t_end - 1e-9:
        order = side * steer * delta_max

        def delta_of(t, t_s=t_s, d_s=d_s, order=order):
            return d_s + np.clip(order - d_s, -RATE * (t - t_s), RATE * (t - t_s))

        def inputs(t, xx, delta_of=delta_of):
            T = vessel.propeller.thrust(xx[0], prop.n, rho)
            return np.array([0.0, 0.0, 0.0, 0.0, delta_of(t), T])

        events = []
        if kind == "zigzag":
            def crossing(t, xx, side=side):
                return side * xx[i_psi] - psi_sw
            crossing.terminal, crossing.direction = True, 1.0
            events = [crossing]
        sol = integrate_adaptive(plant, x, t_end, inputs, rtol=rtol, atol=atol, t_start=t_s, events=events,
                                 dense_output=True)
        evaluations += sol.nfev
        pieces.append((t_s, float(sol.t[-1]), sol.sol, side, delta_of))
        if kind == "zigzag" and len(sol.t_events[0]):
            t_new = float(sol.t_events[0][0])
            x, d_s, t_s, side = sol.y_events[0][0], float(delta_of(t_new)), t_new, -side
        else:
            break
    out = np.zeros((len(plant.state_names), len(grid)))
    delta, turning = np.zeros(len(grid)), np.zeros(len(grid))
    for a, b, dense, side, delta_of in pieces:
        m = (grid >= a) & (grid <= b)
        out[:, m] = dense(grid[m])
        delta[m], turning[m] = delta_of(grid[m]), side
    signals = {n: out[i] for i, n in enumerate(plant.state_names)}
    signals.update(delta=delta, turning=turning)
    for n in ("p", "phi"):
        signals.setdefault(n, np.zeros(len(grid)))
    return signals, evaluations


def metrics_of(kind, t, s, psi_sw, delta_max):
    if kind == "zigzag":
        m = zigzag_metrics(t, s["psi"], s["turning"], s["x"], s["y"], s["u"], s["v"], s["phi"], psi_sw, delta_max)
        return {k: m[k] for k in ("overshoot_1_deg", "overshoot_2_deg", "time_to_second_execute_s")}
    m = turning_metrics(t, s["psi"], s["x"], s["y"], s["u"], s["v"], s["r"], s["phi"], 1.0, delta_max)
    return {k: m[k] for k in ("advance_m", "tactical_diameter_m", "transfer_m")}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--dt", type=float, default=0.1)
    args = ap.parse_args(argv)
    campaign = read_campaign(Path(__file__).resolve().parents[1] / "datasets" / "container_son_nomoto")
    model = model_for_campaign("lagrangian", campaign)
    vessel = fit_model(campaign, model, links=rudder_slipstream_links(model, campaign.particulars)).to_vessel()
    U = vessel.particulars.U0
    prop = approach_propulsion(vessel, U)
    plant = Plant(vessel)
    build, sim = best_of(lambda: ManoeuvreSimulator(vessel, args.dt), args.repeat)
    report = {"build_s": build}
    print(f"compiled step: build {build * 1e3:.1f} ms ({sim.system.n_instructions} casadi instructions), dt = {args.dt:g} s")
    cases = {"zigzag 10/10": ("zigzag", np.deg2rad(10.0), np.deg2rad(10.0), lambda: sim.zigzag(U)),
             "turning circle 35": ("turn", np.deg2rad(35.0), None, lambda: sim.turning_circle(U, 35.0,
                                                                                           heading_change_deg=360.0))}
    for label, (kind, dmax, psw, run_fixed) in cases.items():
        t_fixed, res = best_of(run_fixed, args.repeat)
        grid = res.t
        t_end = float(grid[-1])
        ref, _ = adaptive(plant, vessel, prop, kind, dmax, psw, t_end, 1e-12, 1e-12, grid)
        ref_metrics = metrics_of(kind, grid, ref, psw, dmax)

        def track_error(s):
            return float(np.max(np.hypot(s["x"] - ref["x"], s["y"] - ref["y"])))

        def metric_error(s):
            m = metrics_of(kind, grid, s, psw, dmax)
            return {k: (None if m[k] is None or ref_metrics[k] is None else abs(m[k] - ref_metrics[k])) for k in m}

        fixed_err = track_error(res.signals)
        row = {"steps": len(grid), "fixed_s": t_fixed, "fixed_track_error_m": fixed_err,
               "fixed_metric_errors": metric_error(res.signals), "reference_metrics": ref_metrics, "adaptive": []}
        matched = None
        for rtol in (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
            atol = rtol * 1e-2
            t_ad, (sig, nfev) = best_of(lambda: adaptive(plant, vessel, prop, kind, dmax, psw, t_end, rtol, atol, grid),
                                        args.repeat)
            err = track_error(sig)
            row["adaptive"].append({"rtol": rtol, "time_s": t_ad, "rhs_evaluations": nfev, "track_error_m": err,
                                    "metric_errors": metric_error(sig)})
            if matched is None and err <= fixed_err:
                matched = row["adaptive"][-1]
        row["matched"] = matched
        # the other way round: the largest compiled step as accurate as RK45 at rtol 1e-6
        target = next(a for a in row["adaptive"] if a["rtol"] == 1e-6)
        row["fixed_steps"] = []
        for dt in (0.1, 0.2, 0.5, 1.0, 2.0):
            other = ManoeuvreSimulator(vessel, dt)
            run = (lambda o=other: o.zigzag(U)) if kind == "zigzag" else \
                (lambda o=other: o.turning_circle(U, 35.0, heading_change_deg=360.0))
            t_dt, res_dt = best_of(run, args.repeat)
            common = np.arange(0.0, t_end - 2.0, 2.0)           # every 2 s, a time every step size hits
            ref_c, _ = adaptive(plant, vessel, prop, kind, dmax, psw, t_end, 1e-12, 1e-12, common)
            k = np.rint(common / dt).astype(int)
            k = k[k < len(res_dt.t)]
            err = float(np.max(np.hypot(res_dt["x"][k] - ref_c["x"][:len(k)], res_dt["y"][k] - ref_c["y"][:len(k)])))
            row["fixed_steps"].append({"dt": dt, "time_s": t_dt, "track_error_m": err})
        fits = [f for f in row["fixed_steps"] if f["track_error_m"] <= target["track_error_m"]]
        row["matched_fixed"] = max(fits, key=lambda f: f["dt"]) if fits else None
        report[label] = row
        print(f"{label}: compiled RK4 {len(grid)} steps in {t_fixed * 1e3:.1f} ms, track error {fixed_err:.3g} m, "
              f"metric errors {_fmt(row['fixed_metric_errors'])}")
        for a in row["adaptive"]:
            print(f"   RK45 rtol {a['rtol']:.0e}: {a['time_s'] * 1e3:8.1f} ms ({a['rhs_evaluations']:6d} evaluations), "
                  f"track error {a['track_error_m']:.3g} m, metric errors {_fmt(a['metric_errors'])}")
        if matched is not None:
            print(f"   matched accuracy: RK45 at rtol {matched['rtol']:.0e} takes {matched['time_s'] * 1e3:.1f} ms; "
                  f"ratio RK45 / compiled RK4 = {matched['time_s'] / t_fixed:.1f} "
                  f"({matched['time_s'] / (t_fixed + build):.1f} counting the build)")
        else:
            print("   matched accuracy: no RK45 tolerance down to 1e-10 is as accurate as the compiled RK4 at dt = 0.1 s")
        for f in row["fixed_steps"]:
            print(f"   compiled RK4 dt {f['dt']:4.1f} s: {f['time_s'] * 1e3:7.1f} ms, track error {f['track_error_m']:.3g} m")
        mf, target = row["matched_fixed"], next(a for a in row["adaptive"] if a["rtol"] == 1e-6)
        if mf is not None:
            print(f"   at RK45 rtol 1e-6's accuracy ({target['track_error_m']:.3g} m): compiled RK4 dt {mf['dt']:g} s takes "
                  f"{mf['time_s'] * 1e3:.1f} ms; ratio RK45 / compiled RK4 = {target['time_s'] / mf['time_s']:.1f}")
    print(json.dumps(report, indent=1, default=float))
    record("manoeuvres", _figures(report, args.dt))
    return report


def _figures(report, dt) -> dict:
    """The main figures of ``report``: per manoeuvre the compiled loop's time and error and the two matched ratios."""
    out = {"build_s": report["build_s"], "dt_s": dt}
    for label, key in (("zigzag 10/10", "zigzag"), ("turning circle 35", "turning")):
        row = report[label]
        out[f"{key}_compiled_s"] = row["fixed_s"]
        out[f"{key}_track_error_m"] = row["fixed_track_error_m"]
        if row["matched"] is not None:
            out[f"{key}_matched_rk45_rtol"] = row["matched"]["rtol"]
            out[f"{key}_rk45_over_compiled"] = row["matched"]["time_s"] / row["fixed_s"]
        target = next(a for a in row["adaptive"] if a["rtol"] == 1e-6)
        if row["matched_fixed"] is not None:
            out[f"{key}_matched_dt_s"] = row["matched_fixed"]["dt"]
            out[f"{key}_rk45_1e-6_over_compiled_at_matched_dt"] = target["time_s"] / row["matched_fixed"]["time_s"]
    return out


def _fmt(errors):
    return ", ".join(f"{k} {v:.2g}" for k, v in errors.items() if v is not None)


if __name__ == "__main__":
    main()
