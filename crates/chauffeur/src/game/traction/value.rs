//! The solved traction game: the tube, the value, both players' optimal play and its error
//! estimate.

use super::grid::{TractionGrid, axis};
use super::motions::{Motion, motion, motions};
use super::{PLAY_COURANT, Scheme, SolverError, TractionLimits, TractionSettings, Variant, validate};
use crate::game::grid::{Cell, HalfGrid, Slabs};
use crate::game::richardson::{RichardsonEstimate, estimate};
use crate::game::sweep::sweep;
use crate::game::tube::{Progress, Step, TubeGame, march};
use serde::Serialize;

/// The game under the traction limit as a tube ([`super::tube`]): a slab per speed (and yaw-rate)
/// node, each with the controls available there.
struct TractionTube {
    grid: TractionGrid,
    steps: Vec<Vec<Step>>,
    stencils: Vec<Vec<[Slabs; 2]>>,
    reach: f64,
}

impl TubeGame for TractionTube {
    fn plane(&self) -> &HalfGrid {
        &self.grid.plane
    }
    fn slabs(&self) -> usize {
        self.grid.nv * self.grid.nw
    }
    fn controls(&self, slab: usize) -> (&[Step], &[[Slabs; 2]]) {
        (&self.steps[slab], &self.stencils[slab])
    }
    fn evader_reach(&self) -> f64 {
        self.reach
    }
}

/// The solved game under the traction limit.
#[derive(Debug, Clone)]
pub struct TractionValue {
    /// Which variant.
    pub variant: Variant,
    /// The limits.
    pub limits: TractionLimits,
    /// The settings used.
    pub settings: TractionSettings,
    /// The grid.
    pub grid: TractionGrid,
    /// Least capture time at each node, s (`∞`: not reached by `t_max`, capture not
    /// guaranteed), index `(l·nv + m)·slab + j·nx + i`.
    pub capture_time: Vec<f64>,
    /// `capture_time` with `∞` replaced by a time past the end (for feedback, which needs
    /// differences).
    capped: Vec<f64>,
    /// The solver's step, s.
    pub time_step: f64,
    /// Steps taken.
    pub steps: usize,
    /// Time at which the front stopped (all reached, stalled, or `t_max`), s.
    pub final_time: f64,
}

/// Both players' choice at a state (from [`TractionValue::play`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TractionPlay {
    /// `T*` at the state, s.
    pub value: f64,
    /// The pursuer's tangential acceleration, m/s².
    pub accel: f64,
    /// The pursuer's yaw rate (A, rad/s) or yaw acceleration (B, rad/s²); > 0 turns left.
    pub turn: f64,
    /// The evader's heading in the reduced frame, rad.
    pub evader_heading: f64,
}

/// A point of an optimal play ([`TractionValue::play_out`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TractionPlayPoint {
    /// Time, s.
    pub t: f64,
    /// Evader's reduced position x, m.
    pub x: f64,
    /// Evader's reduced position y, m.
    pub y: f64,
    /// Pursuer's speed, m/s.
    pub speed: f64,
    /// Pursuer's yaw rate, rad/s.
    pub yaw_rate: f64,
    /// Pursuer's tangential acceleration over the next step, m/s².
    pub accel: f64,
    /// `T*` at the state, s.
    pub value: f64,
}

impl TractionValue {
    /// Solves a variant of the game.
    ///
    /// ```
    /// use chauffeur::game::traction::*;
    /// let limits = chauffeur::scenario::preset("near-optimal").unwrap().traction_limits(Variant::InstantTurn);
    /// let mut s = TractionSettings::preset(Variant::InstantTurn, TractionAccuracy::Coarse);
    /// s.nodes = 61;
    /// let v = TractionValue::solve(Variant::InstantTurn, &limits, &s).unwrap();
    /// // Straight ahead at top speed: the gap over the closing speed, (3 − 0.5)/(2 − 0.5) s.
    /// assert!((v.value([3.0, 0.0], 2.0, 0.0) - 2.5 / 1.5).abs() < 0.02);
    /// ```
    pub fn solve(variant: Variant, limits: &TractionLimits, settings: &TractionSettings) -> Result<Self, SolverError> {
        Self::solve_with_progress(variant, limits, settings, &mut |_| {})
    }

    /// [`TractionValue::solve`], reporting after every step of the tube to `progress`.
    pub fn solve_with_progress(
        variant: Variant,
        limits: &TractionLimits,
        settings: &TractionSettings,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<Self, SolverError> {
        validate(variant, limits, settings)?;
        let grid = TractionGrid::new(variant, limits, settings);
        let h = settings.sl_courant * settings.spacing() / limits.top_speed;
        let slab_motions: Vec<Vec<Motion>> = (0..grid.nv * grid.nw)
            .map(|sl| motions(variant, limits, settings, h, grid.v(sl % grid.nv), grid.w(sl / grid.nv, sl % grid.nv)))
            .collect();
        let tube = TractionTube {
            grid,
            steps: slab_motions.iter().map(|ms| ms.iter().map(|m| m.step).collect()).collect(),
            // Each control's slab stencils at the speed and yaw rate it ends at, unmirrored and
            // mirrored: the same for every node of a slab.
            stencils: slab_motions
                .iter()
                .map(|ms| ms.iter().map(|m| [grid.slab_stencil(m.v1, m.w1), grid.slab_stencil(m.v1, -m.w1)]).collect())
                .collect(),
            reach: h * limits.evader_speed,
        };
        match settings.scheme {
            Scheme::Tube => {
                let max_steps = (settings.t_max / h).ceil() as usize;
                let front = march(&tube, limits.capture_radius, h, max_steps, |p, _| progress(p));
                let (t, steps) = (front.capture_time, front.steps);
                let final_time = steps as f64 * h;
                Ok(Self::from_parts(variant, *limits, *settings, t, h, steps, final_time))
            }
            Scheme::Sweep => {
                let r = sweep(&tube, limits.capture_radius, h, settings.t_max, progress);
                let final_time = r.capture_time.iter().copied().filter(|t| t.is_finite()).fold(0.0, f64::max);
                Ok(Self::from_parts(variant, *limits, *settings, r.capture_time, h, r.sweeps, final_time))
            }
        }
    }

    /// A value from its solved parts (the solver's result, or a saved game read back): the grid
    /// is rebuilt from the limits and settings. `capture_time` must have [`TractionGrid::len`]
    /// values (checked by the callers).
    pub(crate) fn from_parts(
        variant: Variant,
        limits: TractionLimits,
        settings: TractionSettings,
        capture_time: Vec<f64>,
        time_step: f64,
        steps: usize,
        final_time: f64,
    ) -> Self {
        let grid = TractionGrid::new(variant, &limits, &settings);
        let capped = capture_time.iter().map(|&v| if v.is_finite() { v } else { final_time + 10.0 }).collect();
        Self { variant, limits, settings, grid, capture_time, capped, time_step, steps, final_time }
    }

    /// `T*` at a state (evader at `z` in the pursuer's frame, pursuer speed `v` and yaw rate `w`;
    /// `w` is ignored in variant A), multilinear; where a corner is unreached, the value of the
    /// heaviest corner (so `∞` where capture is not guaranteed). States beyond the grid take the
    /// clamped state's value.
    pub fn value(&self, z: [f64; 2], v: f64, w: f64) -> f64 {
        let (Cell { k: corner, a, b, .. }, slabs) = self.grid.stencil(z, v, w);
        let nx = self.grid.plane.nx;
        let mut sum = 0.0;
        let (mut heaviest, mut hw) = (f64::INFINITY, -1.0);
        for (&o, &wt) in slabs.offsets[..slabs.used].iter().zip(&slabs.weights[..slabs.used]) {
            let k = o + corner;
            for (off, pw) in [(0, (1.0 - a) * (1.0 - b)), (1, a * (1.0 - b)), (nx, (1.0 - a) * b), (nx + 1, a * b)] {
                let (val, weight) = (self.capture_time[k + off], wt * pw);
                if weight > hw {
                    (heaviest, hw) = (val, weight);
                }
                if weight > 0.0 {
                    sum += weight * val;
                }
            }
        }
        if sum.is_finite() { sum } else { heaviest }
    }

    /// The look-ahead step of [`TractionValue::play`] and [`TractionValue::play_out`], s: the
    /// solver's step, but at most that of Courant number [`PLAY_COURANT`]. Variant B solves at
    /// Courant 3 (its value converges as well, a third cheaper), but a strategy that commits to
    /// a control for 0.18 s (the standard grid's step) turns late: on μ = 0.3 the slip plant
    /// steered by the standard B game's play captured at 3.919 s with the solver's step and at
    /// 3.806 s with this one. On the fine games of μ = 0.2, 0.3 and 0.5 the two are within 1 %
    /// (4.221, 3.710, 3.059 s against 4.236, 3.700, 3.087 s); Courant 1 or 1.5 is no better.
    /// For variant A's presets this is the solver's step, to the bit.
    pub fn play_step(&self) -> f64 {
        self.time_step.min(PLAY_COURANT * self.settings.spacing() / self.limits.top_speed)
    }

    /// Both players' optimal choice at a state: the evader climbs `∇T*` in the plane, the
    /// pursuer takes the control whose image after one look-ahead step
    /// ([`TractionValue::play_step`]) and the evader's reply has the least `T*`.
    pub fn play(&self, z: [f64; 2], v: f64, w: f64) -> TractionPlay {
        let g = &self.grid;
        let h = self.play_step();
        let (_, grad) = g.interp(&self.capped, z, v, w);
        let evader_heading = grad[1].atan2(grad[0]);
        let reach = h * self.limits.evader_speed;
        let mut best = (f64::INFINITY, 0.0, 0.0);
        for m in motions(self.variant, &self.limits, &self.settings, h, v, w) {
            let foot = m.step.foot(z[0], z[1]);
            let (val, gr) = g.interp(&self.capped, foot, m.v1, m.w1);
            let gn = gr[0].hypot(gr[1]);
            let cand = if gn > 0.0 {
                let q = [foot[0] + reach * gr[0] / gn, foot[1] + reach * gr[1] / gn];
                g.interp(&self.capped, q, m.v1, m.w1).0.max(val)
            } else {
                val
            };
            if cand < best.0 {
                best = (cand, m.accel, m.turn);
            }
        }
        TractionPlay { value: self.value(z, v, w), accel: best.1, turn: best.2, evader_heading }
    }

    /// The optimal play from a state on the game's own kinematic model, both players choosing
    /// every look-ahead step ([`TractionValue::play`]), until capture or `t_limit` s.
    pub fn play_out(&self, z0: [f64; 2], v0: f64, w0: f64, t_limit: f64) -> Vec<TractionPlayPoint> {
        let h = self.play_step();
        let (mut z, mut v, mut w) = (z0, v0, w0);
        let mut out = Vec::new();
        let steps = (t_limit.clamp(0.0, 1e4) / h).ceil() as usize;
        for n in 0..=steps {
            let p = self.play(z, v, w);
            let yaw_rate = if self.variant == Variant::InstantTurn { p.turn } else { w };
            out.push(TractionPlayPoint {
                t: n as f64 * h,
                x: z[0],
                y: z[1],
                speed: v,
                yaw_rate,
                accel: p.accel,
                value: p.value,
            });
            if z[0].hypot(z[1]) <= self.limits.capture_radius || n == steps {
                break;
            }
            let (a, alpha, wh) = match self.variant {
                Variant::InstantTurn => (p.accel, 0.0, p.turn),
                Variant::WheelForces => (p.accel, p.turn, w),
            };
            let (px, py, th) = motion(h, v, wh, a, alpha);
            let e = [
                z[0] + h * self.limits.evader_speed * p.evader_heading.cos(),
                z[1] + h * self.limits.evader_speed * p.evader_heading.sin(),
            ];
            let (s, c) = th.sin_cos();
            let (dx, dy) = (e[0] - px, e[1] - py);
            z = [c * dx + s * dy, -s * dx + c * dy];
            v = (v + a * h).clamp(self.limits.min_speed, self.limits.top_speed);
            if self.variant == Variant::WheelForces {
                let bound = (self.limits.traction_accel / v.max(1e-9)).min(self.limits.max_yaw_rate);
                w = (w + alpha * h).clamp(-bound, bound);
            }
        }
        out
    }

    /// `T*` at a state with its Richardson error estimate from this grid and two coarser ones
    /// (every axis coarsened by 2 and by 4; the step follows the plane spacing), checked against
    /// the bounds the game gives ([`TractionValue::bounds_at`]).
    pub fn richardson_at(&self, z: [f64; 2], v: f64, w: f64) -> Result<RichardsonEstimate, SolverError> {
        let e = estimate((self.value(z, v, w), self.grid.plane.dx), |k| {
            let s = self.settings.coarsened(k);
            TractionValue::solve(self.variant, &self.limits, &s).map(|t| (t.value(z, v, w), t.grid.plane.dx))
        })?;
        let (lower, upper) = self.bounds_at(z, v, w);
        Ok(e.bounded(lower, upper))
    }

    /// Bounds on the true `T*` at a state that need no solve: at least the straight chase's
    /// `(|z| − l)/(v_max − w2)` (the evader running straight away closes the gap no faster,
    /// whatever the pursuer does), at most this grid's value (the discrete pursuer, held to a
    /// sampled control set and a step, is no faster than the continuous one: the schemes
    /// converge from above). A variant B estimate is bounded below by variant A's too, which the
    /// caller has (`RichardsonEstimate::bounded`).
    pub fn bounds_at(&self, z: [f64; 2], v: f64, w: f64) -> (f64, f64) {
        let l = &self.limits;
        let gap = (z[0].hypot(z[1]) - l.capture_radius).max(0.0);
        (gap / (l.top_speed - l.evader_speed), self.value(z, v, w))
    }

    /// The plane slice at the speed node nearest `v` (and yaw rate 0 in variant B) as rows of
    /// `(x, y, T*)`, y from −L to L.
    pub fn slice(&self, v: f64) -> Vec<(f64, f64, f64)> {
        let g = &self.grid;
        let p = &g.plane;
        let (m, c) = axis(v, g.v_min, g.dv, g.nv);
        let m = if c > 0.5 { m + 1 } else { m };
        let l = g.nw / 2;
        let base = (l * g.nv + m) * g.slab();
        let mut out = Vec::with_capacity(p.nx * (2 * p.ny - 1));
        for jj in 0..(2 * p.ny - 1) {
            let (j, sign) = if jj < p.ny - 1 { (p.ny - 1 - jj, -1.0) } else { (jj - (p.ny - 1), 1.0) };
            for i in 0..p.nx {
                out.push((p.x(i), sign * p.y(j), self.capture_time[base + p.index(i, j)]));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::GameParams;
    use crate::game::solver::{SolverSettings, ValueFunction};
    use crate::game::traction::TractionAccuracy;

    fn limits() -> TractionLimits {
        TractionLimits {
            top_speed: 2.0,
            min_speed: 0.3,
            evader_speed: 0.5,
            capture_radius: 0.5,
            traction_accel: 0.3 * 9.81,
            wheel_force: 1.24 / 0.095,
            max_yaw_rate: 0.3 * 9.81 / 0.3,
            mass: 17.0,
            yaw_inertia: 0.6,
            half_track: 0.24,
            axle_offset: 0.047,
        }
    }

    #[test]
    fn variant_a_at_constant_top_speed_is_the_classical_game() {
        // No tangential force: the speed stays at its node, and the top-speed slice is the
        // classical game with R = v_max²/a_max (= 2 m with a_max = 2 m/s²).
        let lim = TractionLimits { wheel_force: 0.0, traction_accel: 2.0, ..limits() };
        let s = TractionSettings {
            extent: 8.0,
            nodes: 201,
            speed_nodes: 2,
            yaw_nodes: 1,
            turn_samples: 4,
            sl_courant: 1.25,
            t_max: 40.0,
            scheme: Scheme::Tube,
        };
        let a = TractionValue::solve(Variant::InstantTurn, &lim, &s).unwrap();
        let game = GameParams { turn_radius: lim.top_speed_turn_radius(), ..GameParams::default() };
        assert!((game.turn_radius - 2.0).abs() < 1e-12);
        let c = ValueFunction::solve(&game, &SolverSettings { nodes: 201, ..SolverSettings::default() }).unwrap();
        for z in [[-1.0, 0.0], [3.0, 2.0], [0.0, 4.0], [-4.0, -3.0], [5.0, -1.0]] {
            let (ta, tc) = (a.value(z, 2.0, 0.0), c.value(z));
            // The same scheme, grid, step and controls (u ∈ {−1, 0, 1} on exact arcs), computed
            // with the spacings' inverses instead of divisions: bit for bit equal with
            // divisions, and with inverses round-off is amplified where the evader's reply
            // direction (the gradient's) is ill-conditioned at kinks of φ, by up to 1.1·10⁻⁴
            // relative (measured). The grid's own error is about 1 % here (T at the start:
            // 8.819 s on 201², 8.741 s on 401²), so 5·10⁻⁴ tells round-off from another game.
            assert!((ta - tc).abs() <= 5e-4 * tc, "{z:?}: {ta} vs {tc}");
        }
    }

    #[test]
    fn the_swept_stationary_scheme_agrees_with_the_tube_within_the_tubes_error_estimate() {
        // Two discretisations of one game (the tube's level sets, the stationary scheme's
        // capture times), each first order: on the coarse preset their values at the paper's
        // start differ by less than the tube's own three-grid error estimate, and the swept
        // value lies between the tube's extrapolation (less its error) and the tube's value.
        let (lim, z) = (limits(), [-1.0, 0.0]);
        let s = TractionSettings::preset(Variant::InstantTurn, TractionAccuracy::Coarse);
        let tube = TractionValue::solve(Variant::InstantTurn, &lim, &s).unwrap();
        let est = tube.richardson_at(z, 2.0, 0.0).unwrap();
        let (extrapolated, error) = est.extrapolation().expect("the coarse preset's grids are asymptotic");
        let swept_settings = TractionSettings { scheme: Scheme::Sweep, ..s };
        let swept = TractionValue::solve(Variant::InstantTurn, &lim, &swept_settings).unwrap();
        let (t, ts) = (tube.value(z, 2.0, 0.0), swept.value(z, 2.0, 0.0));
        assert!((ts - t).abs() <= error, "swept {ts} against the tube's {t} ± {error}");
        assert!(ts >= extrapolated - error && ts <= t, "swept {ts}, tube {t}, extrapolated {extrapolated} ± {error}");
        // Straight ahead at top speed: the tail chase, gap over closing speed, as the tube's.
        let ahead = swept.value([3.0, 0.0], 2.0, 0.0);
        assert!((ahead - 2.5 / 1.5).abs() < 0.02, "{ahead}");
        // The same bits on one thread as on the pool (fixed blocks, module docs).
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let again = one.install(|| TractionValue::solve(Variant::InstantTurn, &lim, &swept_settings).unwrap());
        assert!(again.capture_time.iter().zip(&swept.capture_time).all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    fn settings(variant: Variant, nodes: usize, speeds: usize, yaws: usize) -> TractionSettings {
        TractionSettings {
            nodes,
            speed_nodes: speeds,
            yaw_nodes: yaws,
            ..TractionSettings::preset(variant, TractionAccuracy::Coarse)
        }
    }

    #[test]
    fn variant_b_approaches_variant_a_as_the_torque_bound_grows() {
        // Same grid, same step, same least speed: with 10 times the wheel force B's yaw rate
        // comes within a few hundredths of a second to any value (α·h ≫ the lateral limit's ω),
        // and the friction ellipse, not the force, bounds a_t in both: B's control set becomes
        // A's. (The presets' Courant numbers differ, 2 for A and 3 for B; here B takes A's, so
        // that what is compared is the games, not the steps: at Courant 3 on this coarse plane the
        // step is 0.36 s.)
        let z = [-1.0, 0.0];
        let a_settings = settings(Variant::InstantTurn, 43, 17, 1);
        let a10 = {
            let lim = TractionLimits { wheel_force: 10.0 * limits().wheel_force, ..limits() };
            TractionValue::solve(Variant::InstantTurn, &lim, &a_settings).unwrap()
        };
        let b = |factor: f64| {
            let lim = TractionLimits { wheel_force: factor * limits().wheel_force, ..limits() };
            let s =
                TractionSettings { sl_courant: a_settings.sl_courant, ..settings(Variant::WheelForces, 43, 17, 17) };
            TractionValue::solve(Variant::WheelForces, &lim, &s).unwrap()
        };
        let (ta, tb1, tb10) = (a10.value(z, 2.0, 0.0), b(1.0).value(z, 2.0, 0.0), b(10.0).value(z, 2.0, 0.0));
        // Measured on this 43² × 17 × 17 grid: A 2.258 s, B 3.768 s with the paper's torque
        // bound, 2.368 s with ten times it (the lateral force's moment then matters little). The
        // gap to A shrinks fourteenfold; what is left is the yaw-rate axis's interpolation error
        // (5 % on this grid).
        assert!(tb1 > tb10 && tb10 >= ta - 0.01, "A {ta}, B×1 {tb1}, B×10 {tb10}");
        assert!((tb10 - ta).abs() < 0.1 * (tb1 - ta), "A {ta}, B×1 {tb1}, B×10 {tb10}");
        assert!((tb10 - ta).abs() < 0.08 * ta, "A {ta}, B×10 {tb10}");
    }

    #[test]
    fn variant_b_balances_the_wheels_moment_against_the_lateral_force() {
        // Eq. (1) with F3 = M·v·ω: at constant speed and full differential force the yaw rate
        // rises as ω* (1 − e^{−t/τ}), τ = I/(d·M·v), to ω* = 2·b·F_w/(d·M·v), where the wheels'
        // moment holds the lateral force's. The friction limit is lifted so that it does not cut
        // in first.
        let lim = TractionLimits { traction_accel: 100.0, max_yaw_rate: 100.0, top_speed: 2.0, ..limits() };
        let s = settings(Variant::WheelForces, 43, 9, 9);
        let (h, v) = (0.05, 1.0);
        let tau = lim.yaw_inertia / (lim.axle_offset * lim.mass * v);
        let w_star = 2.0 * lim.half_track * lim.wheel_force / (lim.axle_offset * lim.mass * v);
        let mut w = 0.0;
        for n in 1..=200 {
            // The control that turns hardest left: the whole force difference, no tangential force.
            let m = motions(Variant::WheelForces, &lim, &s, h, v, w)
                .into_iter()
                .max_by(|a, b| a.w1.total_cmp(&b.w1))
                .unwrap();
            w = m.w1;
            let exact = w_star * (1.0 - (-(n as f64) * h / tau).exp());
            assert!((w - exact).abs() <= 1e-9 * w_star, "step {n}: {w} against {exact}");
        }
        // Neglecting the moment (d = 0) turns faster, so it lowers T*: the moment is a cost.
        let t = |d: f64| {
            let lim = TractionLimits { axle_offset: d, ..limits() };
            TractionValue::solve(Variant::WheelForces, &lim, &s).unwrap().value([-1.0, 0.0], 2.0, 0.0)
        };
        // Measured on this 43² × 9 × 9 grid (Courant 3): 4.060 against 3.818 s (+6.3 %; +10 %
        // on the standard grid at Courant 2, 3.637 against 3.300 s).
        let (with, without) = (t(limits().axle_offset), t(0.0));
        assert!(with > 1.03 * without, "with the moment {with} s, without {without} s");
    }

    #[test]
    fn the_optimal_play_keeps_t_plus_t_star_at_the_start_value() {
        // Along the closed-loop play of both players on the game's own model, t + T*(z(t)) is
        // the value of the start (the strategies are consistent with T*) to within 2 %, and the
        // capture happens then.
        let v = TractionValue::solve(
            Variant::InstantTurn,
            &limits(),
            &TractionSettings::preset(Variant::InstantTurn, TractionAccuracy::Coarse),
        )
        .unwrap();
        let t0 = v.value([-1.0, 0.0], 2.0, 0.0);
        let play = v.play_out([-1.0, 0.0], 2.0, 0.0, 3.0 * t0);
        let last = play.last().unwrap();
        assert!(last.x.hypot(last.y) <= v.limits.capture_radius, "no capture: {last:?}");
        for p in &play {
            assert!((p.t + p.value - t0).abs() <= 0.02 * t0, "{p:?} against T*(start) = {t0}");
            assert!((v.limits.min_speed..=v.limits.top_speed).contains(&p.speed), "{p:?}");
            // Within the friction ellipse (A's yaw rate is the control).
            let lat = p.speed * p.yaw_rate;
            assert!(p.accel * p.accel + lat * lat <= v.limits.traction_accel.powi(2) * (1.0 + 1e-9), "{p:?}");
        }
        // It brakes to turn: the speed falls well under the top speed.
        let slowest = play.iter().map(|p| p.speed).fold(f64::INFINITY, f64::min);
        assert!(slowest < 0.6 * v.limits.top_speed, "slowest {slowest}");
        // And beats the classical game with the traction's radius at top speed (5.49 s on 401²).
        assert!(t0 < 0.6 * 5.49, "{t0}");
    }

    #[test]
    fn limits_that_cannot_work_are_refused_naming_the_key() {
        let base = limits();
        let coarse = settings(Variant::InstantTurn, 43, 17, 1);
        for (lim, key) in [
            (TractionLimits { min_speed: 2.0, ..base }, "traction.min_speed"),
            (TractionLimits { min_speed: 3.0, ..base }, "traction.min_speed"),
            (TractionLimits { traction_accel: f64::NAN, ..base }, "traction.traction_accel"),
            (TractionLimits { traction_accel: 0.0, ..base }, "traction.traction_accel"),
            (TractionLimits { evader_speed: 2.0, ..base }, "traction.evader_speed"),
            (TractionLimits { wheel_force: -1.0, ..base }, "traction.wheel_force"),
        ] {
            let e = TractionValue::solve(Variant::InstantTurn, &lim, &coarse).unwrap_err();
            assert_eq!(e.key, key, "{e}");
        }
        let e = TractionValue::solve(
            Variant::InstantTurn,
            &base,
            &TractionSettings { nodes: 4001, speed_nodes: 1001, ..coarse },
        )
        .unwrap_err();
        assert_eq!(e.key, "solver.nodes", "{e}");
        let e = TractionValue::solve(Variant::InstantTurn, &base, &TractionSettings { sl_courant: 1e-300, ..coarse })
            .unwrap_err();
        assert_eq!(e.key, "solver.sl_courant", "{e}");
    }

    #[test]
    fn a_surface_too_slippery_to_turn_leaves_an_escape_region() {
        // a_max = 0.05 m/s²: the tightest turn at the least speed is 1.8 m, and braking from
        // 2 m/s takes 34 s. An evader 1 m behind escapes within the horizon (T* = ∞ there);
        // the solve ends at the horizon, not later.
        let lim = TractionLimits { traction_accel: 0.05, ..limits() };
        let s = TractionSettings { t_max: 8.0, ..settings(Variant::InstantTurn, 43, 9, 1) };
        let v = TractionValue::solve(Variant::InstantTurn, &lim, &s).unwrap();
        assert!(v.value([-1.0, 0.0], 2.0, 0.0).is_infinite());
        // Ahead at 1 m the pursuer, unable to turn, still closes in: at least 0.5/1.5 s if the
        // evader flees straight, within a step of that whichever way it runs.
        let ahead = v.value([1.0, 0.0], 2.0, 0.0);
        assert!(ahead >= 0.5 / 1.5 - v.time_step && ahead <= 0.5 / 1.5 + 2.0 * v.time_step, "{ahead}");
        assert!(v.final_time <= s.t_max + v.time_step);
        assert!(v.capture_time.iter().any(|t| t.is_infinite()));
    }
}
