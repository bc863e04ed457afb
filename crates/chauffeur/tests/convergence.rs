//! The default steps are converged: halving both the control period and the plant step changes
//! each stage's capture time by less than 1 ms (issue 2, "Integration").

use chauffeur::run::{run_scenario, solve_game};
use chauffeur::scenario::preset;

#[test]
fn halving_both_steps_moves_every_capture_time_by_less_than_a_millisecond() {
    let value = solve_game(&preset("classical").unwrap()).unwrap();
    for name in ["classical", "feedback", "near-optimal"] {
        let t = |factor: f64| {
            let mut s = preset(name).unwrap();
            s.numerics.control_period *= factor;
            s.numerics.plant_step *= factor;
            run_scenario(&s, Some(value.clone()), &mut ()).unwrap().capture_time.unwrap()
        };
        let (full, half) = (t(1.0), t(0.5));
        // Measured: 0.8 ms (classical), 0.3 ms (feedback), 0.1 ms (near-optimal).
        assert!((full - half).abs() < 1e-3, "{name}: {full} s vs {half} s with both steps halved");
    }
}
