//! Stage 3: the near-optimal pursuer.

mod common;

use common::run;

use chauffeur::robot::SlipRobot;
use chauffeur::scenario::{PursuerKind, Scenario, preset};
use chauffeur::sim::Segment;
use chauffeur::trajectory::TrajectoryRow as Sample;

/// The preset's scenario on surface μ with the given pursuer.
fn on(mu: f64, kind: PursuerKind) -> Scenario {
    let mut s = preset("near-optimal").unwrap();
    s.surface.mu = mu;
    s.pursuer.kind = kind;
    s
}

/// Rows of the first curve segment.
fn first_curve(rows: &[Sample]) -> &[Sample] {
    let a = rows.iter().position(|r| r.segment == Some(Segment::Curve)).expect("a curve");
    let b = a + rows[a..].iter().position(|r| r.segment != Some(Segment::Curve)).unwrap_or(rows.len() - a);
    &rows[a..b]
}

#[test]
fn observer_estimate_converges_to_the_true_lateral_traction() {
    let (_, rows) = run(&preset("near-optimal").unwrap());
    let curve = first_curve(&rows);
    let peak = SlipRobot::default().lateral_peak();
    let t0 = curve[0].t;
    // The estimate lags the force by the filter (Tf = 2 ms) plus one sample: compare with F3 two
    // samples earlier.
    let mut worst = 0.0f64;
    for w in curve.windows(3).filter(|w| w[2].t >= t0 + 0.2) {
        worst = worst.max((w[2].f3_hat.unwrap() - w[0].f3.unwrap()).abs());
    }
    assert!(worst < 0.05 * peak, "observer error {worst} N against 5 % of {peak} N");
}

#[test]
fn lateral_traction_reaches_and_holds_the_peak_on_mu_0_3() {
    let (_, rows) = run(&preset("near-optimal").unwrap());
    let curve = first_curve(&rows);
    let peak = SlipRobot::default().lateral_peak();
    let reach = curve.iter().position(|r| r.f3.unwrap().abs() >= 0.9 * peak).expect("reaches 90 % of the peak");
    let held = &curve[reach..];
    let low = held.iter().map(|r| r.f3.unwrap().abs()).fold(f64::INFINITY, f64::min);
    assert!(low >= 0.9 * peak, "after reaching, |F3| fell to {low} N (peak {peak} N)");
    // Reached within the curve's first 2.5 s, not at its very end.
    assert!(held.len() > 200 && curve[reach].t - curve[0].t < 2.5);
}

#[test]
fn both_turn_directions_mirror() {
    let (rows_a, rows_b) = common::mirrored_runs("near-optimal");
    // One of the two turns right, the other left, each with the lateral force into its turn.
    let (ca, cb) = (first_curve(&rows_a), first_curve(&rows_b));
    assert!(ca[ca.len() / 2].f3.unwrap() * cb[cb.len() / 2].f3.unwrap() < 0.0);
}

#[test]
fn captures_on_every_surface_faster_than_stage_2_within_the_torque_bound() {
    for mu in [0.2, 0.3, 0.5, 0.7, 1.0] {
        let (esc, rows) = run(&on(mu, PursuerKind::NearOptimal));
        let (fb, _) = run(&on(mu, PursuerKind::Feedback));
        let (t_esc, t_fb) = (esc.capture_time.expect("captured"), fb.capture_time.expect("captured"));
        let worst = rows.iter().map(|x| x.tau1.unwrap().abs().max(x.tau2.unwrap().abs())).fold(0.0, f64::max);
        assert!(worst <= 1.24, "μ = {mu}: torque {worst}");
        // On μ = 0.2 the nominal turn already asks for more than the peak (M·v²/R = 34 N against
        // μMg = 33.4 N), so Stage 2 drives the tyre to the peak too and the margin is thin
        // (measured 9.518 s against 9.540 s); it is still 20× the capture time's step error
        // (< 1 ms, tests/convergence.rs).
        assert!(t_esc < t_fb, "μ = {mu}: near-optimal {t_esc} s, feedback {t_fb} s");
    }
}

#[test]
fn on_high_friction_the_torque_bound_not_traction_limits_the_turn() {
    // Holding the peak F3 needs the yaw moment F3·d from the wheels: |F1 − F2| = |F3|·d/b, which
    // the bound (2·1.24/0.095 = 26 N) gives up to |F3| = 133 N, below the peak on μ = 1 (167 N).
    let ratio = |mu: f64| {
        let (_, rows) = run(&on(mu, PursuerKind::NearOptimal));
        let mut m = SlipRobot::default();
        m.surface.mu = mu;
        let c = first_curve(&rows);
        let f = c.iter().map(|r| r.f3.unwrap().abs()).fold(0.0, f64::max) / m.lateral_peak();
        let sat = c.iter().filter(|r| r.tau1.unwrap().abs().max(r.tau2.unwrap().abs()) >= 1.2399).count() as f64;
        (f, sat / c.len() as f64)
    };
    let (f_low, _) = ratio(0.3);
    let (f_high, sat_high) = ratio(1.0);
    // Measured: 50 % of the peak with the torques at the bound 48 % of the curve.
    assert!(f_low > 0.98, "μ = 0.3 reaches the peak: {f_low}");
    assert!(f_high < 0.85 && sat_high > 0.3, "μ = 1.0: {f_high} of the peak, saturated {sat_high}");
}

#[test]
fn near_optimal_beats_classical_which_beats_feedback() {
    let t = |name: &str| run(&preset(name).unwrap()).0.capture_time.unwrap();
    let (no, cl, fb) = (t("near-optimal"), t("classical"), t("feedback"));
    assert!(no < cl && cl < fb, "near-optimal {no}, classical {cl}, feedback {fb}");
}

#[test]
fn segment_switches_cause_no_torque_spike_or_loss_of_control() {
    // Turn-in (onto Stage 2's yaw-rate law, before the hand-over to the extremum seeking) and
    // turn-out (from the seeking onto the heading law). Measured on μ = 0.3: torque jumps of
    // 0.014 and 0.027 N·m at the switches, against up to 0.63 N·m between samples inside the curve
    // (the seeking's own periodic switching); the yaw rate changes by at most 0.006 rad/s per
    // sample around them.
    let (r, rows) = run(&preset("near-optimal").unwrap());
    assert!(r.captured);
    let switches: Vec<usize> = (1..rows.len()).filter(|&k| rows[k].segment != rows[k - 1].segment).collect();
    assert!(switches.len() >= 2, "the run has a turn in and a turn out");
    for &k in &switches {
        let (a, b) = (&rows[k - 1], &rows[k]);
        let jump = (b.tau1.unwrap() - a.tau1.unwrap()).abs().max((b.tau2.unwrap() - a.tau2.unwrap()).abs());
        assert!(jump < 0.1, "torque jump {jump} N·m at t = {}", b.t);
        let yaw: Vec<f64> = rows[k.saturating_sub(50)..(k + 50).min(rows.len())].iter().map(|x| x.phidot).collect();
        // Continuous (0.02 rad/s per 1 ms sample is 20 rad/s²) and bounded: the path turns at most
        // at μg/v = 1.47 rad/s, the body a little faster while the sideslip grows (measured
        // 1.61 rad/s); a spin-out would pass 2.5 rad/s.
        assert!(yaw.windows(2).all(|w| (w[1] - w[0]).abs() < 0.02) && yaw.iter().all(|y| y.abs() < 2.5), "t = {}", b.t);
    }
}

#[test]
fn with_the_axle_at_the_centre_of_mass_the_observer_gives_no_nan_and_the_pursuer_still_captures() {
    // d = 0: F3 has no yaw moment, so the yaw rate carries no information about it; the
    // observer's estimate stays 0 and the curves stay on Stage 2's law (no hand-over).
    let mut s = chauffeur::scenario::preset("near-optimal").unwrap();
    s.robot.axle_offset = 0.0;
    let (r, rows) = common::run(&s);
    assert!(rows.iter().all(|x| x.f3_hat.is_some_and(f64::is_finite)));
    assert!(rows.iter().all(|x| x.f3_hat == Some(0.0)));
    let mut stage2 = s.clone();
    stage2.pursuer.kind = chauffeur::scenario::PursuerKind::Feedback;
    let (r2, _) = common::run(&stage2);
    // Without an estimate the near-optimal pursuer is Stage 2 on curves and on straights.
    assert!((r.capture_time.unwrap() - r2.capture_time.unwrap()).abs() < 1e-9, "{r:?} {r2:?}");
}

#[test]
fn a_seeded_disturbance_repeats_to_the_bit_and_an_empty_one_is_no_disturbance() {
    use chauffeur::run::run_scenario;
    use chauffeur::sim::Disturbances;
    let mut s = preset("near-optimal").unwrap();
    s.solver.nodes = 101;
    s.numerics.integrator = chauffeur::sim::Integrator::Etdrk4;
    s.numerics.plant_step = s.numerics.control_period;
    let value = chauffeur::plan::solve_game(&s).unwrap();
    let capture = |s: &Scenario| {
        let mut rows: Vec<Sample> = Vec::new();
        let t = run_scenario(s, Some(value.clone()), &mut rows).unwrap().capture_time;
        (t, rows)
    };
    let (clean, clean_rows) = capture(&s);
    // A section with a seed but nothing on is not a disturbance: the same run to the bit.
    let mut seeded = s.clone();
    seeded.disturbance.seed = 9;
    assert_eq!(capture(&seeded).0, clean);
    // Gyroscope noise, a delay and a lag: the same seed gives the same run, another seed
    // another, and every row stays finite.
    let mut d = s.clone();
    d.disturbance = Disturbances {
        yaw_rate_noise: 0.0055,
        delay_periods: 2,
        actuator_lag: 0.005,
        seed: 1,
        ..Disturbances::default()
    };
    let (a, rows_a) = capture(&d);
    let (b, rows_b) = capture(&d);
    assert_eq!(a, b);
    let tau = |r: &Sample| r.tau1.expect("a slip run records its torques");
    assert!(rows_a.iter().zip(&rows_b).all(|(x, y)| tau(x).to_bits() == tau(y).to_bits()));
    d.disturbance.seed = 2;
    let (_, rows_c) = capture(&d);
    assert!(rows_a.iter().zip(&rows_c).any(|(x, y)| tau(x) != tau(y)), "another seed, other torques");
    assert!(rows_a.iter().all(|r| r.px.is_finite() && tau(r).is_finite() && r.tau2.is_some_and(f64::is_finite)));
    // The lag smooths the torques: the largest change between samples is smaller than the
    // undisturbed run's (where a sliding mode may switch by the whole bound in one period).
    let jump = |rows: &[Sample]| rows.windows(2).map(|w| (tau(&w[1]) - tau(&w[0])).abs()).fold(0.0, f64::max);
    let mut lag = s.clone();
    lag.disturbance.actuator_lag = 0.01;
    let (_, rows_lag) = capture(&lag);
    assert!(jump(&rows_lag) < jump(&clean_rows), "{} against {}", jump(&rows_lag), jump(&clean_rows));
    // With a lag T and period Δ a step moves at most (1 − e^{−Δ/T}) of the torque range 2·τmax.
    let bound = -(-s.numerics.control_period / 0.01f64).exp_m1() * 2.0 * s.pursuer.torque_limit;
    assert!(jump(&rows_lag) <= bound * (1.0 + 1e-12), "{} against {bound}", jump(&rows_lag));
}
