//! The stepping simulation from outside the library: the same trajectory bit for bit as the
//! engine's own loop, resets that forget the run, and runs that share one solved game and one
//! guidance across threads.

use chauffeur::control::NearOptimalPursuer;
use chauffeur::control::feedback::IoController;
use chauffeur::frame::{Point, Pose};
use chauffeur::guidance::Guidance;
use chauffeur::plan::{ScenarioSimulation, guidance, settings, slip_plant, solve_game};
use chauffeur::recording::RunStats;
use chauffeur::run::{build_simulation, run_scenario};
use chauffeur::scenario::{Scenario, preset};
use chauffeur::sim::{Control, EvaderPolicy, Sample, SlipRecord, simulate};
use chauffeur::trajectory::TrajectoryRow;
use std::sync::Arc;

/// The near-optimal preset on a coarse game grid (the run, not the game, is under test).
fn scenario() -> Scenario {
    let mut s = preset("near-optimal").unwrap();
    s.solver.nodes = 101;
    s.game.time_limit = 12.0;
    s
}

/// A scripted evader: a heading that is a function of time alone (as a learning agent's would be
/// from the library's point of view).
fn scripted_heading(t: f64) -> f64 {
    -1.2 + 0.8 * (0.9 * t).sin()
}

struct Scripted;
impl EvaderPolicy for Scripted {
    fn heading(&mut self, t: f64, _evader: Point, _pursuer: &Pose) -> f64 {
        scripted_heading(t)
    }
}

#[test]
fn a_run_stepped_from_outside_with_a_scripted_evader_is_the_engines_run_bit_for_bit() {
    let s = scenario();
    let value = solve_game(&s).unwrap();
    // From outside: the library's players for the pursuer, the evader's heading given each step.
    let ScenarioSimulation::Slip(mut sim) = build_simulation(&s, Some(value.clone())).unwrap() else {
        panic!("the near-optimal pursuer drives the slip plant")
    };
    let mut stepped: Vec<Sample<SlipRecord>> = Vec::new();
    let mut last_rows = Vec::new();
    while sim.outcome().is_none() {
        let control = Control { pursuer: None, evader_heading: Some(scripted_heading(sim.time())) };
        sim.step_with(control, &mut stepped);
        last_rows.push(sim.last_sample().unwrap());
    }
    let stepped_result = *sim.outcome().unwrap();
    // The engine's loop with the same pursuer and a policy giving the same headings.
    let controller =
        IoController { model: s.controller_model(), gains: s.pursuer.gains, torque_limit: s.pursuer.torque_limit };
    let mut pursuer =
        NearOptimalPursuer::new(controller, s.pursuer.near_optimal, guidance(&s, value), s.game.pursuer_speed);
    let (plant, x0) = slip_plant(&s);
    let mut looped: Vec<Sample<SlipRecord>> = Vec::new();
    let evader = Point::new(s.start.evader[0], s.start.evader[1]);
    let looped_result =
        simulate(&plant, &mut pursuer, &mut Scripted, &settings(&s), x0.to_array(), evader, &mut looped);
    assert!(stepped.len() > 1000, "a real chase: {} samples", stepped.len());
    assert_eq!(stepped, looped, "trajectories differ");
    assert_eq!(stepped, last_rows, "last_sample gives each recorded row");
    assert_eq!(stepped_result, looped_result);
}

#[test]
fn an_outside_pursuer_input_is_applied_as_given_within_the_torque_bound() {
    let s = scenario();
    let ScenarioSimulation::Slip(mut sim) = build_simulation(&s, None).unwrap() else { panic!("slip plant") };
    let mut rows: Vec<Sample<SlipRecord>> = Vec::new();
    let demand = chauffeur::robot::Torques { tau1: 0.4, tau2: 5.0 };
    for _ in 0..50 {
        sim.step_with(Control { pursuer: Some(demand), evader_heading: None }, &mut rows);
    }
    let limit = s.pursuer.torque_limit;
    // The right wheel gets what was asked; the left is clipped to the actuators' bound.
    assert!(rows.iter().all(|r| r.body.tau1 == 0.4 && r.body.tau2 == limit));
    // An outside input carries no controller diagnostics.
    assert!(rows.iter().all(|r| r.segment.is_none() && r.diagnostics.is_empty()));
    assert!((sim.time() - 50.0 * s.numerics.control_period).abs() < 1e-12);
}

#[test]
fn reset_forgets_the_run_and_replays_it_exactly() {
    let s = scenario();
    let mut sim = build_simulation(&s, None).unwrap();
    let (mut first, mut second): (Vec<TrajectoryRow>, Vec<TrajectoryRow>) = (Vec::new(), Vec::new());
    let a = sim.run(&mut first);
    sim.reset();
    let b = sim.run(&mut second);
    assert!(a.captured);
    assert_eq!(a, b);
    assert_eq!(first, second);
}

#[test]
fn a_sweeps_figures_read_off_the_samples_are_those_read_off_the_rows() {
    // On the paper's surface (μ = 0.3: the lateral force near its peak, torques at their bound
    // on curves) and on the kinematic Stage 1, whose body has no forces or torques.
    for kind in ["near-optimal", "classical"] {
        let s = Scenario { pursuer: preset(kind).unwrap().pursuer, ..scenario() };
        let mut sim = build_simulation(&s, None).unwrap();
        let mut by_rows = RunStats::for_scenario(&s);
        let a = sim.run(&mut by_rows);
        sim.reset();
        let mut by_samples = RunStats::for_scenario(&s);
        let b = sim.run_stats(&mut by_samples);
        assert!(a.captured, "{kind}");
        assert_eq!(a, b, "{kind}");
        assert_eq!(by_rows, by_samples, "{kind}");
        if kind == "near-optimal" {
            assert!(by_rows.peak_traction_ratio > 0.9 && by_rows.saturation_time > 0.0, "{by_rows:?}");
        } else {
            assert_eq!((by_rows.peak_traction_ratio, by_rows.saturation_time), (0.0, 0.0));
        }
    }
}

fn assert_send_sync<T: Send + Sync>() {}
fn assert_send<T: Send>() {}

#[test]
fn eight_runs_share_one_solved_game_and_one_guidance_on_two_threads() {
    assert_send_sync::<Guidance>();
    assert_send::<ScenarioSimulation>();
    let base = scenario();
    let value = solve_game(&base).unwrap();
    let jobs: Vec<Scenario> = (0..8)
        .map(|k| {
            let mut s = base.clone();
            s.start.evader = [-1.5 + 0.4 * k as f64, -0.5 - 0.3 * k as f64];
            if k % 2 == 1 {
                s.pursuer.kind = chauffeur::scenario::PursuerKind::Feedback;
            }
            s
        })
        .collect();
    let run = |s: &Scenario, v: &Arc<_>| {
        let mut rows: Vec<TrajectoryRow> = Vec::new();
        (run_scenario(s, Some(Arc::clone(v)), &mut rows).unwrap(), rows)
    };
    let alone: Vec<_> = jobs.iter().map(|s| run(s, &value)).collect();
    let together: Vec<_> = std::thread::scope(|sc| {
        let halves: Vec<_> = jobs
            .chunks(4)
            .map(|chunk| {
                let v = &value;
                sc.spawn(move || chunk.iter().map(|s| run(s, v)).collect::<Vec<_>>())
            })
            .collect();
        halves.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(Arc::strong_count(&value), 1, "every run let go of the shared game");
    assert!(alone.iter().all(|(r, _)| r.captured));
    assert_eq!(alone, together);
}
