//! The stationary minimum-time problem of a game solved by Gauss–Seidel sweeps: the fast
//! alternative to marching the tube (`game::tube`), for the same games (its `TubeGame`s).
//!
//! The tube marches the level set `φ(·, τ)` step after step to the horizon, every node at every
//! step. The capture time is also the fixed point of the stationary semi-Lagrangian scheme
//!
//! ```text
//! T(z) = min_u max_{|e| ≤ 1} [ h + T(Z_u(z) + h·w2·e) ],     T = 0 on |z| ≤ l,
//! ```
//!
//! (the dynamic-programming principle over one step `h`, with `T` interpolated by the same
//! multilinear stencil and the evader's reply taken along the interpolant's gradient, as in the
//! tube). Iterated in place, node after node, in alternating orderings of the grid (rows up and
//! down, columns left and right), each value at once feeds the nodes after it in the ordering, so
//! information crosses the grid along the ordering in one sweep instead of one step per update:
//! the fast-sweeping idea (Zhao, "A fast sweeping method for Eikonal equations", Math. Comp. 74,
//! 2005; Kao, Osher and Tsai, "Fast sweeping methods for static Hamilton–Jacobi equations", SIAM
//! J. Numer. Anal. 42, 2005; for semi-Lagrangian schemes of pursuit–evasion games, Falcone and
//! Ferretti, *Semi-Lagrangian Approximation Schemes for Linear and Hamilton–Jacobi Equations*,
//! SIAM 2013, ch. 8, whose fixed-point iteration this accelerates). The scheme is monotone
//! (non-negative weights) and the iteration starts above the solution (every node unreached),
//! so values only fall and the iteration converges; it stops when a sweep lowers no value by
//! more than [`TOLERANCE`] s.
//!
//! **The capture step.** A step whose end (after the evader's reply) lies inside the capture
//! circle is cut at the circle: `T = h·d₀/(d₀ − d₁)` with `d` the distance beyond the circle at
//! the step's start and end, the same linear first arrival the tube interpolates.
//!
//! **Unreached nodes** hold [`UNREACHED`] times the horizon `t_max`, a finite value (a stencil
//! mixing it with finite values stays finite, where `∞` would give `0·∞`); values above the
//! horizon are `∞` in the result, as the tube's unreached nodes.
//!
//! **Parallel and deterministic.** The rows are cut into [`BLOCKS`] blocks, a fixed number
//! whatever the thread count; each block is swept in place, reading its own values as it writes
//! them and the other blocks' from the previous sweep (Gauss–Seidel within a block, Jacobi
//! between blocks), so the result is the same bits on any machine and any number of threads.

use super::grid::Field;
use super::tube::{Progress, TubeGame};
use rayon::prelude::*;

/// The value an unreached node holds during the sweeps, as a multiple of the horizon: finite,
/// so that a stencil mixing it with reached nodes gives a large finite value rather than
/// `0·∞`, and not far above the horizon, so that such blends settle in a few sweeps instead of
/// creeping down from a huge sentinel.
pub const UNREACHED: f64 = 2.0;

/// A sweep that lowers no value by more than this ends the iteration, s (a thousandth of a
/// millisecond: four orders below the schemes' error on the finest grids used).
pub const TOLERANCE: f64 = 1e-6;

/// The blocks of rows swept in parallel (fixed, so that the result does not depend on the
/// thread count).
pub const BLOCKS: usize = 16;

/// The most sweeps before the iteration gives up converging (each costs one tube step).
pub const MAX_SWEEPS: usize = 10_000;

/// The result: the capture time at every node (`∞`: not reached within the horizon) and the
/// sweeps taken.
pub(crate) struct Swept {
    pub capture_time: Vec<f64>,
    pub sweeps: usize,
}

/// A block's view of the field: its own values as they are now, the others' from the last sweep.
struct BlockView<'a> {
    last: &'a [f64],
    own: &'a [f64],
    start: usize,
}

impl Field for BlockView<'_> {
    #[inline(always)]
    fn at(&self, k: usize) -> f64 {
        let r = k.wrapping_sub(self.start);
        if r < self.own.len() { self.own[r] } else { self.last[k] }
    }
}

/// Solves the stationary scheme of `game` with step `h` by sweeps (module docs); values above
/// `t_max` are unreached. `progress` sees each sweep (`steps` counts sweeps, `time` is the
/// largest value lowered in it, `unreached` the nodes above the horizon).
pub(crate) fn sweep<G: TubeGame>(
    game: &G,
    capture_radius: f64,
    h: f64,
    t_max: f64,
    progress: &mut dyn FnMut(&Progress),
) -> Swept {
    let plane = *game.plane();
    let nx = plane.nx;
    let n = plane.len() * game.slabs();
    let mut t = vec![UNREACHED * t_max; n];
    for (node, tt) in t.iter_mut().enumerate() {
        let k = node % plane.len();
        if plane.x(k % nx).hypot(plane.y(k / nx)) <= capture_radius {
            *tt = 0.0;
        }
    }
    let mut last_best = vec![0u8; n];
    let mut last = t.clone();
    let rows = n / nx;
    let block = rows.div_ceil(BLOCKS) * nx;
    let reach = game.evader_reach();
    let band = Band::new(game, reach);
    // Rows lowered in the last sweep (all, to start), and in this one.
    let mut lowered_last = vec![true; rows];
    let mut lowered_now = vec![false; rows];
    let mut full = true;
    let mut sweeps = 0;
    while sweeps < MAX_SWEEPS {
        last.copy_from_slice(&t);
        let order = sweeps % 4;
        let lowered = t
            .par_chunks_mut(block)
            .zip(last_best.par_chunks_mut(block))
            .zip(lowered_now.par_chunks_mut(block / nx))
            .enumerate()
            .map(|(b, ((own, best_of), now_rows))| {
                let start = b * block;
                let own_rows = own.len() / nx;
                let mut lowered = 0.0f64;
                for rr in 0..own_rows {
                    let r = if order & 1 == 0 { rr } else { own_rows - 1 - rr };
                    let row = start / nx + r;
                    now_rows[r] = false;
                    if !full && !band.touched(row, &lowered_last) {
                        continue;
                    }
                    let (steps, stencils) = game.controls(row / plane.ny);
                    let y = plane.y(row % plane.ny);
                    for ii in 0..nx {
                        let i = if order & 2 == 0 { ii } else { nx - 1 - ii };
                        let local = r * nx + i;
                        let now = own[local];
                        if now == 0.0 {
                            continue;
                        }
                        let x = plane.x(i);
                        let d0 = x.hypot(y) - capture_radius;
                        let f = BlockView { last: &last, own, start };
                        let mut best = now;
                        let first = best_of[local] as usize;
                        let mut best_n = first;
                        for m in std::iter::once(first).chain((0..steps.len()).filter(|&m| m != first)) {
                            let foot = steps[m].foot(x, y);
                            let cell = plane.cell(foot);
                            let slabs = &stencils[m][usize::from(cell.mirrored)];
                            let val = plane.value(&f, cell, slabs);
                            // The evader's reply only raises the value.
                            if h + val >= best && foot[0].hypot(foot[1]) > capture_radius + reach {
                                continue;
                            }
                            let g = plane.gradient(&f, cell, slabs);
                            let gn = (g[0] * g[0] + g[1] * g[1]).sqrt();
                            let q = if gn > 0.0 {
                                [foot[0] + reach * g[0] / gn, foot[1] + reach * g[1] / gn]
                            } else {
                                // A flat stencil (inside the capture circle): the evader runs
                                // straight away.
                                let r = foot[0].hypot(foot[1]).max(f64::MIN_POSITIVE);
                                [foot[0] * (1.0 + reach / r), foot[1] * (1.0 + reach / r)]
                            };
                            let d1 = q[0].hypot(q[1]) - capture_radius;
                            let cand = if d1 <= 0.0 {
                                h * d0 / (d0 - d1)
                            } else {
                                let cq = plane.cell(q);
                                h + plane.value(&f, cq, &stencils[m][usize::from(cq.mirrored)]).max(val)
                            };
                            if cand < best {
                                best = cand;
                                best_n = m;
                            }
                        }
                        if best < now {
                            lowered = lowered.max(now - best);
                            own[local] = best;
                            best_of[local] = best_n as u8;
                            now_rows[r] = true;
                        }
                    }
                }
                lowered
            })
            .reduce(|| 0.0, f64::max);
        sweeps += 1;
        let unreached = t.iter().filter(|&&v| v > t_max).count();
        progress(&Progress { steps: sweeps, max_steps: MAX_SWEEPS, time: lowered, unreached, nodes: n });
        std::mem::swap(&mut lowered_last, &mut lowered_now);
        if lowered <= TOLERANCE {
            // The band's sweeps have settled: one sweep of every node confirms it (a node
            // outside the band may still move if the band's reach was too short).
            if full {
                break;
            }
            full = true;
        } else {
            full = false;
        }
    }
    for v in &mut t {
        if *v > t_max {
            *v = f64::INFINITY;
        }
    }
    Swept { capture_time: t, sweeps }
}

/// The rows a row's update reads: its own slab's and the slabs its controls' feet fall among,
/// within `reach` rows of it (the farthest a foot, with the evader's reply and the stencil's
/// cell, lies from its node, over the plane).
struct Band {
    ny: usize,
    reach: usize,
    reads: Vec<Vec<usize>>,
}

impl Band {
    fn new<G: TubeGame>(game: &G, evader_reach: f64) -> Self {
        let plane = game.plane();
        let l = plane.extent;
        let corners = [[-l, 0.0], [l, 0.0], [-l, l], [l, l]];
        let mut far = 0.0f64;
        let reads = (0..game.slabs())
            .map(|s| {
                let (steps, stencils) = game.controls(s);
                for st in steps {
                    for z in corners {
                        let f = st.foot(z[0], z[1]);
                        far = far.max((f[0] - z[0]).hypot(f[1] - z[1]));
                    }
                }
                let mut r: Vec<usize> = std::iter::once(s)
                    .chain(stencils.iter().flat_map(|pair| {
                        pair.iter().flat_map(|sl| sl.offsets[..sl.used].iter().map(|o| o / plane.len()))
                    }))
                    .collect();
                r.sort_unstable();
                r.dedup();
                r
            })
            .collect();
        // |y| of a foot: a row's feet read rows within the reach of its own |y| (mirrored too).
        let reach = ((far + evader_reach) / plane.dx).ceil() as usize + 2;
        Self { ny: plane.ny, reach, reads }
    }

    /// Whether any row that `row` reads was lowered (`lowered[slab·ny + j]`).
    fn touched(&self, row: usize, lowered: &[bool]) -> bool {
        let (s, j) = (row / self.ny, row % self.ny);
        let (lo, hi) = (j.saturating_sub(self.reach), (j + self.reach).min(self.ny - 1));
        self.reads[s].iter().any(|&r| lowered[r * self.ny + lo..=r * self.ny + hi].iter().any(|&x| x))
    }
}
