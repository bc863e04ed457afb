//! The pursuer's controls in the traction game and the motions they make over a step.

use super::{FORCE_SUMS, TractionLimits, TractionSettings, Variant, YAW_SAMPLES};
use crate::game::tube::Step;

/// One control held over a step, and what it does: the pursuer's displacement `(px, py)` and
/// rotation `θ` (as cos, sin) in its frame at the step's start, and the speed and yaw rate at the
/// end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Motion {
    pub step: Step,
    pub v1: f64,
    pub w1: f64,
    /// The control: tangential acceleration, m/s².
    pub accel: f64,
    /// The control: yaw rate (A) or yaw acceleration (B).
    pub turn: f64,
}

/// The pursuer's motion over `h` from speed `v` and yaw rate `w` with tangential acceleration
/// `a` and yaw acceleration `alpha` (both constant): the exact arc when both are 0, else
/// Simpson's rule (`O(h⁵)`).
pub(super) fn motion(h: f64, v: f64, w: f64, a: f64, alpha: f64) -> (f64, f64, f64) {
    if a == 0.0 && alpha == 0.0 && w != 0.0 {
        // Constant speed and yaw rate: the exact arc (the classical game's motion).
        let th = w * h;
        let rho = v / w;
        return (rho * th.sin(), rho * (1.0 - th.cos()), th);
    }
    let f = |t: f64| {
        let th = w * t + 0.5 * alpha * t * t;
        let (s, c) = th.sin_cos();
        let sp = v + a * t;
        (sp * c, sp * s)
    };
    let (f0, fm, f1) = (f(0.0), f(0.5 * h), f(h));
    let px = h / 6.0 * (f0.0 + 4.0 * fm.0 + f1.0);
    let py = h / 6.0 * (f0.1 + 4.0 * fm.1 + f1.1);
    (px, py, w * h + 0.5 * alpha * h * h)
}

/// The motions of the controls available at speed `v` and yaw rate `w` over a step `h`.
pub(super) fn motions(
    variant: Variant,
    g: &TractionLimits,
    s: &TractionSettings,
    h: f64,
    v: f64,
    w: f64,
) -> Vec<Motion> {
    let am = g.traction_accel;
    // Acceleration that keeps the speed within [v_min, v_max] over the step.
    let clamp_a = |a: f64| a.clamp((g.min_speed - v) / h, (g.top_speed - v) / h);
    let mut out: Vec<Motion> = Vec::new();
    let mut push = |a: f64, alpha: f64, w0: f64, turn: f64| {
        let a = clamp_a(a);
        let v1 = (v + a * h).clamp(g.min_speed, g.top_speed);
        // Variant B: the yaw acceleration is cut so that the yaw rate ends the step within the
        // lateral limit at the new speed (inside the step it may exceed the bound by O(h²):
        // ω is linear in t, the bound a_max/v convex).
        let (alpha, w1) = match variant {
            Variant::InstantTurn => (alpha, 0.0),
            Variant::WheelForces => {
                let bound = if v1 * g.max_yaw_rate > am { am / v1 } else { g.max_yaw_rate };
                let alpha = alpha.clamp((-bound - w0) / h, (bound - w0) / h);
                (alpha, (w0 + alpha * h).clamp(-bound, bound))
            }
        };
        let (px, py, th) = motion(h, v, w0, a, alpha);
        let (sn, cs) = th.sin_cos();
        let m = Motion { step: Step { px, py, c: cs, s: sn }, v1, w1, accel: a, turn };
        if !out.iter().any(|o| o.step.px == px && o.step.py == py && o.step.c == cs && o.v1 == m.v1 && o.w1 == m.w1) {
            out.push(m);
        }
    };
    match variant {
        Variant::InstantTurn => {
            // The set {a_t² + (v·ω)² ≤ a_max², |a_t| ≤ a_τ, |ω| ≤ ω_max}: its vertices (the
            // straight runs at ±a_τ, the corners where the ellipse meets |a_t| = a_τ) and
            // `turn_samples/2 − 1` points on each curved arc between the corners, which include
            // the full turns at constant speed (the classical game's controls).
            // Near the speed bounds the step's own bound on a_t (it may not carry the speed out
            // of [v_min, v_max]) cuts the set instead of a_τ, and the ellipse then allows more
            // turn: the corners are taken at the tighter of the two.
            let at = g.tangential_accel().min(am);
            let a_hi = at.min((g.top_speed - v) / h).max(0.0);
            let a_lo = (-at).max((g.min_speed - v) / h).min(0.0);
            let vv = v.max(1e-9);
            let wcap = |w: f64| w.clamp(-g.max_yaw_rate, g.max_yaw_rate);
            // The corners' angles on the ellipse, a_t = a_max·cos θ.
            let (th_hi, th_lo) = ((a_hi / am).clamp(-1.0, 1.0).acos(), (a_lo / am).clamp(-1.0, 1.0).acos());
            let per_arc = s.turn_samples / 2 - 1;
            push(a_hi, 0.0, 0.0, 0.0);
            push(a_lo, 0.0, 0.0, 0.0);
            for side in [1.0, -1.0] {
                for k in 0..=per_arc + 1 {
                    // k = 0 and k = per_arc + 1 are the corners, then samples evenly in the angle;
                    // the middle one is the full turn at constant speed when a_hi = −a_lo.
                    let th = th_hi + (th_lo - th_hi) * k as f64 / (per_arc + 1) as f64;
                    let (sn, cs) =
                        if (th - std::f64::consts::FRAC_PI_2).abs() < 1e-12 { (1.0, 0.0) } else { th.sin_cos() };
                    let w = wcap(side * am * sn / vv);
                    push((am * cs).clamp(a_lo, a_hi), 0.0, w, w);
                }
                // The full turn at constant speed, always among the controls.
                let w = wcap(side * am / vv);
                push(0.0, 0.0, w, w);
            }
            // The flat faces a_t = a_hi and a_t = a_lo (at top speed a_hi = 0: the partial turns
            // of a tail chase): samples evenly in ω between the corners. The Hamiltonian is
            // linear, but a singular arc (the bearing of the evader held) needs a turn between
            // the extremes, and a control held over a step can only approximate it from nearby
            // samples.
            for a in [a_hi, a_lo] {
                let wc = wcap((am * am - a * a).max(0.0).sqrt() / vv);
                for k in 1..s.turn_samples / 2 {
                    let w = wc * (2.0 * k as f64 / (s.turn_samples / 2) as f64 - 1.0);
                    push(a, 0.0, w, w);
                }
            }
        }
        Variant::WheelForces => {
            let f = g.wheel_force;
            let lat = (v * w).abs().min(am);
            let avail = (am * am - lat * lat).max(0.0).sqrt();
            let smax = (2.0 * f).min(g.mass * avail);
            let k_alpha = g.half_track / g.yaw_inertia;
            // The lateral force's moment: ω̇ = k_α·D − c·ω with c = d·M·v/I (F3 = M·v·ω, the
            // force the turn needs, no slip-angle dynamics), solved exactly over the step at the
            // step's starting speed: ω1 = ω·e^{−ch} + k_α·D·(1 − e^{−ch})/c.
            let c = g.axle_offset * g.mass * v / g.yaw_inertia;
            let decay = (-c * h).exp();
            // (1 − e^{−ch})/c, → h as c → 0 (exp_m1 keeps it accurate there).
            let gain = if (c * h).abs() > 1e-12 { -(-c * h).exp_m1() / c } else { h };
            // Controls (F1 + F2, F1 − F2) = (S, D) with S ∈ {0, ±S_max/2, ±S_max} (the
            // polygon's vertices lie at S = 0 and S = ±S_max) and, for each, D at the ends of its
            // range |D| ≤ 2·F_w − |S| and in between, evenly in the yaw rate the step ends at
            // (within the lateral limit). The Hamiltonian is linear, but a control held over a
            // step whose α·h exceeds the small yaw rates of a tail chase could not follow a
            // singular arc from the vertices alone. The edges' midpoints (S = ±S_max/2: one
            // wheel braking or driving while the other turns) matter most: without them T*(start)
            // on μ = 0.3 is 8 % higher on the coarse preset's grid and 2.3 % on the standard one
            // (4.026 against 3.713 s, 3.375 against 3.300 s); nine yaw samples instead of five
            // lower the standard grid's by another 0.4 % only, at 1.8 times the cost.
            for sum in FORCE_SUMS.map(|q| q * smax) {
                let a = clamp_a(sum / g.mass);
                let v1 = (v + a * h).clamp(g.min_speed, g.top_speed);
                let bound = if v1 * g.max_yaw_rate > am { am / v1 } else { g.max_yaw_rate };
                let reach = k_alpha * (2.0 * f - sum.abs()) * gain;
                let centre = w * decay;
                let (lo, hi) = ((centre - reach).max(-bound), (centre + reach).min(bound));
                let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, hi) };
                for n in 0..YAW_SAMPLES {
                    let w1 = lo + (hi - lo) * n as f64 / (YAW_SAMPLES - 1) as f64;
                    let alpha = (w1 - w) / h;
                    push(sum / g.mass, alpha, w, alpha);
                }
            }
        }
    }
    out
}
