//! Times saving and reading the paper's solved game as `.npz` (for BENCHMARKS.md).
//!
//! `cargo run --release -p chauffeur --example save_game`

use chauffeur::game::GameParams;
use chauffeur::game::solver::{SolverSettings, ValueFunction};
use std::time::Instant;

fn main() {
    let t0 = Instant::now();
    let v = ValueFunction::solve(&GameParams::default(), &SolverSettings::default()).unwrap();
    let solve = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let bytes = v.to_npz().unwrap();
    let save = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let back = ValueFunction::from_npz(&bytes).unwrap();
    let read = t0.elapsed().as_secs_f64();
    assert_eq!(back.capture_time.len(), v.capture_time.len());
    println!(
        "401² game: solve {solve:.2} s, to_npz {save:.2} s ({:.1} MB, {} snapshots), from_npz {read:.2} s",
        bytes.len() as f64 / 1e6,
        v.snapshots.len()
    );
}
