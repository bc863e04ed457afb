//! Helpers shared by the whole-run tests of the slipping pursuers.

use chauffeur::game::solver::ValueFunction;
use chauffeur::plan::solve_game;
use chauffeur::run::run_scenario;
use chauffeur::scenario::{Scenario, preset};
use chauffeur::sim::RunSummary;
use chauffeur::trajectory::TrajectoryRow as Sample;
use std::sync::{Arc, OnceLock};

/// The paper's game (401²), solved once per test binary.
pub fn game() -> Arc<ValueFunction> {
    static V: OnceLock<Arc<ValueFunction>> = OnceLock::new();
    V.get_or_init(|| solve_game(&preset("classical").unwrap()).unwrap()).clone()
}

/// Runs a scenario with the shared game, keeping every row.
pub fn run(s: &Scenario) -> (RunSummary, Vec<Sample>) {
    let mut rows = Vec::new();
    let r = run_scenario(s, Some(game()), &mut rows).unwrap();
    (r, rows)
}

/// Runs a preset with the evader ahead-right of the pursuer and with its mirror image (off the
/// dispersal line, where the right-turn convention would break the symmetry), asserts that the
/// runs mirror each other about the y axis, and returns the rows of both.
pub fn mirrored_runs(name: &str) -> (Vec<Sample>, Vec<Sample>) {
    let mut a = preset(name).unwrap();
    a.start.evader = [1.5, 3.0];
    let mut b = a.clone();
    b.start.evader = [-1.5, 3.0];
    let (ra, rows_a) = run(&a);
    let (rb, rows_b) = run(&b);
    assert!((ra.capture_time.unwrap() - rb.capture_time.unwrap()).abs() < 1e-6);
    for (p, q) in rows_a.iter().zip(&rows_b) {
        // x flips, y stays, the wheels swap, the lateral force (and its estimate) flips.
        assert!((p.px + q.px).abs() < 1e-6 && (p.py - q.py).abs() < 1e-6, "t = {}", p.t);
        assert!((p.tau1.unwrap() - q.tau2.unwrap()).abs() < 1e-6);
        assert!((p.f3.unwrap() + q.f3.unwrap()).abs() < 1e-4);
        if let (Some(x), Some(y)) = (p.f3_hat, q.f3_hat) {
            assert!((x + y).abs() < 1e-4);
        }
    }
    (rows_a, rows_b)
}
