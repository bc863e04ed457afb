//! The classical Homicidal Chauffeur game (Section II of the paper; Isaacs, *Differential Games*).
//!
//! The pursuer moves at constant speed `w1` and steers by its curvature `κ`, `|κ| ≤ 1/R`; the
//! evader moves with simple motion at `w2 < w1` in any direction; capture when `|PE| ≤ l`.
//!
//! # Reduced coordinates
//!
//! Isaacs' reduction puts the pursuer at the origin of its own frame: `z = (x, y)` is the evader's
//! position with `x` along the pursuer's heading and `y` to its left (the body frame of
//! [`crate::frame`]). With the pursuer's turn rate `ω = w1·u/R`, `u ∈ [−1, 1]` (`u > 0` turns
//! left) and the evader's heading `ψ` in that frame,
//!
//! ```text
//! ẋ = −w1 + ω·y + w2·cos ψ,     ẏ = −ω·x + w2·sin ψ.
//! ```
//!
//! # Hamiltonian and optimal controls
//!
//! For the minimum capture time `T(z)`, `min_u max_ψ ∇T·f + 1 = 0` with
//! `∇T·f = −w1·p_x + (w1/R)·u·σ + w2·(p_x cos ψ + p_y sin ψ)`, `p = ∇T`,
//! and the **switching function** `σ = p_x·y − p_y·x` (`= p × z`). So
//!
//! * the evader runs along the gradient: `ψ* = atan2(p_y, p_x)`;
//! * the pursuer turns at full rate against the sign of `σ`: `u* = −sgn σ`, singular (straight,
//!   `u = 0`) where `σ ≡ 0` along a path;
//! * `H(z, p) = min_u max_ψ p·f = −w1·p_x − (w1/R)·|σ| + w2·|p|`.
//!
//! The solver ([`solver`]) computes the capture-time tube and `T`; [`strategy`] turns it into
//! feedback for both players; [`kind`] is Isaacs' game of kind.

#[cfg(feature = "archive")]
pub mod archive;
pub mod grid;
pub mod kind;
pub mod richardson;
pub mod solver;
pub mod strategy;
pub mod sweep;
pub mod traction;
mod tube;
pub use tube::Progress;

use crate::frame::{Point, Pose};
use serde::{Deserialize, Serialize};

/// Which kind of segment of the nominal pursuit the pursuer is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Segment {
    /// A straight run.
    Straight,
    /// A turn.
    Curve,
}

impl Segment {
    /// The name used in output files.
    pub fn as_str(self) -> &'static str {
        match self {
            Segment::Straight => "straight",
            Segment::Curve => "curve",
        }
    }
}

/// The parameters of the game.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GameParams {
    /// Pursuer speed `w1`, m/s (> 0). Default 2 (the paper's).
    pub pursuer_speed: f64,
    /// Evader speed `w2`, m/s, in [0, w1). Default 0.5.
    pub evader_speed: f64,
    /// Capture radius `l`, m (> 0). Default 0.5.
    pub capture_radius: f64,
    /// Pursuer's minimum turning radius `R`, m (> 0). Default 2.
    pub turn_radius: f64,
}

impl Default for GameParams {
    fn default() -> Self {
        Self { pursuer_speed: 2.0, evader_speed: 0.5, capture_radius: 0.5, turn_radius: 2.0 }
    }
}

impl GameParams {
    /// Speed ratio `γ = w2/w1`.
    pub fn speed_ratio(&self) -> f64 {
        self.evader_speed / self.pursuer_speed
    }

    /// Maximum turn rate `w1/R`, rad/s.
    pub fn max_turn_rate(&self) -> f64 {
        self.pursuer_speed / self.turn_radius
    }

    /// The game's Hamiltonian `H(z, p) = −w1·p_x − (w1/R)·|p_x y − p_y x| + w2·|p|`.
    pub fn hamiltonian(&self, z: [f64; 2], p: [f64; 2]) -> f64 {
        let sigma = p[0] * z[1] - p[1] * z[0];
        -self.pursuer_speed * p[0] - self.max_turn_rate() * sigma.abs() + self.evader_speed * p[0].hypot(p[1])
    }

    /// Reduced-frame velocity `ż` for pursuer control `u ∈ [−1, 1]` and evader heading `ψ`
    /// (reduced frame).
    pub fn dynamics(&self, z: [f64; 2], u: f64, psi: f64) -> [f64; 2] {
        let omega = self.max_turn_rate() * u;
        let (s, c) = psi.sin_cos();
        [-self.pursuer_speed + omega * z[1] + self.evader_speed * c, -omega * z[0] + self.evader_speed * s]
    }
}

/// The evader's position in the pursuer's reduced frame.
pub fn reduced(pursuer: &Pose, evader: Point) -> [f64; 2] {
    reduced_trig(pursuer, pursuer.heading.sin_cos(), evader)
}

/// [`reduced`] with `(sin φ, cos φ)` of the pursuer's heading at hand.
pub fn reduced_trig(pursuer: &Pose, trig: (f64, f64), evader: Point) -> [f64; 2] {
    let (x, y) = crate::frame::to_body_trig(trig, evader.x - pursuer.position.x, evader.y - pursuer.position.y);
    [x, y]
}

/// A problem with a game solver's inputs (the classical one's or [`traction`]'s): the key,
/// the value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid value for `{key}`: {value} (allowed: {allowed})")]
pub struct SolverError {
    /// Dotted key.
    pub key: &'static str,
    /// The value.
    pub value: String,
    /// What is allowed.
    pub allowed: &'static str,
}

pub(crate) fn check(ok: bool, key: &'static str, value: f64, allowed: &'static str) -> Result<(), SolverError> {
    if ok { Ok(()) } else { Err(SolverError { key, value: value.to_string(), allowed }) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hamiltonian_is_the_min_max_of_p_dot_f() {
        let g = GameParams::default();
        for (z, p) in [([1.0, 0.5], [0.3, -0.8]), ([-2.0, 1.0], [0.6, 0.1]), ([0.2, -3.0], [-0.4, 0.4])] {
            let mut best = f64::INFINITY;
            for iu in 0..=20 {
                let u = -1.0 + iu as f64 / 10.0;
                let mut worst = f64::NEG_INFINITY;
                for k in 0..3600 {
                    let psi = k as f64 / 3600.0 * std::f64::consts::TAU;
                    let f = g.dynamics(z, u, psi);
                    worst = worst.max(p[0] * f[0] + p[1] * f[1]);
                }
                best = best.min(worst);
            }
            // ψ sampled every 0.1°: the max is within |p|·w2·(1 − cos 0.05°) of exact.
            assert!((best - g.hamiltonian(z, p)).abs() < 1e-6, "{best} vs {}", g.hamiltonian(z, p));
        }
    }
}
