//! Sign conventions and frames: the **one** place that defines them.
//!
//! Every other module takes its geometry from the functions here.
//!
//! * SI units throughout (m, s, kg, N, N·m, rad); angles in radians.
//! * World frame: x to the right, y up, z out of the plane; angles counter-clockwise from +x.
//! * The robot's heading φ is the angle of its longitudinal axis from +x (counter-clockwise).
//!   Heading unit vector `e_long = (cos φ, sin φ)`; left-pointing lateral unit vector
//!   `e_lat = (−sin φ, cos φ)` (docs/paper-notes.md, "Conventions").
//! * `Pc` is the centre of mass; the wheel-axle centre `P0` lies a distance `d` **behind** it:
//!   `P0 = Pc − d·e_long`.
//! * Wheel 1 is the **right** wheel, at `P0 − b·e_lat`; wheel 2 the left, at `P0 + b·e_lat`.
//!   A larger forward force on wheel 1 therefore turns the robot left (counter-clockwise), as the
//!   term `(F1 − F2)·b` of eq. (1.1) says.
//! * Wheel spin rates `θ̇i` are positive when the wheel rolls the robot forward.
//! * `F1`, `F2` are the longitudinal traction forces of the wheels along `e_long`; `F3` is the total
//!   lateral traction at `P0` along `e_lat`. The lateral force opposes lateral slip, so
//!   `F3 = −F(sa)` with the Magic Formula `F` of eq. (6), odd in its argument. In a right
//!   (clockwise) turn the lateral force points right: `F3 < 0`.
//! * Wheel-centre speeds (eqs. 3–4, corrected in docs/paper-notes.md: they are speeds, not derivatives):
//!   `v1 = ẋc cos φ + ẏc sin φ + b φ̇` (right), `v2 = ẋc cos φ + ẏc sin φ − b φ̇` (left),
//!   forward speed `v = (v1 + v2)/2`, lateral speed of `P0` (eq. 5):
//!   `η̇ = ẏc cos φ − ẋc sin φ − d φ̇`.
//! * Turn direction: [`Turn::Left`] is counter-clockwise (φ̇ > 0), [`Turn::Right`] clockwise.

use serde::{Deserialize, Serialize};

/// A point of the plane, world coordinates, m.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// x coordinate, m.
    pub x: f64,
    /// y coordinate, m.
    pub y: f64,
}

impl Point {
    /// A point from its coordinates.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// Euclidean distance to `other`, m (overflow-safe).
    pub fn distance(self, other: Point) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

/// Position and heading of a body in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// Position of the body's reference point (`Pc` for the robot), m.
    pub position: Point,
    /// Heading φ, rad, counter-clockwise from +x.
    pub heading: f64,
}

/// Heading unit vector `e_long = (cos φ, sin φ)`.
pub fn heading_unit(phi: f64) -> [f64; 2] {
    let (s, c) = phi.sin_cos();
    [c, s]
}

/// Left-pointing lateral unit vector `e_lat = (−sin φ, cos φ)`.
pub fn lateral_unit(phi: f64) -> [f64; 2] {
    let (s, c) = phi.sin_cos();
    [-s, c]
}

/// Body-frame components `(u, w)` of a world vector `(ax, ay)`: `u` along `e_long`, `w` along
/// `e_lat`.
pub fn to_body(phi: f64, ax: f64, ay: f64) -> (f64, f64) {
    to_body_trig(phi.sin_cos(), ax, ay)
}

/// [`to_body`] with `(sin φ, cos φ)` already at hand (an integrator's stages have it).
#[inline]
pub fn to_body_trig((s, c): (f64, f64), ax: f64, ay: f64) -> (f64, f64) {
    (ax * c + ay * s, -ax * s + ay * c)
}

/// World components of a body-frame vector `(u, w)` (inverse of [`to_body`]).
pub fn to_world(phi: f64, u: f64, w: f64) -> (f64, f64) {
    let (s, c) = phi.sin_cos();
    (u * c - w * s, u * s + w * c)
}

/// Geometry of the wheel axle relative to the centre of mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxleGeometry {
    /// Half the distance between the wheel centres, `b`, m.
    pub half_track: f64,
    /// Distance from `Pc` back to the axle centre `P0`, `d`, m.
    pub axle_offset: f64,
}

/// Wheel-centre and axle kinematics of eqs. (3)–(5) (corrected form).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelKinematics {
    /// Longitudinal speed of the right wheel centre `v1`, m/s.
    pub v1: f64,
    /// Longitudinal speed of the left wheel centre `v2`, m/s.
    pub v2: f64,
    /// Forward speed `v = (v1 + v2)/2`, m/s (equal to the longitudinal speed of `Pc`).
    pub v: f64,
    /// Lateral speed of the axle centre `P0` along `e_lat`, `η̇`, m/s.
    pub eta_dot: f64,
}

impl AxleGeometry {
    /// Wheel-centre speeds and the lateral speed of `P0` from the world velocity of `Pc`
    /// and the yaw rate.
    pub fn kinematics(&self, phi: f64, vx: f64, vy: f64, phidot: f64) -> WheelKinematics {
        let (u, w) = to_body(phi, vx, vy);
        self.kinematics_body(u, w, phidot)
    }

    /// The same from the body-frame velocity `(u, w)` of `Pc`.
    #[inline]
    pub fn kinematics_body(&self, u: f64, w: f64, phidot: f64) -> WheelKinematics {
        WheelKinematics {
            v1: u + self.half_track * phidot,
            v2: u - self.half_track * phidot,
            v: u,
            eta_dot: w - self.axle_offset * phidot,
        }
    }
}

/// Direction of a turn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Turn {
    /// Counter-clockwise, φ̇ > 0, curvature > 0.
    Left,
    /// Clockwise, φ̇ < 0, curvature < 0.
    Right,
}

impl Turn {
    /// +1 for a left turn, −1 for a right turn: the sign of φ̇ and of the curvature.
    pub fn sign(self) -> f64 {
        match self {
            Turn::Left => 1.0,
            Turn::Right => -1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn body_frame_round_trip_and_orthonormal_axes() {
        for phi in [-3.0, -0.7, 0.0, 0.4, 2.9] {
            let (u, w) = to_body(phi, 1.3, -0.4);
            let (x, y) = to_world(phi, u, w);
            assert_relative_eq!(x, 1.3, epsilon = 1e-14);
            assert_relative_eq!(y, -0.4, epsilon = 1e-14);
            let el = heading_unit(phi);
            let et = lateral_unit(phi);
            // e_lat is e_long rotated +90°: cross product +1, dot product 0.
            assert_relative_eq!(el[0] * et[1] - el[1] * et[0], 1.0, epsilon = 1e-14);
            assert_relative_eq!(el[0] * et[0] + el[1] * et[1], 0.0, epsilon = 1e-14);
        }
    }

    #[test]
    fn right_wheel_is_faster_in_a_left_turn() {
        let g = AxleGeometry { half_track: 0.24, axle_offset: 0.047 };
        let k = g.kinematics(0.3, 2.0 * 0.3f64.cos(), 2.0 * 0.3f64.sin(), 1.0);
        assert!(k.v1 > k.v2);
        assert_relative_eq!(k.v, 2.0, epsilon = 1e-14);
        // Pure rotation about Pc moves P0 (behind Pc) to the right: η̇ = −d φ̇.
        assert_relative_eq!(k.eta_dot, -0.047, epsilon = 1e-14);
    }
}
