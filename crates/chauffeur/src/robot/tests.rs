//! Tests of the parent module.

use super::*;
use proptest::prelude::*;

fn robot() -> SlipRobot {
    SlipRobot::default()
}

#[test]
fn the_papers_tyre_exceeds_the_friction_circle_in_a_driven_turn() {
    // Why the option exists: at the lateral peak with a wheel near its longitudinal peak,
    // the independent forces add up to far more than μ·F_z.
    let m = robot();
    let slip = Slip { sr1: m.surface.longitudinal.peak_slip(), sr2: 0.0, sa: m.surface.lateral.peak_slip() };
    let f = m.forces(&slip);
    assert!(f.f1.hypot(0.5 * f.f3) > 1.3 * m.wheel_peak(), "{f:?}");
}

#[test]
fn rolling_without_slip_has_no_traction() {
    let m = robot();
    let s = RobotState::rolling(1.0, 2.0, 0.7, 2.0, m.params.wheel_radius);
    let c = m.contact(&s);
    assert!(c.slip.sr1.abs() < 1e-15 && c.slip.sr2.abs() < 1e-15 && c.slip.sa.abs() < 1e-15);
    assert!(c.forces.f1.abs() < 1e-12 && c.forces.f3.abs() < 1e-12);
}

#[test]
fn lateral_force_opposes_lateral_slip_forwards_and_backwards() {
    let m = robot();
    for speed in [2.0, -2.0, 0.0] {
        // Slide to the left (+e_lat) at heading 0.
        let s = RobotState { vx: speed, vy: 0.3, omega1: speed / 0.095, omega2: speed / 0.095, ..Default::default() };
        assert!(m.contact(&s).forces.f3 < 0.0, "speed {speed}");
    }
}

#[test]
fn locked_and_spinning_wheels_give_bounded_forces_of_the_right_sign() {
    let m = robot();
    let locked = RobotState { vx: 2.0, ..Default::default() };
    let c = m.contact(&locked);
    assert!(c.forces.f1 < 0.0 && c.forces.f1.abs() <= m.wheel_peak());
    let spinning = RobotState { omega1: 50.0, omega2: 50.0, ..Default::default() };
    let c = m.contact(&spinning);
    assert!(c.forces.f1 > 0.0 && c.forces.f1 <= m.wheel_peak());
}

#[test]
fn stiffness_bound_matches_the_issue_figure_at_two_metres_per_second() {
    let m = robot();
    let s = RobotState::rolling(0.0, 0.0, 0.0, 2.0, m.params.wheel_radius);
    let lam = m.stiffness_bound(&s);
    // The wheel-spin eigenvalue is ≈ 1.7·10³ s⁻¹; the bound must cover it, within a factor 1.5.
    assert!(lam > 1.7e3 && lam < 2.6e3, "{lam}");
}

proptest! {
    #[test]
    fn the_friction_circle_keeps_every_wheel_within_mu_fz_and_the_forces_directions(
        sr1 in -2.0f64..2.0, sr2 in -2.0f64..2.0, sa in -1.5f64..1.5,
    ) {
        let paper = robot();
        let combined = SlipRobot::new(paper.params, Surface { combined_slip: CombinedSlip::FrictionCircle, ..paper.surface });
        let slip = Slip { sr1, sr2, sa };
        let (f0, f) = (paper.forces(&slip), combined.forces(&slip));
        let limit = combined.wheel_peak();
        let resultant = |f: &Forces| [f.f1.hypot(0.5 * f.f3), f.f2.hypot(0.5 * f.f3)];
        for r in resultant(&f) {
            prop_assert!(r <= limit * (1.0 + 1e-12), "{r} > {limit}");
        }
        // Scaled, never turned or grown.
        for (a, b) in [(f0.f1, f.f1), (f0.f2, f.f2), (f0.f3, f.f3)] {
            prop_assert!(a * b >= 0.0 && b.abs() <= a.abs() * (1.0 + 1e-15));
        }
        // Inside the circle the paper's forces are kept exactly; the slopes are scaled with them.
        if resultant(&f0).iter().all(|&r| r <= limit) {
            prop_assert_eq!(f0, f);
        }
        let (fs, _) = combined.forces_and_slopes(&slip);
        prop_assert_eq!(fs, f);
    }

    #[test]
    fn linear_saturated_forces_never_pass_their_peaks_and_match_the_formula_near_zero_slip(
        v in prop::array::uniform8(-30.0f64..30.0),
    ) {
        let paper = robot();
        let mut surface = paper.surface;
        surface.tyre = crate::tire::TyreModel::LinearSaturated;
        let m = SlipRobot::new(paper.params, surface);
        let c = m.contact(&RobotState::from_array(&v));
        let (dw, dl) = (m.wheel_peak(), m.lateral_peak());
        prop_assert!(c.forces.f1.abs() <= dw && c.forces.f2.abs() <= dw && c.forces.f3.abs() <= dl);
        // The same slopes at zero slip as the Magic Formula: its cornering stiffness.
        let zero = Slip { sr1: 0.0, sr2: 0.0, sa: 0.0 };
        let (_, k) = m.forces_and_slopes(&zero);
        let (_, k0) = paper.forces_and_slopes(&zero);
        prop_assert_eq!(k, k0);
    }

    #[test]
    fn the_tabled_derivative_is_the_formulas_to_round_off_of_the_peak_forces(
        v in prop::array::uniform8(-30.0f64..30.0), combined in any::<bool>(), sv in -2.0f64..2.0,
        linear in any::<bool>(),
    ) {
        // The integrator's later stages: the same slips, the lateral curve from its
        // table (within 3·10⁻¹³ of the peak, tire's test), with the vertical shift and the
        // friction circle applied as in the formula's path.
        let paper = robot();
        let mut surface = paper.surface;
        surface.lateral.sv = sv;
        if combined {
            surface.combined_slip = CombinedSlip::FrictionCircle;
        }
        // The linear-saturated tyre has no table: its tabled path evaluates the curve.
        if linear {
            surface.tyre = crate::tire::TyreModel::LinearSaturated;
        }
        let m = SlipRobot::new(paper.params, surface);
        let s = RobotState::from_array(&v);
        let trig = s.phi.sin_cos();
        let tau = Torques { tau1: 0.7, tau2: -0.4 };
        let table = crate::tire::ShapeTable::new(&m.surface.lateral);
        let (a, b) = (m.derivative_at_trig(&s, tau, trig).to_array(), m.derivative_at_trig_tabled(&s, tau, trig, &table).to_array());
        // A force error δF moves an acceleration by δF/M (δF·b/I for the yaw): scale each
        // component by the largest it can take from a force of one lateral peak.
        let p = &m.params;
        let f = m.lateral_peak();
        let scale = [1.0, 1.0, 1.0, f / p.mass, f / p.mass, f * p.half_track.max(p.axle_offset) / p.yaw_inertia, f * p.wheel_radius / p.wheel_inertia, f * p.wheel_radius / p.wheel_inertia];
        for i in 0..8 {
            prop_assert!((a[i] - b[i]).abs() <= 1e-11 * scale[i] + 1e-15 * a[i].abs(), "{i}: {} against {}", a[i], b[i]);
        }
        // The first stage's (its contact too): the same derivative as the later stages', the
        // contact the formula's but for the lateral force (round-off of the peak) and its
        // slope (3·10⁻¹⁰ of the peak slope, tire's test).
        let (d, c) = m.derivative_with_contact_tabled(&s, tau, trig, &table);
        prop_assert_eq!(d.to_array(), b);
        let (_, c0) = m.derivative_with_trig(&s, tau, trig);
        prop_assert_eq!((c.kinematics, c.slip), (c0.kinematics, c0.slip));
        for (x, y) in [(c.forces.f1, c0.forces.f1), (c.forces.f2, c0.forces.f2), (c.forces.f3, c0.forces.f3)] {
            prop_assert!((x - y).abs() <= 1e-11 * f, "{x} against {y}");
        }
        let peak_slope = m.surface.lateral.stiffness(f);
        prop_assert!((c.slopes[2] - c0.slopes[2]).abs() <= 1e-9 * peak_slope, "{:?} against {:?}", c.slopes, c0.slopes);
        // The longitudinal slopes are the formula's, scaled by the same friction circle
        // factors (which the lateral force's round-off moves by as little).
        for i in 0..2 {
            prop_assert!((c.slopes[i] - c0.slopes[i]).abs() <= 1e-11 * c0.slopes[i].abs().max(1.0), "{i}: {:?} against {:?}", c.slopes, c0.slopes);
        }
    }

    #[test]
    fn model_is_finite_for_any_finite_state(
        v in prop::array::uniform8(-1e6f64..1e6),
        t1 in -1e3f64..1e3, t2 in -1e3f64..1e3,
    ) {
        let m = robot();
        let s = RobotState::from_array(&v);
        let (d, c) = m.derivative_with_contact(&s, Torques { tau1: t1, tau2: t2 });
        prop_assert!(d.to_array().iter().all(|x| x.is_finite()));
        prop_assert!(c.slip.sr1.is_finite() && c.slip.sr2.is_finite() && c.slip.sa.is_finite());
        prop_assert!(c.forces.f3.abs() <= m.lateral_peak() * (1.0 + 1e-12));
    }

    #[test]
    fn slip_is_continuous_through_standstill(v in -1e-3f64..1e-3, w in 0.0f64..20.0) {
        let m = robot();
        let a = RobotState { vx: v, omega1: w, omega2: w, ..Default::default() };
        let b = RobotState { vx: v + 1e-9, ..a };
        let (ca, cb) = (m.contact(&a), m.contact(&b));
        // |∂sr/∂v| ≤ (1 + r|ω|/ε)/ε, so a 1e-9 m/s step moves sr by at most ~1e-5 here.
        prop_assert!((ca.slip.sr1 - cb.slip.sr1).abs() < 1e-4);
    }
}
