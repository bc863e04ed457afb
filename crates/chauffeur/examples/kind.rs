use chauffeur::game::GameParams;
use chauffeur::game::kind::critical_capture_ratio;
use chauffeur::game::solver::{SolverSettings, ValueFunction};
use std::time::Instant;
fn main() {
    for gamma in [0.2, 0.4, 0.6, 0.8] {
        let crit = critical_capture_ratio(gamma);
        for d in [-0.1, -0.05, 0.05, 0.1] {
            let lr = crit + d;
            if lr <= 0.02 {
                continue;
            }
            let game = GameParams {
                pursuer_speed: 1.0,
                evader_speed: gamma,
                capture_radius: lr,
                turn_radius: 1.0,
            };
            let s = SolverSettings {
                nodes: 201,
                extent: 5.0,
                t_max: 60.0,
                snapshot_interval: 0.5,
                ..SolverSettings::default()
            };
            let t0 = Instant::now();
            let v = ValueFunction::solve(&game, &s).unwrap();
            let full = v.full_grid();
            let unreached = full
                .iter()
                .filter(|(x, y, t)| x.hypot(*y) < 1.0 && !t.is_finite())
                .count();
            let tmax = full
                .iter()
                .filter(|(x, y, t)| x.hypot(*y) < 1.0 && t.is_finite())
                .map(|p| p.2)
                .fold(0.0, f64::max);
            print!("tmax_inner {tmax:.1} ");
            println!(
                "gamma {gamma} crit {crit:.4} l/R {lr:.4}: unreached {unreached} final_time {:.1} steps {} {:.2}s",
                v.final_time,
                v.steps,
                t0.elapsed().as_secs_f64()
            );
        }
    }
}
