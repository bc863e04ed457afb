//! A closed-loop 10-second Stage 3 run: the near-optimal pursuer on
//! μ = 0.3 against the optimal evader, the game solved once outside the timing.

use chauffeur::plan::solve_game;

use chauffeur::run::run_scenario;
use chauffeur::scenario::preset;
use chauffeur::sim::Integrator;
use criterion::{Criterion, criterion_group, criterion_main};

fn stage3(c: &mut Criterion) {
    let mut s = preset("near-optimal").unwrap();
    // Far enough that the run lasts the whole 10 s.
    s.start.evader = [0.0, -6.0];
    s.game.time_limit = 10.0;
    let value = solve_game(&s).unwrap();
    let mut g = c.benchmark_group("stage3");
    g.sample_size(20);
    for (name, plant_step, integrator) in [
        ("run_10s_default_steps", 1e-4, Integrator::Rk4),
        ("run_10s_plant_step_0.5ms", 5e-4, Integrator::Rk4),
        ("run_10s_etdrk4_1ms", 1e-3, Integrator::Etdrk4),
    ] {
        let mut s = s.clone();
        s.numerics.plant_step = plant_step;
        s.numerics.integrator = integrator;
        g.bench_function(name, |b| b.iter(|| run_scenario(&s, Some(value.clone()), &mut ()).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, stage3);
criterion_main!(benches);
