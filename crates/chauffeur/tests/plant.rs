//! Whole-run facts of the slip plant driven open loop.

use chauffeur::control::{OpenLoop, TorqueTable};
use chauffeur::evader::FixedHeading;
use chauffeur::frame::Point;
use chauffeur::robot::{RobotState, SlipRobot, Torques};
use chauffeur::sim::ode::{RK4, observed_order};
use chauffeur::sim::{SimulationSettings, SlipPlant, simulate};
use chauffeur::trajectory::TrajectoryRow as Sample;

fn plant() -> SlipPlant {
    SlipPlant::new(SlipRobot::default(), 1.24)
}

fn settings(time_limit: f64) -> SimulationSettings {
    SimulationSettings {
        control_period: 1e-3,
        plant_step: 1e-4,
        capture_radius: 0.5,
        time_limit,
        evader_speed: 0.0,
        integrator: Default::default(),
    }
}

fn table(t: &[f64], tau1: &[f64], tau2: &[f64]) -> TorqueTable {
    TorqueTable { t: t.to_vec(), tau1: tau1.to_vec(), tau2: tau2.to_vec() }
}

/// The preset's schedule: accelerate, turn hard (beyond the lateral peak), straighten.
fn turn_table() -> TorqueTable {
    table(&[0.0, 2.0, 2.0, 2.9, 2.9, 6.0], &[0.8, 0.8, 1.24, 1.24, 0.3, 0.3], &[0.8, 0.8, 0.0, 0.0, 0.3, 0.3])
}

fn run(p: &SlipPlant, tab: TorqueTable, x0: RobotState, t_end: f64) -> Vec<Sample> {
    let mut rows = Vec::new();
    let far = Point::new(1e4, 1e4);
    simulate(p, &mut OpenLoop { table: tab }, &mut FixedHeading(0.0), &settings(t_end), x0.to_array(), far, &mut rows);
    rows.iter().map(Sample::from).collect()
}

#[test]
fn equal_torques_keep_a_straight_line_with_no_lateral_slip_or_yaw() {
    let p = plant();
    let phi0 = 0.8;
    let rows = run(&p, table(&[0.0], &[0.9], &[0.9]), RobotState::rolling(1.0, -2.0, phi0, 0.0, 0.095), 3.0);
    let last = rows.last().unwrap();
    assert!(last.v.unwrap() > 2.0, "it accelerated");
    for r in &rows {
        // Symmetric inputs: yaw rate, lateral slip and F3 are identically zero (round-off only).
        assert!(r.phidot.abs() < 1e-12 && r.eta_dot.unwrap().abs() < 1e-12 && r.f3.unwrap().abs() < 1e-9);
        assert!((r.phi - phi0).abs() < 1e-12);
        // Distance from the line through the start along φ0.
        let off = -(r.px - 1.0) * phi0.sin() + (r.py + 2.0) * phi0.cos();
        assert!(off.abs() < 1e-9, "off-line by {off}");
    }
}

#[test]
fn mirrored_torques_give_the_mirrored_path() {
    let p = plant();
    let t = turn_table();
    let mirrored = table(&t.t, &t.tau2, &t.tau1);
    let a = run(&p, t, RobotState::rolling(0.0, 0.0, 0.0, 0.0, 0.095), 6.0);
    let b = run(&p, mirrored, RobotState::rolling(0.0, 0.0, 0.0, 0.0, 0.095), 6.0);
    assert_eq!(a.len(), b.len());
    let max_y = a.iter().map(|r| r.py.abs()).fold(0.0, f64::max);
    assert!(max_y > 1.0, "the path turns");
    for (ra, rb) in a.iter().zip(&b) {
        // Mirror about the x axis: y, φ, φ̇, F3, sa flip; x and the swapped wheels agree.
        assert!((ra.px - rb.px).abs() < 1e-9 && (ra.py + rb.py).abs() < 1e-9);
        assert!((ra.phi + rb.phi).abs() < 1e-9 && (ra.f3.unwrap() + rb.f3.unwrap()).abs() < 1e-6);
        assert!((ra.omega1.unwrap() - rb.omega2.unwrap()).abs() < 1e-7);
    }
}

#[test]
fn translating_and_rotating_the_start_moves_the_path_rigidly() {
    let p = plant();
    let a = run(&p, turn_table(), RobotState::rolling(0.0, 0.0, 0.0, 0.0, 0.095), 6.0);
    let (dx, dy, rot) = (3.0, -7.0, 2.1);
    let b = run(&p, turn_table(), RobotState::rolling(dx, dy, rot, 0.0, 0.095), 6.0);
    let (s, c) = rot.sin_cos();
    for (ra, rb) in a.iter().zip(&b) {
        let (x, y) = (dx + c * ra.px - s * ra.py, dy + s * ra.px + c * ra.py);
        // Round-off in the rotated frame grows slowly through the slide; 1 µm over 6 s.
        assert!((x - rb.px).abs() < 1e-6 && (y - rb.py).abs() < 1e-6, "t = {}", ra.t);
        assert!((ra.phi + rot - rb.phi).abs() < 1e-9 && (ra.sa.unwrap() - rb.sa.unwrap()).abs() < 1e-7);
    }
}

#[test]
fn with_no_torque_the_robot_slows_and_its_kinetic_energy_never_rises() {
    let p = plant();
    // A sliding, spinning start: lateral slip, yaw rate and mismatched wheel spins all dissipate.
    let x0 = RobotState { vx: 2.0, vy: 0.8, phidot: 2.0, omega1: 30.0, omega2: 5.0, ..Default::default() };
    let rows = run(&p, table(&[0.0], &[0.0], &[0.0]), x0, 4.0);
    let ke = |r: &Sample| {
        let s = RobotState {
            vx: r.vx,
            vy: r.vy,
            phidot: r.phidot,
            omega1: r.omega1.unwrap(),
            omega2: r.omega2.unwrap(),
            ..Default::default()
        };
        p.model().kinetic_energy(&s)
    };
    let e0 = ke(&rows[0]);
    for w in rows.windows(2) {
        // Traction power is −Σ F·(slip velocity) ≤ 0; RK4's error per 1 ms sample is far below 1e-9·E0.
        assert!(ke(&w[1]) <= ke(&w[0]) + 1e-9 * e0, "energy rose at t = {}", w[1].t);
    }
    let last = rows.last().unwrap();
    assert!(ke(last) < 0.9 * e0, "energy was dissipated");
    assert!(last.vx.hypot(last.vy) < 2.0f64.hypot(0.8));
}

#[test]
fn rk4_on_the_plant_converges_at_fourth_order() {
    let p = plant();
    let x0 = RobotState::rolling(0.0, 0.0, 0.3, 1.5, 0.095).to_array();
    let tau = Torques { tau1: 1.24, tau2: 0.1 };
    use chauffeur::sim::Vehicle;
    let f = |_t: f64, y: &[f64; 8]| p.derivative(y, &tau);
    let t_end = 0.2;
    let solve = |n: usize| RK4.integrate(f, 0.0, x0, t_end / n as f64, n);
    let reference = solve(32_000);
    let err = |n: usize| {
        let y = solve(n);
        // Wheel spin rates carry the stiff modes: measure the error there and in position.
        (0..8).map(|i| (y[i] - reference[i]).abs()).fold(0.0, f64::max)
    };
    let (e1, e2, e3) = (err(500), err(1000), err(2000));
    let (p1, p2) = (observed_order(e1, e2), observed_order(e2, e3));
    assert!((p1 - 4.0).abs() < 0.3 && (p2 - 4.0).abs() < 0.3, "observed orders {p1}, {p2}");
}

#[test]
fn recorded_forces_satisfy_newton_against_finite_differences() {
    let p = plant();
    let rows = run(&p, turn_table(), RobotState::rolling(0.0, 0.0, 0.0, 0.0, 0.095), 6.0);
    let m = &p.model().params;
    let dt = 1e-3;
    let mut checked = 0;
    let mut last_change = 0.0;
    for k in 1..rows.len() - 1 {
        if rows[k].tau1 != rows[k - 1].tau1 || rows[k].tau2 != rows[k - 1].tau2 {
            last_change = rows[k].t;
        }
        let (a, r, b) = (&rows[k - 1], &rows[k], &rows[k + 1]);
        // Central differences need the inputs continuous over [t−Δ, t+Δ]: skip torque steps.
        // The start and every torque step excite wheel-spin transients with time constants near
        // 0.5 ms, which 1 ms differences cannot resolve: skip 50 ms after each, and the steps.
        if r.t - last_change < 0.05 || r.tau1 != b.tau1 || r.tau2 != b.tau2 {
            continue;
        }
        let d = |f: fn(&Sample) -> f64| (f(b) - f(a)) / (2.0 * dt);
        let (f1, f2, f3) = (r.f1.unwrap(), r.f2.unwrap(), r.f3.unwrap());
        let (s, c) = r.phi.sin_cos();
        let res = [
            m.mass * d(|x| x.vx) - ((f1 + f2) * c - f3 * s),
            m.mass * d(|x| x.vy) - ((f1 + f2) * s + f3 * c),
            m.yaw_inertia * d(|x| x.phidot) - ((f1 - f2) * m.half_track - f3 * m.axle_offset),
            m.wheel_inertia * d(|x| x.omega1.unwrap()) - (r.tau1.unwrap() - f1 * m.wheel_radius),
            m.wheel_inertia * d(|x| x.omega2.unwrap()) - (r.tau2.unwrap() - f2 * m.wheel_radius),
        ];
        // Central-difference error Δ²/6·|x'''|: at most a few 0.1 N in the hard slide (50 N peak).
        let tol = [0.5, 0.5, 0.05, 1e-3, 1e-3];
        for (i, (e, t)) in res.iter().zip(tol).enumerate() {
            assert!(e.abs() < t, "eq {i} residual {e} at t = {}", r.t);
        }
        checked += 1;
    }
    assert!(checked > 5000);
}

#[test]
fn slip_stays_finite_from_standstill_with_full_torque() {
    for mu in [0.05, 0.3] {
        slip_from_standstill(mu);
    }
}

fn slip_from_standstill(mu: f64) {
    let mut model = SlipRobot::default();
    model.surface.mu = mu;
    let p = SlipPlant::new(model, 1.24);
    for (t1, t2) in [(1.24, 1.24), (-1.24, -1.24), (1.24, -1.24), (1.24, 0.0)] {
        let rows = run(&p, table(&[0.0], &[t1], &[t2]), RobotState::default(), 1.0);
        for r in &rows {
            for x in [r.sr1, r.sr2, r.sa, r.f1, r.f2, r.f3, r.omega1, r.v] {
                assert!(x.unwrap().is_finite());
            }
            assert!(r.f1.unwrap().abs() <= p.model().wheel_peak() + 1e-9);
        }
        // The wheel spins up past the traction peak iff the torque asks for more than the peak:
        // τ/r = 13 N against μ·Fz = 4.2 N on μ = 0.05 (spins), 25 N on μ = 0.3 (grips).
        let last = rows.last().unwrap();
        let spins = last.sr1.unwrap().abs() > p.model().surface.longitudinal.peak_slip();
        if t1 == t2 {
            assert_eq!(spins, 1.24 / 0.095 > p.model().wheel_peak(), "mu = {mu}");
        }
    }
}

#[test]
fn default_steps_are_converged() {
    // Halving both the control period and the plant step moves the end of the open-loop turn by
    // under 1 mm, i.e. under 0.5 ms of travel at 2 m/s (the 1 ms criterion).
    let p = plant();
    let end = |dt: f64, h: f64| {
        let s = SimulationSettings { control_period: dt, plant_step: h, ..settings(6.0) };
        let far = Point::new(1e4, 1e4);
        let x0 = RobotState::default().to_array();
        simulate(&p, &mut OpenLoop { table: turn_table() }, &mut FixedHeading(0.0), &s, x0, far, &mut ()).final_state
    };
    let a = end(1e-3, 1e-4);
    let b = end(5e-4, 5e-5);
    let gap = (a[0] - b[0]).hypot(a[1] - b[1]);
    assert!(gap < 1e-3, "end positions differ by {gap} m");
}
