/* The book's "Explore" chapter (notebooks/explore.ipynb): interactive figures, offline.
 *
 * Reads the data the build computed with granlib (one JSON block, #granlib-explore-data) and
 * the models' equations generated from granlib's sympy derivations (window.GranlibSingleModel
 * and window.GranlibDoubleModel, written by granlib.chapters.explore.single_model_js and
 * double_model_js), and draws with the plotly bundle served from the book's own _static folder.
 *
 * Single pendulum: any impact case is simulated here -- the generated right-hand side, Eq. (5)
 * with the resistance of Eq. (1)-(4), integrated with classical RK4 at a fixed step in each of
 * the paper's two phases, the end of each phase located by re-stepping from the last step
 * (regula falsi on the step size).  Double pendulum: any impact case too, at any impact
 * angles and rates of the sliders' range -- granlib.solvers.events.run_regimes' event-driven regimes
 * (free, sliding, stick; the MLCP at each switch), each regime's right-hand side integrated
 * here with RK4 at a fixed step and each end located by re-stepping.  On a point of the
 * build's grid, granlib's exact solution (computed by the build) is drawn under the page's
 * curves and its stopping time shown beside the page's; the map shows the build's grid, and a
 * click on one of its cells loads that case.
 */
(function () {
  "use strict";

  // ---------------------------------------------------------------------------------------
  // the single pendulum, simulated in the page
  // ---------------------------------------------------------------------------------------

  const M = window.GranlibSingleModel;
  const P = M.params;
  const DEG = Math.PI / 180;

  /** Resistance (F_x, F_z) (N) at E with the signs of V_E frozen to (sx, sz). */
  function force(q, dq, q0, sx, sz) {
    const k = M.kinematics(q, dq, P.L, q0);
    const z = k[0];
    if (!P.resistance || z <= 0) return [0, 0];
    const law = sz > 0 ? M.force_plunging : (sz < 0 ? M.force_withdrawing : M.force_level);
    return law(sx, k[2], k[3], z, Math.tan(q), Math.cos(q), P.d_c, P.rho, P.g, P.beta,
               P.eta_h, P.eta_vp, P.lam_p, P.eta_vw, P.lam_w);
  }

  /** q'' of Eq. (5). */
  function acceleration(q, dq, q0, sx, sz) {
    const d = M.dynamics(q, dq, P.m, P.L, q0, P.g);
    const f = force(q, dq, q0, sx, sz);
    return (d[1] + d[2] * f[0] + d[3] * f[1]) / d[0];
  }

  /** One classical RK4 step of length h from (q, dq). */
  function rk4(q, dq, h, q0, sx, sz) {
    const a1 = acceleration(q, dq, q0, sx, sz);
    const q2 = q + 0.5 * h * dq, v2 = dq + 0.5 * h * a1;
    const a2 = acceleration(q2, v2, q0, sx, sz);
    const q3 = q + 0.5 * h * v2, v3 = dq + 0.5 * h * a2;
    const a3 = acceleration(q3, v3, q0, sx, sz);
    const q4 = q + h * v3, v4 = dq + h * a3;
    const a4 = acceleration(q4, v4, q0, sx, sz);
    return [q + h / 6 * (dq + 2 * v2 + 2 * v3 + v4), dq + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)];
  }

  /** The three ends of a phase (granlib.models.single._events_phase), each positive inside it:
   * q' leaves its side ("q' = 0"), q leaves its side ("q = 0", the vertical), the tip rises
   * above the surface by more than round-off ("leave"). sign(V_Ex) = sign(q'),
   * sign(V_Ez) = -sign(q') sign(q). */
  function phaseEnds(y, q0, sx, sz) {
    const sRate = sx, sAngle = -sz * sx;
    return [sRate * y[1], sAngle * y[0], M.kinematics(y[0], y[1], P.L, q0)[0] + P.surface_tol * P.L];
  }
  const END_NAMES = ["q' = 0", "q = 0", "leave"];

  /** Step size s in (0, h] at which end function `which` reaches zero from the state y
   * (regula falsi, Illinois variant, on the RK4 step from y). */
  function locate(y, h, q0, sx, sz, which, gLeft, gRight) {
    let a = 0, b = h, fa = gLeft, fb = gRight, side = 0;
    for (let i = 0; i < 200 && b - a > 1e-16; i++) {
      const s = (a * fb - b * fa) / (fb - fa);
      const c = Math.min(Math.max(s, a + 1e-3 * (b - a)), b - 1e-3 * (b - a));
      const fc = phaseEnds(rk4(y[0], y[1], c, q0, sx, sz), q0, sx, sz)[which];
      if (fc > 0) {
        a = c; fa = fc;
        if (side === -1) fb /= 2;
        side = -1;
      } else {
        b = c; fb = fc;
        if (side === 1) fa /= 2;
        side = 1;
      }
      if (fc === 0) break;
    }
    return b;   // the end of the bracket, where the end function is <= 0
  }

  /** One phase from (t0, y0) with frozen signs; returns {status (0 end, 1 t_max, 2 the tip
   * left the bed), t, y, reason, ts, qs, dqs}. */
  function phase(y0, t0, q0, sx, sz, h, tMax, every) {
    let y = y0.slice(), t = t0, g = phaseEnds(y, q0, sx, sz);
    const ts = [t], qs = [y[0]], dqs = [y[1]];
    const nMax = Math.max(1, Math.ceil((tMax - t0) / h * (1 - 1e-12)));
    for (let i = 0; i < nMax; i++) {
      const last = i === nMax - 1;
      const hi = last ? tMax - t : h;
      const yNew = rk4(y[0], y[1], hi, q0, sx, sz);
      const gNew = phaseEnds(yNew, q0, sx, sz);
      let first = -1, sFirst = Infinity;
      for (let j = 0; j < 3; j++) {
        if (g[j] > 0 && gNew[j] <= 0) {
          const s = locate(y, hi, q0, sx, sz, j, g[j], gNew[j]);
          if (s < sFirst) { sFirst = s; first = j; }
        }
      }
      if (first >= 0) {
        const yEnd = rk4(y[0], y[1], sFirst, q0, sx, sz);
        if (first === 0) yEnd[1] = 0;   // on the zero the end located, as granlib does
        if (first === 1) yEnd[0] = 0;
        const tEnd = t + sFirst;
        ts.push(tEnd); qs.push(yEnd[0]); dqs.push(yEnd[1]);
        return {status: first === 2 ? 2 : 0, t: tEnd, y: yEnd, reason: END_NAMES[first],
                ts: ts, qs: qs, dqs: dqs};
      }
      y = yNew; g = gNew;
      t = last ? tMax : t0 + (i + 1) * h;
      if ((i + 1) % every === 0 || last) { ts.push(t); qs.push(y[0]); dqs.push(y[1]); }
    }
    return {status: 1, t: t, y: y, reason: "t_max", ts: ts, qs: qs, dqs: dqs};
  }

  /** granlib.models.single.stop_kind: "rest" if the static resistance can hold the rod at q. */
  function stopKind(q, q0) {
    const z = M.kinematics(q, 0, P.L, q0)[0];
    const d = M.dynamics(q, 0, P.m, P.L, q0, P.g);
    const torqueG = d[1], leverX = d[2], leverZ = d[3];
    let lowest = 0, highest = 0;
    if (z > 0 && P.resistance) {
      const c = Math.cos(q);
      const sh = M.static_bounds(z, c, P.d_c, P.rho, P.g, P.eta_h, P.eta_vp, P.lam_p)[0];
      const sp = M.static_bounds(z, c, P.d_c, P.rho, P.g, P.eta_h, P.eta_vp, P.lam_p)[1];
      const sw = M.static_bounds(z, c, P.d_c, P.rho, P.g, P.eta_h, P.eta_vw, P.lam_w)[1];
      const e1 = leverZ * -sp, e2 = leverZ * sw;
      lowest = -Math.abs(leverX) * sh + Math.min(e1, e2);
      highest = Math.abs(leverX) * sh + Math.max(e1, e2);
    }
    return (lowest <= -torqueG && -torqueG <= highest) ? "rest" : "turning point";
  }

  /** The paper's two phases, plunging then withdrawing (granlib.models.single.simulate_single with
   * method "events", its right-hand side integrated here with RK4 at step h).  Returns
   * {status, tStop (s or null), stop (code of granlib.chapters.explore.STOP_KINDS), t, q (deg), dq}. */
  function simulateSingle(q0Deg, dq0, h, every) {
    h = h || P.step;
    every = every || 5;
    const q0 = q0Deg * DEG;
    let y = [q0, dq0], t = 0, result = null;
    const t_ = [], q_ = [], dq_ = [], phases = [];
    const PHASES = [["plunging", -1, 1], ["withdrawing", -1, -1]];
    for (let k = 0; k < PHASES.length; k++) {
      const [regime, sx, sz] = PHASES[k];
      result = phase(y, t, q0, sx, sz, h, P.t_max, every);
      for (let i = (k === 0 ? 0 : 1); i < result.ts.length; i++) {
        t_.push(result.ts[i]); q_.push(result.qs[i] / DEG); dq_.push(result.dqs[i]);
      }
      phases.push({regime: regime, start: t, end: result.t, reason: result.reason});
      t = result.t; y = result.y;
      // the paper's While loop: a plunge that ends at rest before the vertical is the stop
      if (result.status !== 0 || Math.abs(y[1]) < P.rate_zero) break;
    }
    const status = result.status;
    let stop = status === 2 ? 2 : 3;
    if (status === 0) stop = stopKind(y[0], q0) === "rest" ? 1 : 0;
    return {status: status, tStop: status === 0 ? t : null, stop: stop, t: t_, q: q_, dq: dq_,
            phases: phases, end: t};
  }

  // ---------------------------------------------------------------------------------------
  // the double pendulum, simulated in the page: granlib.solvers.events.run_regimes (the exact,
  // event-driven regimes free / sliding / stick, the MLCP at each switch) with the regime's
  // right-hand side integrated by RK4 at a fixed step and each end located by re-stepping
  // ---------------------------------------------------------------------------------------

  const DM = window.GranlibDoubleModel;
  const DP = DM ? DM.params : null;

  function solve2(a11, a12, a21, a22, r1, r2) {
    const det = a11 * a22 - a12 * a21;
    return [(r1 * a22 - a12 * r2) / det, (a11 * r2 - a21 * r1) / det];
  }

  /** granlib.models.double.regime_terms: everything a regime needs at state y. */
  function regimeTerms(y, q10, q20, mx, mz) {
    const [q1, q2, dq1, dq2] = y;
    const [a11, a12, a21, a22, b1, b2, B11, B12, B21, B22] = DM.dynamics(
      q1, q2, dq1, dq2, DP.m1, DP.m2, DP.L1, DP.L2, q10, q20, DP.g);
    const [J11, J12, J21, J22, jdx, jdz] = DM.velocity_jacobian(q1, q2, dq1, dq2, DP.L1, DP.L2,
                                                                 q10, q20);
    const k = DM.kinematics(q1, q2, dq1, dq2, DP.L1, DP.L2, q10, q20);
    const z = k[0], vx = k[2], vz = k[3];
    const [u1, u2] = solve2(a11, a12, a21, a22, b1, b2);
    const [m11, m21] = solve2(a11, a12, a21, a22, B11, B21);
    const [m12, m22] = solve2(a11, a12, a21, a22, B12, B22);
    const a0x = J11 * u1 + J12 * u2 + jdx, a0z = J21 * u1 + J22 * u2 + jdz;
    const w11 = J11 * m11 + J12 * m21, w12 = J11 * m12 + J12 * m22;
    const w21 = J21 * m11 + J22 * m21, w22 = J21 * m12 + J22 * m22;
    let fx = 0, fz = 0;
    if (DP.resistance && z > 0) {
      const law = mz > 0 ? M.force_plunging : (mz < 0 ? M.force_withdrawing : M.force_level);
      [fx, fz] = law(mx, vx, vz, z, Math.tan(q2), Math.cos(q2), DP.d_c, DP.rho, DP.g, DP.beta,
                     DP.eta_h, DP.eta_vp, DP.lam_p, DP.eta_vw, DP.lam_w);
    }
    if (mx === 0 && mz === 0) [fx, fz] = solve2(w11, w12, w21, w22, -a0x, -a0z);
    else if (mx === 0) fx = -(a0x + w12 * fz) / w11;
    else if (mz === 0) fz = -(a0z + w21 * fx) / w22;
    let sx = 0, sp = 0, sw = 0;
    if (DP.resistance && z > 0) {
      const c = Math.cos(q2);
      sx = M.static_bounds(z, c, DP.d_c, DP.rho, DP.g, DP.eta_h, DP.eta_vp, DP.lam_p)[0];
      sp = M.static_bounds(z, c, DP.d_c, DP.rho, DP.g, DP.eta_h, DP.eta_vp, DP.lam_p)[1];
      sw = M.static_bounds(z, c, DP.d_c, DP.rho, DP.g, DP.eta_h, DP.eta_vw, DP.lam_w)[1];
    }
    return {u: [u1, u2], m: [m11, m12, m21, m22], a0: [a0x, a0z], W: [[w11, w12], [w21, w22]],
            F: [fx, fz], sx: sx, sp: sp, sw: sw, V: [vx, vz], z: z,
            A: [[a11, a12], [a21, a22]], J: [[J11, J12], [J21, J22]]};
  }

  function regimeRate(y, q10, q20, mx, mz) {
    const r = regimeTerms(y, q10, q20, mx, mz);
    return [y[2], y[3], r.u[0] + r.m[0] * r.F[0] + r.m[1] * r.F[1],
            r.u[1] + r.m[2] * r.F[0] + r.m[3] * r.F[1]];
  }

  function rk4Double(y, h, q10, q20, mx, mz) {
    const k1 = regimeRate(y, q10, q20, mx, mz);
    const y2 = y.map((v, i) => v + 0.5 * h * k1[i]);
    const k2 = regimeRate(y2, q10, q20, mx, mz);
    const y3 = y.map((v, i) => v + 0.5 * h * k2[i]);
    const k3 = regimeRate(y3, q10, q20, mx, mz);
    const y4 = y.map((v, i) => v + h * k3[i]);
    const k4 = regimeRate(y4, q10, q20, mx, mz);
    return y.map((v, i) => v + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]));
  }

  /** 2-norm condition number of a 1 x 1 or 2 x 2 matrix (numpy.linalg.cond). */
  function cond(A) {
    if (A.length === 1) return A[0][0] === 0 ? Infinity : 1;
    const [[a, b], [c, d]] = A;
    const s = a * a + b * b + c * c + d * d, det = Math.abs(a * d - b * c);
    const root = Math.sqrt(Math.max(s * s - 4 * det * det, 0));
    const big = Math.sqrt((s + root) / 2), small = Math.sqrt(Math.max((s - root) / 2, 0));
    return small === 0 ? Infinity : big / small;
  }

  function solveSmall(A, r) {
    if (A.length === 1) return [r[0] / A[0][0]];
    return solve2(A[0][0], A[0][1], A[1][0], A[1][1], r[0], r[1]);
  }

  /** granlib.solvers.events.mlcp: the new modes of the components in `zero` (velocity 0 at y). */
  function mlcp(y, q10, q20, modes, zero) {
    zero = zero.slice().sort();
    const probe = [0, 1].map(c => zero.includes(c) ? 1 : modes[c]);
    const r = regimeTerms(y, q10, q20, probe[0], probe[1]);
    const a0 = r.a0, W = r.W;
    const lo = [-r.sx, -r.sp], hi = [r.sx, r.sw];
    const Fk = [0, 1].map(c => zero.includes(c) ? 0 : r.F[c]);
    const accK = [0, 1].map(i => a0[i] + W[i][0] * Fk[0] + W[i][1] * Fk[1]);
    const span = [0, 1].map(c => Math.max(Math.abs(hi[c] - lo[c]), 1e-300));
    const choices = zero.length === 1 ? [[1], [-1], [0]]
      : [[1, 1], [1, -1], [1, 0], [-1, 1], [-1, -1], [-1, 0], [0, 1], [0, -1], [0, 0]];
    let best = null, bestViolation = Infinity;
    for (const choice of choices) {
      const F = Fk.slice();
      const fixed = zero.filter((c, k) => choice[k] !== 0);
      const held = zero.filter((c, k) => choice[k] === 0);
      for (const c of fixed) F[c] = choice[zero.indexOf(c)] > 0 ? lo[c] : hi[c];
      if (held.length) {
        const Whh = held.map(i => held.map(j => W[i][j]));
        if (cond(Whh) > 1e10) continue;
        const rhs = held.map(i => -(accK[i] + fixed.reduce((acc, j) => acc + W[i][j] * F[j], 0)));
        solveSmall(Whh, rhs).forEach((v, k) => { F[held[k]] = v; });
      }
      const acc = [0, 1].map(i => accK[i] + zero.reduce((a, j) => a + W[i][j] * F[j], 0));
      const scale = [0, 1].map(i => Math.abs(a0[i]) + Math.abs(W[i][0]) * Math.abs(F[0])
                                    + Math.abs(W[i][1]) * Math.abs(F[1]) + 1e-300);
      let violation = 0;
      zero.forEach((c, k) => {
        const m = choice[k];
        if (m > 0) violation = Math.max(violation, -acc[c] / scale[c]);
        else if (m < 0) violation = Math.max(violation, acc[c] / scale[c]);
        else violation = Math.max(violation, (lo[c] - F[c]) / span[c], (F[c] - hi[c]) / span[c]);
      });
      if (violation < bestViolation - DP.mlcp_tol) { best = choice; bestViolation = violation; }
    }
    const out = modes.slice();
    zero.forEach((c, k) => { out[c] = best[k]; });
    return out;
  }

  /** granlib.solvers.events.project: the held velocity components set exactly to zero. */
  function project(y, q10, q20, modes) {
    const held = [0, 1].filter(c => modes[c] === 0);
    if (!held.length) return y;
    const r = regimeTerms(y, q10, q20, 1, 1);
    const A = r.A, J = held.map(c => r.J[c]);
    const dq = [y[2], y[3]];
    // M^-1 J^T, one column per held component
    const cols = J.map(row => solve2(A[0][0], A[0][1], A[1][0], A[1][1], row[0], row[1]));
    const S = J.map(row => cols.map(col => row[0] * col[0] + row[1] * col[1]));
    const Jdq = J.map(row => row[0] * dq[0] + row[1] * dq[1]);
    const lam = solveSmall(S, Jdq);
    const corr = [0, 1].map(i => cols.reduce((acc, col, k) => acc + col[i] * lam[k], 0));
    return [y[0], y[1], dq[0] - corr[0], dq[1] - corr[1]];
  }

  /** Terminal end functions of the regime `modes` (each positive inside it) and labels. */
  function regimeEnds(y, q10, q20, modes) {
    const r = regimeTerms(y, q10, q20, modes[0], modes[1]);
    const g = [], labels = [];
    for (let c = 0; c < 2; c++) {
      if (modes[c] !== 0) {
        g.push(modes[c] * r.V[c] + DP.velocity_tol); labels.push(["velocity", c]);
      } else {
        g.push(r.F[c] + (c === 0 ? r.sx : r.sp)); labels.push(["exit", c, -1]);
        g.push((c === 0 ? r.sx : r.sw) - r.F[c]); labels.push(["exit", c, 1]);
      }
    }
    g.push(r.z + DP.surface_tol * (DP.L1 + DP.L2)); labels.push(["leave"]);
    // joint A below the surface ends the run: the model resists link 2's immersed part only
    g.push(-DM.joint_depth(y[0], DP.L1, DP.L2, q10, q20)[0]); labels.push(["joint"]);
    return {g: g, labels: labels};
  }

  function levels(y) {
    const th = DP.threshold;
    return [y[2] - th, y[2] + th, y[3] - th, y[3] + th];
  }

  /** Step size in (0, h] at which f(rk4 step) crosses zero, f(0) = fa and f(h) = fb on
   * opposite sides (regula falsi, Illinois); returns the end on fb's side. */
  function locateDouble(y, h, q10, q20, modes, f, fa, fb) {
    let a = 0, b = h, side = 0;
    const sa = Math.sign(fa);
    for (let i = 0; i < 200 && b - a > 1e-16; i++) {
      const s = (a * fb - b * fa) / (fb - fa);
      const c = Math.min(Math.max(s, a + 1e-3 * (b - a)), b - 1e-3 * (b - a));
      const fc = f(rk4Double(y, c, q10, q20, modes[0], modes[1]));
      if (Math.sign(fc) === sa && fc !== 0) {
        a = c; fa = fc;
        if (side === -1) fb /= 2;
        side = -1;
      } else {
        b = c; fb = fc;
        if (side === 1) fa /= 2;
        side = 1;
      }
      if (fc === 0) break;
    }
    return b;
  }

  const STATUS_STOP = 0, STATUS_TMAX = 1, STATUS_LEFT = 2, STATUS_SWITCHES = 3, STATUS_JOINT = 7;

  /** The double pendulum from impact to the paper's stopping time (granlib.models.double
   * .simulate_double, method "events", each regime integrated here with RK4 at step h).
   * Returns {status, tStop, stop (code of granlib.chapters.explore.STOP_KINDS), t, q1, q2 (deg), dq1,
   * dq2, phases [{regime, start, end}]}. */
  function simulateDouble(q10Deg, q20Deg, dq10, dq20, h, every) {
    h = h || DP.step;
    every = every || 5;
    const q10 = q10Deg * DEG, q20 = q20Deg * DEG;
    let y = [q10, q20, dq10, dq20], t = 0;
    const k0 = DM.kinematics(y[0], y[1], y[2], y[3], DP.L1, DP.L2, q10, q20);
    let modes = [Math.sign(k0[2]), Math.sign(k0[3])];
    const zero0 = [0, 1].filter(c => modes[c] === 0);
    if (zero0.length) modes = mlcp(y, q10, q20, modes, zero0);
    const out = {t: [0], q1: [y[0] / DEG], q2: [y[1] / DEG], dq1: [y[2]], dq2: [y[3]], phases: []};
    const record = (tt, yy) => {
      out.t.push(tt); out.q1.push(yy[0] / DEG); out.q2.push(yy[1] / DEG);
      out.dq1.push(yy[2]); out.dq2.push(yy[3]);
    };
    const inside = yy => Math.max(Math.abs(yy[2]), Math.abs(yy[3])) <= DP.threshold * (1 + 1e-9);
    let status = null, tStop = null, yStop = null, switches = 0;
    const regimeName = m => REGIME_NAME[(m[0] === 0 ? 2 : 0) + (m[1] === 0 ? 1 : 0)];
    while (status === null) {
      if (modes[0] === 0 && modes[1] === 0) {
        out.phases.push({regime: "stick", start: t, end: DP.t_max});
        tStop = t; yStop = y; status = STATUS_STOP;
        break;
      }
      if (switches >= DP.max_switches) { status = STATUS_SWITCHES; break; }
      y = project(y, q10, q20, modes);
      const start = t;
      if (inside(y)) { tStop = t; yStop = y; status = STATUS_STOP;
                       out.phases.push({regime: regimeName(modes), start: t, end: t}); break; }
      let ends = regimeEnds(y, q10, q20, modes), lv = levels(y);
      const nMax = Math.max(1, Math.ceil((DP.t_max - t) / h * (1 - 1e-12)));
      const t0 = t;
      let fired = null, yEnd = null, tEnd = null;
      for (let i = 0; i < nMax && fired === null && status === null; i++) {
        const last = i === nMax - 1;
        const hi = last ? DP.t_max - t : h;
        const yNew = rk4Double(y, hi, q10, q20, modes[0], modes[1]);
        const endsNew = regimeEnds(yNew, q10, q20, modes), lvNew = levels(yNew);
        // the first terminal end within the step
        let sEnd = Infinity, which = -1;
        for (let j = 0; j < ends.g.length; j++) {
          if (ends.g[j] >= 0 && endsNew.g[j] <= 0 && !(ends.g[j] === 0 && endsNew.g[j] === 0)) {
            const sj = locateDouble(y, hi, q10, q20, modes,
                                    yy => regimeEnds(yy, q10, q20, modes).g[j],
                                    ends.g[j], endsNew.g[j]);
            if (sj < sEnd) { sEnd = sj; which = j; }
          }
        }
        // the stopping criterion, checked where a rate crosses a level (before that end)
        let sStop = Infinity;
        for (let j = 0; j < 4; j++) {
          if ((lv[j] > 0) !== (lvNew[j] > 0)) {
            const sj = locateDouble(y, hi, q10, q20, modes, yy => levels(yy)[j], lv[j], lvNew[j]);
            if (sj < sStop && sj <= sEnd && inside(rk4Double(y, sj, q10, q20, modes[0], modes[1])))
              sStop = sj;
          }
        }
        if (sStop < Infinity) {
          yStop = rk4Double(y, sStop, q10, q20, modes[0], modes[1]);
          tStop = t + sStop;
          record(tStop, yStop);
          out.phases.push({regime: regimeName(modes), start: start, end: tStop});
          status = STATUS_STOP;
          break;
        }
        if (which >= 0) {
          yEnd = rk4Double(y, sEnd, q10, q20, modes[0], modes[1]);
          tEnd = t + sEnd;
          fired = ends.labels[which];
          break;
        }
        y = yNew; ends = endsNew; lv = lvNew;
        t = last ? DP.t_max : t0 + (i + 1) * h;
        if ((i + 1) % every === 0) record(t, y);
      }
      if (status !== null) break;
      if (fired === null) {   // t_max
        record(t, y);
        out.phases.push({regime: regimeName(modes), start: start, end: t});
        status = STATUS_TMAX;
        break;
      }
      record(tEnd, yEnd);
      out.phases.push({regime: regimeName(modes), start: start, end: tEnd});
      t = tEnd; y = yEnd;
      if (fired[0] === "leave") { status = STATUS_LEFT; break; }
      if (fired[0] === "joint") { status = STATUS_JOINT; break; }
      // the switch (granlib.solvers.events._switch)
      const zero = new Set();
      if (fired[0] === "velocity") { modes[fired[1]] = 0; zero.add(fired[1]); }
      else modes[fired[1]] = fired[2] > 0 ? -1 : 1;
      [0, 1].forEach(c => { if (modes[c] === 0) zero.add(c); });
      if (zero.size) modes = mlcp(y, q10, q20, modes, Array.from(zero));
      switches += 1;
    }
    let stop = status === STATUS_LEFT ? 2 : (status === STATUS_TMAX ? 3
                                             : (status === STATUS_JOINT ? 5 : 4));
    if (status === STATUS_STOP) {
      const still = [yStop[0], yStop[1], 0, 0];
      const m = mlcp(still, q10, q20, [0, 0], [0, 1]);
      stop = (m[0] === 0 && m[1] === 0) ? 1 : 0;
    }
    out.status = status; out.tStop = status === STATUS_STOP ? tStop : null; out.stop = stop;
    out.end = out.t[out.t.length - 1];
    return out;
  }
  const REGIME_NAME = ["free", "sliding z", "sliding x", "stick"];

  const api = {simulateSingle: simulateSingle, stopKind: stopKind,
               simulateDouble: DM ? simulateDouble : null};
  window.granlibExplore = api;
  if (typeof document === "undefined") return;   // loaded outside a page (no figures)

  // ---------------------------------------------------------------------------------------
  // the page
  // ---------------------------------------------------------------------------------------

  const STOP_WORDS = ["turning point", "rest", "tip left the bed", "t_max reached", "no stop",
                      "joint reached the bed"];
  const REGIMES = [["free", "#d9d9d9"], ["sliding z", "#f28e2b"], ["sliding x", "#af7aa1"],
                   ["stick", "#4e4e4e"]];
  const BLUE = "#1f77b4", RED = "#d62728", GREEN = "#2ca02c", GREY = "#9a9a9a";
  const BED = "rgba(194, 160, 110, 0.45)";
  // plotly's own `responsive` option collapses some plots to zero height when the window
  // narrows (a page opened at 1280 px, then resized to 400 px): the page resizes them itself
  const CONFIG = {responsive: false, displayModeBar: false, scrollZoom: false};
  let resizeTimer = null;
  function resizePlots() {
    document.querySelectorAll(".granlib-explore .explore-plot").forEach(div => {
      if (div._fullLayout) Plotly.Plots.resize(div);
    });
  }
  if (typeof window.addEventListener === "function") {
    window.addEventListener("resize", () => {
      clearTimeout(resizeTimer);
      resizeTimer = setTimeout(resizePlots, 100);
    });
  }

  function el(tag, attrs, children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "text") e.textContent = v; else e.setAttribute(k, v);
    }
    for (const c of children || []) e.appendChild(c);
    return e;
  }

  /** "; difference 2.2e-12 s." as nodes, the number in one piece (never "2.2e-" on one line
   * and "12" on the next); `none` when there is no difference to show. */
  function difference(diff, none) {
    if (diff === null) return none ? [document.createTextNode(none)] : [];
    return [document.createTextNode("; difference "),
            el("span", {class: "explore-number", text: diff.toExponential(1) + " s"}),
            document.createTextNode(".")];
  }

  function fmt(x, digits) { return x === null || x === undefined ? "—" : x.toFixed(digits); }
  function num(x) { return (+x.toFixed(6)).toString().replace("-", "−"); }

  function layout(title, xTitle, yTitle, extra) {
    return Object.assign({
      title: {text: title, font: {size: 13}, x: 0.02, xanchor: "left"},
      margin: {l: 52, r: 12, t: 34, b: 42}, height: 270, autosize: true,
      xaxis: {title: {text: xTitle}, zeroline: false},
      yaxis: {title: {text: yTitle}, zeroline: false},
      showlegend: true,
      // above the plot area, at its right (the title is at its left): never over a curve
      legend: {orientation: "h", x: 1, xanchor: "right", y: 1, yanchor: "bottom",
               bgcolor: "rgba(255,255,255,0)", font: {size: 11}},
      font: {size: 12}, paper_bgcolor: "white", plot_bgcolor: "white",
    }, extra || {});
  }

  /** A value with its unit, as the page writes it: −3 rad/s, 30°. */
  function withUnit(text, unit) { return unit === "°" ? text + unit : text + " " + unit; }

  /** A labelled slider with a number box beside it, both moving together.  A typed value the
   * slider cannot take is never changed silently: a message under the row (a live region, so
   * a screen reader reads it too) names the parameter, its allowed range and what the page
   * did -- kept the last value (not a number), moved it to the nearest end of the range (out
   * of it) or to the slider's step. */
  function control(id, label, min, max, step, value, unit, show, parse) {
    show = show || (v => String(+(+v).toFixed(6)));
    parse = parse || (v => +v);
    const range = el("input", {type: "range", id: id, min: min, max: max, step: step,
                               value: value, "aria-label": label});
    const box = el("input", {type: "text", inputmode: "decimal", id: id + "-value",
                             value: show(value), "aria-label": label + " (value)",
                             "aria-describedby": id + "-message"});
    const message = el("p", {class: "explore-message", id: id + "-message", role: "status",
                             "aria-live": "polite"});
    const row = el("div", {class: "explore-control"}, [
      el("label", {for: id, text: label}), range, box, el("span", {class: "unit", text: unit}),
      message]);
    const listeners = [];
    const shown = v => withUnit(show(v).replace("-", "−"), unit);
    function say(text, invalid) {
      message.textContent = text;
      message.dataset.kind = text ? (invalid ? "error" : "note") : "";
      if (invalid) box.setAttribute("aria-invalid", "true"); else box.removeAttribute("aria-invalid");
    }
    function set(v, fromBox) {
      v = Math.min(Math.max(+v, +range.min), +range.max);
      if (!Number.isFinite(v)) return;
      range.value = v;
      if (!fromBox) box.value = show(range.value);
      listeners.forEach(f => f(+range.value));
    }
    range.addEventListener("input", () => { say(""); set(range.value, false); });
    box.addEventListener("change", () => {
      const typed = box.value.trim();
      // a minus sign as the page writes it (−), a decimal comma
      const text = typed.replace(/[\u2212\u2013]/g, "-").replace(/^([^.,]*),([^.,]*)$/, "$1.$2");
      const v = text === "" ? NaN : parse(text);
      const lo = +range.min, hi = +range.max;
      const allowed = `${label} takes values from ${show(lo).replace("-", "−")} to ${shown(hi)}`;
      const before = shown(range.value);
      if (!Number.isFinite(v)) {
        say((typed === "" ? "No value typed" : `“${typed}” is not a number`) +
            `: ${allowed}. Kept ${before}.`, true);
      } else if (v < lo || v > hi) {
        set(v, true);
        say(`${withUnit(show(v).replace("-", "−"), unit)} is outside the allowed range: ` +
            `${allowed}. Set to ${shown(range.value)}, the nearest allowed value.`, true);
      } else {
        set(v, true);
        say(show(range.value) === show(v) ? ""
          : `${withUnit(show(v).replace("-", "−"), unit)} lies between two steps of the ` +
            `slider (${label} moves in steps of ${shown(+range.step)}): set to ` +
            `${shown(range.value)}.`, false);
      }
      box.value = show(range.value);
    });
    return {row: row, range: range, box: box, message: message, onChange: f => listeners.push(f),
            // set by the page (a click on the map, a new case's time span): any message about
            // an earlier typed value is stale
            set: v => { say(""); set(v, false); }, refresh: () => { box.value = show(range.value); },
            get value() { return +range.value; }};
  }

  function playButton(ctrl, id) {
    const button = el("button", {type: "button", id: id, class: "explore-play", text: "Play"});
    let timer = null;
    function stop() { clearInterval(timer); timer = null; button.textContent = "Play"; }
    button.addEventListener("click", () => {
      if (timer) { stop(); return; }
      if (ctrl.value >= +ctrl.range.max) ctrl.set(+ctrl.range.min);
      button.textContent = "Pause";
      timer = setInterval(() => {
        const next = ctrl.value + (+ctrl.range.max - +ctrl.range.min) / 80;
        if (next >= +ctrl.range.max) { ctrl.set(+ctrl.range.max); stop(); } else ctrl.set(next);
      }, 50);
    });
    return button;
  }

  /** Sketch of links through the points pts (pivot first) over a bed whose surface is at
   * depth surface (z down: the plot's y is -z), the part below the surface in red. */
  function chainTraces(pts, surface, width) {
    const xs = pts.map(p => p[0]), ys = pts.map(p => -p[1]);
    const traces = [{x: xs, y: ys, mode: "lines+markers", line: {color: BLUE, width: 4},
                     marker: {size: 7, color: "#333"}, name: "links", hoverinfo: "skip"}];
    const a = pts[pts.length - 2], b = pts[pts.length - 1];
    if (b[1] > surface) {
      const s = Math.max(0, Math.min(1, (surface - a[1]) / (b[1] - a[1])));
      const e = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
      traces.push({x: [e[0], b[0]], y: [-e[1], -b[1]], mode: "lines",
                   line: {color: RED, width: 6}, name: "immersed part", hoverinfo: "skip"});
    }
    return traces;
  }

  function drawingLayout(title, reach, surface) {
    return layout(title, "x (m)", "−z (m)", {
      height: 280, showlegend: false,
      xaxis: {range: [-0.15 * reach, 1.05 * reach], zeroline: false, title: {text: "x (m)"}},
      yaxis: {range: [-1.12 * reach, 0.08 * reach], scaleanchor: "x", zeroline: false,
              title: {text: "−z (m)"}},
      shapes: [{type: "rect", xref: "paper", x0: 0, x1: 1, y0: -surface, y1: -2 * reach,
                fillcolor: BED, line: {width: 0}, layer: "below"}],
    });
  }

  function timeMarker(t) {
    return [{type: "line", xref: "x", yref: "paper", x0: t, x1: t, y0: 0, y1: 1,
             line: {color: GREEN, width: 1.5, dash: "dot"}}];
  }

  // ---- the single pendulum --------------------------------------------------------------

  function nearestIndex(values, v) {
    let best = 0;
    values.forEach((x, i) => { if (Math.abs(x - v) < Math.abs(values[best] - v)) best = i; });
    return best;
  }
  function isGridValue(values, v) { return values.some(x => Math.abs(x - v) < 1e-9); }

  function buildSingle(box, data) {
    const grid = data.single, paper = data.paper_single;
    const qMin = grid.q0[0], qMax = grid.q0[grid.q0.length - 1];
    const rMin = grid.dq0[0], rMax = grid.dq0[grid.dq0.length - 1];
    const start = paper.length ? paper[paper.length > 1 ? 1 : 0] : {q0: qMin, dq0: rMin};
    const cq0 = control("single-q0", "impact angle q₀", qMin, qMax, 0.1, start.q0, "°");
    const cdq0 = control("single-dq0", "impact rate q̇₀", rMin, rMax, 0.01, start.dq0, "rad/s");
    const ct = control("single-time", "time t", 0, 1, 0.001, 0, "s", v => (+v).toFixed(4));
    const readout = el("div", {class: "explore-readout", id: "single-readout"});
    const figQ = el("div", {class: "explore-plot", id: "single-q"});
    const figDq = el("div", {class: "explore-plot", id: "single-dq"});
    const figDraw = el("div", {class: "explore-plot explore-drawing", id: "single-drawing"});
    box.replaceChildren(
      el("div", {class: "explore-controls"}, [cq0.row, cdq0.row]), readout,
      el("div", {class: "explore-figures"}, [figQ, figDq]),
      el("p", {class: "explore-hint", text: "Blue: this case, simulated in the page. Dotted " +
        "grey: the paper's cases, q₀ = " + paper.map(c => num(c.q0)).filter((v, i, a) =>
        a.indexOf(v) === i).join(", ") + "° with q̇₀ = " + paper.map(c => num(c.dq0)).join(", ") +
        " rad/s (granlib's exact solution, computed by the build). The dotted green line " +
        "marks the time of the drawing."}),
      el("div", {class: "explore-controls"}, [ct.row, playButton(ct, "single-play")]), figDraw);

    const faint = paper.map(c => ({t: c.t, q: c.q, dq: c.dq,
                                   name: `paper's case q̇₀ = ${num(c.dq0)} rad/s`}));
    let run = null;
    const state = {run: null};

    function curves(key, yTitle) {
      const traces = faint.map(c => ({x: c.t, y: c[key], mode: "lines", name: c.name,
                                      line: {color: GREY, width: 1.2, dash: "dot"},
                                      opacity: 0.8, hoverinfo: "x+y+name",
                                      showlegend: false}));
      traces.push({x: run.t, y: run[key], mode: "lines", name: "this case",
                   line: {color: BLUE, width: 2.2}, showlegend: false});
      return traces;
    }

    function drawRod() {
      const t = Math.min(ct.value, run.end);
      const i = Math.max(0, run.t.findIndex(x => x >= t));
      const q = run.q[i] * DEG, q0 = cq0.value * DEG;
      const surface = P.L * Math.cos(q0);
      Plotly.react(figDraw, chainTraces([[0, 0], [P.L * Math.sin(q), P.L * Math.cos(q)]],
                                        surface),
                   drawingLayout(`the rod at t = ${run.t[i].toFixed(3)} s (q = ${(q / DEG).toFixed(1)}°)`,
                                 P.L, surface), CONFIG);
      const mark = timeMarker(run.t[i]);
      Plotly.relayout(figQ, {shapes: mark});
      Plotly.relayout(figDq, {shapes: mark});
    }

    function update() {
      const q0 = cq0.value, dq0 = cdq0.value;
      run = simulateSingle(q0, dq0);
      state.run = run;
      const onGrid = isGridValue(grid.q0, q0) && isGridValue(grid.dq0, dq0);
      const i = nearestIndex(grid.q0, q0), j = nearestIndex(grid.dq0, dq0);
      const exact = grid.t_stop[i][j], exactStop = grid.stop[i][j];
      const lines = [
        el("p", {}, [el("strong", {text: "Stopping time (RK4 in this page): "}),
                     el("span", {id: "single-t-stop", text: run.tStop === null ? "none"
                                 : run.tStop.toFixed(9) + " s"}),
                     document.createTextNode(" — "),
                     el("span", {id: "single-stop-kind", text: STOP_WORDS[run.stop]})])];
      if (onGrid) {
        const diff = (run.tStop === null || exact === null) ? null
          : Math.abs(run.tStop - exact);
        lines.push(el("p", {id: "single-grid-line"}, [document.createTextNode(
          `On the build's grid: granlib's exact solution gives `),
          el("span", {id: "single-t-stop-granlib", text: exact === null ? "none"
                      : exact.toFixed(9) + " s"}),
          document.createTextNode(` (${STOP_WORDS[exactStop]})`), ...difference(diff, "")]));
      } else {
        lines.push(el("p", {id: "single-grid-line"}, [document.createTextNode(
          `Between the build's grid points; the nearest, q₀ = ${num(grid.q0[i])}°, ` +
          `q̇₀ = ${num(grid.dq0[j])} rad/s, stops at ` +
          (exact === null ? "no time" : exact.toFixed(6) + " s") +
          ` (granlib's exact solution, ${STOP_WORDS[exactStop]}).`)]));
      }
      readout.replaceChildren(...lines);
      readout.dataset.onGrid = onGrid ? "yes" : "no";
      Plotly.react(figQ, curves("q", "q (°)"), layout("q(t)", "t (s)", "q (°)"), CONFIG);
      Plotly.react(figDq, curves("dq", "q̇ (rad/s)"), layout("q̇(t)", "t (s)", "q̇ (rad/s)"),
                   CONFIG);
      ct.range.max = run.end;
      ct.range.step = run.end / 400;
      ct.refresh();
      if (ct.value > run.end) ct.set(run.end); else drawRod();
    }
    cq0.onChange(update);
    cdq0.onChange(update);
    ct.onChange(drawRod);
    update();
    ct.set(run.end);
    return state;
  }

  // ---- the double pendulum: the build's grid ----------------------------------------

  /** The double pendulum's curves (granlib.chapters.explore.pack_curves): base64 of gzip, inflated
   * by the browser's own DecompressionStream.  Returns cell index -> [q1, q2, q1', q2']. */
  async function unpackCurves(block, cases, samples) {
    const bytes = Uint8Array.from(atob(block), c => c.charCodeAt(0));
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
    const body = new DataView(await new Response(stream).arrayBuffer());
    const n = cases * 4, size = n * samples;
    return function (index) {
      const out = [];
      for (let r = 0; r < 4; r++) {
        const row = index * 4 + r;
        const low = body.getFloat64(8 * row, true), high = body.getFloat64(8 * (n + row), true);
        const values = new Array(samples);
        let rate = 0, code = 0;
        for (let k = 0; k < samples; k++) {
          const at = 16 * n + row * samples + k;
          const second = body.getUint8(at) | (body.getUint8(at + size) << 8);
          rate = (rate + second) & 0xFFFF;
          code = (code + rate) & 0xFFFF;
          values[k] = low + code / 65535 * (high - low);
        }
        out.push(values);
      }
      return out;
    };
  }

  function buildDouble(box, mapBox, data, curvesOf) {
    const g = data.double;
    const n1 = g.dq10.length, n2 = g.dq20.length;
    const first = data.paper_double.length ? data.paper_double[0] : [g.dq10[0], g.dq20[0]];
    const [rMin, rMax] = DP.rate_range;
    const ca1 = control("double-q10", "impact angle q₁₀", DP.q10_range[0], DP.q10_range[1], 0.1,
                        g.q10, "°");
    const ca2 = control("double-q20", "impact angle q₂₀", DP.q20_range[0], DP.q20_range[1], 0.1,
                        g.q20, "°");
    const c1 = control("double-dq10", "impact rate q̇₁₀", rMin, rMax, 0.01, first[0], "rad/s");
    const c2 = control("double-dq20", "impact rate q̇₂₀", rMin, rMax, 0.01, first[1], "rad/s");
    const ct = control("double-time", "time t", 0, 1, 0.001, 0, "s", v => (+v).toFixed(4));
    const readout = el("div", {class: "explore-readout", id: "double-readout"});
    const timeline = el("div", {class: "explore-timeline", id: "double-timeline"});
    const legend = el("div", {class: "explore-legend"}, REGIMES.map(([name, colour]) =>
      el("span", {}, [el("i", {style: `background:${colour}`}), document.createTextNode(name)])));
    const figQ = el("div", {class: "explore-plot", id: "double-q"});
    const figDq = el("div", {class: "explore-plot", id: "double-dq"});
    const figDraw = el("div", {class: "explore-plot explore-drawing", id: "double-drawing"});
    const figMap = el("div", {class: "explore-plot explore-map", id: "double-map"});
    box.replaceChildren(
      el("div", {class: "explore-controls"}, [ca1.row, ca2.row, c1.row, c2.row]), readout,
      timeline, legend, el("div", {class: "explore-figures"}, [figQ, figDq]),
      el("p", {class: "explore-hint", text: "Solid: this case, simulated in the page. On a " +
        "point of the build's grid, granlib's exact curves (computed by the build) are drawn " +
        "under them, dotted. The dotted green line marks the time of the drawing."}),
      el("div", {class: "explore-controls"}, [ct.row, playButton(ct, "double-play")]), figDraw);
    const hint = el("p", {class: "explore-hint", id: "double-map-hint"});
    mapBox.replaceChildren(figMap, hint);

    const L1 = DP.L1, L2 = DP.L2;
    const state = {run: null, grid: null};

    /** The build's grid cell of the current case, or null between grid points. */
    function gridCell() {
      if (Math.abs(ca1.value - g.q10) > 1e-9 || Math.abs(ca2.value - g.q20) > 1e-9) return null;
      if (!isGridValue(g.dq10, c1.value) || !isGridValue(g.dq20, c2.value)) return null;
      return [nearestIndex(g.dq20, c2.value), nearestIndex(g.dq10, c1.value)];
    }

    function surface() { return L1 * Math.cos(ca1.value * DEG) + L2 * Math.cos(ca2.value * DEG); }

    function drawChain() {
      const run = state.run;
      if (!run) return;
      const t = Math.min(ct.value, run.end);
      const k = Math.max(0, run.t.findIndex(x => x >= t));
      const q1 = run.q1[k] * DEG, q2 = run.q2[k] * DEG;
      const A = [L1 * Math.sin(q1), L1 * Math.cos(q1)];
      const tip = [A[0] + L2 * Math.sin(q2), A[1] + L2 * Math.cos(q2)];
      Plotly.react(figDraw, chainTraces([[0, 0], A, tip], surface()),
                   drawingLayout(`the chain at t = ${run.t[k].toFixed(3)} s`, L1 + L2, surface()),
                   CONFIG);
      const mark = timeMarker(run.t[k]);
      Plotly.relayout(figQ, {shapes: mark});
      Plotly.relayout(figDq, {shapes: mark});
    }

    function noImpact() {
      const q1 = ca1.value * DEG, q2 = ca2.value * DEG;
      // granlib.models.double.validate_impact: the tip must move into the bed (dz_tip/dt > 0)
      return !(DM.kinematics(q1, q2, c1.value, c2.value, L1, L2, q1, q2)[3] > 0);
    }

    function update() {
      const cell = gridCell();
      const a = c1.value, b = c2.value;
      const caseText = `Case q₁₀ = ${num(ca1.value)}°, q₂₀ = ${num(ca2.value)}°, ` +
        `q̇₁₀ = ${num(a)} rad/s, q̇₂₀ = ${num(b)} rad/s`;
      if (noImpact()) {
        state.run = null;
        readout.replaceChildren(
          el("p", {}, [el("strong", {text: "Stopping time: "}),
                       el("span", {id: "double-t-stop", text: "none"}),
                       document.createTextNode(" — "),
                       el("span", {id: "double-stop-kind", text: "no impact"})]),
          el("p", {id: "double-case", text: caseText + ": these rates move the tip away " +
                   "from the bed (no impact)."}));
        timeline.replaceChildren(el("span", {class: "explore-none", text: "no impact"}));
        Plotly.react(figQ, [], layout("q₁(t), q₂(t)", "t (s)", "angle (°)"), CONFIG);
        Plotly.react(figDq, [], layout("q̇₁(t), q̇₂(t)", "t (s)", "rate (rad/s)"), CONFIG);
        Plotly.react(figDraw, [], drawingLayout("no impact", L1 + L2, surface()), CONFIG);
        markMap();
        return;
      }
      const run = simulateDouble(ca1.value, ca2.value, a, b);
      state.run = run;
      const lines = [el("p", {}, [el("strong", {text: "Stopping time (simulated in this page): "}),
                                  el("span", {id: "double-t-stop", text: run.tStop === null
                                              ? "none" : run.tStop.toFixed(9) + " s"}),
                                  document.createTextNode(" — "),
                                  el("span", {id: "double-stop-kind", text: STOP_WORDS[run.stop]})])];
      let exact = null;
      if (cell) {
        const [i, j] = cell;
        const tg = g.t_stop[i][j];
        const diff = (tg === null || run.tStop === null) ? null : Math.abs(tg - run.tStop);
        lines.push(el("p", {id: "double-grid-line"}, [
          document.createTextNode("On the build's grid: granlib's exact solution gives "),
          el("span", {id: "double-t-stop-granlib", text: tg === null ? "none"
                      : tg.toFixed(9) + " s"}),
          document.createTextNode(` (${STOP_WORDS[g.stop[i][j]]})`), ...difference(diff, ".")]));
        if (g.curve[i][j] !== null) {
          const curves = curvesOf(g.curve[i][j]);
          const end = g.phases[i][j][g.phases[i][j].length - 1][0];
          exact = {t: curves[0].map((_, k) => end * k / (g.samples - 1)), curves: curves};
        }
      } else {
        lines.push(el("p", {id: "double-grid-line", text: "Not a point of the build's grid " +
          `(q₁₀ = ${num(g.q10)}°, q₂₀ = ${num(g.q20)}°, rates ${num(g.dq10[0])} to ` +
          `${num(g.dq10[n1 - 1])} rad/s in steps of ${num(g.dq10[1] - g.dq10[0])}): ` +
          "this case exists only in this page."}));
      }
      lines.push(el("p", {id: "double-case", text: caseText + "."}));
      readout.replaceChildren(...lines);
      readout.dataset.onGrid = cell ? "yes" : "no";
      // the regime timeline, impact to the stop
      const end = run.phases.length ? run.phases[run.phases.length - 1].end : 0;
      const last = run.tStop === null ? run.end : run.tStop;
      timeline.replaceChildren(...run.phases.map(ph => {
        const to = Math.min(ph.end, last);
        const code = REGIME_NAME.indexOf(ph.regime);
        return el("span", {title: `${ph.regime}: ${ph.start.toFixed(4)}–${to.toFixed(4)} s`,
                           "data-regime": ph.regime,
                           style: `flex:0 0 ${100 * Math.max(to - ph.start, 0) / Math.max(last, end, 1e-300)}%;` +
                                  `background:${REGIMES[code][1]}`});
      }));
      const series = (key, name, colour) => ({x: run.t, y: run[key], mode: "lines", name: name,
                                              line: {color: colour, width: 2.2}});
      const under = (k, name, colour) => exact ? [{x: exact.t, y: exact.curves[k], mode: "lines",
        name: name + " (granlib)", showlegend: false, hoverinfo: "skip",
        line: {color: colour, width: 5, dash: "dot"}, opacity: 0.35}] : [];
      Plotly.react(figQ, [...under(0, "q₁", BLUE), ...under(1, "q₂", RED),
                          series("q1", "q₁", BLUE), series("q2", "q₂", RED)],
                   layout("q₁(t), q₂(t)", "t (s)", "angle (°)"), CONFIG);
      Plotly.react(figDq, [...under(2, "q̇₁", BLUE), ...under(3, "q̇₂", RED),
                           series("dq1", "q̇₁", BLUE), series("dq2", "q̇₂", RED)],
                   layout("q̇₁(t), q̇₂(t)", "t (s)", "rate (rad/s)"), CONFIG);
      ct.range.max = run.end;
      ct.range.step = run.end / 400;
      ct.refresh();
      if (ct.value > run.end) ct.set(run.end); else drawChain();
      markMap();
    }

    function markMap() {
      const cell = gridCell();
      Plotly.restyle(figMap, {x: [cell ? [g.dq10[cell[1]]] : []],
                              y: [cell ? [g.dq20[cell[0]]] : []]}, [1]);
      const t = cell ? g.t_stop[cell[0]][cell[1]] : null;
      hint.textContent = cell
        ? `Shown in the double pendulum's figures: q̇₁₀ = ${num(g.dq10[cell[1]])}, ` +
          `q̇₂₀ = ${num(g.dq20[cell[0]])} rad/s (granlib's stopping time ` +
          `${t === null ? "none" : t.toFixed(6) + " s"}). Click a cell to load another case.`
        : "The case shown above is not a cell of this map. Click a cell to load it.";
    }

    // the map: the build's grid, granlib's exact stopping times
    const hover = g.t_stop.map((row, i) => row.map((t, j) => {
      const head = `q̇₁₀ = ${num(g.dq10[j])}, q̇₂₀ = ${num(g.dq20[i])} rad/s<br>`;
      if (g.no_impact[i][j]) return head + "no impact";
      return head + (t === null ? STOP_WORDS[g.stop[i][j]] : `${t.toFixed(6)} s, ${STOP_WORDS[g.stop[i][j]]}`);
    }));
    Plotly.newPlot(figMap, [
      {type: "heatmap", x: g.dq10, y: g.dq20, z: g.t_stop, text: hover, hoverinfo: "text",
       colorscale: "Viridis", hoverongaps: false,
       colorbar: {title: {text: "stopping time (s)", side: "right"}, thickness: 12}},
      {type: "scatter", mode: "markers", x: [], y: [], hoverinfo: "skip",
       marker: {symbol: "square-open", size: 14, color: "white", line: {width: 2}},
       showlegend: false}],
      layout(`stopping time over (q̇₁₀, q̇₂₀), q₁₀ = ${num(g.q10)}°, q₂₀ = ${num(g.q20)}°`,
             "q̇₁₀ (rad/s)", "q̇₂₀ (rad/s)",
             {height: 360, showlegend: false, margin: {l: 56, r: 8, t: 34, b: 44}}), CONFIG)
      .then(() => {
        figMap.on("plotly_click", ev => {
          const p = ev.points.find(pt => pt.curveNumber === 0) || ev.points[0];
          if (!p) return;
          loading = true;
          ca1.set(g.q10); ca2.set(g.q20); c1.set(p.x);
          loading = false;
          c2.set(p.y);
        });
      });
    let loading = false;
    const changed = () => { if (!loading) update(); };
    [ca1, ca2, c1, c2].forEach(c => c.onChange(changed));
    ct.onChange(drawChain);
    update();
    ct.set(state.run ? state.run.end : 0);
    return state;
  }

  async function start() {
    const dataNode = document.getElementById("granlib-explore-data");
    const single = document.getElementById("explore-single");
    const double = document.getElementById("explore-double");
    const map = document.getElementById("explore-map");
    if (!dataNode || !window.Plotly) return;
    const data = JSON.parse(dataNode.textContent);
    api.data = data;
    if (single) {
      api.single = buildSingle(single, data);
      single.dataset.status = "ready";
    }
    if (double && map) {
      const g = data.double;
      const curvesOf = await unpackCurves(g.curves, g.curve_count, g.samples);
      api.double = buildDouble(double, map, data, curvesOf);
      double.dataset.status = map.dataset.status = "ready";
    }
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
