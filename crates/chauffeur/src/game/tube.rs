//! The one semi-Lagrangian tube of every game: the minimum-time front marched over a grid.
//!
//! A game is what [`TubeGame`] asks: its grid (the half plane, stacked in slabs for its other
//! state axes, [`super::grid`]), the controls available on each slab — each held over one step
//! `h`, with the motion of the pursuer's frame it makes ([`Step`]) and the stencil of the slabs
//! its foot falls among — and the evader's reach `h·w2`. The tube is then the same for all:
//!
//! ```text
//! φⁿ⁺¹(z) = min(φⁿ(z), min_u max_{|e| ≤ 1} φⁿ(Z_u(z) + h·w2·e)),     φ⁰(z) = |z| − l,
//! ```
//!
//! with `Z_u(z) = Rot(−θ_u)(z − P_u)` the node's image in the pursuer's frame after the step. The
//! evader's maximum over its disc of radius `h·w2` is taken at the point along the unit gradient
//! of the interpolant at `Z_u(z)` (exact to `O((h·w2)²·Δψ²)` for a smooth `φ`). The first arrival
//! `T(z) = min{τ : φ(z, τ) ≤ 0}` is interpolated linearly inside the step at which `φ` crosses
//! 0; nodes the front never reaches keep `T = ∞`. The march stops when every node is reached,
//! when a step changes nothing, or at the step budget.
//!
//! Multilinear interpolation has non-negative weights, so the pursuer's part of the update is
//! monotone (the property the convergence of such schemes rests on: Falcone and Ferretti,
//! *Semi-Lagrangian Approximation Schemes for Linear and Hamilton–Jacobi Equations*, SIAM 2013,
//! ch. 8; Bardi, Falcone and Soravia, "Numerical methods for pursuit-evasion games via viscosity
//! solutions", 1999). Each node tries the control that was best at its last step first: the
//! others are then mostly rejected on their first interpolation (the evader's reply only raises
//! the value), and the result does not depend on the order. Rows are updated in parallel.

use super::grid::{HalfGrid, Slabs};
use rayon::prelude::*;

/// A control held over one step, as the tube sees it: the pursuer's displacement `(px, py)` and
/// rotation `θ` (as `cos θ`, `sin θ`) in its frame at the step's start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Step {
    pub px: f64,
    pub py: f64,
    pub c: f64,
    pub s: f64,
}

impl Step {
    /// The foot `Rot(−θ)(z − P)` of the node at `(x, y)`.
    #[inline(always)]
    pub fn foot(&self, x: f64, y: f64) -> [f64; 2] {
        let (dx, dy) = (x - self.px, y - self.py);
        [self.c * dx + self.s * dy, -self.s * dx + self.c * dy]
    }
}

/// What a game gives the tube.
pub(crate) trait TubeGame: Sync {
    /// The plane every slab of the field copies.
    fn plane(&self) -> &HalfGrid;
    /// The number of slabs (1 for a plane game).
    fn slabs(&self) -> usize;
    /// The controls of slab `slab`: their steps and, for each, the slabs its foot is read from
    /// (unmirrored, mirrored: a mirrored point reads the yaw rate with its sign turned).
    fn controls(&self, slab: usize) -> (&[Step], &[[Slabs; 2]]);
    /// How far the evader moves in a step, `h·w2`, m.
    fn evader_reach(&self) -> f64;
    /// The gradient's norm (the classical game takes `hypot`, whose bits its saved values and
    /// trajectories were computed with; a plain square root is as accurate here).
    #[inline(always)]
    fn gradient_norm(g: [f64; 2]) -> f64 {
        (g[0] * g[0] + g[1] * g[1]).sqrt()
    }
}

/// How far a solve has come, after each step of its tube: what a progress bar or a user's
/// callback sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Steps taken.
    pub steps: usize,
    /// The most steps the solve may take (its horizon over its step); it usually stops sooner,
    /// when every node is reached or a step changes nothing.
    pub max_steps: usize,
    /// The front's time, s: every node with `T` below it is settled.
    pub time: f64,
    /// Nodes the front has not reached yet.
    pub unreached: usize,
    /// Nodes of the grid.
    pub nodes: usize,
}

/// The tube's state: the level set now and the first arrival so far.
pub(crate) struct Front {
    /// `φ(·, τ)` at the march's time, slab after slab.
    pub phi: Vec<f64>,
    /// First arrival time at each node, s (`∞`: not yet reached).
    pub capture_time: Vec<f64>,
    /// Steps taken.
    pub steps: usize,
}

/// Marches the tube of `game` with step `h` from `φ⁰ = |z| − l` until every node is reached,
/// a step changes nothing, or `max_steps`; `after_step(progress, φ)` sees the initial level set
/// (`steps = 0`) and every step's (the classical game keeps snapshots of it; a caller's progress
/// callback is called from there).
pub(crate) fn march<G: TubeGame>(
    game: &G,
    capture_radius: f64,
    h: f64,
    max_steps: usize,
    mut after_step: impl FnMut(&Progress, &[f64]),
) -> Front {
    let plane = *game.plane();
    let n = plane.len() * game.slabs();
    let mut phi = vec![0.0f64; n];
    let mut t = vec![f64::INFINITY; n];
    for (node, (p, tt)) in phi.iter_mut().zip(t.iter_mut()).enumerate() {
        let k = node % plane.len();
        *p = plane.x(k % plane.nx).hypot(plane.y(k / plane.nx)) - capture_radius;
        if *p <= 0.0 {
            *tt = 0.0;
        }
    }
    let unreached = t.iter().filter(|x| x.is_infinite()).count();
    after_step(&Progress { steps: 0, max_steps, time: 0.0, unreached, nodes: n }, &phi);
    let mut next = phi.clone();
    // The index of each node's best control at its last step (a game has at most 256).
    let mut last_best = vec![0u8; n];
    let mut steps = 0usize;
    loop {
        let tau = steps as f64 * h;
        let (changed, unreached) = update(game, h, tau, &phi, &mut next, &mut t, &mut last_best);
        std::mem::swap(&mut phi, &mut next);
        steps += 1;
        after_step(&Progress { steps, max_steps, time: steps as f64 * h, unreached, nodes: n }, &phi);
        if unreached == 0 || !changed || steps >= max_steps {
            break;
        }
    }
    Front { phi, capture_time: t, steps }
}

/// One step of the tube at time `tau`: `next` from `phi`, first arrivals into `t`. Returns
/// whether any value fell and how many nodes are still unreached.
fn update<G: TubeGame>(
    game: &G,
    h: f64,
    tau: f64,
    phi: &[f64],
    next: &mut [f64],
    t: &mut [f64],
    last_best: &mut [u8],
) -> (bool, usize) {
    let plane = game.plane();
    let nx = plane.nx;
    let reach = game.evader_reach();
    next.par_chunks_mut(nx)
        .zip(t.par_chunks_mut(nx))
        .zip(last_best.par_chunks_mut(nx))
        .enumerate()
        .map(|(row, ((out, trow), brow))| {
            let (steps, stencils) = game.controls(row / plane.ny);
            let y = plane.y(row % plane.ny);
            let mut changed = false;
            let mut unreached = 0usize;
            for i in 0..nx {
                let x = plane.x(i);
                let c0 = phi[row * nx + i];
                let mut best = c0;
                let first = brow[i] as usize;
                for n in std::iter::once(first).chain((0..steps.len()).filter(|&n| n != first)) {
                    let foot = steps[n].foot(x, y);
                    let cell = plane.cell(foot);
                    let slabs = &stencils[n][usize::from(cell.mirrored)];
                    let val = plane.value(phi, cell, slabs);
                    if val >= best {
                        continue;
                    }
                    let g = plane.gradient(phi, cell, slabs);
                    let gn = G::gradient_norm(g);
                    let cand = if gn > 0.0 {
                        let q = [foot[0] + reach * g[0] / gn, foot[1] + reach * g[1] / gn];
                        let cell = plane.cell(q);
                        plane.value(phi, cell, &stencils[n][usize::from(cell.mirrored)]).max(val)
                    } else {
                        val
                    };
                    if cand < best {
                        best = cand;
                        brow[i] = n as u8;
                    }
                }
                out[i] = best;
                if best < c0 {
                    changed = true;
                }
                if trow[i].is_infinite() {
                    if best <= 0.0 {
                        trow[i] = tau + h * c0 / (c0 - best);
                    } else {
                        unreached += 1;
                    }
                }
            }
            (changed, unreached)
        })
        .reduce(|| (false, 0), |a, b| (a.0 || b.0, a.1 + b.1))
}
