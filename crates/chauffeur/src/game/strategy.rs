//! Optimal play for both players as feedback at any reduced state.
//!
//! # Why snapshots of the tube
//!
//! For the paper's parameters `T` is discontinuous (a barrier runs from the capture circle to a
//! free end, with a jump of several seconds), and the literal recipes — bang-bang curvature from
//! the finite-difference gradient of the gridded `T`, the evader along that gradient — let the
//! evader park the relative state on the smeared barrier end. Here both players' controls come
//! from the gradient of the tube's snapshot `φ(·, τk)` with `τk` the first snapshot time after
//! `T(z)`: the front that has just swept over `z`. `φ` is continuous across the barrier, and its
//! gradient at `z` is the outward normal of the front that actually reached `z` first.
//!
//! # Controls
//!
//! With `p = ∇φ(z, τk)` and the normalised switching function `σ̂ = (p_x y − p_y x)/(|p|·|z|)`
//! (the sine of the angle from `z` to `p`):
//!
//! * evader: heading `ψ = atan2(p_y, p_x)` in the reduced frame (it climbs the gradient; kept
//!   as the unit vector `p/|p|`, [`Play::evader_direction`]);
//! * pursuer: `u = −clamp(σ̂/ε, −1, 1)`, curvature `u/R`. Away from singular arcs `|σ̂|` is of
//!   order 1 and `u = ∓1` (bang-bang, [`super`]); on the singular arcs — the straight run away
//!   from an evader behind, and the universal line of the tail chase ahead — `σ̂ ≈ 0` and the
//!   thin boundary layer `ε` ([`StrategySettings::boundary_layer`]) turns the sign into a smooth
//!   correction, so the pursuer runs straight without chattering and is held on the line.
//! * **Dispersal line** (the evader exactly behind, beyond the straight run): both turns are
//!   equally good. Within [`StrategySettings::dispersal_band`] of the axis behind the pursuer
//!   the decision is taken from the gradient on the **right** side, at `(x, −band)`: where it says
//!   "turn" (`σ̂ > 1/2` there), the pursuer turns right (clockwise), the paper's convention.
//!   Elsewhere in the band it runs straight as the symmetric gradient says. The choice comes
//!   from the band, not from round-off.

use super::Segment;
use super::solver::ValueFunction;
use serde::{Deserialize, Serialize};

/// Settings of the feedback strategies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StrategySettings {
    /// Width `ε` of the boundary layer in `σ̂` (dimensionless, in (0, 1)). Default 0.002.
    pub boundary_layer: f64,
    /// Half-width of the dispersal band behind the pursuer, in grid spacings (≥ 1). Default 2.
    pub dispersal_band: f64,
    /// Half-angle of the cone ahead of the pursuer, around the universal line, where the tail
    /// chase holds the evader on the nose, rad. Default 0.2.
    pub chase_cone: f64,
    /// Bearing below which the tail chase's turn is proportional (time constant `β/(w1/R)`),
    /// rad. Default 0.02.
    pub chase_linear: f64,
}

impl Default for StrategySettings {
    fn default() -> Self {
        Self { boundary_layer: 0.002, dispersal_band: 2.0, chase_cone: 0.2, chase_linear: 0.02 }
    }
}

/// Both players' optimal controls at a reduced state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Play {
    /// `T(z)`, s (∞ where capture is not guaranteed).
    pub value: f64,
    /// Pursuer's control `u ∈ [−1, 1]`: curvature `u/R`, `u > 0` turns left.
    pub turn: f64,
    /// Evader's direction of motion in the reduced frame: the unit vector `(cos ψ, sin ψ)` of
    /// its heading `ψ` there (`ψ = 0`: the pursuer's heading). Kept as a vector, not an angle,
    /// because the engine moves the evader along it: the angle would cost an `atan2` here and a
    /// `sin_cos` there at every sample; [`Play::evader_heading`] gives the angle.
    pub evader_direction: [f64; 2],
    /// Straight (`|u| < 1/2`) or curve.
    pub segment: Segment,
    /// On the tail chase near the universal line ahead: the bearing of the evader, rad, which the
    /// pursuer turns to null (a straight segment whose heading points at the evader).
    pub chase_bearing: Option<f64>,
    /// The gradient used, `∇φ(z, τk)`.
    pub gradient: [f64; 2],
}

impl Play {
    /// The evader's heading in the reduced frame, rad in `(−π, π]` (0 = the pursuer's heading).
    pub fn evader_heading(&self) -> f64 {
        self.evader_direction[1].atan2(self.evader_direction[0])
    }
}

/// The unit vector along `v`; along `fallback` (then `+x`) where `v` is zero.
#[inline]
fn unit_or(v: [f64; 2], fallback: [f64; 2]) -> [f64; 2] {
    for w in [v, fallback] {
        let n = (w[0] * w[0] + w[1] * w[1]).sqrt();
        if n > 0.0 && n.is_finite() {
            return [w[0] / n, w[1] / n];
        }
    }
    [1.0, 0.0]
}

impl ValueFunction {
    /// The snapshot index used for a state of value `t`: the first snapshot time after `t`.
    fn snapshot_for(&self, t: f64) -> usize {
        // t ≥ 0: truncation is the floor.
        let k = (t / self.settings.snapshot_interval) as usize + 1;
        k.min(self.snapshots.len() - 1)
    }

    fn switching(&self, z: [f64; 2], t: f64) -> (f64, [f64; 2]) {
        let k = if t.is_finite() { self.snapshot_for(t) } else { self.snapshots.len() - 1 };
        let p = self.snapshot_gradient(k, z);
        // One square root of the product (no overflow for grid-sized z and gradients of order 1).
        let norm = ((p[0] * p[0] + p[1] * p[1]) * (z[0] * z[0] + z[1] * z[1])).sqrt();
        let sigma = p[0] * z[1] - p[1] * z[0];
        (if norm > 0.0 { sigma / norm } else { 0.0 }, p)
    }

    /// Optimal play at reduced state `z`.
    pub fn play(&self, z: [f64; 2], s: &StrategySettings) -> Play {
        if !self.grid.contains(z) {
            return self.far_play(z, s);
        }
        let value = self.value(z);
        let l = self.game.capture_radius;
        let band = s.dispersal_band * self.grid.dx;
        let (mut sig, mut p) = self.switching(z, value);
        if z[0] < -l && z[1].abs() <= band {
            let zr = [z[0], -band];
            let (sig_right, p_right) = self.switching(zr, self.value(zr));
            if sig_right > 0.5 {
                sig = sig_right;
                p = p_right;
            }
        }
        // The bearing matters only ahead of the capture circle (the tail chase): no `atan2` behind.
        let chase_bearing = (z[0] > l).then(|| z[1].atan2(z[0])).filter(|b| b.abs() < s.chase_cone);
        let turn = match chase_bearing {
            // Universal line ahead: turn towards the evader, proportionally near the nose.
            Some(bearing) => (bearing / s.chase_linear).clamp(-1.0, 1.0),
            None => -(sig / s.boundary_layer).clamp(-1.0, 1.0),
        };
        let evader_direction = unit_or(p, z);
        let segment = if turn.abs() < 0.5 { Segment::Straight } else { Segment::Curve };
        Play { value, turn, evader_direction, segment, gradient: p, chase_bearing }
    }

    /// The play beyond the solved grid, where the tube says nothing: far from the pursuer the
    /// game's optimal play is to turn towards the evader at full rate and then run straight at
    /// it, while the evader runs straight away along the line of sight (Isaacs' far field,
    /// where `∇T` points along `z`). The pursuer turns with the same proportional law near its
    /// nose as on the grid, so the hand-over at the grid's edge is smooth. `value` is the far
    /// field's estimate `|θ|·R/w1 + (|z| − l)/(w1 − w2)` (turn, then close in), flagged by the
    /// caller's grid check: no report prints it as the game's value.
    fn far_play(&self, z: [f64; 2], s: &StrategySettings) -> Play {
        let g = &self.game;
        let bearing = z[1].atan2(z[0]);
        let chase = bearing.abs() < s.chase_cone;
        let turn = if chase { (bearing / s.chase_linear).clamp(-1.0, 1.0) } else { bearing.signum() };
        let distance = (z[0] * z[0] + z[1] * z[1]).sqrt();
        let closing = g.pursuer_speed - g.evader_speed;
        let value = bearing.abs() * g.turn_radius / g.pursuer_speed + (distance - g.capture_radius).max(0.0) / closing;
        let gradient =
            if distance > 0.0 { [z[0] / (distance * closing), z[1] / (distance * closing)] } else { [0.0; 2] };
        let segment = if turn.abs() < 0.5 { Segment::Straight } else { Segment::Curve };
        Play {
            value,
            turn,
            evader_direction: unit_or(z, [1.0, 0.0]),
            segment,
            gradient,
            chase_bearing: chase.then_some(bearing),
        }
    }
}
