"""An independent NumPy/SciPy implementation of vdamp's five-mass model, and a benchmark against vdamp.

What is shared with vdamp and what is not:

* Shared (read from `crates/core/examples/export_crossing.rs`'s JSON): the vehicle parameters, the
  scenario, the tire's *effective road* tables (rigid-ring envelope + contact-patch average on a 1 mm
  grid) with each wheel's start distance, the static equilibrium state, and vdamp's pitch-rate trace.
* Re-implemented here from the equations in `crates/core/src/model.rs` (not exported): the derived corner
  constants (laden body with the driver as a point mass, spring preloads, damper normalisation), the
  progressive springs with bump and rebound stops, the asymmetric degressive dampers scaled by the damper
  state, the anti-roll bars, the tire that cannot pull, the MacPherson friction growth with the horizontal
  wheel force, Dahl friction, the rigid-body accelerations, and the cubic Hermite road sampler.
* Different on purpose: vdamp integrates Dahl's friction in the suspension *deflection* (closed form between
  reversals of the deflection rate, fixed-step RK4 with the step split at reversals). Here Dahl's equation is
  integrated in *time* as four extra states, dζ/dt = (v − |v|·ζ) / x₀, the textbook form, whose eigenvalue
  −|v|/x₀ is stiff; `scipy.integrate.solve_ivp` with an adaptive method handles it (RK45 by default).

Checks (exit status 1 if any fails): the Python forces vanish at vdamp's equilibrium (|residual| < 1e-4 N),
the Python road sampler reproduces vdamp's road input at every sample (< 1e-12 m), and the two pitch-rate
traces agree: max |Δ| ≤ 1e-3 of the trace's peak |wy| on every crossing.

Timing (one run of this script, both sides on the same machine): the Python time is the wall time of the
`solve_ivp` call of one crossing (from the equilibrium to the end of the log, output at the 100 Hz sample
instants; one call per crossing — it takes seconds). The Rust time is the median over `--repeat` runs of
`Simulation::run` (integration from the equilibrium into the 100 Hz log, preallocated buffer) measured with
`std::time::Instant` inside the `export_crossing --time` process; its set-up (`Simulation::new`: road
envelope and Newton equilibrium, which the Python side receives ready-made) is reported separately and in a
second, conservative ratio.

Run (from the repository root):
    python -m venv /tmp/bench && /tmp/bench/bin/pip install -r python/benchmarks/requirements.txt
    /tmp/bench/bin/python python/benchmarks/solve_ivp_model.py [--crossings 9] [--repeat 20]
        [--method RK45] [--rtol 1e-6] [--atol 1e-9] [--vdamp-step-ms 5]

Accuracy of the reference: at the default RK45 rtol 1e-6, atol 1e-9 (absolute, on states in m, rad, m/s,
rad/s and the dimensionless Dahl states) its pitch rate differs from a DOP853 run at rtol 1e-10, atol 1e-13
by ≤ 1.1e-6 of the peak (measured on the 8.73 km/h intact and front oil-empty crossings), about 100× below
the disagreement with vdamp at its 5 ms step, which is vdamp's own step error (it shrinks with
--vdamp-step-ms 1). LSODA at rtol 1e-6 fails on the front oil-empty crossing (it returns a wrong trace), so
it is not the default.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[2]
DOF = 7
TRACE_TOLERANCE = 1e-3  # max |Δwy| relative to the trace's peak |wy|
EQUILIBRIUM_TOLERANCE_N = 1e-4
ROAD_TOLERANCE_M = 1e-12


def degressive(v, knee, beta):
    """model.rs `degressive`: unit slope at 0, slope `beta` far above the knee (algebraic sigmoid)."""
    u = v / knee
    return knee * u / np.sqrt(1.0 + u * u) * (1.0 - beta) + beta * v


class Road:
    """The effective road tables of the front and rear tires, sampled as road.rs `EffectiveRoad::sample`."""

    def __init__(self, crossing):
        roads = crossing["roads"]
        self.grid = roads[0]["grid_m"]
        n = max(len(r["height"]) for r in roads)
        # Tables padded to one length; `length` keeps each table's own end (vdamp returns 0 from its last node).
        self.height = np.zeros((2, n + 1))
        self.slope = np.zeros((2, n + 1))
        self.length = np.zeros(4, dtype=int)
        self.start = np.zeros(4)
        for i in range(4):
            r = roads[i // 2]
            self.length[i] = len(r["height"])
            self.start[i] = r["start_m"]
        for k, r in enumerate(roads):
            self.height[k, : len(r["height"])] = r["height"]
            self.slope[k, : len(r["slope"])] = r["slope"]
        self.axle = np.array([0, 0, 1, 1])
        self.start_distance = np.array(crossing["start_distance"])
        self.speed = crossing["speed_mps"]

    def sample(self, t):
        """Effective height (m) and slope per corner at time `t`."""
        s = self.speed * t - self.start_distance
        u = (s - self.start) / self.grid
        valid = u >= 0.0
        idx = np.where(valid, u, 0.0).astype(int)
        valid &= idx + 1 < self.length
        idx = np.where(valid, idx, 0)
        f = u - idx
        h0 = self.height[self.axle, idx]
        h1 = self.height[self.axle, idx + 1]
        m0 = self.slope[self.axle, idx] * self.grid
        m1 = self.slope[self.axle, idx + 1] * self.grid
        f2 = f * f
        f3 = f2 * f
        z = (2 * f3 - 3 * f2 + 1) * h0 + (f3 - 2 * f2 + f) * m0 + (-2 * f3 + 3 * f2) * h1 + (f3 - f2) * m1
        dz = (
            (6 * f2 - 6 * f) * h0 + (3 * f2 - 4 * f + 1) * m0 + (-6 * f2 + 6 * f) * h1 + (3 * f2 - 2 * f) * m1
        ) / self.grid
        return np.where(valid, z, 0.0), np.where(valid, dz, 0.0)


class Model:
    """The five-mass model of model.rs, set up from the vehicle parameters and the damper states."""

    def __init__(self, vehicle, damper_state, g):
        self.g = g
        l = vehicle["wheelbase_m"]
        m = vehicle["mass_kg"]
        front, rear = vehicle["front"], vehicle["rear"]
        axles = [front, front, rear, rear]
        m_body = m - 2.0 * (front["unsprung_mass_kg"] + rear["unsprung_mass_kg"])
        a_body = (m * l * (1.0 - vehicle["front_axle_load_share"]) - 2.0 * rear["unsprung_mass_kg"] * l) / m_body
        md = vehicle["driver_mass_kg"]
        dx, dy = vehicle["driver_position_m"]
        self.mass = m_body + md
        shift_x, shift_y = md * dx / self.mass, md * dy / self.mass
        self.i_pitch = vehicle["body_pitch_inertia_kgm2"] + m_body * shift_x**2 + md * (dx - shift_x) ** 2
        self.i_roll = vehicle["body_roll_inertia_kgm2"] + m_body * shift_y**2 + md * (dy - shift_y) ** 2
        front_share = 1.0 - a_body / l
        nominal = np.array([front_share, front_share, 1.0 - front_share, 1.0 - front_share])
        col = lambda f: np.array([f(a) for a in axles], dtype=float)  # noqa: E731 (one column per corner)
        self.x = np.array([a_body, a_body, a_body - l, a_body - l]) - shift_x
        self.y = np.array([1, -1, 1, -1]) * col(lambda a: a["track_m"] / 2.0) - shift_y
        self.m_u = col(lambda a: a["unsprung_mass_kg"])
        self.preload = m_body * nominal / 2.0 * g
        self.k = col(lambda a: a["spring_rate_n_per_m"])
        self.prog = col(lambda a: a["spring"]["progression"] / (3.0 * a["spring"]["progression_travel_m"] ** 2))
        self.bump_clear = col(lambda a: a["spring"]["bump_stop_clearance_m"])
        self.rebound_clear = col(lambda a: a["spring"]["rebound_stop_clearance_m"])
        self.stop_c3 = col(lambda a: a["spring"]["stop_cubic_n_per_m3"])
        d = [a["damper"] for a in axles]
        self.comp_knee = np.array([x["compression_knee_mps"] for x in d])
        self.comp_beta = np.array([x["compression_high_speed_ratio"] for x in d])
        self.reb_knee = np.array([x["rebound_knee_mps"] for x in d])
        self.reb_beta = np.array([x["rebound_high_speed_ratio"] for x in d])
        self.reb_gain = np.array([x["rebound_gain"] for x in d])
        v_ref = np.array([x["reference_speed_mps"] for x in d])
        norm = (
            degressive(v_ref, self.comp_knee, self.comp_beta)
            + self.reb_gain * degressive(v_ref, self.reb_knee, self.reb_beta)
        ) / (2.0 * v_ref)
        self.c0 = col(lambda a: a["damping_ns_per_m"]) / norm * np.array(damper_state, dtype=float)
        self.friction = col(lambda a: a["friction_n"])
        self.presliding = col(lambda a: a["friction_presliding_m"])
        self.friction_gain = col(lambda a: a["friction_horizontal_gain"])
        self.k_arb = col(lambda a: a["anti_roll_bar_n_per_m"])
        self.k_t = col(lambda a: a["tire"]["vertical_stiffness_n_per_m"])
        self.c_t = col(lambda a: a["tire"]["vertical_damping_ns_per_m"])
        self.tire_preload = (self.preload + self.m_u * g) / self.k_t
        self.partner = np.array([1, 0, 3, 2])

    def rhs(self, t, y, road):
        """d/dt of [z, θ, φ, z_FL..z_RR, their velocities, ζ_FL..ζ_RR] (ζ: Dahl's normalised state)."""
        z, th, ph = y[0], y[1], y[2]
        vz, vth, vph = y[DOF], y[DOF + 1], y[DOF + 2]
        zw = y[3:DOF]
        vw = y[DOF + 3 : 2 * DOF]
        zeta = y[2 * DOF :]
        defl = zw - (z - self.x * th + self.y * ph)
        rate = vw - (vz - self.x * vth + self.y * vph)
        rz, slope = road.sample(t)
        pen = self.tire_preload + rz - zw
        tire = np.where(pen > 0.0, np.maximum(self.k_t * pen + self.c_t * (slope * road.speed - vw), 0.0), 0.0)
        level = self.friction + self.friction_gain * tire * (np.sqrt(slope * slope + 1e-6) - 1e-3)
        bump = np.maximum(defl - self.bump_clear, 0.0)
        rebound = np.maximum(-defl - self.rebound_clear, 0.0)
        spring = self.preload + self.k * defl * (1.0 + self.prog * defl * defl) + self.stop_c3 * (bump**3 - rebound**3)
        damper = self.c0 * np.where(
            rate >= 0.0,
            degressive(rate, self.comp_knee, self.comp_beta),
            self.reb_gain * degressive(rate, self.reb_knee, self.reb_beta),
        )
        arb = self.k_arb * (defl - defl[self.partner])
        f = spring + damper + level * zeta + arb
        dy = np.empty_like(y)
        dy[0:3] = y[DOF : DOF + 3]
        dy[3:DOF] = vw
        dy[DOF] = f.sum() / self.mass - self.g
        dy[DOF + 1] = -(self.x * f).sum() / self.i_pitch
        dy[DOF + 2] = (self.y * f).sum() / self.i_roll
        dy[DOF + 3 : 2 * DOF] = (tire - f) / self.m_u - self.g
        dy[2 * DOF :] = (rate - np.abs(rate) * zeta) / self.presliding
        return dy

    def residual_n(self, state, road):
        """Force residual at a state with relaxed friction at t = 0 (the equilibrium must make it vanish)."""
        y = np.concatenate([state, np.zeros(4)])
        dy = self.rhs(0.0, y, road)
        scale = np.concatenate([[self.mass, self.i_pitch, self.i_roll], self.m_u])
        return np.abs(dy[DOF : 2 * DOF] * scale).max()


def cargo_example():
    """Builds `export_crossing` (release) and returns the executable's path, as cargo reports it."""
    cmd = [
        "cargo", "build", "--release", "--locked", "-p", "vdamp-core", "--features", "serde",
        "--example", "export_crossing", "--message-format", "json",
    ]
    out = subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.PIPE, text=True).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable") and msg["target"]["name"] == "export_crossing":
            return msg["executable"]
    sys.exit("cargo did not report the export_crossing executable")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--crossings", type=int, default=9, help="how many of the exported crossings (1-9)")
    p.add_argument("--repeat", type=int, default=20, help="Rust runs per crossing for the median")
    p.add_argument("--method", default="RK45", help="solve_ivp method (RK45, LSODA, Radau, DOP853, ...)")
    p.add_argument("--rtol", type=float, default=1e-6)
    p.add_argument("--atol", type=float, default=1e-9)
    p.add_argument("--vdamp-step-ms", type=float, default=5.0, help="vdamp's RK4 step (must divide 10 ms)")
    args = p.parse_args()

    exe = cargo_example()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "crossings.json")
        step = ["--step-ms", str(args.vdamp_step_ms)]
        subprocess.run([exe, "--count", str(args.crossings), "--out", path, *step], check=True)
        with open(path) as f:
            doc = json.load(f)
    timing = json.loads(
        subprocess.run(
            [exe, "--count", str(args.crossings), "--time", "--repeat", str(args.repeat), *step],
            check=True, stdout=subprocess.PIPE, text=True,
        ).stdout
    )
    g = doc["g"]
    print(f"solve_ivp {args.method}, rtol {args.rtol:g}, atol {args.atol:g}; vdamp RK4 at "
          f"{timing['step_s'] * 1e3:g} ms, median of {timing['repeat']} runs")
    print(f"{'crossing':<28} {'python s':>9} {'nfev':>7} {'vdamp run ms':>12} {'setup ms':>9} {'ratio':>7} "
          f"{'max|Δwy| rad/s':>15} {'max/peak':>9} {'rms/peak':>9}")
    ok = True
    py_total = rs_run_total = rs_setup_total = 0.0
    worst_max = worst_rms = 0.0
    for crossing, rust in zip(doc["crossings"], timing["crossings"]):
        model = Model(crossing["vehicle"], crossing["scenario"]["damper_state"], g)
        road = Road(crossing)
        t = np.array(crossing["t"])
        wy_rust = np.array(crossing["wy"])
        eq = np.array(crossing["equilibrium"])
        residual = model.residual_n(eq, road)
        road_err = max(
            np.abs(np.stack(road.sample(ti), axis=1) - np.array(ri)).max()
            for ti, ri in zip(t, crossing["road_input"])
        )
        if residual > EQUILIBRIUM_TOLERANCE_N or road_err > ROAD_TOLERANCE_M:
            print(f"{crossing['label']}: equilibrium residual {residual:.2e} N, road error {road_err:.2e} m")
            ok = False
        y0 = np.concatenate([eq, np.zeros(4)])  # Dahl states relaxed, as vdamp starts its friction branches
        started = time.perf_counter()
        sol = solve_ivp(
            model.rhs, (t[0], t[-1]), y0, method=args.method, t_eval=t, rtol=args.rtol, atol=args.atol,
            args=(road,),
        )
        elapsed = time.perf_counter() - started
        if not sol.success:
            print(f"{crossing['label']}: solve_ivp failed: {sol.message}")
            ok = False
            continue
        wy = sol.y[DOF + 1]
        diff = np.abs(wy - wy_rust)
        peak = np.abs(wy_rust).max()
        rel_max, rel_rms = diff.max() / peak, np.sqrt(np.mean(diff**2)) / peak
        worst_max, worst_rms = max(worst_max, rel_max), max(worst_rms, rel_rms)
        ok &= rel_max <= TRACE_TOLERANCE
        py_total += elapsed
        rs_run_total += rust["run_s"]
        rs_setup_total += rust["setup_s"]
        print(f"{crossing['label']:<28} {elapsed:>9.3f} {sol.nfev:>7} {rust['run_s'] * 1e3:>12.3f} "
              f"{rust['setup_s'] * 1e3:>9.3f} {elapsed / rust['run_s']:>7.0f} {diff.max():>15.2e} "
              f"{rel_max:>9.2e} {rel_rms:>9.2e}")
    n = len(timing["crossings"])
    print(f"total over {n} crossings: solve_ivp {py_total:.2f} s, vdamp run {rs_run_total * 1e3:.2f} ms "
          f"(+ set-up {rs_setup_total * 1e3:.2f} ms)")
    print(f"speed ratio solve_ivp / vdamp: {py_total / rs_run_total:.0f}x integration only, "
          f"{py_total / (rs_run_total + rs_setup_total):.0f}x with vdamp's set-up (goal >= 500x)")
    print(f"pitch-rate agreement, worst crossing: max |Δ| {worst_max:.2e}, RMS {worst_rms:.2e} of the peak "
          f"(tolerance on max: {TRACE_TOLERANCE:g})")
    if not ok:
        print("FAILED: the two implementations disagree beyond the stated tolerances")
        sys.exit(1)


if __name__ == "__main__":
    main()
