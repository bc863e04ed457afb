//! The pursuit game under the robot's own limits: speed (and yaw rate) as states, the turn
//! bounded by traction instead of a fixed radius (the paper, Section II, calls this game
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
//!   (the real robot needs the seeking's climb, about 0.3 s). Optimistic.
//! * The moment `F3·d` of the lateral force about the centre of mass (eq. 1: `I·φ̈ =
//!   b·(F1 − F2) − F3·d`) is kept in variant B with `F3 = M·v·ω`, the force the turn needs
//!   ([`TractionLimits::axle_offset`]): `ω̇ = b·(F1 − F2)/I − (d·M·v/I)·ω`. With `d = 4.7 cm`
//!   and `F3` at the peak (50 N on μ = 0.3, 117 N on 0.7) that moment (2.4 and 5.5 N·m) is
//!   comparable to the most the wheels give (6.3 N·m): it slows the turn's onset and, on high μ,
//!   leaves little moment to hold the peak. Neglecting it (`d = 0`, as before) lowered `T*(start)`
//!   on μ = 0.3 by 9 % on the standard grid (3.300 against 3.637 s, at Courant number 2).
//!   Variant A, whose yaw rate is chosen instantly, has no moment balance.
//! * The friction ellipse couples the two directions; the paper's tyre (eq. 6) does not, and so
//!   lets each wheel exceed `μ·F_z` by up to 13 % in a turn: on the friction side the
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

mod grid;
mod motions;
mod value;

pub use grid::TractionGrid;
pub use value::{TractionPlay, TractionPlayPoint, TractionValue};

use super::richardson::coarsened_nodes;
use super::{SolverError, check};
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
    /// Files without the key (before the moment was modelled) read as `0`.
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

/// Numerical settings: the grid, the step and the horizon of a solve.
///
/// The default is the grid of the traction-optimal pursuer's game (a scenario's
/// `traction_game` section): variant A at the coarse preset's 12-cm spacing and 33 speeds on a
/// ±8 m plane (135² nodes, about 7 s on 2 cores). Its plane is wider than the presets' so that
/// the optimal play covers the starts of a study (within ±4 m of the pursuer) and the edge's
/// clamped values stay away from them. A key left out takes its default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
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
    /// How the scheme is solved: `tube` (march the level set to the horizon, the reference) or
    /// `sweep` (Gauss–Seidel sweeps of the stationary scheme, [`crate::game::sweep`]).
    pub scheme: Scheme,
}

/// How a game's semi-Lagrangian scheme is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scheme {
    /// March the tube of level sets step by step to the horizon (`game::tube`).
    #[default]
    Tube,
    /// Sweep the stationary scheme in place until it settles ([`crate::game::sweep`]).
    Sweep,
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

impl Default for TractionSettings {
    fn default() -> Self {
        Self { extent: 8.0, nodes: 135, ..Self::preset(Variant::InstantTurn, TractionAccuracy::Coarse) }
    }
}

impl TractionSettings {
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
        Self { extent: 5.0, nodes, speed_nodes, yaw_nodes, turn_samples: 16, sl_courant, t_max, scheme: Scheme::Tube }
    }

    /// Plane spacing, m.
    pub fn spacing(&self) -> f64 {
        2.0 * self.extent / (self.nodes - 1) as f64
    }

    /// The settings with every axis coarsened by `2^k` (nodes `(n − 1)/2^k + 1`).
    pub fn coarsened(&self, k: u32) -> Self {
        Self {
            nodes: coarsened_nodes(self.nodes, k),
            // The speed axis needs no middle node.
            speed_nodes: ((self.speed_nodes - 1) >> k) + 1,
            yaw_nodes: coarsened_nodes(self.yaw_nodes, k),
            ..*self
        }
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

/// Yaw rates sampled per tangential force in variant B (the ends of the reachable range and
/// three between).
pub(crate) const YAW_SAMPLES: usize = 5;

/// Variant B's tangential forces `S = F1 + F2` as fractions of `S_max` (the motions' module).
pub(crate) const FORCE_SUMS: [f64; 5] = [0.0, 1.0, -1.0, 0.5, -0.5];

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
    check(s.extent > g.capture_radius, "solver.extent", s.extent, "a number in (capture_radius, 10000] m")?;
    validate_settings(variant, s)?;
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

/// Validates the settings alone, whatever the limits (each key's own range; [`validate`] adds
/// the checks that need the limits: the plane wider than the capture circle, the solve's size).
pub fn validate_settings(variant: Variant, s: &TractionSettings) -> Result<(), SolverError> {
    let pos = |x: f64| x.is_finite() && x > 0.0;
    check(pos(s.extent) && s.extent <= 1e4, "solver.extent", s.extent, "a number in (capture_radius, 10000] m")?;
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
