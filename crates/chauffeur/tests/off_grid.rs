//! Guidance beyond the solved grid: the far field's play captures where
//! capture is possible, and no game value is reported for a start outside the grid.

use chauffeur::plan::{game_value_at_start, solve_game};

use chauffeur::run::record;
use chauffeur::scenario::{EvaderPolicyKind, PursuerKind, preset};

#[test]
fn a_start_beyond_the_grid_is_captured_and_reports_no_game_value() {
    for kind in [PursuerKind::Classical, PursuerKind::NearOptimal] {
        let mut s = preset("near-optimal").unwrap();
        s.pursuer.kind = kind;
        s.evader.policy = EvaderPolicyKind::Optimal;
        s.solver.nodes = 201;
        // The evader 11 m straight behind the pursuer: beyond the ±8 m grid.
        s.start.evader = [0.0, -10.0];
        let value = solve_game(&s).unwrap();
        assert_eq!(game_value_at_start(&s, &value), None);
        let run = record(s.clone(), Some(value.clone())).unwrap();
        assert!(run.summary.captured, "{kind:?}: {:?}", run.summary);
        assert_eq!(run.details.game_value_at_start, None);
        // It cannot beat turning around (π·R/w1 at least) and closing the 10.5 m gap at
        // w1 − w2; it takes no longer than that plus the detour of the turn (a circle of R).
        let g = &s.game;
        let lower = std::f64::consts::PI * g.turn_radius / g.pursuer_speed;
        let t = run.summary.capture_time.unwrap();
        assert!(t > lower, "{kind:?}: {t}");
        let gap = 11.0 - g.capture_radius + 2.0 * g.turn_radius;
        let upper = lower + gap / (g.pursuer_speed - s.evader.speed) + 2.0;
        assert!(t < upper, "{kind:?}: {t} ≥ {upper}");
        // On the grid the value is reported, as before.
        let mut on = s.clone();
        on.start.evader = [0.0, -5.0];
        assert!(game_value_at_start(&on, &value).is_some());
    }
}

#[test]
fn a_fast_start_that_carries_the_pursuer_off_the_grid_still_captures() {
    // From 5 m/s (2.5 × the game's speed) Stage 3 overshoots; beyond the grid the far-field
    // play brings it back.
    let mut s = preset("near-optimal").unwrap();
    s.start.speed = 5.0;
    s.solver.nodes = 201;
    let run = record(s, None).unwrap();
    assert!(run.summary.captured, "{:?}", run.summary);
}
