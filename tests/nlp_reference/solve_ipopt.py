#!/usr/bin/env python3
"""Reference NLP solutions of lab2car's MPC problems, by IPOPT through CasADi.

Requirements (PyPI): casadi==3.8.2 (tests/nlp_reference/requirements.txt; the
wheel bundles IPOPT with MUMPS, numpy comes with it).

What this checks (issue: "on at least 20 reference problems, with and without
active constraints, the SQP solution's cost is within 1e-3 relative of a
reference NLP solution obtained another way, with constraint violation <= 1e-4"):
``tests/mpc_optimality.rs`` compares the library's SQP against the optima
written here.

Regenerate both data files (from the repository root):

    pip install -r tests/nlp_reference/requirements.txt
    cargo run --release --example dump_ocp        # -> tests/nlp_reference/problems.json
    python3 tests/nlp_reference/solve_ipopt.py    # -> tests/nlp_reference/solutions.json
    cargo test --release --test mpc_optimality -- --nocapture

``dump_ocp -- --settings SQP_ITERS ADMM_ITERS ADMM_TOL SQP_TOL [SCENE...]``
prints the library's merit per scene under other solver settings.
Arguments of this script: [problems.json [solutions.json [SCENE...]]].

``problems.json`` holds, per scene of ``tests/nlp_reference/scenes.rs``, the
OCP exactly as the library's SQP sees it (parameters, x0, maneuver arrays,
hard tubes per step, the curvature table's samples) and the library's
solution. This script formulates the SAME problem, independently of the
library's code, from the specification in ``src/mpc/ocp.rs``,
``src/mpc/model.rs``, ``src/mpc/curvature.rs`` and ``src/mpc/sqp.rs``:

* multiple shooting: decision variables u_k (k < N) and x_k (k = 1..N), the
  dynamics x_{k+1} = F(x_k, u_k) (classical RK4 with ``rk4_substeps``
  substeps, zero-order hold) as equality constraints;
* kappa(s): cubic Hermite interpolation of the table's kappa and dkappa/ds
  samples (held at the end values outside [0, length]); the segment index
  comes from floor(), whose derivative is zero, so the expression and its
  derivatives are exactly those of the C1 interpolant;
* cost: sum_k 1/2 sum_i w_i r_i^2 (tracking or cruise, lateral, heading,
  accel, steer, lateral acceleration, jerk, steer rate; terminal factor);
* rows: jerk, steer rate, the widened acceleration and steering boxes are
  plain (hard) bounds; every exact-penalty row g in [lo, hi] with weight w1
  gets a slack t >= 0 (g - hi <= t, lo - g <= t, cost w1 t), every soft box
  a slack e (g - soft_hi <= e, soft_lo - g <= e, cost w2/2 e^2). The
  smooth NLP's optimum is min over u of cost + sum psi(g), the library's
  merit (``sqp::merit``). The terminal stage's exact-penalty weights are
  times the terminal factor, the speed rows' times SPEED_SLACK_FACTOR.
* the speed within each step (the library's speed-dip row, the exact
  minimum of v_k + a_k t + jerk_k t^2 / 2 inside the step): in the NLP at
  DIP_SAMPLES - 1 interior samples sharing one L1 slack (smooth); the
  re-evaluation below prices the exact minimum as the library does.
* tubes: the C1 tubes of ``OcpContext::tube`` (src/mpc/ocp.rs, "C1
  tubes"): the piecewise-linear interpolant of the hard tube knots (CasADi
  linear interpolant, argument clamped to the knot range, so the end value
  is held), with every knot's corner rounded within TUBE_ROUNDING knot
  spacings of it, on the safe side (``round_corner``): a parabola tangent
  to both lines where rounding cuts into the free space, two cubic Hermite
  pieces through the knot where it would bulge out of it. The nearest
  knot's index comes from floor() (derivative zero) and its neighbours'
  values from a linear interpolant evaluated at that integer, so the
  expression and its derivatives are exactly those of the C1 curve.

Each problem is solved twice: warm-started from the library's solution and
cold-started from u = 0 (its rollout as the states); the better optimum is
the reference, and both are recorded. Every optimum is re-evaluated by a
single-shooting rollout of its u with the formulas above (``objective`` =
cost + penalty of that rollout, ``max_violation`` = the largest slack of an
exact-penalty row, the library's definition); the script also evaluates the
library's u the same way (``library_merit_here``), which must reproduce the
library's merit to rounding: that checks this formulation against the
library's.
"""

import json
import math
import os
import sys
import time

import casadi as ca
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
MIN_FRENET_FACTOR = 0.1
L2C_SOURCE_DOMAIN = 2
CORNER_SMOOTHING = 0.01  # src/mpc/ocp.rs CORNER_SMOOTHING
TUBE_ROUNDING = 0.25  # src/mpc/ocp.rs TUBE_ROUNDING
SPEED_SLACK_FACTOR = 10.0  # src/mpc/ocp.rs SPEED_SLACK_FACTOR
DIP_MARGIN = 0.05  # src/mpc/ocp.rs DIP_MARGIN
# Interior samples of each step at which the NLP bounds the speed (the
# library's speed-dip row is the exact minimum; see Ocp.dip_row).
DIP_SAMPLES = 64
DOMAIN_SLACK_FACTOR = 0.1  # src/mpc/ocp.rs DOMAIN_SLACK_FACTOR
ROW_NAMES = ["speed_dip", "speed", "lateral_accel", "frenet", "front", "rear", "tube"]


class Ocp:
    """One problem of problems.json, with its model, cost and rows."""

    def __init__(self, p):
        self.p = p
        self.N = p["horizon"]
        self.dt = p["dt"]
        prm = p["params"]
        self.prm = prm
        self.w = prm["weights"]
        veh = prm["vehicle"]
        self.L = veh["wheelbase"]
        self.FL = veh["front_length"]
        self.RL = veh["rear_length"]
        self.W = veh["width"]
        self.sub = min(max(int(prm["rk4_substeps"]), 1), 16)
        self.x0 = np.array(p["x0"], dtype=float)
        self.tracks = bool(p["tracks"])
        self.m = int(p["body_points"])
        # Curvature table: one linear interpolant on the segment index
        # returning (kappa_k, kappa_{k+1}, d_k, d_{k+1}); it is only ever
        # evaluated at integers, where it returns the samples exactly.
        c = p["curvature"]
        self.c_count = int(c["count"])
        self.c_h = c["spacing"]
        self.c_len = c["length"]
        kap = np.array(c["kappa"], dtype=float)
        dk = np.array(c["dkappa_ds"], dtype=float)
        if self.c_count >= 2 and self.c_h > 0:
            segs = self.c_count - 1
            grid = list(range(segs)) if segs >= 2 else [0.0, 1.0]
            vals = np.stack([kap[:-1], kap[1:], dk[:-1], dk[1:]], axis=1)
            if segs < 2:
                vals = np.vstack([vals, vals])
            self.c_interp = ca.interpolant(
                "kappa_samples", "linear", [grid], vals.flatten().tolist()
            )
        else:
            self.c_interp = None
        # Tubes: a parametric linear interpolant on the knots.
        self.kn = int(p["knot_count"])
        self.kh = p["knot_spacing"]
        self.tl = [np.array(r, dtype=float) for r in p["tube_left"]]
        self.tr = [np.array(r, dtype=float) for r in p["tube_right"]]
        if self.kn >= 2:
            grid = [j * self.kh for j in range(self.kn)]
            self.t_interp = ca.interpolant("tube", "linear", [grid], 1)
            # Knot j -> (g_{j-1}, g_j, g_{j+1}) (the end knot's own value
            # beyond the range: slope 0 there), on the grid 0..kn with one
            # extra point, so that every knot index is a segment's start and
            # the interpolant returns its samples exactly.
            self.n_interp = ca.interpolant("tube_knots", "linear", [list(range(self.kn + 1))], 3)
        self.build_step()

    # ---- model -------------------------------------------------------------

    def kappa(self, s):
        """kappa(s) of the Hermite table (curvature.rs, CurvatureTable::eval)."""
        if self.c_interp is None:
            return 0.0 * s
        h = self.c_h
        sc = ca.fmin(ca.fmax(s, 0.0), self.c_len)
        pos = sc / h
        k = ca.fmin(ca.floor(pos), self.c_count - 2)
        t = pos - k
        v = self.c_interp(k)
        k0, k1, d0, d1 = v[0], v[1], v[2], v[3]
        t2 = t * t
        t3 = t2 * t
        return (
            (2 * t3 - 3 * t2 + 1) * k0
            + (t3 - 2 * t2 + t) * h * d0
            + (-2 * t3 + 3 * t2) * k1
            + (t3 - t2) * h * d1
        )

    def f(self, x, u):
        """Continuous Frenet kinematic bicycle (model.rs)."""
        s, n, om, v, a, beta = x[0], x[1], x[2], x[3], x[4], x[5]
        kap = self.kappa(s)
        raw = 1 - kap * n
        factor = ca.if_else(raw > MIN_FRENET_FACTOR, raw, MIN_FRENET_FACTOR)
        sdot = v * ca.cos(om) / factor
        return ca.vertcat(
            sdot,
            v * ca.sin(om),
            v * ca.tan(beta) / self.L - kap * sdot,
            a,
            u[0],
            u[1],
        )

    def build_step(self):
        x = ca.MX.sym("x", 6)
        u = ca.MX.sym("u", 2)
        h = self.dt / self.sub
        y = x
        for _ in range(self.sub):
            k1 = self.f(y, u)
            k2 = self.f(y + 0.5 * h * k1, u)
            k3 = self.f(y + 0.5 * h * k2, u)
            k4 = self.f(y + h * k3, u)
            y = y + h / 6 * (k1 + 2 * (k2 + k3) + k4)
        self.F = ca.Function("F", [x, u], [y])

    def rollout(self, U):
        X = [self.x0]
        for k in range(self.N):
            X.append(np.array(self.F(X[-1], U[k])).flatten())
        return np.array(X)

    # ---- boxes, cost, rows ---------------------------------------------------

    def accel_box(self, k):
        t = k * self.dt
        a0 = self.x0[4]
        pr = self.prm
        return (min(pr["accel_min"], a0 + t * pr["jerk_max"]), max(pr["accel_max"], a0 + t * pr["jerk_min"]))

    def steer_box(self, k):
        t = k * self.dt
        b0 = self.x0[5]
        pr = self.prm
        return (
            min(-pr["steer_max"], b0 + t * pr["steer_rate_max"]),
            max(pr["steer_max"], b0 - t * pr["steer_rate_max"]),
        )

    def stage_cost(self, k, x, u):
        w = self.w
        N = self.N
        c = 0
        if k >= 1:
            fct = w["terminal"] if k >= N else 1.0
            kk = min(k, N)
            if self.tracks:
                c += 0.5 * fct * w["progress"] * (x[0] - self.p["s_ref"][kk]) ** 2
                c += 0.5 * fct * w["speed_ref"] * (x[3] - self.p["v_ref"][kk]) ** 2
                c += 0.5 * fct * w["accel_ref"] * (x[4] - self.p["a_ref"][kk]) ** 2
            else:
                c += 0.5 * fct * w["cruise"] * (x[3] - self.p["speed_limit"]) ** 2
            c += 0.5 * fct * w["lateral"] * x[1] ** 2
            c += 0.5 * fct * w["heading"] * x[2] ** 2
            c += 0.5 * fct * w["accel"] * x[4] ** 2
            c += 0.5 * fct * w["steer"] * x[5] ** 2
            c += 0.5 * fct * w["lateral_accel"] * self.lat_acc(x) ** 2
        if k < N:
            c += 0.5 * w["jerk"] * u[0] ** 2 + 0.5 * w["steer_rate"] * u[1] ** 2
        return c

    def lat_acc(self, x):
        return x[3] ** 2 * ca.tan(x[5]) / self.L

    def tube(self, k, side, s):
        row = (self.tl if side == 0 else self.tr)[k]
        if self.kn == 0 or not (self.kh > 0):
            return None
        if self.kn == 1:
            return float(row[0]) + 0 * s if math.isfinite(row[0]) else None
        if not np.all(np.isfinite(row[: self.kn])):
            # Not in the reference data (checked in main); the library frees
            # the row on segments with an infinite knot.
            raise ValueError("infinite tube knot")
        sc = ca.fmin(ca.fmax(s, 0.0), (self.kn - 1) * self.kh)
        pl = self.t_interp(sc, ca.DM(row[: self.kn]))
        # The C1 corner at the nearest knot j (src/mpc/ocp.rs round_corner).
        g = row[: self.kn]
        nb = np.stack([np.concatenate([g[:1], g[:-1]]), g, np.concatenate([g[1:], g[-1:]])], axis=1)
        nb = np.vstack([nb, nb[-1:]])
        h = self.kh
        w = TUBE_ROUNDING * h
        j = ca.fmin(ca.fmax(ca.floor(s / h + 0.5), 0), self.kn - 1)
        r = s - j * h
        v = self.n_interp(j, ca.DM(nb.flatten().tolist()))
        gl, gj, gr = v[0], v[1], v[2]
        ml = (gj - gl) / h
        mr = (gr - gj) / h
        dm = mr - ml
        t = r + w
        parabola = gj - ml * w + ml * t + dm * t * t / (4 * w)
        mid = 0.5 * (ml + mr)
        tl = (r + w) / w
        tr = r / w
        hermite = ca.if_else(
            r <= 0,
            gj + ml * r + w * (mid - ml) * (tl * tl * tl - tl * tl),
            gj + mr * r + w * (mid - mr) * tr * (1 - tr) * (1 - tr),
        )
        cuts = dm <= 0 if side == 0 else dm >= 0
        corner = ca.if_else(cuts, parabola, hermite)
        return ca.if_else(ca.fabs(r) < w, corner, pl)

    def rows(self, k, x):
        """Exact-penalty rows of stage k >= 1: (name, g, lo, hi, soft_lo, soft_hi, w1, w2)."""
        N = self.N
        kk = min(k, N)
        w = self.w
        pr = self.prm
        inf = math.inf
        out = []
        s, n, om, v = x[0], x[1], x[2], x[3]
        out.append(("speed", v, 0.0, inf, -inf, self.p["speed_limit"], SPEED_SLACK_FACTOR * w["hard_slack"], w["speed_limit"]))
        la = pr["lateral_accel_max"]
        out.append(("lateral_accel", self.lat_acc(x), -la, la, -inf, inf, w["hard_slack"], 0.0))
        out.append(("frenet", self.kappa(s) * n, -inf, 1 - MIN_FRENET_FACTOR, -inf, inf, w["hard_slack"], 0.0))
        upper = self.p["s_upper"][kk]
        if math.isfinite(upper):
            if self.p["upper_source"][kk] == L2C_SOURCE_DOMAIN:
                g = s
            else:
                # Leading front corner (src/mpc/ocp.rs): + W/2 sqrt(sin^2 + eps^2).
                g = s + self.FL * ca.cos(om) + 0.5 * self.W * ca.sqrt(ca.sin(om) ** 2 + CORNER_SMOOTHING ** 2)
                if k >= N:
                    b = -pr["fallback_accel"]
                    g = g + v * v / (2 * b)
            wf = w["hard_slack"] * (DOMAIN_SLACK_FACTOR if self.p["upper_source"][kk] == L2C_SOURCE_DOMAIN else 1.0)
            out.append(("front", g, -inf, upper, -inf, inf, wf, 0.0))
        lower = self.p["s_lower"][kk]
        if math.isfinite(lower):
            out.append(("rear", s - self.RL * ca.cos(om) - 0.5 * self.W * ca.sqrt(ca.sin(om) ** 2 + CORNER_SMOOTHING ** 2), lower, inf, -inf, inf, w["hard_slack"], 0.0))
        half = 0.5 * self.W
        cl = pr["soft_clearance"]
        mm = max(self.m, 2)
        for j in range(min(self.m, 6)):
            d = -self.RL + (self.FL + self.RL) * j / (mm - 1)
            at = s + d * ca.cos(om)
            lat = n + d * ca.sin(om)
            for side in range(2):
                gam = self.tube(kk, side, at)
                if gam is None:
                    continue
                g = lat - gam
                if side == 0:
                    out.append(("tube", g, -inf, -half, -inf, -half - cl, w["hard_slack"], w["soft_tube"]))
                else:
                    out.append(("tube", g, half, inf, half + cl, inf, w["hard_slack"], w["soft_tube"]))
        if k >= N:
            # Terminal stage: the exact-penalty weights times the terminal
            # factor, like its cost weights (src/mpc/ocp.rs stage_rows).
            f = max(w["terminal"], 1.0)
            out = [(nm, g, lo, hi, slo, shi, w1 * f, w2) for (nm, g, lo, hi, slo, shi, w1, w2) in out]
        return out

    def dip_row(self, k, x, u):
        """The library's speed-dip row of step k < N at a numeric (x_k, u_k)
        (src/mpc/ocp.rs, "Speed within a step"): the speed's minimum
        v + a t + jerk t^2 / 2 at t = -a / jerk when a < 0 < jerk and t lies
        in [DIP_MARGIN dt, (1 - DIP_MARGIN) dt]; otherwise None."""
        a, j = float(x[4]), float(u[0])
        if not (a < 0.0 < j and self.dt > 0.0):
            return None
        t = -a / j
        if not (DIP_MARGIN * self.dt <= t <= (1.0 - DIP_MARGIN) * self.dt):
            return None
        w1 = SPEED_SLACK_FACTOR * self.w["hard_slack"]
        return ("speed_dip", float(x[3]) + a * t + 0.5 * j * t * t, 0.0, math.inf, -math.inf, math.inf, w1, 0.0)

    # ---- evaluation of a control sequence (single shooting) ------------------

    def evaluate(self, U):
        """(cost, penalty, max slack, hard-limit violation, active classes) of U's rollout."""
        X = self.rollout(U)
        cost = 0.0
        pen = 0.0
        worst = 0.0
        limit_viol = 0.0
        active = set()
        pr = self.prm
        for k in range(self.N + 1):
            x = X[k]
            u = U[k] if k < self.N else np.zeros(2)
            cost += float(self.stage_cost(k, x, u))
            tol = 1e-4
            dip = self.dip_row(k, x, u) if k < self.N else None
            if dip is not None:
                g, w1 = dip[1], dip[6]
                hard = max(-g, 0.0)
                pen += w1 * hard
                worst = max(worst, hard)
                if g <= tol:
                    active.add("speed_dip")
            if k < self.N:
                limit_viol = max(limit_viol, u[0] - pr["jerk_max"], pr["jerk_min"] - u[0])
                limit_viol = max(limit_viol, abs(u[1]) - pr["steer_rate_max"])
                if u[0] >= pr["jerk_max"] - tol or u[0] <= pr["jerk_min"] + tol:
                    active.add("jerk")
                if abs(u[1]) >= pr["steer_rate_max"] - tol:
                    active.add("steer_rate")
            if k == 0:
                continue
            alo, ahi = self.accel_box(k)
            blo, bhi = self.steer_box(k)
            limit_viol = max(limit_viol, x[4] - ahi, alo - x[4], x[5] - bhi, blo - x[5])
            if x[4] >= ahi - tol or x[4] <= alo + tol:
                active.add("accel")
            if x[5] >= bhi - tol or x[5] <= blo + tol:
                active.add("steer")
            for (name, g, lo, hi, slo, shi, w1, w2) in self.rows(k, x):
                g = float(g)
                hard = max(lo - g, g - hi, 0.0)
                soft = max(slo - g, g - shi, 0.0)
                pen += 0.5 * w2 * soft * soft + w1 * hard
                worst = max(worst, hard)
                if g <= lo + tol or g >= hi - tol:
                    active.add(name if name != "tube" else "tube_hard")
                if g < slo - tol or g > shi + tol:
                    active.add(name + "_soft")
        return cost, pen, worst, max(limit_viol, 0.0), sorted(active), X

    # ---- the smooth NLP ----------------------------------------------------

    def solve(self, U0, X0, label):
        N = self.N
        pr = self.prm
        opti_x = []  # (sym, lb, ub, init)
        g_list = []
        lbg = []
        ubg = []
        J = 0

        def var(n, lb, ub, init):
            v = ca.MX.sym("v%d" % len(opti_x), n)
            opti_x.append((v, lb, ub, init))
            return v

        U = []
        Xs = [ca.DM(self.x0)]
        for k in range(N):
            U.append(
                var(2, [pr["jerk_min"], -pr["steer_rate_max"]], [pr["jerk_max"], pr["steer_rate_max"]], list(U0[k]))
            )
        for k in range(1, N + 1):
            alo, ahi = self.accel_box(k)
            blo, bhi = self.steer_box(k)
            lb = [-math.inf, -math.inf, -math.inf, -math.inf, alo, blo]
            ub = [math.inf, math.inf, math.inf, math.inf, ahi, bhi]
            Xs.append(var(6, lb, ub, list(X0[k])))
        for k in range(N):
            g_list.append(self.F(Xs[k], U[k]) - Xs[k + 1])
            lbg += [0.0] * 6
            ubg += [0.0] * 6
        for k in range(N + 1):
            x = Xs[k]
            u = U[k] if k < N else ca.DM.zeros(2)
            J += self.stage_cost(k, x, u)
            if k < N:
                # The speed within step k, v_k + a_k t + jerk_k t^2 / 2 >= 0,
                # at DIP_SAMPLES - 1 interior samples with one L1 slack (the
                # library prices the exact minimum; between samples the NLP
                # may dip by at most jerk (dt / DIP_SAMPLES)^2 / 8).
                t = var(1, [0.0], [math.inf], [1e-3])
                J += SPEED_SLACK_FACTOR * self.w["hard_slack"] * t
                for i in range(1, DIP_SAMPLES):
                    tau = self.dt * i / DIP_SAMPLES
                    g_list.append(-(x[3] + x[4] * tau + 0.5 * u[0] * tau * tau) - t)
                    lbg.append(-math.inf)
                    ubg.append(0.0)
            if k == 0:
                continue
            # Start values of the slacks: the row distances at X0.
            x_num = X0[k]
            rows_num = self.rows(k, x_num)
            for (name, g, lo, hi, slo, shi, w1, w2), rn in zip(self.rows(k, x), rows_num):
                gn = float(rn[1])
                if math.isfinite(lo) or math.isfinite(hi):
                    t = var(1, [0.0], [math.inf], [max(lo - gn, gn - hi, 0.0) + 1e-3])
                    J += w1 * t
                    if math.isfinite(hi):
                        g_list.append(g - hi - t)
                        lbg.append(-math.inf)
                        ubg.append(0.0)
                    if math.isfinite(lo):
                        g_list.append(lo - g - t)
                        lbg.append(-math.inf)
                        ubg.append(0.0)
                if w2 > 0 and (math.isfinite(slo) or math.isfinite(shi)):
                    e = var(1, [-math.inf], [math.inf], [max(slo - gn, gn - shi, 0.0)])
                    J += 0.5 * w2 * e * e
                    if math.isfinite(shi):
                        g_list.append(g - shi - e)
                        lbg.append(-math.inf)
                        ubg.append(0.0)
                    if math.isfinite(slo):
                        g_list.append(slo - g - e)
                        lbg.append(-math.inf)
                        ubg.append(0.0)
        z = ca.vertcat(*[v for (v, _, _, _) in opti_x])
        lbz = sum([list(lb) for (_, lb, _, _) in opti_x], [])
        ubz = sum([list(ub) for (_, _, ub, _) in opti_x], [])
        z0 = sum([list(i) for (_, _, _, i) in opti_x], [])
        # Start strictly inside the hard bounds.
        z0 = [min(max(v, lo), hi) for v, lo, hi in zip(z0, lbz, ubz)]
        nlp = {"x": z, "f": J, "g": ca.vertcat(*g_list)}
        opts = {
            "ipopt.tol": 1e-10,
            "ipopt.acceptable_tol": 1e-8,
            "ipopt.constr_viol_tol": 1e-10,
            "ipopt.max_iter": 3000,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "print_time": False,
        }
        solver = ca.nlpsol("nlp_" + label, "ipopt", nlp, opts)
        t0 = time.time()
        sol = solver(x0=z0, lbx=lbz, ubx=ubz, lbg=lbg, ubg=ubg)
        elapsed = time.time() - t0
        st = solver.stats()
        zs = np.array(sol["x"]).flatten()
        Uopt = zs[: 2 * N].reshape(N, 2)
        gv = np.array(sol["g"]).flatten()
        lbg_a = np.array(lbg)
        ubg_a = np.array(ubg)
        viol = float(np.max(np.maximum(np.maximum(lbg_a - gv, gv - ubg_a), 0.0))) if len(gv) else 0.0
        bviol = float(np.max(np.maximum(np.maximum(np.array(lbz) - zs, zs - np.array(ubz)), 0.0)))
        cost, pen, worst, limit_viol, active, X = self.evaluate(Uopt)
        return {
            "status": st["return_status"],
            "iterations": int(st["iter_count"]),
            "seconds": elapsed,
            "ipopt_objective": float(sol["f"]),
            "nlp_constraint_violation": max(viol, bviol),
            "objective": cost + pen,
            "cost": cost,
            "penalty": pen,
            "max_violation": worst,
            "limit_violation": limit_viol,
            "active": active,
            "u": Uopt.tolist(),
        }


def main():
    if ca.__version__ != "3.8.2":
        print("warning: casadi %s, the data was generated with 3.8.2" % ca.__version__, file=sys.stderr)
    src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "problems.json")
    dst = sys.argv[2] if len(sys.argv) > 2 else os.path.join(HERE, "solutions.json")
    only = set(sys.argv[3:])
    with open(src) as fh:
        data = json.load(fh)
    out = []
    for p in data["problems"]:
        if only and p["name"] not in only:
            continue
        ocp = Ocp(p)
        lib = p["library"]
        U_lib = np.array(lib["u"], dtype=float)
        c, pen, worst, lv, active, X_lib = ocp.evaluate(U_lib)
        here = c + pen
        warm = ocp.solve(U_lib, X_lib, "warm")
        U_zero = np.zeros((ocp.N, 2))
        cold = ocp.solve(U_zero, ocp.rollout(U_zero), "cold")
        best = min((warm, cold), key=lambda r: r["objective"] + 1e3 * r["max_violation"])
        rec = {
            "name": p["name"],
            "objective": best["objective"],
            "max_violation": best["max_violation"],
            "status": best["status"],
            "start": "warm" if best is warm else "cold",
            "active": best["active"],
            "u": best["u"],
            "library_merit": lib["merit"],
            "library_merit_here": here,
            "library_max_violation_here": worst,
            "warm": {k: v for k, v in warm.items() if k != "u"},
            "cold": {k: v for k, v in cold.items() if k != "u"},
        }
        out.append(rec)
        rel = (lib["merit"] - best["objective"]) / abs(best["objective"])
        print(
            "%-26s ref %.10e (%s %s/%s, %d+%d it) lib %.10e here %.3e rel %+.2e viol %.1e active %s"
            % (
                p["name"],
                best["objective"],
                rec["start"],
                warm["status"][:8],
                cold["status"][:8],
                warm["iterations"],
                cold["iterations"],
                lib["merit"],
                (here - lib["merit"]) / max(abs(lib["merit"]), 1e-300),
                rel,
                best["max_violation"],
                ",".join(best["active"]),
            ),
            flush=True,
        )
    with open(dst, "w") as fh:
        json.dump(
            {
                "generator": "python3 tests/nlp_reference/solve_ipopt.py",
                "casadi": ca.__version__,
                "solutions": out,
            },
            fh,
            indent=1,
        )
        fh.write("\n")
    print("wrote %d solutions to %s" % (len(out), dst))


if __name__ == "__main__":
    main()
