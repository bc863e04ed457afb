//! The default steps are converged: halving both the control period and the plant step changes
//! each stage's capture time by less than 1 ms, and the plant step alone
//! is converged far below that on every surface of the Stage 3 study.

use chauffeur::game::solver::ValueFunction;
use chauffeur::plan::solve_game;
use chauffeur::run::run_scenario;
use chauffeur::scenario::{Scenario, preset};
use chauffeur::sim::Integrator;
use std::sync::Arc;

/// The classical game of the presets, solved once per test.
fn game() -> Arc<ValueFunction> {
    solve_game(&preset("classical").unwrap()).unwrap()
}

/// The capture time of preset `name` changed by `edit`, s.
fn capture(value: &Arc<ValueFunction>, name: &str, edit: impl FnOnce(&mut Scenario)) -> f64 {
    let mut s = preset(name).unwrap();
    edit(&mut s);
    run_scenario(&s, Some(value.clone()), &mut ()).unwrap().capture_time.expect("captured")
}

#[test]
fn halving_both_steps_moves_every_capture_time_by_less_than_a_millisecond() {
    let value = game();
    for name in ["classical", "feedback", "near-optimal"] {
        let t = |factor: f64| {
            capture(&value, name, |s| {
                s.numerics.control_period *= factor;
                s.numerics.plant_step *= factor;
            })
        };
        let (full, half) = (t(1.0), t(0.5));
        // Measured: 0.8 ms (classical), 0.4 ms (feedback), 0.84 ms (near-optimal, whose sliding
        // modes are realised smoothly for this reason: with a 0.2-wide boundary layer on the
        // periodic switching function it moved by 1.7 ms, with other gains by up to 16 ms).
        assert!((full - half).abs() < 1e-3, "{name}: {full} s vs {half} s with both steps halved");
    }
}

#[test]
fn the_exponential_integrator_is_converged_at_one_step_per_control_period() {
    // The fast setting's criterion (its runs must not move with the step): ETDRK4 with plant step = control period = 1 ms,
    // against a run with both steps 4× smaller. Measured: 0.56 ms (near-optimal), 0.45 ms
    // (feedback).
    let value = game();
    for name in ["feedback", "near-optimal"] {
        let t = |step: f64| {
            capture(&value, name, |s| {
                s.numerics.integrator = Integrator::Etdrk4;
                s.numerics.control_period = step;
                s.numerics.plant_step = step;
            })
        };
        let (coarse, fine) = (t(1e-3), t(2.5e-4));
        assert!((coarse - fine).abs() < 1e-3, "{name}: {coarse} s vs {fine} s with 4× smaller steps");
    }
}

#[test]
fn the_plant_step_is_converged_on_every_surface() {
    // The control period is part of the controller (a 1 kHz digital law); the plant step is the
    // numerical one. Halving it at the default 1 ms control period moved no capture time by more
    // than 5 µs (RK4 at h·λ ≈ 0.2 on μ = 0.3, 0.6 on μ = 1). Held to 50 µs, a twentieth of the
    // 1 ms criterion.
    let value = game();
    for name in ["feedback", "near-optimal"] {
        for mu in [0.2, 0.3, 0.5, 0.7, 1.0] {
            let t = |factor: f64| {
                capture(&value, name, |s| {
                    s.surface.mu = mu;
                    s.numerics.plant_step *= factor;
                })
            };
            let (full, half) = (t(1.0), t(0.5));
            assert!((full - half).abs() < 5e-5, "{name}, μ = {mu}: {full} s vs {half} s with the plant step halved");
        }
    }
}

#[test]
fn the_exponential_integrator_stays_accurate_on_high_friction() {
    // The explicit remainder of ETDRK4 stiffens with μ; its substeps follow an accuracy budget
    // (`h·λe ≤ 0.35`). Stage 2 at "1 ms" against RK4 at 0.1 ms, measured: 0.16, 0.72, 1.15 ms on
    // μ = 0.5, 0.7, 1 (with one step per millisecond everywhere: 1.5, 6.4, 24.9 ms).
    let value = game();
    for mu in [0.5, 0.7, 1.0] {
        let t = |integrator: Integrator, plant_step: f64| {
            capture(&value, "feedback", |s| {
                s.surface.mu = mu;
                s.numerics.integrator = integrator;
                s.numerics.plant_step = plant_step;
            })
        };
        let (fast, reference) = (t(Integrator::Etdrk4, 1e-3), t(Integrator::Rk4, 1e-4));
        assert!((fast - reference).abs() < 2e-3, "μ = {mu}: ETDRK4 {fast} s, RK4 {reference} s");
    }
}
