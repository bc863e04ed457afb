//! Plant benchmarks: one derivative evaluation, the lateral curve's table a plant builds for the
//! exponential integrator, and a 10-second open-loop run at the default steps.

use chauffeur::control::{OpenLoop, TorqueTable};
use chauffeur::evader::FixedHeading;
use chauffeur::frame::Point;
use chauffeur::robot::{RobotState, SlipRobot, Torques};
use chauffeur::sim::{SimulationSettings, SlipPlant, Vehicle, simulate};
use criterion::{Criterion, black_box, criterion_group, criterion_main};

fn derivative(c: &mut Criterion) {
    let p = SlipPlant::new(SlipRobot::default(), 1.24);
    let s = RobotState { vx: 1.9, vy: 0.3, phi: 0.4, phidot: 1.1, omega1: 22.0, omega2: 19.0, ..Default::default() }
        .to_array();
    let tau = Torques { tau1: 1.0, tau2: 0.4 };
    c.bench_function("plant_derivative", |b| b.iter(|| p.derivative(black_box(&s), black_box(&tau))));
}

fn shape_table(c: &mut Criterion) {
    let curve = chauffeur::tire::MagicFormula::LATERAL;
    c.bench_function("shape_table_new", |b| b.iter(|| chauffeur::tire::ShapeTable::new(black_box(&curve))));
}

fn open_loop_run(c: &mut Criterion) {
    let p = SlipPlant::new(SlipRobot::default(), 1.24);
    let table = TorqueTable {
        t: vec![0.0, 2.0, 2.0, 2.9, 2.9, 10.0],
        tau1: vec![0.8, 0.8, 1.24, 1.24, 0.3, 0.3],
        tau2: vec![0.8, 0.8, 0.0, 0.0, 0.3, 0.3],
    };
    let settings = SimulationSettings {
        control_period: 1e-3,
        plant_step: 1e-4,
        capture_radius: 0.5,
        time_limit: 10.0,
        evader_speed: 0.0,
        integrator: Default::default(),
    };
    let mut g = c.benchmark_group("open_loop");
    g.sample_size(20);
    g.bench_function("run_10s_default_steps", |b| {
        b.iter(|| {
            let mut pursuer = OpenLoop { table: table.clone() };
            let x0 = RobotState::default().to_array();
            simulate(&p, &mut pursuer, &mut FixedHeading(0.0), &settings, x0, Point::new(1e3, 1e3), &mut ())
        })
    });
    g.finish();
}

criterion_group!(benches, derivative, shape_table, open_loop_run);
criterion_main!(benches);
