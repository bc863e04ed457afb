//! Faster numerics must not move results: every capture time of a small study —
//! Stages 2 and 3 from 12 seeded evader starts on μ = 0.3 and 0.7, with the study integrator —
//! stays within 0.1 ms of the times recorded in `data/regression_capture_times.csv`
//! (see `data/regression_study.toml` for how they were made). 0.1 ms is a tenth of a control
//! period, and far under the integrator's own error against 4× smaller steps (0.3–6.5 ms).

use chauffeur::scenario::{parse_toml, preset};
use chauffeur::study::{Games, Study, run_job};

#[test]
fn every_capture_time_of_the_regression_study_is_within_0_1_ms_of_the_recorded_one() {
    let study: Study = parse_toml(include_str!("data/regression_study.toml")).unwrap();
    let jobs = study.expand(&preset(&study.base).unwrap()).unwrap();
    let mut games = Games::default();
    games.solve_missing(&jobs).unwrap();
    let recorded: Vec<Vec<String>> = include_str!("data/regression_capture_times.csv")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(recorded.len(), jobs.len());
    let mut worst = 0.0_f64;
    for (job, row) in jobs.iter().zip(&recorded) {
        assert_eq!(job.index.to_string(), row[0]);
        // The same run: kind, surface and start as recorded.
        let s = &job.scenario;
        assert_eq!(s.surface.mu, row[2].parse::<f64>().unwrap());
        assert_eq!(s.start.evader, [row[3].parse::<f64>().unwrap(), row[4].parse::<f64>().unwrap()]);
        let want: f64 = row[5].parse().unwrap();
        let got = run_job(job, &games).capture_time.expect("captured");
        worst = worst.max((got - want).abs());
        assert!((got - want).abs() <= 1e-4, "run {} ({}, μ = {}): {got} s against {want} s", job.index, row[1], row[2]);
    }
    eprintln!("largest change {worst:e} s over {} runs", jobs.len());
}
