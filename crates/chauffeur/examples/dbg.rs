use chauffeur::frame::{Point, Pose};
use chauffeur::game::solver::{SolverSettings, ValueFunction};
use chauffeur::game::strategy::StrategySettings;
use chauffeur::game::{GameParams, reduced};
use chauffeur::guidance::{ClassicalPursuer, Guidance, OptimalEvasion};
use chauffeur::sim::{Sample, SimulationSettings, Unicycle, simulate};
use std::sync::Arc;
fn main() {
    let game = GameParams::default();
    let s = SolverSettings {
        nodes: 401,
        ..SolverSettings::default()
    };
    let v = Arc::new(ValueFunction::solve(&game, &s).unwrap());
    for eps in [0.002] {
        println!("eps {eps}");
        let g = Guidance::new(
            v.clone(),
            StrategySettings {
                boundary_layer: eps,
                ..StrategySettings::default()
            },
        );
        let u = Unicycle {
            speed: 2.0,
            min_radius: 2.0,
        };
        let set = SimulationSettings {
            control_period: 1e-3,
            plant_step: 1e-3,
            capture_radius: 0.5,
            time_limit: 30.0,
            evader_speed: 0.5,
        };
        let starts: Vec<[f64; 2]> = vec![
            [-1.0, 0.0],
            [-0.7, 0.0],
            [-2.0, 0.0],
            [-4.0, 0.0],
            [-6.0, 0.0],
            [-1.3, 5.0],
            [-1.3, 4.8],
            [-1.3, 5.2],
            [-1.5, -4.5],
            [0.0, 1.5],
            [0.0, -3.0],
            [2.0, 2.0],
            [3.0, 0.0],
            [5.0, -1.0],
            [-3.0, 3.0],
            [-0.5, 2.0],
            [1.0, -1.0],
            [-5.0, -5.0],
            [4.0, 4.0],
            [-2.5, -1.0],
            [0.3, 0.8],
            [-1.0, 0.3],
            [-1.0, -0.05],
        ];
        for z0 in starts {
            // pursuer at origin heading +x; evader at z0 (reduced = world).
            let mut rows: Vec<Sample> = Vec::new();
            let mut p = ClassicalPursuer(g.clone());
            let mut e = OptimalEvasion(g.clone());
            let r = simulate(
                &u,
                &mut p,
                &mut e,
                &set,
                [0.0, 0.0, 0.0],
                Point::new(z0[0], z0[1]),
                &mut rows,
            );
            let t0 = v.value(z0);
            let mut dev: f64 = 0.0;
            let mut maxz: f64 = 0.0;
            for row in rows.iter() {
                let z = reduced(
                    &Pose {
                        position: Point::new(row.px, row.py),
                        heading: row.phi,
                    },
                    Point::new(row.ex, row.ey),
                );
                maxz = maxz.max(z[0].abs()).max(z[1].abs());
                dev = dev.max((row.t + v.value(z) - t0).abs());
            }
            // switch count
            let mut sw = 0;
            for w in rows.windows(2) {
                if w[0].segment != w[1].segment {
                    sw += 1;
                }
            }
            if false {
                for w in rows.windows(2) {
                    if w[0].segment == w[1].segment {
                        continue;
                    }
                    let row = &w[1];
                    let z = reduced(
                        &Pose {
                            position: Point::new(row.px, row.py),
                            heading: row.phi,
                        },
                        Point::new(row.ex, row.ey),
                    );
                    println!(
                        "  t {:.2} z ({:.3},{:.3}) T {:.3} t+T {:.3} kappa {:.3} seg {:?}",
                        row.t,
                        z[0],
                        z[1],
                        v.value(z),
                        row.t + v.value(z),
                        row.curvature.unwrap(),
                        row.segment
                    );
                }
            }
            println!(
                "z0 {:?}: T0 {:.3} capture {:?} dev {:.3} maxz {:.2} segswitches {}",
                z0,
                t0,
                r.capture_time(),
                dev,
                maxz,
                sw
            );
        }
    }
}
