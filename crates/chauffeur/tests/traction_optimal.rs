//! The traction-optimal pursuer: the slip robot playing the optimal play of
//! the game under the traction limit, against that game's optimal evader.

use chauffeur::game::traction::Variant;
use chauffeur::plan::{solve_game, solve_traction_game};
use chauffeur::run::run_scenario;
use chauffeur::scenario::{EvaderPolicyKind, Scenario, preset};
use chauffeur::trajectory::TrajectoryRow;

fn on(name: &str, mu: f64) -> Scenario {
    let mut s = preset(name).unwrap();
    s.surface.mu = mu;
    s
}

#[test]
fn it_brakes_to_turn_and_captures_sooner_than_every_pursuer_of_the_classical_game() {
    for mu in [0.2, 0.3] {
        let s = on("traction-optimal", mu);
        assert!(!s.needs_game(), "the classical game is not used");
        let game = solve_traction_game(&s).unwrap();
        let t_star = game.value(chauffeur::plan::reduced_start(&s), s.start.speed, 0.0);
        let mut rows: Vec<TrajectoryRow> = Vec::new();
        // The run plays the game just solved (the one its own run would solve).
        let mut sim = chauffeur::run::traction_optimal_simulation_with(&s, game.clone()).unwrap();
        let t = sim.run(&mut rows).capture_time.expect("captured");
        // The game is a lower bound up to its own assumptions (instant turns, no slip-angle
        // dynamics; its friction ellipse is stricter than the plant's tyre, so not strictly):
        // measured 21 % and 29 % above it on μ = 0.2 and 0.3.
        assert!(t >= 0.95 * t_star && t <= 1.5 * t_star, "μ = {mu}: {t} against T* = {t_star}");
        // It brakes well below the top speed, as the optimal play does.
        let slowest = rows.iter().map(|r| r.vx.hypot(r.vy)).fold(f64::INFINITY, f64::min);
        let top = s.traction_limits(Variant::InstantTurn).top_speed;
        assert!(slowest < 0.75 * top, "μ = {mu}: slowest {slowest}");
        // Sooner than the traction-aware pursuer (the best of the classical game's), on its own
        // faced evader.
        let mut ta = on("traction-aware", mu);
        ta.solver.nodes = 201;
        let t_ta = run_scenario(&ta, Some(solve_game(&ta).unwrap()), &mut ()).unwrap().capture_time.unwrap();
        assert!(t < t_ta, "μ = {mu}: {t} against traction-aware {t_ta}");
    }
}

#[test]
fn another_evader_policy_is_caught_too() {
    use chauffeur::plan::ScenarioSimulation;
    use chauffeur::run::traction_optimal_simulation_with;
    let own = on("traction-optimal", 0.3);
    let mut s = own.clone();
    s.evader.policy = EvaderPolicyKind::Flee;
    // One game for both runs (the evader's policy does not enter it).
    let game = solve_traction_game(&own).unwrap();
    let run = |s: &Scenario| match traction_optimal_simulation_with(s, game.clone()).unwrap() {
        ScenarioSimulation::Slip(mut sim) => sim.run(&mut ()).capture_time(),
        _ => panic!("the traction-optimal pursuer drives the slip plant"),
    };
    let optimal = run(&own).unwrap();
    let flee = run(&s).expect("captured");
    // Fleeing straight away from the pursuer is not the optimal evasion: it is caught sooner.
    assert!(flee < optimal, "flee {flee}, optimal {optimal}");
}

#[test]
fn a_surface_it_cannot_turn_on_is_refused_or_escapes_without_a_hang() {
    // μ = 0.01, the lowest surface allowed: a_max = 0.1 m/s², the game's grid stays valid, the
    // evader 1 m behind escapes it: the run ends at the time limit, uncaptured.
    let mut s = on("traction-optimal", 0.01);
    s.game.time_limit = 5.0;
    // A coarse game (the preset's is 135²): the escape and the end without a hang do not depend
    // on the grid, and the front of this surface's game crawls to its horizon on every node.
    s.traction_game.nodes = 67;
    let r = run_scenario(&s, None, &mut ()).unwrap();
    assert!(r.capture_time.is_none());
    // Below it, refused by the key.
    let e = run_scenario(&on("traction-optimal", 0.005), None, &mut ()).unwrap_err();
    assert_eq!(e.key, "surface.mu");
}

#[test]
fn a_study_solves_each_distinct_traction_game_once_and_its_runs_equal_single_runs() {
    use chauffeur::study::{Games, Job, run_job};
    let mut scenarios = Vec::new();
    // Coarse grids (the preset's is 135²): sharing a game and solving it alone give the same
    // run on any grid, and these solve in about a second each instead of seven.
    for (mu, evader, nodes) in
        [(0.3, [0.0, 0.0], 67), (0.3, [1.0, -1.0], 67), (0.5, [0.0, 0.0], 67), (0.3, [0.0, 0.0], 53)]
    {
        let mut s = on("traction-optimal", mu);
        s.start.evader = evader;
        // The grid is the scenario's own (`traction_game`): another grid, another game.
        s.traction_game.nodes = nodes;
        scenarios.push(s);
    }
    let jobs: Vec<Job> =
        scenarios.iter().enumerate().map(|(index, s)| Job { index, values: Vec::new(), scenario: s.clone() }).collect();
    let mut games = Games::default();
    assert_eq!(games.solve_missing(&jobs).unwrap(), 3, "one game per surface and grid");
    assert_eq!(games.solve_missing(&jobs).unwrap(), 0, "nothing left to solve");
    for (job, s) in jobs.iter().zip(&scenarios) {
        let shared = run_job(job, &games).capture_time;
        let alone = run_scenario(s, None, &mut ()).unwrap().capture_time;
        assert_eq!(shared, alone, "{:?}", s.start.evader);
        assert!(shared.is_some());
    }
}

#[test]
fn from_beyond_the_games_plane_it_closes_in_and_captures() {
    // The evader 10.8 m away, beyond the ±8 m plane of the game: both players fall back (the
    // pursuer closes in at its limits, the evader runs away) until the state is on the plane.
    // Without the fall-back the clamped edge values sent the pursuer away (seen in a sweep on a
    // ±5 m plane: 8 of 40 starts beyond 4.5 m uncaptured at the 20 s limit).
    let mut s = on("traction-optimal", 0.3);
    s.start.evader = [6.0, -8.0];
    let t = run_scenario(&s, None, &mut ()).unwrap().capture_time.expect("captured");
    // At least the gap over the top closing speed 2.5 m/s (whatever the evader does), and
    // well inside the time limit.
    let gap = (6.0f64).hypot(9.0) - s.game.capture_radius;
    assert!(t > gap / 2.5 && t < 0.5 * s.game.time_limit, "{t}");
}

#[test]
fn given_a_variant_b_game_it_plays_its_yaw_acceleration_and_captures() {
    use chauffeur::game::traction::{TractionAccuracy, TractionSettings, TractionValue};
    use chauffeur::plan::ScenarioSimulation;
    use chauffeur::run::traction_optimal_simulation_with;
    use std::sync::Arc;
    // Variant B (yaw rate a state, built up by the wheels' differential force) on its coarse
    // grid: the pursuer feeds its measured yaw rate into the game and tracks the play's yaw
    // acceleration, the evader answers B's optimal evasion at that yaw rate.
    let s = on("traction-optimal", 0.3);
    let limits = s.traction_limits(Variant::WheelForces);
    let settings = TractionSettings::preset(Variant::WheelForces, TractionAccuracy::Coarse);
    let game = Arc::new(TractionValue::solve(Variant::WheelForces, &limits, &settings).unwrap());
    let t_star = game.value(chauffeur::plan::reduced_start(&s), s.start.speed, 0.0);
    // A saved B game is the scenario's (run --game takes it), and another surface's is refused
    // naming the key.
    assert!(chauffeur::plan::check_traction_game(&s, &game).is_ok());
    let e = chauffeur::plan::check_traction_game(&on("traction-optimal", 0.5), &game).unwrap_err();
    assert_eq!(e.key, "surface.mu", "{e}");
    // B's yaw rate depends on the lateral force's moment, so on the axle offset too.
    let mut offset = s.clone();
    offset.robot.axle_offset = 0.0;
    let e = chauffeur::plan::check_traction_game(&offset, &game).unwrap_err();
    assert_eq!(e.key, "robot.axle_offset", "{e}");
    let ScenarioSimulation::Slip(mut sim) = traction_optimal_simulation_with(&s, game).unwrap() else {
        panic!("the traction-optimal pursuer drives the slip plant")
    };
    let t = sim.run(&mut ()).capture_time().expect("captured");
    // B is no strict lower bound for the plant (its friction ellipse is stricter than the paper's
    // tyre, which gives up to 12.6 % more force at the limit), and the plant builds its lateral
    // force over the slip-angle dynamics B leaves out, which costs time: measured 4.025 s against
    // T*_B = 4.019 s on this grid (whose value is 16 % above the extrapolated 3.46 s; on the fine
    // 169² × 33 × 33 grid 3.701 s against 3.512 s, +5.4 %).
    assert!(t >= 0.9 * t_star && t <= 1.25 * t_star, "{t} against T*_B = {t_star}");
}
