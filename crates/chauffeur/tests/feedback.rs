//! Stage 2: the input–output linearizing pursuer.

mod common;

use common::run;

use chauffeur::control::IoGains;
use chauffeur::control::feedback::{IoController, Reference};
use chauffeur::evader::FixedHeading;
use chauffeur::frame::Point;
use chauffeur::robot::{RobotState, SlipRobot, Torques};
use chauffeur::scenario::preset;
use chauffeur::sim::{Action, Measurement, Pursuer, SimulationSettings, SlipPlant, simulate};
use chauffeur::trajectory::TrajectoryRow as Sample;

struct Fixed(IoController, Reference);

impl Pursuer<Torques> for Fixed {
    fn act(&mut self, m: &Measurement, _e: Point) -> Action<Torques> {
        Action::input(self.0.torques(m, &self.1))
    }
}

/// Runs the exact model (controller model = plant) with the bound lifted from `x0`.
fn track(reference: Reference, x0: RobotState, t_end: f64) -> Vec<Sample> {
    let model = SlipRobot::default();
    let plant = SlipPlant::new(model, f64::INFINITY);
    let ctrl = IoController { model, gains: IoGains::default(), torque_limit: f64::INFINITY };
    // The default 1 ms control period: the law compensates the fast wheel modes' response over the
    // hold, and what remains of the zero-order hold is O(p·Δ) at most (1 % for p = 10 rad/s).
    let s = SimulationSettings {
        control_period: 1e-3,
        plant_step: 1e-4,
        capture_radius: 0.1,
        time_limit: t_end,
        evader_speed: 0.0,
        integrator: Default::default(),
    };
    let mut rows = Vec::new();
    let far = Point::new(1e4, 1e4);
    simulate(&plant, &mut Fixed(ctrl, reference), &mut FixedHeading(0.0), &s, x0.to_array(), far, &mut rows);
    rows.iter().map(Sample::from).collect()
}

/// A state rolling without longitudinal slip at forward speed `v` and yaw rate `r`.
fn rolling(phi: f64, v: f64, r: f64) -> RobotState {
    let mut x = RobotState::rolling(0.0, 0.0, phi, v, 0.095);
    x.phidot = r;
    x.omega1 = (v + 0.24 * r) / 0.095;
    x.omega2 = (v - 0.24 * r) / 0.095;
    x
}

/// `v̇` and `ṙ` of the model at `x` (the initial derivatives of the outputs).
fn output_rates(x: &RobotState) -> (f64, f64) {
    let d = SlipRobot::default().derivative(x, Torques::default());
    let (s, c) = x.phi.sin_cos();
    // v = u along the heading: u̇ = d/dt(ẋ cos φ + ẏ sin φ).
    (d.vx * c + d.vy * s + x.phidot * (-x.vx * s + x.vy * c), d.phidot)
}

/// Closed-form response of `(d/dt + p)^n e = 0` from `e(0), ė(0), ë(0)`.
fn closed_form(n: usize, p: f64, e: [f64; 3], t: f64) -> f64 {
    let c1 = e[1] + p * e[0];
    let c2 = e[2] + 2.0 * p * e[1] + p * p * e[0];
    match n {
        2 => (e[0] + c1 * t) * (-p * t).exp(),
        _ => (e[0] + c1 * t + 0.5 * c2 * t * t) * (-p * t).exp(),
    }
}

#[test]
fn curve_outputs_follow_the_designed_second_order_error_dynamics() {
    let g = IoGains::default();
    // Perturbed start: 1.6 m/s instead of 2, yaw rate 0.3 instead of 1 rad/s, wheels rolling.
    let x0 = rolling(0.4, 1.6, 0.3);
    let rows = track(Reference::YawRate { speed: 2.0, yaw_rate: 1.0 }, x0, 2.0);
    let (v_dot0, r_dot0) = output_rates(&x0);
    let (mut max_ev, mut max_er) = (0.0f64, 0.0f64);
    for r in &rows {
        let ev = r.v.unwrap() - 2.0 - closed_form(2, g.speed_pole, [-0.4, v_dot0, 0.0], r.t);
        let er = r.phidot - 1.0 - closed_form(2, g.yaw_rate_pole, [-0.7, r_dot0, 0.0], r.t);
        max_ev = max_ev.max(ev.abs());
        max_er = max_er.max(er.abs());
    }
    // Measured 0.06 % (speed) and 0.11 % (yaw rate) of the initial errors (0.4 m/s, 0.7 rad/s);
    // the bound p·Δ is 1 %: assert 0.3 %.
    assert!(max_ev < 0.003 * 0.4, "speed deviates from the closed form by {max_ev} (yaw rate {max_er})");
    assert!(max_er < 0.003 * 0.7, "yaw rate deviates from the closed form by {max_er}");
}

#[test]
fn straight_heading_follows_the_designed_third_order_error_dynamics() {
    let g = IoGains::default();
    let x0 = rolling(0.25, 2.0, -0.2);
    let rows = track(Reference::Heading { speed: 2.0, heading: 0.0, rate: 0.0 }, x0, 3.0);
    let r_dot0 = output_rates(&x0).1;
    let mut max_e = 0.0f64;
    for r in &rows {
        let e = r.phi - closed_form(3, g.heading_pole, [0.25, -0.2, r_dot0], r.t);
        max_e = max_e.max(e.abs());
    }
    // Measured 0.06 % of the initial error: assert 0.3 % as above.
    assert!(max_e < 0.003 * 0.25, "heading deviates from the closed form by {max_e}");
}

#[test]
fn captures_on_every_surface_within_the_torque_bound() {
    for mu in [0.2, 0.3, 0.5, 0.7, 1.0] {
        let mut s = preset("feedback").unwrap();
        s.surface.mu = mu;
        let (r, rows) = run(&s);
        assert!(r.captured, "μ = {mu}: not captured, final distance {}", r.final_distance);
        let worst = rows.iter().map(|x| x.tau1.unwrap().abs().max(x.tau2.unwrap().abs())).fold(0.0, f64::max);
        assert!(worst <= 1.24, "μ = {mu}: torque {worst}");
        assert!(rows.iter().all(|x| x.f1.unwrap().is_finite() && x.sa.unwrap().is_finite()));
    }
}

#[test]
fn feedback_is_slower_than_the_classical_pursuer() {
    let (fb, _) = run(&preset("feedback").unwrap());
    let (cl, _) = run(&preset("classical").unwrap());
    let (t_fb, t_cl) = (fb.capture_time.unwrap(), cl.capture_time.unwrap());
    assert!(t_fb > t_cl, "feedback {t_fb} vs classical {t_cl}");
}

#[test]
fn mirrored_start_gives_the_mirrored_run() {
    common::mirrored_runs("feedback");
}

#[test]
fn segment_switches_cause_no_torque_spike_or_loss_of_control() {
    // At each switch between straight and curve the torques move by at most what one control
    // period allows elsewhere in the run, and the yaw rate stays continuous and bounded.
    let (r, rows) = run(&preset("feedback").unwrap());
    assert!(r.captured);
    let jump = |w: &[Sample]| {
        (w[1].tau1.unwrap() - w[0].tau1.unwrap()).abs().max((w[1].tau2.unwrap() - w[0].tau2.unwrap()).abs())
    };
    let switches: Vec<usize> = (1..rows.len()).filter(|&k| rows[k].segment != rows[k - 1].segment).collect();
    assert!(switches.len() >= 2, "the run has a turn in and a turn out");
    // The largest sample-to-sample torque change away from the switches (±20 ms).
    let near = |k: usize| switches.iter().any(|&s| k + 20 >= s && k <= s + 20);
    let ordinary = (1..rows.len()).filter(|&k| !near(k)).map(|k| jump(&rows[k - 1..=k])).fold(0.0, f64::max);
    for &k in &switches {
        let at_switch = jump(&rows[k - 1..=k]);
        // The law maps ν to force *rates*, so a jump of ν at a switch moves the torques little.
        // Measured: 0.014 N·m at the turn-in and 0.007 at the turn-out, against 0.008 N·m
        // elsewhere: at most twice the ordinary largest change, and below 0.2 N·m.
        assert!(at_switch <= 2.0 * ordinary && at_switch < 0.2, "torque jump {at_switch} N·m at t = {}", rows[k].t);
        let yaw: Vec<f64> = rows[k.saturating_sub(50)..(k + 50).min(rows.len())].iter().map(|x| x.phidot).collect();
        assert!(yaw.windows(2).all(|w| (w[1] - w[0]).abs() < 0.05) && yaw.iter().all(|y| y.abs() < 1.5));
    }
}

#[test]
fn both_slip_pursuers_capture_with_the_models_mu_twenty_percent_off() {
    // The wheel-force bias learns what the controller's model misses; without it both pursuers
    // lost the evader here (the sensitivity table of `reproduce` shows the capture times).
    for name in ["feedback", "near-optimal"] {
        for factor in [0.8, 1.2] {
            let mut s = preset(name).unwrap();
            let mut believed = s.surface;
            believed.mu *= factor;
            s.pursuer.model.surface = Some(believed);
            let (r, rows) = run(&s);
            assert!(r.captured, "{name}, model μ × {factor}: final distance {}", r.final_distance);
            assert!(rows.iter().all(|x| x.tau1.unwrap().abs() <= 1.24 && x.tau2.unwrap().abs() <= 1.24));
        }
    }
}
