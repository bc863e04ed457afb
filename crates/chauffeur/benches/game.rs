//! Value-function solver benchmarks: the paper's game on 201² and 401² nodes (±8 m).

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

criterion_group!(benches, solve);
criterion_main!(benches);
