//! The pursuit game under the robot's own limits: speed (and yaw rate) as states, the turn
//! bounded by traction instead of a fixed radius (issue 13; the paper, Section II, calls this game
//! "extremely hard, if not impossible" and plays the classical one instead).
//!
//! # The games
//!
//! Reduced coordinates as in the classical game ([`super`]: the evader at `z = (x, y)` in the
//! pursuer's body frame, `x` along the heading, `y` to the left), plus the pursuer's speed `v`
//! and, in variant B, its yaw rate `ω` (counter-clockwise positive, [`crate::frame`]):
//!
//! ```text
//! ẋ = −v + ω·y + w2·cos ψ,   ẏ = −ω·x + w2·sin ψ,   v̇ = a_t,   (B:) ω̇ = α.
//! ```
//!
//! * **Variant A** ([`Variant::InstantTurn`], states `x, y, v`): the yaw rate is chosen
//!   instantly; the controls `(a_t, ω)` lie in the friction ellipse `a_t² + (v·ω)² ≤ a_max²`
//!   with `|a_t| ≤ a_τ = 2·F_w/M` (the wheel-force bound `F_w`, [`TractionLimits::wheel_force`])
//!   and `|ω| ≤ ω_max`; `v_min ≤ v ≤ v_max`.
//! * **Variant B** ([`Variant::WheelForces`], states `x, y, v, ω`): the two wheel forces are the
//!   controls, `|F_i| ≤ F_w`, `a_t = (F1 + F2)/M`, `α = b·(F1 − F2)/I` (wheel 1 right, so
//!   `F1 > F2` turns left); the friction ellipse bounds the tangential acceleration given the
//!   lateral one, `|a_t| ≤ √(a_max² − (v·ω)²)`, and the lateral acceleration is a state
//!   constraint `|v·ω| ≤ a_max`, `|ω| ≤ ω_max`; `v_min ≤ v ≤ v_max` (`v_min = 0` by default).
//!
//! The evader has simple motion at `w2`; capture when `|z| ≤ l`. `T*(state)` is the least time
//! the pursuer can force capture in against any evasion.
//!
//! # Assumptions, and where they are optimistic
//!
//! * No slip-angle dynamics: the lateral force is there the moment it is needed, up to the peak
//!   (the real robot needs the seeking's climb, about 0.3 s, issue 12). Optimistic.
//! * The moment `F3·d` of the lateral force about the centre of mass (eq. 1: `I·φ̈ =
//!   b·(F1 − F2) − F3·d`) is kept in variant B with `F3 = M·v·ω`, the force the turn needs
//!   ([`TractionLimits::axle_offset`]): `ω̇ = b·(F1 − F2)/I − (d·M·v/I)·ω`. With `d = 4.7 cm`
//!   and `F3` at the peak (50 N on μ = 0.3, 117 N on 0.7) that moment (2.4 and 5.5 N·m) is
//!   comparable to the most the wheels give (6.3 N·m): it slows the turn's onset and, on high μ,
//!   leaves little moment to hold the peak. Neglecting it (`d = 0`, as before) lowered `T*(start)`
//!   on μ = 0.3 by 9 % on the standard grid (3.300 against 3.637 s, at Courant number 2).
//!   Variant A, whose yaw rate is chosen instantly, has no moment balance.
//! * The friction ellipse couples the two directions; the paper's tyre (eq. 6) does not, and so
//!   lets each wheel exceed `μ·F_z` by up to 13 % in a turn (issue 13): on the friction side the
//!   game is *pessimistic* against the paper's plant.
//! * Variant B holds `|v·ω| ≤ a_max` by clamping `ω` at the end of each step (the pursuer can
//!   always shed yaw rate fast enough, `α` reaching 10 rad/s² with the paper's robot).
//! * `ω_max` bounds the grid in variant B; by default it is the traction limit's turn rate at
//!   0.3 m/s (`a_max/0.3`), which no optimal play from the paper's start comes near.
//!
//! # Scheme
//!
//! The classical solver's semi-Lagrangian tube ([`super::solver`]) on a tensor grid: the half
//! plane of [`super::grid::HalfGrid`] (mirror symmetry `T(x, −y, v, ω) = T(x, y, v, −ω)`) times
//! uniform speed nodes (times uniform yaw-rate nodes in B), multilinear interpolation.
//! `φⁿ⁺¹ = min(φⁿ, min_u max_{|e|≤1} φⁿ(F_u(state) + h·w2·e))` where `F_u` is the state after the
//! pursuer holds control `u` for `h` (its displacement by Simpson's rule on the arc with the
//! speed and yaw rate varying linearly, `O(h⁵)`), and the evader's maximum is taken along the
//! interpolant's gradient as in the classical scheme. The pursuer's minimum over its control set
//! is not at corners in variant A: the Hamiltonian is linear in `(a_t, ω)`, so its minimum lies
//! on the boundary of the convex set, sampled at [`TractionSettings::turn_samples`] angles plus
//! the exact corners where the ellipse meets `|a_t| = a_τ`. In variant B the set is a polygon in
//! `(F1 + F2, F1 − F2)`; its vertices, the midpoints of its edges and points between on five
//! lines of constant `F1 + F2` are the controls (25: a control held over a step is not at a
//! vertex of the one-step problem, and the edges' midpoints lower `T*` by 2–8 %). Speeds beyond
//! `[v_min, v_max]` are excluded by clamping `a_t` within the step.
//!
//! Feedback for both players ([`TractionValue::play`]) comes from the arrival time `T` itself:
//! the evader climbs its gradient, the pursuer takes the control whose one-step image, after the
//! evader's best reply, has the least `T`.

use super::grid::{Cell, HalfGrid, Rounding, Slabs};
use super::tube::{Step, TubeGame, march};
use super::solver::{RichardsonEstimate, SolverError, check, richardson};
use serde::{Deserialize, Serialize};

/// Which game under the traction limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// Variant A: states `(x, y, v)`, the yaw rate chosen instantly within the friction ellipse.
    InstantTurn,
    /// Variant B: states `(x, y, v, ω)`, the wheel forces as controls.
    WheelForces,
}

impl Variant {
    /// The name on the command line and in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Variant::InstantTurn => "instant-turn",
            Variant::WheelForces => "wheel-forces",
        }
    }
}

/// The physical limits of the game (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TractionLimits {
    /// Top speed `v_max`, m/s (the classical game's pursuer speed, to compare at the same top
    /// speed).
    pub top_speed: f64,
    /// Least speed `v_min`, m/s, in `[0, v_max)`.
    pub min_speed: f64,
    /// Evader's speed `w2`, m/s, in `[0, v_max)`.
    pub evader_speed: f64,
    /// Capture radius `l`, m.
    pub capture_radius: f64,
    /// Peak traction per unit mass `a_max`, m/s²: the friction ellipse's radius.
    pub traction_accel: f64,
    /// Bound on each wheel's tractive force `F_w`, N (the torque bound over the wheel radius, and
    /// at most the wheel's longitudinal peak). `0` leaves the speed constant.
    pub wheel_force: f64,
    /// Largest yaw rate `ω_max`, rad/s (bounds variant B's grid).
    pub max_yaw_rate: f64,
    /// Mass `M`, kg.
    pub mass: f64,
    /// Yaw moment of inertia `I`, kg·m².
    pub yaw_inertia: f64,
    /// Half-track `b`, m.
    pub half_track: f64,
    /// Offset `d` of the axle ahead of the centre of mass, m: in variant B the lateral force the
    /// turn needs, `F3 = M·v·ω`, acts there and its moment `−F3·d` opposes the yaw rate (eq. 1).
    /// `0` neglects it, and is variant A's (its yaw rate is chosen at once: no moment balance).
    /// Files without the key (before issue 13's moment) read as `0`.
    #[serde(default)]
    pub axle_offset: f64,
}

/// The speed below which the default `ω_max` is the traction limit's turn rate, m/s.
pub const YAW_RATE_BOUND_SPEED: f64 = 0.3;

impl TractionLimits {
    /// Bound on the tangential acceleration from the wheel forces, `a_τ = 2·F_w/M`, m/s².
    pub fn tangential_accel(&self) -> f64 {
        2.0 * self.wheel_force / self.mass
    }

    /// Bound on the yaw acceleration, `2·b·F_w/I`, rad/s².
    pub fn yaw_accel(&self) -> f64 {
        2.0 * self.half_track * self.wheel_force / self.yaw_inertia
    }

    /// The turning radius the traction allows at top speed, `v_max²/a_max`, m: the radius of
    /// the classical game this one reduces to at constant top speed.
    pub fn top_speed_turn_radius(&self) -> f64 {
        self.top_speed * self.top_speed / self.traction_accel
    }
}

/// Numerical settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TractionSettings {
    /// Half-width of the plane `[−L, L]²`, m.
    pub extent: f64,
    /// Nodes a side of the plane (odd).
    pub nodes: usize,
    /// Speed nodes over `[v_min, v_max]` (≥ 2).
    pub speed_nodes: usize,
    /// Yaw-rate nodes over `[−ω_max, ω_max]` (odd; variant B only, 1 in variant A).
    pub yaw_nodes: usize,
    /// Samples of the control set's curved boundary in variant A (even: `turn_samples/2 − 1` on
    /// each turning side between the corners, the full turn at constant speed among them), beside
    /// the set's four corners and two straight runs.
    pub turn_samples: usize,
    /// Courant number `v_max·h/Δx` of the step `h`.
    pub sl_courant: f64,
    /// Largest capture time computed, s.
    pub t_max: f64,
}

/// Accuracy presets (plane of ±5 m: moving the edge to ±4 or ±8 m changes variant A's `T*` at
/// the paper's start on μ = 0.3 by under 0.1 %).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TractionAccuracy {
    /// Quick looks.
    Coarse,
    /// The default.
    Standard,
    /// Reference values.
    Fine,
}

impl TractionSettings {
    /// The grid of the traction-optimal pursuer's game: variant A at the coarse preset's 12-cm
    /// spacing and 33 speeds on a ±8 m plane (135² nodes, about 7 s on 2 cores). The plane is
    /// wider than the preset's so that the optimal play covers the starts of a study (within ±4 m
    /// of the pursuer) and the edge's clamped values stay away from them.
    pub fn traction_optimal() -> Self {
        Self { extent: 8.0, nodes: 135, ..Self::preset(Variant::InstantTurn, TractionAccuracy::Coarse) }
    }

    /// The settings of a preset for a variant.
    pub fn preset(variant: Variant, a: TractionAccuracy) -> Self {
        let level = match a {
            TractionAccuracy::Coarse => 0,
            TractionAccuracy::Standard => 1,
            TractionAccuracy::Fine => 2,
        };
        // Every axis refined together (the step follows the plane): the scheme's error goes as
        // (Δx² + Δv² + Δω²)/h + h, so refining the plane alone with coarse speeds grows it.
        let (nodes, speed_nodes, yaw_nodes) = match variant {
            Variant::InstantTurn => ([85, 169, 337][level], [33, 65, 129][level], 1),
            Variant::WheelForces => ([43, 85, 169][level], [9, 17, 33][level], [9, 17, 33][level]),
        };
        // Variant B's horizon is 12 s, so that its fine grid's bound on node updates (every step
        // to t_max, 25 controls) stays within MAX_NODE_UPDATES: every node of the ±5 m plane is
        // reached well before (the front stops at 4.9 s on μ = 0.3, 5.5 s on 0.2, 7.6 s on 0.1).
        let t_max = match variant {
            Variant::InstantTurn => 20.0,
            Variant::WheelForces => 12.0,
        };
        // Courant number: 2 for A; 3 for B, whose error is dominated by the speed and yaw-rate
        // axes' interpolation (refining them on 85² × 17 × 17 lowers T* by 0.03–0.05 s, the
        // step from Courant 3 to 2 by 0.006 s on μ = 0.3) and whose fine grid then solves in
        // 54 steps instead of 80 (three-grid estimate 1.5 % instead of 2.9 %, order 1.71).
        let sl_courant = match variant {
            Variant::InstantTurn => 2.0,
            Variant::WheelForces => 3.0,
        };
        Self { extent: 5.0, nodes, speed_nodes, yaw_nodes, turn_samples: 16, sl_courant, t_max }
    }

    /// Plane spacing, m.
    pub fn spacing(&self) -> f64 {
        2.0 * self.extent / (self.nodes - 1) as f64
    }

    /// The settings with every axis coarsened by `2^k` (nodes `(n − 1)/2^k + 1`).
    pub fn coarsened(&self, k: u32) -> Self {
        let c = |n: usize| (n - 1) / (1 << k) + 1;
        Self { nodes: c(self.nodes), speed_nodes: c(self.speed_nodes), yaw_nodes: c(self.yaw_nodes), ..*self }
    }
}

/// The largest Courant number of a strategy's look-ahead step ([`TractionValue::play_step`]):
/// variant A's presets' own.
pub const PLAY_COURANT: f64 = 2.0;

/// The most node updates (nodes × controls × steps) a solve may take: about 30 min on 2 cores
/// at the 18 ns a node update measured (the bound counts every step to `t_max`; solves usually
/// stop sooner, when every node is reached).
pub const MAX_NODE_UPDATES: f64 = 1e11;

/// The most nodes a grid may have (three `f64` fields of them are held).
pub const MAX_NODES: f64 = 1.5e8;

/// Validates limits and settings for a variant.
pub fn validate(variant: Variant, g: &TractionLimits, s: &TractionSettings) -> Result<(), SolverError> {
    let pos = |x: f64| x.is_finite() && x > 0.0;
    check(pos(g.top_speed), "traction.top_speed", g.top_speed, "a finite number > 0 m/s")?;
    check(
        g.min_speed.is_finite() && g.min_speed >= 0.0 && g.min_speed < g.top_speed,
        "traction.min_speed",
        g.min_speed,
        "a number in [0, top_speed) m/s",
    )?;
    check(
        g.evader_speed.is_finite() && g.evader_speed >= 0.0 && g.evader_speed < g.top_speed,
        "traction.evader_speed",
        g.evader_speed,
        "a number in [0, top_speed) m/s",
    )?;
    check(pos(g.capture_radius), "traction.capture_radius", g.capture_radius, "a finite number > 0 m")?;
    check(pos(g.traction_accel), "traction.traction_accel", g.traction_accel, "a finite number > 0 m/s²")?;
    check(
        g.wheel_force.is_finite() && g.wheel_force >= 0.0,
        "traction.wheel_force",
        g.wheel_force,
        "a finite number ≥ 0 N",
    )?;
    check(pos(g.max_yaw_rate), "traction.max_yaw_rate", g.max_yaw_rate, "a finite number > 0 rad/s")?;
    check(pos(g.mass), "traction.mass", g.mass, "a finite number > 0 kg")?;
    check(pos(g.yaw_inertia), "traction.yaw_inertia", g.yaw_inertia, "a finite number > 0 kg·m²")?;
    check(pos(g.half_track), "traction.half_track", g.half_track, "a finite number > 0 m")?;
    check(
        g.axle_offset.is_finite() && g.axle_offset.abs() <= 1e3,
        "traction.axle_offset",
        g.axle_offset,
        "a finite number of metres, |d| ≤ 1000",
    )?;
    check(
        pos(s.extent) && s.extent > g.capture_radius && s.extent <= 1e4,
        "solver.extent",
        s.extent,
        "a number in (capture_radius, 10000] m",
    )?;
    check(
        s.nodes % 2 == 1 && (11..=4001).contains(&s.nodes),
        "solver.nodes",
        s.nodes as f64,
        "an odd whole number in [11, 4001]",
    )?;
    check(
        (2..=1001).contains(&s.speed_nodes),
        "solver.speed_nodes",
        s.speed_nodes as f64,
        "a whole number in [2, 1001]",
    )?;
    match variant {
        Variant::InstantTurn => check(s.yaw_nodes == 1, "solver.yaw_nodes", s.yaw_nodes as f64, "1 in variant A")?,
        Variant::WheelForces => check(
            s.yaw_nodes % 2 == 1 && (3..=1001).contains(&s.yaw_nodes),
            "solver.yaw_nodes",
            s.yaw_nodes as f64,
            "an odd whole number in [3, 1001]",
        )?,
    }
    check(
        s.turn_samples % 4 == 0 && (4..=124).contains(&s.turn_samples),
        "solver.turn_samples",
        s.turn_samples as f64,
        "a multiple of 4 in [4, 124]",
    )?;
    check(pos(s.sl_courant) && s.sl_courant <= 100.0, "solver.sl_courant", s.sl_courant, "a number in (0, 100]")?;
    check(pos(s.t_max) && s.t_max <= 1e4, "solver.t_max", s.t_max, "a number in (0, 10000] s")?;
    let (nodes, updates) = solve_cost(variant, g, s);
    check(
        nodes <= MAX_NODES,
        "solver.nodes",
        s.nodes as f64,
        "a grid of at most 1.5·10⁸ nodes (plane × speeds × yaw rates): fewer nodes",
    )?;
    check(
        updates <= MAX_NODE_UPDATES,
        "solver.sl_courant",
        s.sl_courant,
        "settings whose solve stays within 10¹¹ node updates (about 30 min on 2 cores): fewer nodes, a larger sl_courant or a smaller t_max",
    )?;
    Ok(())
}

/// The size of a solve: grid nodes and node updates (nodes × controls × steps) at most.
pub fn solve_cost(variant: Variant, g: &TractionLimits, s: &TractionSettings) -> (f64, f64) {
    let plane = (s.nodes as f64) * ((s.nodes - 1) / 2 + 1) as f64;
    let nodes = plane * s.speed_nodes as f64 * s.yaw_nodes as f64;
    let controls = match variant {
        Variant::InstantTurn => 2.0 * s.turn_samples as f64 + 4.0,
        Variant::WheelForces => (FORCE_SUMS.len() * YAW_SAMPLES) as f64,
    };
    let h = s.sl_courant * s.spacing() / g.top_speed;
    (nodes, nodes * controls * (s.t_max / h).ceil())
}

/// The tensor grid: the half plane, speeds, yaw rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractionGrid {
    /// The half plane.
    pub plane: HalfGrid,
    /// Speed nodes.
    pub nv: usize,
    /// Lowest speed, m/s.
    pub v_min: f64,
    /// Speed spacing, m/s.
    pub dv: f64,
    /// Yaw-rate nodes (1 in variant A), uniform in `q = ω/ω_lim(v) ∈ [−1, 1]`, so that every
    /// node is a state the traction allows ([`TractionGrid::yaw_bound`]).
    pub nw: usize,
    /// Largest yaw rate `ω_max`, rad/s.
    pub w_max: f64,
    /// Peak traction per unit mass, m/s².
    pub a_max: f64,
    /// Spacing of `q` (0 in variant A).
    pub dq: f64,
    inv_dv: f64,
}

/// Where `u` falls on a uniform axis of `n ≥ 2` nodes from `lo` spaced `du`: the lower node and
/// the offset in `[0, 1]`, clamped to the axis.
#[inline(always)]
fn axis(u: f64, lo: f64, du: f64, n: usize) -> (usize, f64) {
    let f = ((u - lo) / du).clamp(0.0, (n - 1) as f64);
    let i = (f as usize).min(n - 2);
    (i, f - i as f64)
}

impl TractionGrid {
    /// The grid of a variant's game for its limits and settings.
    pub(crate) fn new(variant: Variant, g: &TractionLimits, s: &TractionSettings) -> Self {
        let nx = s.nodes;
        let plane = HalfGrid::new(nx, s.extent, Rounding::Reciprocal);
        let nv = s.speed_nodes;
        let dv = (g.top_speed - g.min_speed) / (nv - 1) as f64;
        let (nw, dq) = match variant {
            Variant::InstantTurn => (1, 0.0),
            Variant::WheelForces => (s.yaw_nodes, 2.0 / (s.yaw_nodes - 1) as f64),
        };
        let (w_max, a_max) = (g.max_yaw_rate, g.traction_accel);
        Self { plane, nv, v_min: g.min_speed, dv, nw, w_max, a_max, dq, inv_dv: 1.0 / dv }
    }

    /// Nodes of one speed–yaw-rate slab (the half plane).
    pub fn slab(&self) -> usize {
        self.plane.nx * self.plane.ny
    }

    /// Speed of node `m`, m/s.
    pub fn v(&self, m: usize) -> f64 {
        self.v_min + m as f64 * self.dv
    }

    /// The largest yaw rate at speed `v`, `ω_lim(v) = min(ω_max, a_max/v)`, rad/s: the lateral
    /// acceleration's state constraint.
    pub fn yaw_bound(&self, v: f64) -> f64 {
        if v * self.w_max > self.a_max { self.a_max / v } else { self.w_max }
    }

    /// Yaw rate of node `l` at speed node `m`, rad/s (0 in variant A).
    pub fn w(&self, l: usize, m: usize) -> f64 {
        if self.nw == 1 { 0.0 } else { (-1.0 + l as f64 * self.dq) * self.yaw_bound(self.v(m)) }
    }

    /// Total nodes.
    pub fn len(&self) -> usize {
        self.slab() * self.nv * self.nw
    }

    /// Whether the grid is empty (never: validation requires nodes).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The multilinear stencil at a state: its plane cell and the slabs around its speed and yaw
    /// rate (the yaw rate's sign turned where the point is mirrored from `y < 0`).
    #[inline(always)]
    fn stencil(&self, z: [f64; 2], v: f64, w: f64) -> (Cell, Slabs) {
        let cell = self.plane.cell(z);
        (cell, self.slab_stencil(v, if cell.mirrored { -w } else { w }))
    }

    /// The speed–yaw-rate part of a stencil at speed `v` and yaw rate `w` (already mirrored
    /// where the point is): it does not depend on the plane, so the solver computes it once per
    /// control and slab instead of once per node (two divisions fewer per interpolation).
    #[inline(always)]
    pub(crate) fn slab_stencil(&self, v: f64, w: f64) -> Slabs {
        let slab = self.slab();
        let fv = ((v - self.v_min) * self.inv_dv).clamp(0.0, (self.nv - 1) as f64);
        let m = (fv as usize).min(self.nv - 2);
        let c = fv - m as f64;
        let base = |l: usize, m: usize| (l * self.nv + m) * slab;
        if self.nw == 1 {
            return Slabs {
                offsets: [base(0, m), base(0, m + 1), 0, 0],
                weights: [1.0 - c, c, 0.0, 0.0],
                used: 2,
            };
        }
        let vc = self.v_min + fv * self.dv;
        let (l, d) = axis(w / self.yaw_bound(vc), -1.0, self.dq, self.nw);
        Slabs {
            offsets: [base(l, m), base(l, m + 1), base(l + 1, m), base(l + 1, m + 1)],
            weights: [(1.0 - c) * (1.0 - d), c * (1.0 - d), (1.0 - c) * d, c * d],
            used: 4,
        }
    }

    /// Value and plane gradient of the multilinear interpolant of `f` at a state.
    #[inline(always)]
    fn interp(&self, f: &[f64], z: [f64; 2], v: f64, w: f64) -> (f64, [f64; 2]) {
        let (cell, slabs) = self.stencil(z, v, w);
        (self.plane.value(f, cell, &slabs), self.plane.gradient(f, cell, &slabs))
    }
}

/// One control held over a step, and what it does: the pursuer's displacement `(px, py)` and
/// rotation `θ` (as cos, sin) in its frame at the step's start, and the speed and yaw rate at the
/// end.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Motion {
    step: Step,
    v1: f64,
    w1: f64,
    /// The control: tangential acceleration, m/s².
    accel: f64,
    /// The control: yaw rate (A) or yaw acceleration (B).
    turn: f64,
}

/// Yaw rates sampled per tangential force in variant B (the ends of the reachable range and
/// three between).
const YAW_SAMPLES: usize = 5;

/// Variant B's tangential forces `S = F1 + F2` as fractions of `S_max` ([`motions`]).
const FORCE_SUMS: [f64; 5] = [0.0, 1.0, -1.0, 0.5, -0.5];

/// The pursuer's motion over `h` from speed `v` and yaw rate `w` with tangential acceleration
/// `a` and yaw acceleration `alpha` (both constant): the exact arc when both are 0, else
/// Simpson's rule (`O(h⁵)`).
fn motion(h: f64, v: f64, w: f64, a: f64, alpha: f64) -> (f64, f64, f64) {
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
fn motions(variant: Variant, g: &TractionLimits, s: &TractionSettings, h: f64, v: f64, w: f64) -> Vec<Motion> {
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
        let max_steps = (settings.t_max / h).ceil() as usize;
        let front = march(&tube, limits.capture_radius, h, max_steps, |_, _| {});
        let (t, steps) = (front.capture_time, front.steps);
        let final_time = steps as f64 * h;
        Ok(Self::from_parts(variant, *limits, *settings, t, h, steps, final_time))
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
    /// (every axis coarsened by 2 and by 4; the step follows the plane spacing).
    pub fn richardson_at(&self, z: [f64; 2], v: f64, w: f64) -> Result<RichardsonEstimate, SolverError> {
        let coarse = |k: u32| {
            let mut s = self.settings.coarsened(k);
            s.nodes |= 1;
            if self.variant == Variant::WheelForces {
                s.yaw_nodes |= 1;
            }
            TractionValue::solve(self.variant, &self.limits, &s).map(|t| (t.value(z, v, w), t.grid.plane.dx))
        };
        let (tq, hq) = coarse(2)?;
        let (tm, hm) = coarse(1)?;
        Ok(richardson([tq, tm, self.value(z, v, w)], [hq, hm, self.grid.plane.dx]))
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
