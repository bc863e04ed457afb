//! What a user of `sweep` gets: Stage 3 runs from 60 seeded evader starts within ±4 m
//! on μ = 0.3 and on μ = 0.7, with the study integrator (ETDRK4, 1 ms) and a 101² game solved
//! outside the timing, run one after another on one thread through [`run_job`] — the sweep's
//! own per-run path, with its statistics recorder. Curves are included: most starts need a turn.
//!
//! Criterion times the whole set; the simulated play it covers is printed once, so that the
//! figure in BENCHMARKS.md is wall time per 10 s of play.

use chauffeur::run::run_scenario;
use chauffeur::scenario::{parse_toml, preset};
use chauffeur::study::{Games, Job, Study, run_job};
use criterion::{Criterion, criterion_group, criterion_main};

/// The starts of the benchmark's study on one surface.
fn jobs(mu: f64) -> (Vec<Job>, Games) {
    let text = format!(
        r#"
base = "near-optimal"
[[vary]]
key = "numerics.integrator"
values = ["etdrk4"]
[[vary]]
key = "numerics.plant_step"
values = [0.001]
[[vary]]
key = "solver.nodes"
values = [101]
[[vary]]
key = "surface.mu"
values = [{mu}]
[[vary]]
key = "start.evader"
random = {{ low = [-4.0, -4.0], high = [4.0, 4.0], count = 60, seed = 16 }}
"#
    );
    let study: Study = parse_toml(&text).unwrap();
    let jobs = study.expand(&preset("near-optimal").unwrap()).unwrap();
    let mut games = Games::default();
    games.solve_missing(&jobs).unwrap();
    (jobs, games)
}

fn study(c: &mut Criterion) {
    let mut g = c.benchmark_group("study");
    g.sample_size(10);
    for mu in [0.3, 0.7] {
        let (jobs, games) = jobs(mu);
        // The play covered: each run until its capture (or its time limit).
        let play: f64 =
            jobs.iter().map(|j| run_job(j, &games).capture_time.unwrap_or(j.scenario.game.time_limit)).sum();
        eprintln!("study/stage3_60_starts_mu_{mu}: {play:.3} s of play per iteration");
        g.bench_function(format!("stage3_60_starts_mu_{mu}"), |b| {
            b.iter(|| jobs.iter().map(|j| run_job(j, &games).capture_time.unwrap_or(0.0)).sum::<f64>())
        });
        // The same runs through `run_scenario` with a discarding recorder: what the sweep's own
        // path (statistics, results) costs beyond the physics.
        g.bench_function(format!("stage3_60_starts_mu_{mu}_bare_runs"), |b| {
            b.iter(|| {
                jobs.iter()
                    .map(|j| {
                        let r = run_scenario(&j.scenario, games.get(&j.scenario), &mut ()).unwrap();
                        r.capture_time.unwrap_or(0.0)
                    })
                    .sum::<f64>()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, study);
criterion_main!(benches);
