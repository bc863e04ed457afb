//! Value-function solver benchmarks: the paper's game on 201² and 401² nodes (±8 m), and the
//! game under the traction limit (variant A, coarse preset, μ = 0.3: the grid of `reproduce`).

use chauffeur::game::GameParams;
use chauffeur::game::solver::{SolverSettings, ValueFunction};
use criterion::{Criterion, criterion_group, criterion_main};

fn solve(c: &mut Criterion) {
    let game = GameParams::default();
    let mut g = c.benchmark_group("game_solve");
    g.sample_size(10);
    for nodes in [201, 401] {
        let s = SolverSettings { nodes, ..SolverSettings::default() };
        g.bench_function(format!("nodes_{nodes}"), |b| b.iter(|| ValueFunction::solve(&game, &s).unwrap()));
    }
    g.finish();
}

fn traction(c: &mut Criterion) {
    use chauffeur::game::traction::{TractionAccuracy, TractionSettings, TractionValue, Variant};
    let s = chauffeur::scenario::preset("near-optimal").expect("preset");
    let limits = s.traction_limits(Variant::InstantTurn);
    let settings = TractionSettings::preset(Variant::InstantTurn, TractionAccuracy::Coarse);
    let mut g = c.benchmark_group("traction_solve");
    g.sample_size(10);
    g.bench_function("instant_turn_coarse", |b| {
        b.iter(|| TractionValue::solve(Variant::InstantTurn, &limits, &settings).unwrap())
    });
    g.finish();
}

criterion_group!(benches, solve, traction);
criterion_main!(benches);
