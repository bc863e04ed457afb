//! Times a 10-second Stage 3 run and its parts (for BENCHMARKS.md; not a benchmark harness).
//!
//! `cargo run --release -p chauffeur --example profile_stage3`

use chauffeur::frame::{Point, Pose};
use chauffeur::plan::solve_game;
use chauffeur::run::run_scenario;
use chauffeur::scenario::preset;
use std::time::Instant;

fn main() {
    // PRESET=traction-aware times the traction-aware pursuer the same way.
    let name = std::env::var("PRESET").unwrap_or_else(|_| "near-optimal".into());
    let mut s = preset(&name).unwrap();
    s.start.evader = [0.0, -6.0];
    s.game.time_limit = 10.0;
    s.numerics.plant_step = 1e-3;
    s.numerics.integrator = chauffeur::sim::Integrator::Etdrk4;
    s.solver.nodes = std::env::var("NODES").ok().and_then(|v| v.parse().ok()).unwrap_or(401);
    let value = solve_game(&s).unwrap();
    let t0 = Instant::now();
    let n: usize = std::env::var("RUNS").ok().and_then(|v| v.parse().ok()).unwrap_or(20);
    for _ in 0..n {
        run_scenario(&s, Some(value.clone()), &mut ()).unwrap();
    }
    println!("{name} 10 s run: {:.2} ms", t0.elapsed().as_secs_f64() * 1e3 / n as f64);
    // The run with every row kept, as `chauffeur run` and the Python package's `run` make it
    // (crates/chauffeur-py/bench/overhead.py times the same run from Python).
    let t0 = Instant::now();
    for _ in 0..n {
        chauffeur::run::record(s.clone(), Some(value.clone())).unwrap();
    }
    println!("{name} 10 s run with its rows (record): {:.2} ms", t0.elapsed().as_secs_f64() * 1e3 / n as f64);
    let g = chauffeur::plan::guidance(&s, value.clone());
    let t0 = Instant::now();
    let mut acc = 0.0;
    for k in 0..100_000 {
        let a =
            g.advise(&Pose { position: Point::new(0.0, 0.0), heading: 0.3 }, Point::new(-1.0 - 1e-5 * k as f64, 0.7));
        acc += a.play.turn;
    }
    println!("guidance advice: {:.0} ns ({acc})", t0.elapsed().as_secs_f64() * 1e9 / 1e5);
}
