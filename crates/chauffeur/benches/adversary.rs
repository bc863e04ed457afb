//! What a user of `chauffeur challenge` waits for: one evaluation of the adversary (a closed-loop
//! run from the paper's start on μ = 0.3 against a heading schedule, with the search's numerics:
//! ETDRK4 at the 1-ms control period) for Stage 3 and for the traction-optimal pursuer, and one
//! CMA-ES generation's own work (ask and tell, 24 knots, population 13) without the runs. The
//! games are solved outside the timing. A whole search is `budget` evaluations spread over the
//! cores plus the re-plays (BENCHMARKS.md gives its wall time from the program).

use chauffeur::adversary::cmaes::Cmaes;
use chauffeur::adversary::{Arena, CandidateGames, Evader, Fidelity, ScenarioArena};
use chauffeur::evader::HeadingSchedule;
use chauffeur::plan::GameSet;
use chauffeur::scenario::preset;
use criterion::{Criterion, criterion_group, criterion_main};

fn adversary(c: &mut Criterion) {
    let mut g = c.benchmark_group("adversary");
    g.sample_size(10);
    // A schedule that turns across the line of sight and back, as the search's do.
    let schedule = HeadingSchedule { step: 0.4, headings: (0..24).map(|k| 0.6 * (k as f64 * 0.5).sin()).collect() };
    for name in ["near-optimal", "traction-optimal"] {
        let s = preset(name).unwrap().with_surface_mu(0.3);
        let arena = ScenarioArena::new(&s, GameSet::default(), CandidateGames::NONE).unwrap();
        let evader = Evader::Schedule(schedule.clone());
        let t = arena.play(&evader, Fidelity::Search, false).capture_time;
        eprintln!("adversary/{name}_one_evaluation: captured at {t:?} s");
        g.bench_function(format!("{name}_one_evaluation"), |b| {
            b.iter(|| arena.play(&evader, Fidelity::Search, false).capture_time)
        });
    }
    g.bench_function("cmaes_generation_24_knots", |b| {
        let mut es = Cmaes::new(vec![0.0; 24], 0.5, 1);
        b.iter(|| {
            let xs = es.ask();
            let f: Vec<f64> = xs.iter().map(|x| x.iter().map(|v| v * v).sum()).collect();
            es.tell(&f);
        })
    });
    g.finish();
}

criterion_group!(benches, adversary);
criterion_main!(benches);
