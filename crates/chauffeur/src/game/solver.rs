//! The capture-time tube of the Homicidal Chauffeur game: a level-set function solved by
//! semi-Lagrangian dynamic programming.
//!
//! `φ(z, τ) ≤ 0` is the set of reduced states from which the pursuer can force capture within
//! time `τ`. It solves the Hamilton–Jacobi equation of a reach tube,
//!
//! ```text
//! φ_τ = min(0, H(z, ∇φ)),     φ(z, 0) = |z| − l,
//! ```
//!
//! with the game's Hamiltonian `H` ([`GameParams::hamiltonian`]). The minimum capture time is the
//! first arrival time `T(z) = min{τ : φ(z, τ) ≤ 0}`; nodes the front never reaches have
//! `T = ∞` (capture not guaranteed).
//!
//! # Scheme
//!
//! Semi-Lagrangian dynamic programming on a half grid:
//!
//! * `φⁿ⁺¹(z) = min(φⁿ(z), min_u max_{|e| ≤ 1} φⁿ(Z_u(z) + h·w2·e))` with `Z_u` the exact image of
//!   `z` in the pursuer's frame after it drives a step `h` at constant `u ∈ {−1, 0, 1}`
//!   (`u = 0` makes the straight singular arcs exact); the evader's maximum over its reachable disc
//!   is taken along the interpolated gradient at `Z_u(z)`; bilinear interpolation;
//! * `h = sl_courant·Δx/w1` (error `O(Δx²/h + h)`: first to second order for `h ∝ Δx`, less where
//!   `T` has kinks and the barrier's jump); `h` is rounded to divide the snapshot interval;
//! * the arrival time is interpolated linearly inside the step at which `φ` crosses 0;
//! * the symmetry `T(x, y) = T(x, −y)` is built in: only `y ≥ 0` is computed, the mirror image is
//!   read for `y < 0`; beyond the outer edges values are clamped, which perturbs `T` within about
//!   3 m of the edge (measured: 8 ms on the universal line 2 m from the edge of a ±8 m grid,
//!   13 ms at the paper's start against a ±12 m grid);
//! * snapshots of `φ(·, τk)` every [`SolverSettings::snapshot_interval`] are kept (as `f32`) for
//!   the feedback strategies ([`super::strategy`]).
//!
//! Eulerian level-set schemes (local Lax–Friedrichs, and an upwind min–max flux) were tried first:
//! monotone, but their numerical diffusion left `T` at the paper's start 10 % (LLF) and 5 %
//! (upwind) high on 401² nodes, against 0.3 % for this scheme.
//!
//! The grid must hold the whole optimal play: for the paper's parameters the relative state
//! reaches about 6.7 m, so the default extent is ±8 m.
//!
//! Rows are updated in parallel with rayon; the cost is `O(N² · τmax/h) = O(N³)` for `N` nodes a
//! side (`h ∝ Δx`).

use super::GameParams;
pub use super::SolverError;
use super::check;
use super::grid::{Rounding, Slabs};
use super::richardson::{RichardsonEstimate, coarsened_nodes, estimate};
use super::tube::{Progress, Step, TubeGame, march};
use serde::{Deserialize, Serialize};

/// Numerical settings of the solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSettings {
    /// Half-width of the square grid `[−L, L]²`, m. Default 8.
    pub extent: f64,
    /// Nodes per side (odd, so that the axes are grid lines). Default 401.
    pub nodes: usize,
    /// Largest capture time computed, s; nodes not reached by then get `T = ∞`. Default 40.
    pub t_max: f64,
    /// Time between stored snapshots of `φ`, s. Default 0.05.
    pub snapshot_interval: f64,
    /// Courant number `w1·h/Δx` of the semi-Lagrangian scheme's step `h` (> 0; the step is then
    /// rounded down to divide `snapshot_interval`). Its error goes as `Δx²/h + h`, so `h ∝ Δx`
    /// keeps the convergence order. Default 1.25 (`h` = 25 ms at 401 nodes).
    pub sl_courant: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self::preset(Accuracy::Standard)
    }
}

/// Accuracy presets of the solver (grid of ±8 m).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Accuracy {
    /// 201² nodes (Δx = 8 cm): quick looks.
    Coarse,
    /// 401² nodes (Δx = 4 cm): the default.
    Standard,
    /// 801² nodes (Δx = 2 cm): reference values.
    Fine,
}

impl SolverSettings {
    /// The settings of a preset.
    pub fn preset(a: Accuracy) -> Self {
        let nodes = match a {
            Accuracy::Coarse => 201,
            Accuracy::Standard => 401,
            Accuracy::Fine => 801,
        };
        Self { extent: 8.0, nodes, t_max: 40.0, snapshot_interval: 0.05, sl_courant: 1.25 }
    }

    /// Grid spacing, m.
    pub fn spacing(&self) -> f64 {
        2.0 * self.extent / (self.nodes - 1) as f64
    }
}

/// Validates game parameters and settings.
pub fn validate(game: &GameParams, s: &SolverSettings) -> Result<(), SolverError> {
    let pos = |x: f64| x.is_finite() && x > 0.0;
    let within = |x: f64, lo: f64, hi: f64| x.is_finite() && (lo..=hi).contains(&x);
    // The same ranges as the scenario's keys (`scenario::validate` gives their reasons).
    check(
        within(game.pursuer_speed, 1e-3, 100.0),
        "game.pursuer_speed",
        game.pursuer_speed,
        "a number in [0.001, 100] m/s",
    )?;
    check(
        game.evader_speed.is_finite() && game.evader_speed >= 0.0 && game.evader_speed < game.pursuer_speed,
        "game.evader_speed",
        game.evader_speed,
        "a number in [0, game.pursuer_speed)",
    )?;
    check(
        within(game.capture_radius, 1e-3, 100.0),
        "game.capture_radius",
        game.capture_radius,
        "a number in [0.001, 100] m",
    )?;
    check(within(game.turn_radius, 1e-3, 1e3), "game.turn_radius", game.turn_radius, "a number in [0.001, 1000] m")?;
    check(
        pos(s.extent) && s.extent > game.capture_radius && s.extent <= 1e4,
        "solver.extent",
        s.extent,
        "a number in (game.capture_radius, 10 000] m",
    )?;
    check(
        s.nodes % 2 == 1 && (11..=4001).contains(&s.nodes),
        "solver.nodes",
        s.nodes as f64,
        "an odd whole number in [11, 4001]",
    )?;
    check(within(s.sl_courant, 0.01, 100.0), "solver.sl_courant", s.sl_courant, "a number in [0.01, 100]")?;
    check(within(s.t_max, 0.01, 1e4), "solver.t_max", s.t_max, "a number in [0.01, 10 000] s")?;
    check(
        pos(s.snapshot_interval) && s.snapshot_interval <= s.t_max,
        "solver.snapshot_interval",
        s.snapshot_interval,
        "a number in (0, solver.t_max] s",
    )?;
    let (updates, snapshot_bytes) = solve_cost(game, s);
    // Blame what sets the cost: the grid, the snapshot interval when it is shorter than the
    // scheme's step (then it sets the step), or the Courant number.
    let step_from_courant = s.sl_courant * s.spacing() / game.pursuer_speed;
    let (key, value) = if s.nodes > 1601 {
        ("solver.nodes", s.nodes as f64)
    } else if s.snapshot_interval < step_from_courant {
        ("solver.snapshot_interval", s.snapshot_interval)
    } else {
        ("solver.sl_courant", s.sl_courant)
    };
    check(
        updates <= MAX_CELL_UPDATES,
        key,
        value,
        "settings whose solve stays within 2·10¹⁰ cell updates (about 30 min on 2 cores): fewer nodes, a larger sl_courant or a smaller t_max",
    )?;
    check(
        snapshot_bytes <= MAX_SNAPSHOT_BYTES,
        "solver.snapshot_interval",
        s.snapshot_interval,
        "an interval whose snapshots of the tube fit in 4 GiB: a longer interval, fewer nodes or a smaller t_max",
    )?;
    Ok(())
}

/// Whether a grid resolves the game it is to solve: its spacing is at most the capture radius
/// (two spacings across the capture circle). A coarser grid is not an estimate of the game but of
/// another one (at `solver.extent = 10 000` the default 401 nodes are 50 m apart, and every node
/// near the origin reads `T = 0`). The grids of a Richardson estimate below the one asked for are
/// that estimate's business, so [`validate`] does not ask this; a scenario and the program do.
pub fn check_resolution(game: &GameParams, s: &SolverSettings) -> Result<(), SolverError> {
    let dx = s.spacing();
    if dx <= game.capture_radius {
        return Ok(());
    }
    Err(SolverError {
        key: "solver.nodes",
        value: format!(
            "{} (with solver.extent = {} m, a grid spacing of {dx:.4} m against game.capture_radius = {} m)",
            s.nodes, s.extent, game.capture_radius
        ),
        allowed: "enough nodes for solver.extent that the grid spacing 2·extent/(nodes − 1) is at most game.capture_radius (the capture circle spans two spacings): more nodes or a smaller extent",
    })
}

/// The most cell updates (half-grid nodes × time steps) a solve may take.
pub const MAX_CELL_UPDATES: f64 = 2e10;

/// The most memory the tube's snapshots may take, bytes.
pub const MAX_SNAPSHOT_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// The worst-case cost of a solve, before it starts: cell updates (half-grid nodes × the steps
/// up to `t_max`) and the bytes of the snapshots kept (`f32` each), as the solver computes its
/// step.
pub fn solve_cost(game: &GameParams, s: &SolverSettings) -> (f64, f64) {
    let nx = s.nodes as f64;
    let ny = ((s.nodes - 1) / 2 + 1) as f64;
    let dt_target = s.sl_courant * s.spacing() / game.pursuer_speed;
    let per_snapshot = (s.snapshot_interval / dt_target).ceil().max(1.0);
    let dt = s.snapshot_interval / per_snapshot;
    let steps = (s.t_max / dt).ceil();
    let snapshots = (steps / per_snapshot).ceil() + 2.0;
    (steps * nx * ny, snapshots * nx * ny * 4.0)
}

pub use super::grid::HalfGrid;

/// The solved game: capture time on the grid and snapshots of the tube.
#[derive(Debug, Clone)]
pub struct ValueFunction {
    /// The game.
    pub game: GameParams,
    /// The settings used.
    pub settings: SolverSettings,
    /// The half grid.
    pub grid: HalfGrid,
    /// Minimum capture time at each node, s (`∞`: not reached by `t_max`).
    pub capture_time: Vec<f64>,
    /// `φ(·, τk)` at `τk = k·snapshot_interval`, k = 0, 1, ….
    pub snapshots: Vec<Vec<f32>>,
    /// The solver's time step, s.
    pub time_step: f64,
    /// Number of time steps taken.
    pub steps: usize,
    /// Time the front stopped (all reached, stalled, or `t_max`), s.
    pub final_time: f64,
}

impl ValueFunction {
    /// Solves the game on the grid of `settings`.
    ///
    /// ```
    /// use chauffeur::game::GameParams;
    /// use chauffeur::game::solver::{SolverSettings, ValueFunction};
    /// let game = GameParams::default(); // the paper's: w1 = 2, w2 = 0.5, l = 0.5, R = 2
    /// let v = ValueFunction::solve(&game, &SolverSettings { nodes: 201, ..SolverSettings::default() }).unwrap();
    /// // Straight ahead the capture time is the gap over the closing speed, (3 − 0.5)/(2 − 0.5)
    /// // s (within 1 ms on this 8-cm grid).
    /// assert!((v.value([3.0, 0.0]) - 2.5 / 1.5).abs() < 1e-3);
    /// // Both players' optimal controls at a state, and the game saved for another process.
    /// let play = v.play([-1.0, 0.5], &Default::default());
    /// assert!(play.turn.abs() <= 1.0);
    /// let back = ValueFunction::from_npz(&v.to_npz().unwrap()).unwrap();
    /// assert_eq!(back.value([-1.0, 0.5]), v.value([-1.0, 0.5]));
    /// ```
    pub fn solve(game: &GameParams, settings: &SolverSettings) -> Result<Self, SolverError> {
        Self::solve_with_progress(game, settings, &mut |_| {})
    }

    /// [`ValueFunction::solve`], reporting after every step of the tube to `progress`.
    pub fn solve_with_progress(
        game: &GameParams,
        settings: &SolverSettings,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<Self, SolverError> {
        validate(game, settings)?;
        let grid = HalfGrid::new(settings.nodes, settings.extent, Rounding::Divide);
        let w1 = game.pursuer_speed;
        let dt_target = settings.sl_courant * grid.dx / w1;
        let per_snapshot = (settings.snapshot_interval / dt_target).ceil().max(1.0) as usize;
        let dt = settings.snapshot_interval / per_snapshot as f64;
        let max_steps = (settings.t_max / dt).ceil() as usize;
        let tube = ClassicalTube::new(grid, game, dt);
        let mut snapshots: Vec<Vec<f32>> = Vec::new();
        let front = march(&tube, game.capture_radius, dt, max_steps, |p, phi| {
            progress(p);
            if p.steps % per_snapshot == 0 {
                snapshots.push(phi.iter().map(|&v| v as f32).collect());
            }
        });
        // Keep one snapshot past the end so every finite T has a bracketing snapshot.
        if front.steps % per_snapshot != 0 {
            snapshots.push(front.phi.iter().map(|&v| v as f32).collect());
        }
        Ok(Self {
            game: *game,
            settings: *settings,
            grid,
            capture_time: front.capture_time,
            snapshots,
            time_step: dt,
            steps: front.steps,
            final_time: front.steps as f64 * dt,
        })
    }

    /// `T(z)` by bilinear interpolation; where a corner is `∞`, the nearest node's value.
    /// Outside the grid: `NaN` is never returned; the value at the clamped point is.
    pub fn value(&self, z: [f64; 2]) -> f64 {
        let (idx, w) = self.grid.stencil(z);
        let vals = idx.map(|k| self.capture_time[k]);
        if vals.iter().all(|v| v.is_finite()) {
            vals.iter().zip(w).map(|(v, w)| v * w).sum()
        } else {
            let best = (0..4).max_by(|&a, &b| w[a].total_cmp(&w[b])).unwrap_or(0);
            vals[best]
        }
    }

    /// `φ(z, τk)` of snapshot `k`, bilinear.
    pub fn snapshot_value(&self, k: usize, z: [f64; 2]) -> f64 {
        let (idx, w) = self.grid.stencil(z);
        let s = &self.snapshots[k.min(self.snapshots.len() - 1)];
        idx.iter().zip(w).map(|(&i, w)| s[i] as f64 * w).sum()
    }

    /// Gradient of snapshot `k` at `z`: central differences over one cell, in the full plane
    /// (mirror symmetry handled), m/m.
    pub fn snapshot_gradient(&self, k: usize, z: [f64; 2]) -> [f64; 2] {
        let g = &self.grid;
        if g.interior(z) {
            // Inside: the four points one cell away share z's offsets in their cells, so the
            // differences come from one 4×4 patch with one set of bilinear weights (the same
            // values as below, to round-off).
            let s = &self.snapshots[k.min(self.snapshots.len() - 1)];
            let super::grid::Cell { k: c, a, b, .. } = g.cell(z);
            // The patch's rows j − 1 … j + 2 from column i − 1; on the first row (j = 0, near
            // the axis: the tail chase ahead, the dispersal band behind) row −1 is row 1.
            let below = if c < g.nx { c + g.nx } else { c - g.nx };
            let rows = [below - 1, c - 1, c + g.nx - 1, c + 2 * g.nx - 1];
            let at = |di: usize, dj: usize| {
                let (n0, n1) = (rows[dj] + di, rows[dj + 1] + di);
                let (f00, f10, f01, f11) = (s[n0] as f64, s[n0 + 1] as f64, s[n1] as f64, s[n1 + 1] as f64);
                (1.0 - b) * ((1.0 - a) * f00 + a * f10) + b * ((1.0 - a) * f01 + a * f11)
            };
            let gx = (at(2, 1) - at(0, 1)) / (2.0 * g.dx);
            // Mirrored below y = 0: one cell up in y is one cell down in |y|.
            let gy = (at(1, 2) - at(1, 0)) / (2.0 * g.dx);
            return [gx, if z[1] < 0.0 { -gy } else { gy }];
        }
        self.snapshot_gradient_by_points(k, z)
    }

    /// [`ValueFunction::snapshot_gradient`] from four interpolations (any `z`).
    fn snapshot_gradient_by_points(&self, k: usize, z: [f64; 2]) -> [f64; 2] {
        let h = self.grid.dx;
        let f = |x: f64, y: f64| self.snapshot_value(k, [x, y]);
        let gx = (f(z[0] + h, z[1]) - f(z[0] - h, z[1])) / (2.0 * h);
        // Interpolation mirrors |y|; differentiate across y = 0 with the mirrored values.
        let gy = (f(z[0], z[1] + h) - f(z[0], z[1] - h)) / (2.0 * h);
        [gx, gy]
    }

    /// The full-plane grid as rows of `(x, y, T)`, y from −L to L.
    pub fn full_grid(&self) -> Vec<(f64, f64, f64)> {
        let g = &self.grid;
        let mut out = Vec::with_capacity(g.nx * (2 * g.ny - 1));
        for jj in 0..(2 * g.ny - 1) {
            let (j, sign) = if jj < g.ny - 1 { (g.ny - 1 - jj, -1.0) } else { (jj - (g.ny - 1), 1.0) };
            for i in 0..g.nx {
                out.push((g.x(i), sign * g.y(j), self.capture_time[g.index(i, j)]));
            }
        }
        out
    }

    /// The full plane as arrays: node abscissae `x` (`nx`), ordinates `y` from −L to L
    /// (`2·ny − 1`), and `T` row by row, `T[j·nx + i]` at `(x[i], y[j])`.
    pub fn full_plane(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let g = &self.grid;
        let x = (0..g.nx).map(|i| g.x(i)).collect();
        let rows = self.full_grid();
        let y = rows.iter().step_by(g.nx).map(|p| p.1).collect();
        (x, y, rows.into_iter().map(|p| p.2).collect())
    }

    /// Rows of the full plane (`2·ny − 1`).
    pub fn full_rows(&self) -> usize {
        2 * self.grid.ny - 1
    }

    /// Whether every node of the grid was reached (capture guaranteed everywhere on the grid).
    pub fn all_captured(&self) -> bool {
        self.capture_time.iter().all(|t| t.is_finite())
    }
}

/// The classical game as a tube ([`super::tube`]): one plane, and the pursuer's three controls
/// `u ∈ {−1, 0, 1}` held over the step — the exact image of its frame after driving `h` at
/// constant curvature `u/R` (`u = 0` makes the straight singular arcs exact).
struct ClassicalTube {
    grid: HalfGrid,
    steps: [Step; 3],
    stencils: [[Slabs; 2]; 3],
    reach: f64,
}

impl ClassicalTube {
    fn new(grid: HalfGrid, game: &GameParams, h: f64) -> Self {
        let (w1, om) = (game.pursuer_speed, game.max_turn_rate());
        // The pursuer's displacement P and rotation θ over h, in its initial frame.
        let steps = [-1.0, 0.0, 1.0].map(|u: f64| {
            let theta = om * u * h;
            let (px, py) = if u == 0.0 {
                (w1 * h, 0.0)
            } else {
                let rho = w1 / (om * u);
                (rho * theta.sin(), rho * (1.0 - theta.cos()))
            };
            let (s, c) = theta.sin_cos();
            Step { px, py, c, s }
        });
        Self { grid, steps, stencils: [[Slabs::PLANE; 2]; 3], reach: h * game.evader_speed }
    }
}

impl TubeGame for ClassicalTube {
    fn plane(&self) -> &HalfGrid {
        &self.grid
    }
    fn slabs(&self) -> usize {
        1
    }
    fn controls(&self, _slab: usize) -> (&[Step], &[[Slabs; 2]]) {
        (&self.steps, &self.stencils)
    }
    fn evader_reach(&self) -> f64 {
        self.reach
    }
    #[inline(always)]
    fn gradient_norm(g: [f64; 2]) -> f64 {
        g[0].hypot(g[1])
    }
}

impl ValueFunction {
    /// `T(z)` with its Richardson error estimate from this grid and the two coarser ones of
    /// [`coarsened_nodes`] with the same extent, solved here.
    pub fn richardson_at(&self, z: [f64; 2]) -> Result<RichardsonEstimate, SolverError> {
        estimate((self.value(z), self.grid.dx), |k| {
            let s = SolverSettings { nodes: coarsened_nodes(self.settings.nodes, k), ..self.settings };
            ValueFunction::solve(&self.game, &s).map(|v| (v.value(z), v.grid.dx))
        })
    }

    /// Midpoints of neighbouring node pairs (full plane) across which `T` jumps by more than
    /// `jump` seconds, or between a reached and an unreached node: the barrier, as points.
    pub fn barrier_points(&self, jump: f64) -> Vec<[f64; 2]> {
        let g = &self.grid;
        let mut out = Vec::new();
        let t = |i: usize, j: usize| self.capture_time[g.index(i, j)];
        let is_jump = |a: f64, b: f64| (a.is_finite() != b.is_finite()) || (a.is_finite() && (a - b).abs() > jump);
        for j in 0..g.ny {
            for i in 0..g.nx {
                let (x, y) = (g.x(i), g.y(j));
                if i + 1 < g.nx && is_jump(t(i, j), t(i + 1, j)) {
                    out.push([x + 0.5 * g.dx, y]);
                }
                if j + 1 < g.ny && is_jump(t(i, j), t(i, j + 1)) {
                    out.push([x, y + 0.5 * g.dx]);
                }
            }
        }
        let mirrored: Vec<[f64; 2]> = out.iter().filter(|p| p[1] > 0.0).map(|p| [p[0], -p[1]]).collect();
        out.extend(mirrored);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_beyond_their_budget_are_refused_before_they_start() {
        let game = GameParams::default();
        let base = SolverSettings::default();
        for (s, key) in [
            (SolverSettings { sl_courant: 1e-300, ..base }, "solver.sl_courant"),
            (SolverSettings { snapshot_interval: 1e-300, ..base }, "solver.snapshot_interval"),
            (SolverSettings { nodes: 4001, ..base }, "solver.nodes"),
            (SolverSettings { snapshot_interval: 0.0125, nodes: 1601, ..base }, "solver.snapshot_interval"),
        ] {
            let e = ValueFunction::solve(&game, &s).unwrap_err();
            assert_eq!(e.key, key, "{s:?}: {e}");
        }
        // The presets are well inside: the fine grid needs 1.0·10⁹ updates and 1.0 GB at most.
        for a in [Accuracy::Coarse, Accuracy::Standard, Accuracy::Fine] {
            validate(&game, &SolverSettings::preset(a)).unwrap();
        }
        let (updates, bytes) = solve_cost(&game, &SolverSettings::preset(Accuracy::Fine));
        assert!(updates < 1.1e9 && bytes < 1.1e9, "{updates} {bytes}");
    }

    #[test]
    fn the_patch_gradient_equals_the_four_point_one() {
        let game = GameParams::default();
        let v = ValueFunction::solve(&game, &SolverSettings { nodes: 101, ..SolverSettings::default() }).unwrap();
        let k = v.snapshots.len() / 2;
        // A scatter of points over the plane (both half planes, near the axis and the edges).
        for n in 0..2000 {
            let t = n as f64;
            let z = [8.2 * (0.37 * t).sin(), 8.2 * (0.91 * t + 0.3).sin()];
            let (fast, slow) = (v.snapshot_gradient(k, z), v.snapshot_gradient_by_points(k, z));
            let scale = slow[0].abs().max(slow[1].abs()).max(1.0);
            // The same bilinear values in another order: round-off of f32 data over 2·dx.
            assert!((fast[0] - slow[0]).abs() < 1e-9 * scale && (fast[1] - slow[1]).abs() < 1e-9 * scale, "{z:?}");
        }
        // The first row, |y| < dx, where the patch's row below is mirrored (the axis itself, both
        // sides, and the row's upper edge).
        let dx = v.grid.dx;
        for n in 0..400 {
            let x = -7.9 + 15.8 * n as f64 / 399.0;
            for y in [0.0, -0.0, 1e-12, -1e-12, 0.3 * dx, -0.3 * dx, 0.999 * dx, -0.999 * dx] {
                let z = [x, y];
                assert!(v.grid.interior(z) || x.abs() > v.grid.extent - 2.0 * dx, "{z:?}");
                let (fast, slow) = (v.snapshot_gradient(k, z), v.snapshot_gradient_by_points(k, z));
                let scale = slow[0].abs().max(slow[1].abs()).max(1.0);
                assert!((fast[0] - slow[0]).abs() < 1e-9 * scale && (fast[1] - slow[1]).abs() < 1e-9 * scale, "{z:?}");
            }
        }
    }
}
