//! Solves the classical game for the paper's parameters on a few grids and prints `T` at the
//! paper's start (evader 1 m behind the pursuer), with timings.
//!
//! `cargo run --release -p chauffeur --example value_at_start`

use chauffeur::game::GameParams;
use chauffeur::game::solver::{SolverSettings, ValueFunction};
use std::time::Instant;

fn main() {
    let game = GameParams::default();
    for nodes in [101, 201, 401] {
        let s = SolverSettings { nodes, ..SolverSettings::default() };
        let t0 = Instant::now();
        let v = ValueFunction::solve(&game, &s).expect("valid settings");
        let el = t0.elapsed().as_secs_f64();
        let tmax = v.capture_time.iter().cloned().filter(|t| t.is_finite()).fold(0.0, f64::max);
        println!(
            "nodes {nodes}: T(-1,0) = {:.4} s, T(3,0) = {:.4} (exact {:.4}), steps {}, max T {:.2}, all captured {}, {:.2} s",
            v.value([-1.0, 0.0]),
            v.value([3.0, 0.0]),
            2.5 / 1.5,
            v.steps,
            tmax,
            v.all_captured(),
            el
        );
    }
}
