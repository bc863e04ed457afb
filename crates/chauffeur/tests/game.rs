//! The classical Homicidal Chauffeur game: value function, strategies, game of kind.

use chauffeur::control::classical::{PlayOut, play_out};
use chauffeur::game::GameParams;
use chauffeur::game::kind::{capture_guaranteed, critical_capture_ratio};
use chauffeur::game::richardson::richardson;
use chauffeur::game::solver::{SolverSettings, ValueFunction};
use chauffeur::game::strategy::StrategySettings;
use chauffeur::guidance::Guidance;
use chauffeur::run::run_scenario;
use chauffeur::scenario::preset;
use std::sync::{Arc, OnceLock};

/// The paper's game on the standard 401² grid, solved once for the whole test binary.
fn paper() -> &'static Arc<ValueFunction> {
    static V: OnceLock<Arc<ValueFunction>> = OnceLock::new();
    V.get_or_init(|| Arc::new(ValueFunction::solve(&GameParams::default(), &SolverSettings::default()).unwrap()))
}

fn solve(nodes: usize) -> ValueFunction {
    ValueFunction::solve(&GameParams::default(), &SolverSettings { nodes, ..SolverSettings::default() }).unwrap()
}

/// `T` at the paper's start (evader 1 m behind) on 101², 201², 401² grids.
fn start_values() -> [f64; 3] {
    [solve(101).value([-1.0, 0.0]), solve(201).value([-1.0, 0.0]), paper().value([-1.0, 0.0])]
}

#[test]
fn value_is_zero_in_the_capture_disc_and_positive_outside() {
    let v = paper();
    let l = v.game.capture_radius;
    for (x, y, t) in v.full_grid() {
        if x.hypot(y) <= l {
            assert_eq!(t, 0.0);
        } else {
            assert!(t > 0.0 && t.is_finite(), "({x}, {y}): {t}");
        }
    }
}

#[test]
fn straight_ahead_the_capture_time_is_distance_over_closing_speed() {
    let (fine, coarse) = (paper(), solve(201));
    // Up to 3 m from the ±8 m grid's edge: nearer, values clamped at the edge reach in
    // (ARCHITECTURE.md, "Numerics").
    for k in 0..=8 {
        let x = 1.0 + 0.5 * k as f64;
        let exact = (x - 0.5) / (2.0 - 0.5);
        let (e_fine, e_coarse) = ((fine.value([x, 0.0]) - exact).abs(), (coarse.value([x, 0.0]) - exact).abs());
        // On the universal line the straight control transports φ exactly; what remains is the
        // interpolation of the arrival time and of the neighbouring feet, measured at 0.2 ms on
        // 401²: allow 1 ms, and require convergence where the coarse error is resolvable.
        assert!(e_fine < 1e-3, "x = {x}: error {e_fine} s of {exact}");
        if e_coarse > 1e-3 {
            assert!(e_fine < 0.7 * e_coarse, "x = {x}: no convergence ({e_coarse} → {e_fine})");
        }
    }
}

#[test]
fn grid_refinement_converges_at_the_paper_start() {
    let t = start_values();
    // Successive differences shrink (convergence) by more than 2^0.5 (order > 0.5).
    let (d1, d2) = (t[0] - t[1], t[1] - t[2]);
    assert!(d1 > 0.0 && d2 > 0.0 && d1 / d2 > 2f64.sqrt(), "{t:?}");
    let r = richardson(t, [0.16, 0.08, 0.04]);
    // The target: the 401² grid within 1 % of the converged value.
    assert!(r.error / r.extrapolated < 0.01, "{r:?}");
    // And the paper's 8.7 s is within the extrapolated value's error bars plus the paper's rounding.
    assert!((r.extrapolated - 8.7).abs() < r.error + 0.05, "{r:?}");
}

#[test]
fn capture_is_guaranteed_for_the_paper_parameters_with_a_barrier() {
    let v = paper();
    assert!(v.all_captured());
    assert!(capture_guaranteed(0.25, 0.25));
    // The barrier: T jumps across a curve from the capture circle to a free end near (−1.3, ±5.0).
    // Largest jump of T over 0.1 m along the line x = const, y > l, and where it is.
    let max_jump = |x: f64| {
        (0..200)
            .map(|k| 0.6 + 0.03 * k as f64)
            .map(|y| (y, (v.value([x, y - 0.05]) - v.value([x, y + 0.05])).abs()))
            .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a })
    };
    let (y_end, j_end) = max_jump(-1.3);
    assert!((4.6..5.3).contains(&y_end) && j_end > 0.5, "near the free end: jump {j_end} at y = {y_end}");
    assert!(max_jump(-2.0).1 < 0.5, "beyond the free end T is continuous: {:?}", max_jump(-2.0));
    assert!(max_jump(2.0).1 > 5.0, "several seconds near the circle: {:?}", max_jump(2.0));
}

#[test]
fn game_of_kind_matches_isaacs_condition() {
    // Capture from every start iff l/R > √(1 − γ²) + γ·asin γ − 1. The escape region, when there is
    // one, lies next to the capture circle: check the disc |z| < R on a ±5R grid of 201² nodes
    // (Δx = R/20), at a margin of 0.1 in l/R from the boundary, which that grid resolves
    // (closer in, the front creeps across the smeared barrier in very long times).
    let mut checked = 0;
    for gamma in [0.2, 0.4, 0.5, 0.6, 0.7, 0.8] {
        let crit = critical_capture_ratio(gamma);
        for lr in [crit - 0.1, crit + 0.1] {
            if lr < 0.02 {
                continue;
            }
            let game = GameParams { pursuer_speed: 1.0, evader_speed: gamma, capture_radius: lr, turn_radius: 1.0 };
            let s = SolverSettings {
                nodes: 201,
                extent: 5.0,
                t_max: 60.0,
                snapshot_interval: 0.5,
                ..SolverSettings::default()
            };
            let v = ValueFunction::solve(&game, &s).unwrap();
            let inner_escape = v.full_grid().iter().any(|(x, y, t)| x.hypot(*y) < 1.0 && !t.is_finite());
            assert_eq!(!inner_escape, capture_guaranteed(gamma, lr), "γ = {gamma}, l/R = {lr:.4} (critical {crit:.4})");
            checked += 1;
        }
    }
    assert!(checked >= 10);
}

/// Starts spread over the plane: behind, beside, ahead, near the barrier and its free end.
const STARTS: [[f64; 2]; 22] = [
    [-1.0, 0.0],
    [-0.7, 0.0],
    [-2.0, 0.0],
    [-4.0, 0.0],
    [-1.0, 0.3],
    [-2.5, -1.0],
    [0.0, 1.5],
    [0.0, -3.0],
    [0.3, 0.8],
    [1.0, -1.0],
    [2.0, 2.0],
    [3.0, 0.0],
    [5.0, -1.0],
    [4.0, 4.0],
    [-3.0, 3.0],
    [-0.5, 2.0],
    [-1.5, -4.5],
    [-1.3, 4.8],
    [-1.3, 5.2],
    [-4.0, -3.0],
    [6.0, -3.0],
    [1.5, 6.0],
];

fn play(z0: [f64; 2]) -> PlayOut {
    play_out(&Guidance::new(paper().clone(), StrategySettings::default()), z0, 1e-3, 30.0)
}

#[test]
fn optimal_play_captures_from_everywhere_with_t_plus_value_constant() {
    let v = paper();
    for z0 in STARTS {
        let p = play(z0);
        let t0 = v.value(z0);
        let tc = p.capture_time.unwrap_or_else(|| panic!("no capture from {z0:?}"));
        // Along optimal play dT/dt = −1: t + T(z(t)) stays at T(z0). Tolerance: the grid error of
        // T (Richardson: 0.03 s at the start) on smooth paths; paths that run along the barrier
        // (from behind-beside starts) sit within a cell of a jump of seconds, where interpolated
        // T and the players' gradients are smeared: 2 % of T(z0) covers both.
        let tol = 0.02 * t0 + 0.01;
        let dev = p.t.iter().zip(&p.reduced).map(|(t, z)| (t + v.value(*z) - t0).abs()).fold(0.0, f64::max);
        assert!(dev < tol, "{z0:?}: max |t + T − T0| = {dev:.3} s (T0 = {t0:.3})");
        assert!((tc - t0).abs() < tol, "{z0:?}: captured at {tc:.3}, T0 = {t0:.3}");
        // The relative state stays on the grid (the extent holds the whole optimal play).
        assert!(p.reduced.iter().all(|z| v.grid.contains(*z)), "{z0:?} left the grid");
    }
}

#[test]
fn mirrored_starts_give_mirrored_play() {
    // Paths that never enter the dispersal band behind the pursuer (where both turns are equal and
    // the right turn is chosen by convention) must be exact mirror images.
    let band = 2.0 * paper().grid.dx;
    let in_band = |p: &PlayOut| p.reduced.iter().any(|z| z[0] < -0.5 && z[1].abs() <= band);
    let mut checked = 0;
    for z0 in STARTS.iter().filter(|z| z[1] != 0.0) {
        let (a, b) = (play(*z0), play([z0[0], -z0[1]]));
        if in_band(&a) || in_band(&b) {
            continue;
        }
        checked += 1;
        let (ta, tb) = (a.capture_time.unwrap(), b.capture_time.unwrap());
        assert!((ta - tb).abs() < 1e-9, "{z0:?}: {ta} vs {tb}");
        for (za, zb) in a.reduced.iter().zip(&b.reduced) {
            assert!((za[0] - zb[0]).abs() < 1e-6 && (za[1] + zb[1]).abs() < 1e-6);
        }
    }
    assert!(checked >= 5, "only {checked} mirror pairs away from the dispersal band");
}

#[test]
fn evader_exactly_behind_the_pursuer_runs_straight_then_turns_right() {
    let p = play([-1.0, 0.0]);
    // The straight run: the relative state slides back along the axis, y ≡ 0, no chattering.
    let turn = p.reduced.iter().position(|z| z[1].abs() > 1e-9).unwrap();
    let t_turn = p.t[turn];
    assert!(p.reduced[..turn].iter().all(|z| z[1] == 0.0));
    // Turns once the evader is ≈ 3 m behind (the dispersal point of the value function)…
    assert!((1.2..1.5).contains(&t_turn), "turn at {t_turn}");
    // …to the right (clockwise): the pursuer's frame rotates clockwise, so the evader behind swings
    // to the pursuer's right, y < 0.
    assert!(p.reduced[turn + 100][1] < 0.0);
}

#[test]
fn stage_1_capture_time_equals_the_game_value_within_one_percent() {
    let s = preset("classical").unwrap();
    let mut rows = Vec::new();
    let r = run_scenario(&s, Some(paper().clone()), &mut rows).unwrap();
    let t0 = paper().value([-1.0, 0.0]);
    let tc = r.capture_time.unwrap();
    assert!((tc - t0).abs() < 0.01 * t0, "captured at {tc}, T(start) = {t0}");
    // Fig. 1's structure: straight away (evader follows), one right turn, straight to capture.
    let segs: Vec<_> = rows.windows(2).filter(|w| w[0].segment != w[1].segment).map(|w| w[1].segment).collect();
    assert_eq!(segs.len(), 2, "straight → curve → straight, got {segs:?}");
}

#[test]
fn the_optimal_evaders_direction_is_its_heading_on_and_off_the_grid() {
    // The engine moves the evader along `heading_sin_cos`; it must be the heading's own
    // direction (to round-off: one is turned from the play's unit vector, the other through the
    // angle), for evaders ahead, behind, on the axis, at the pursuer and beyond the grid.
    use chauffeur::frame::{Point, Pose};
    use chauffeur::sim::EvaderPolicy;
    let mut evader = chauffeur::guidance::OptimalEvasion(Guidance::new(paper().clone(), StrategySettings::default()));
    let mut checked = 0;
    for (k, heading) in [0.0, 1.1, -2.9, 40.0].into_iter().enumerate() {
        let pursuer = Pose { position: Point::new(0.3 * k as f64, -0.7), heading };
        for (x, y) in [(3.0, 0.4), (-2.5, 1.0), (-3.0, 0.0), (1.0, 0.0), (0.0, 0.0), (30.0, -20.0), (-0.2, -6.5)] {
            let e = Point::new(pursuer.position.x + x, pursuer.position.y + y);
            let (s, c) = evader.heading_sin_cos(0.0, e, &pursuer);
            let (ws, wc) = evader.heading(0.0, e, &pursuer).sin_cos();
            assert!((s - ws).abs() < 1e-13 && (c - wc).abs() < 1e-13, "{heading} {x} {y}: {s} {c} / {ws} {wc}");
            assert!((s * s + c * c - 1.0).abs() < 1e-15);
            checked += 1;
        }
    }
    assert_eq!(checked, 28);
}
