//! The traction-aware pursuer: guidance from the game matched to the turn the
//! controller believes it can make, and a fast climb to the traction peak.

use chauffeur::plan::solve_game;

use chauffeur::run::run_scenario;
use chauffeur::scenario::{EvaderGame, GuidanceGame, Scenario, preset};
use chauffeur::sim::Segment;
use chauffeur::study::{Games, Job};
use chauffeur::trajectory::TrajectoryRow;

/// The traction-aware preset on `mu` with a 201² game (the runs, not the game's accuracy, are
/// under test; the game is solved for each surface, as the guidance depends on it).
fn traction_aware(mu: f64) -> Scenario {
    let mut s = preset("traction-aware").unwrap();
    s.surface.mu = mu;
    s.solver.nodes = 201;
    s
}

fn run(s: &Scenario) -> (Option<f64>, Vec<TrajectoryRow>) {
    let mut rows = Vec::new();
    let r = run_scenario(s, Some(solve_game(s).unwrap()), &mut rows).unwrap();
    (r.capture_time, rows)
}

/// The first curve's rows.
fn first_curve(rows: &[TrajectoryRow]) -> &[TrajectoryRow] {
    let a = rows.iter().position(|r| r.segment == Some(Segment::Curve)).expect("a curve");
    let n = rows[a..].iter().position(|r| r.segment != Some(Segment::Curve)).unwrap_or(rows.len() - a);
    &rows[a..a + n]
}

/// Time from the start of the first curve until |F3| is within 5 % of the plant's lateral peak, s.
fn climb_time(s: &Scenario, rows: &[TrajectoryRow]) -> Option<f64> {
    let peak = chauffeur::robot::SlipRobot::new(s.robot, s.surface).lateral_peak();
    let c = first_curve(rows);
    c.iter().find(|r| r.f3.unwrap().abs() >= 0.95 * peak).map(|r| r.t - c[0].t)
}

#[test]
fn the_matched_radius_is_the_friction_limit_or_the_torque_limit_of_the_controllers_model() {
    // μ = 0.3: the friction limit v²/(μ·g) (the whole weight on the drive wheels).
    let s = traction_aware(0.3);
    assert!((s.matched_turn_radius() - 4.0 / (0.3 * 9.81)).abs() < 1e-12);
    assert_eq!(s.game_params().turn_radius, s.matched_turn_radius());
    // The controller's belief, not the plant's μ, sets it.
    let mut believing = s.clone();
    let mut surface = s.surface;
    surface.mu = 0.36;
    believing.pursuer.model.surface = Some(surface);
    assert!((believing.matched_turn_radius() - 4.0 / (0.36 * 9.81)).abs() < 1e-12);
    // μ = 1: the yaw moment the torque bound can balance, F3 ≤ 2·τmax·b/(rw·d), binds first.
    let s = traction_aware(1.0);
    let p = s.robot;
    let f = 2.0 * s.pursuer.torque_limit * p.half_track / (p.wheel_radius * p.axle_offset);
    assert!(f < 1.0 * p.mass * p.gravity);
    assert!((s.matched_turn_radius() - p.mass * 4.0 / f).abs() < 1e-12);
    // The paper's guidance keeps the paper's game.
    let mut paper = s;
    paper.pursuer.guidance = GuidanceGame::Paper;
    assert_eq!(paper.game_params().turn_radius, paper.game.turn_radius);
}

#[test]
fn it_captures_sooner_than_the_papers_stage_3_within_the_torque_bound() {
    for mu in [0.3, 0.7] {
        let s = traction_aware(mu);
        let (t, rows) = run(&s);
        let mut stage3 = preset("near-optimal").unwrap();
        stage3.surface.mu = mu;
        stage3.solver.nodes = 201;
        let (t3, _) = run(&stage3);
        let (t, t3) = (t.expect("captures"), t3.expect("Stage 3 captures"));
        assert!(t < t3, "μ = {mu}: {t} s against Stage 3's {t3} s");
        let limit = s.pursuer.torque_limit;
        assert!(rows.iter().all(|r| r.tau1.unwrap().abs() <= limit && r.tau2.unwrap().abs() <= limit));
    }
}

/// The longest stretch of the first curve on the falling branch of the lateral curve (slip angle
/// beyond the plant's peak slip) with |F3| more than 2 % under the peak, s.
fn longest_fall(s: &Scenario, rows: &[TrajectoryRow]) -> f64 {
    let robot = chauffeur::robot::SlipRobot::new(s.robot, s.surface);
    let (peak, peak_slip) = (robot.lateral_peak(), s.surface.lateral.peak_slip());
    let (mut longest, mut since) = (0.0_f64, None);
    for r in first_curve(rows) {
        let fallen = r.sa.unwrap().abs() > peak_slip && r.f3.unwrap().abs() < 0.98 * peak;
        match (fallen, since) {
            (true, None) => since = Some(r.t),
            (true, Some(t0)) => longest = longest.max(r.t - t0),
            (false, _) => since = None,
        }
    }
    longest
}

/// The fastest climb the torque bound allows from the same speed: the open-loop turn at full
/// differential torque `(−τmax, +τmax)` from the start (the largest yaw moment, held), s until
/// |F3| is within 5 % of the peak.
fn bang_bang_climb(s: &Scenario) -> f64 {
    let mut open = s.clone();
    open.pursuer.kind = chauffeur::scenario::PursuerKind::OpenLoop;
    let limit = s.pursuer.torque_limit;
    open.pursuer.schedule = Some(chauffeur::control::TorqueTable {
        t: vec![0.0, 2.0],
        tau1: vec![-limit, -limit],
        tau2: vec![limit, limit],
    });
    open.evader.policy = chauffeur::scenario::EvaderPolicyKind::Fixed;
    open.start.evader = [40.0, 40.0];
    open.game.time_limit = 2.0;
    let mut rows = Vec::new();
    run_scenario(&open, None, &mut rows).unwrap();
    let peak = chauffeur::robot::SlipRobot::new(s.robot, s.surface).lateral_peak();
    let first = rows.iter().find(|r| r.f3.unwrap().abs() >= 0.95 * peak).expect("the open-loop turn reaches the peak");
    first.t
}

#[test]
fn the_climb_to_the_peak_is_as_fast_as_the_torque_bound_allows_in_both_turn_directions() {
    for mu in [0.3, 0.7] {
        // Evader ahead-right and its mirror image: a right and a left first turn, long enough
        // on both surfaces to reach the peak.
        let mut right = traction_aware(mu);
        right.start.evader = [1.0, -2.0];
        let mut left = right.clone();
        left.start.evader = [-1.0, -2.0];
        let game = solve_game(&right).unwrap();
        let climb = |s: &Scenario| {
            let mut rows = Vec::new();
            run_scenario(s, Some(game.clone()), &mut rows).unwrap();
            (climb_time(s, &rows), longest_fall(s, &rows), rows)
        };
        let ((tr, fr, rows_r), (tl, fl, rows_l)) = (climb(&right), climb(&left));
        let (tr, tl) = (tr.expect("right turn reaches the peak"), tl.expect("left turn reaches the peak"));
        let bound = bang_bang_climb(&right);
        // Mirror images: the same climb to the millisecond, and opposite turns.
        assert!((tr - tl).abs() < 1.5e-3, "{tr} vs {tl}");
        assert!(first_curve(&rows_r)[10].phidot * first_curve(&rows_l)[10].phidot < 0.0);
        // The entry law puts the whole yaw moment the bound allows into the turn, so it climbs
        // as fast as the open-loop turn at full differential torque, to within two control
        // periods: 0.24 s on μ = 0.3 (the target, 0.3 s, met; Stage 3 takes 1.1 s) and
        // 0.74 s on μ = 0.7, where the bound itself is slower than 0.3 s (F3·d = 5.5 N·m of the
        // 6.3 N·m the wheels give is needed to hold the peak, leaving little to build it).
        assert!(tr <= bound + 2e-3, "μ = {mu}: climb {tr} s against the bound's {bound} s");
        if mu == 0.3 {
            assert!(tr < 0.3, "μ = 0.3: climb {tr} s");
        }
        // No stretch longer than 50 ms on the falling branch more than 2 % under the peak.
        assert!(fr <= 0.05 && fl <= 0.05, "μ = {mu}: {fr} / {fl} s on the falling branch");
    }
}

#[test]
fn with_the_models_mu_twenty_percent_off_it_still_captures() {
    for factor in [0.8, 1.2] {
        let mut s = traction_aware(0.3);
        let mut surface = s.surface;
        surface.mu = 0.3 * factor;
        s.pursuer.model.surface = Some(surface);
        let (t, _) = run(&s);
        assert!(t.is_some(), "model μ × {factor}: not captured");
    }
}

#[test]
fn an_evader_of_the_papers_game_needs_a_second_solve_and_is_caught_too() {
    let mut s = traction_aware(0.3);
    s.evader.game = EvaderGame::Paper;
    assert!(s.evader_needs_own_game());
    let jobs = [Job { index: 0, values: Vec::new(), scenario: s.clone() }];
    let mut games = Games::default();
    assert_eq!(games.solve_missing(&jobs).unwrap(), 2, "the pursuer's matched game and the evader's");
    let r = chauffeur::study::run_job(&jobs[0], &games);
    assert!(r.captured, "{r:?}");
    // Against the faced game's evader the capture time differs: the evaders play differently.
    let faced = traction_aware(0.3);
    let (t_faced, _) = run(&faced);
    assert_ne!(r.capture_time, t_faced);
}

#[test]
fn no_turn_is_reversed_inside_a_curve_segment_on_any_surface() {
    use chauffeur::plan::ScenarioSimulation;
    use chauffeur::run::build_simulation;
    use chauffeur::sim::{SlipRecord, TURN};
    for mu in [0.2, 0.3, 0.5, 0.7, 1.0] {
        let s = traction_aware(mu);
        let ScenarioSimulation::Slip(mut sim) = build_simulation(&s, None).unwrap() else { panic!("slip plant") };
        let mut rows: Vec<chauffeur::sim::Sample<SlipRecord>> = Vec::new();
        let r = sim.run(&mut rows);
        assert!(r.capture_time().is_some(), "μ = {mu}");
        // The commanded turn direction is constant over each contiguous curve segment.
        let mut curves = 0;
        for seg in rows.chunk_by(|a, b| a.segment == b.segment) {
            if seg[0].segment != Some(Segment::Curve) {
                continue;
            }
            curves += 1;
            let first = seg[0].diagnostics.get(TURN).unwrap();
            assert!(first != 0.0, "μ = {mu}: a curve without a direction at t = {}", seg[0].t);
            let flip = seg.iter().find(|x| x.diagnostics.get(TURN) != Some(first));
            assert!(flip.is_none(), "μ = {mu}: the turn reverses inside the curve at t = {}", flip.unwrap().t);
        }
        assert!(curves >= 1, "μ = {mu}");
    }
}

#[test]
fn with_the_friction_circle_no_wheel_exceeds_mu_fz_and_both_stage_3_pursuers_still_capture() {
    // The largest resultant of a wheel, (F_i, F3/2), over the plant's μ·F_z along a run.
    let worst = |s: &Scenario, rows: &[TrajectoryRow]| {
        let limit = chauffeur::robot::SlipRobot::new(s.robot, s.surface).wheel_peak();
        rows.iter()
            .map(|r| {
                let half = 0.5 * r.f3.unwrap();
                r.f1.unwrap().hypot(half).max(r.f2.unwrap().hypot(half)) / limit
            })
            .fold(0.0, f64::max)
    };
    for name in ["near-optimal", "traction-aware"] {
        let mut s = preset(name).unwrap();
        s.solver.nodes = 201;
        let (paper_capture, paper_rows) = run(&s);
        s.surface.combined_slip = chauffeur::robot::CombinedSlip::FrictionCircle;
        let (capture, rows) = run(&s);
        // The paper's tyre: 12.6 % over on Stage 3; the circle: within 0.5 %.
        assert!(worst(&s, &paper_rows) > 1.05, "{name}: {}", worst(&s, &paper_rows));
        assert!(worst(&s, &rows) <= 1.005, "{name}: {}", worst(&s, &rows));
        // Less force in a driven turn: a later capture, but a capture.
        let (t0, t) = (paper_capture.unwrap(), capture.expect("captured with the friction circle"));
        assert!(t > t0 && t < 1.1 * t0, "{name}: {t0} → {t}");
    }
}

#[test]
fn braking_into_a_traction_limited_curve_brings_mu_0_5_within_10_percent_of_the_matched_game() {
    use chauffeur::plan::value_at_start;
    // μ = 0.5: the target, within 10 % of the matched game's value T_R at the start.
    // Measured on this 201² game: 3.005 s against T_R = 2.809 s (+7.0 %); holding the game's speed
    // (the paper's Stage 3 speed loop) it was 3.172 s (+12.9 %).
    let s = traction_aware(0.5);
    let game = solve_game(&s).unwrap();
    let t_r = value_at_start(&s, &game);
    let mut rows = Vec::new();
    let t = run_scenario(&s, Some(game.clone()), &mut rows).unwrap().capture_time.expect("captures");
    let mut holding = s.clone();
    holding.pursuer.near_optimal.curve_speed = None;
    let t_hold = run_scenario(&holding, Some(game), &mut Vec::new()).unwrap().capture_time.expect("captures");
    assert!(t <= 1.10 * t_r, "{t} s against T_R = {t_r} s");
    assert!(t < t_hold, "{t} s against {t_hold} s at the game's speed");
    // It slows only in curves, and never far below the curve speed: the speed loop's boundary
    // layer is 0.01 m/s, and the force loop's lag on a 1.5 m/s² braking overshoots by about as
    // much again (measured: 0.02 m/s under it with the 401² game); 0.05 m/s would be a loop that
    // does not hold the curve speed.
    let v_c = s.pursuer.near_optimal.curve_speed.unwrap() * s.game.pursuer_speed;
    assert!(rows.iter().all(|r| r.v.unwrap() >= v_c - 0.05), "below the curve speed");
    let slowest = rows.iter().min_by(|a, b| a.v.unwrap().total_cmp(&b.v.unwrap())).unwrap();
    assert!(slowest.v.unwrap() < s.game.pursuer_speed - 0.1, "it brakes: least speed {:?}", slowest.v);
    assert_eq!(slowest.segment, Some(Segment::Curve));
}

#[test]
fn where_the_torque_bound_leaves_no_yaw_moment_to_spare_it_keeps_the_games_speed() {
    // μ = 0.7 and 1: the peak's moment F3·d takes 88 % and more of the yaw moment the bound gives,
    // so the faster turn a lower speed allows cannot be built in time: the same run as without.
    for mu in [0.7, 1.0] {
        let s = traction_aware(mu);
        let game = solve_game(&s).unwrap();
        let mut holding = s.clone();
        holding.pursuer.near_optimal.curve_speed = None;
        let t = run_scenario(&s, Some(game.clone()), &mut Vec::new()).unwrap().capture_time;
        let t_hold = run_scenario(&holding, Some(game), &mut Vec::new()).unwrap().capture_time;
        assert_eq!(t, t_hold, "μ = {mu}");
    }
}
