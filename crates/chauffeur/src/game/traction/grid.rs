//! The traction game's tensor grid: the half plane stacked in slabs over speed and yaw rate.

use super::{TractionLimits, TractionSettings, Variant};
use crate::game::grid::{Cell, HalfGrid, Rounding, Slabs};

/// The tensor grid: the half plane, speeds, yaw rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractionGrid {
    /// The half plane.
    pub plane: HalfGrid,
    /// Speed nodes.
    pub nv: usize,
    /// Lowest speed, m/s.
    pub v_min: f64,
    /// Speed spacing, m/s.
    pub dv: f64,
    /// Yaw-rate nodes (1 in variant A), uniform in `q = ω/ω_lim(v) ∈ [−1, 1]`, so that every
    /// node is a state the traction allows ([`TractionGrid::yaw_bound`]).
    pub nw: usize,
    /// Largest yaw rate `ω_max`, rad/s.
    pub w_max: f64,
    /// Peak traction per unit mass, m/s².
    pub a_max: f64,
    /// Spacing of `q` (0 in variant A).
    pub dq: f64,
    inv_dv: f64,
}

/// Where `u` falls on a uniform axis of `n ≥ 2` nodes from `lo` spaced `du`: the lower node and
/// the offset in `[0, 1]`, clamped to the axis.
#[inline(always)]
pub(super) fn axis(u: f64, lo: f64, du: f64, n: usize) -> (usize, f64) {
    let f = ((u - lo) / du).clamp(0.0, (n - 1) as f64);
    let i = (f as usize).min(n - 2);
    (i, f - i as f64)
}

impl TractionGrid {
    /// The grid of a variant's game for its limits and settings.
    pub(crate) fn new(variant: Variant, g: &TractionLimits, s: &TractionSettings) -> Self {
        let nx = s.nodes;
        let plane = HalfGrid::new(nx, s.extent, Rounding::Reciprocal);
        let nv = s.speed_nodes;
        let dv = (g.top_speed - g.min_speed) / (nv - 1) as f64;
        let (nw, dq) = match variant {
            Variant::InstantTurn => (1, 0.0),
            Variant::WheelForces => (s.yaw_nodes, 2.0 / (s.yaw_nodes - 1) as f64),
        };
        let (w_max, a_max) = (g.max_yaw_rate, g.traction_accel);
        Self { plane, nv, v_min: g.min_speed, dv, nw, w_max, a_max, dq, inv_dv: 1.0 / dv }
    }

    /// Nodes of one speed–yaw-rate slab (the half plane).
    pub fn slab(&self) -> usize {
        self.plane.nx * self.plane.ny
    }

    /// Speed of node `m`, m/s.
    pub fn v(&self, m: usize) -> f64 {
        self.v_min + m as f64 * self.dv
    }

    /// The largest yaw rate at speed `v`, `ω_lim(v) = min(ω_max, a_max/v)`, rad/s: the lateral
    /// acceleration's state constraint.
    pub fn yaw_bound(&self, v: f64) -> f64 {
        if v * self.w_max > self.a_max { self.a_max / v } else { self.w_max }
    }

    /// Yaw rate of node `l` at speed node `m`, rad/s (0 in variant A).
    pub fn w(&self, l: usize, m: usize) -> f64 {
        if self.nw == 1 { 0.0 } else { (-1.0 + l as f64 * self.dq) * self.yaw_bound(self.v(m)) }
    }

    /// Total nodes.
    pub fn len(&self) -> usize {
        self.slab() * self.nv * self.nw
    }

    /// Whether the grid is empty (never: validation requires nodes).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The multilinear stencil at a state: its plane cell and the slabs around its speed and yaw
    /// rate (the yaw rate's sign turned where the point is mirrored from `y < 0`).
    #[inline(always)]
    pub(super) fn stencil(&self, z: [f64; 2], v: f64, w: f64) -> (Cell, Slabs) {
        let cell = self.plane.cell(z);
        (cell, self.slab_stencil(v, if cell.mirrored { -w } else { w }))
    }

    /// The speed–yaw-rate part of a stencil at speed `v` and yaw rate `w` (already mirrored
    /// where the point is): it does not depend on the plane, so the solver computes it once per
    /// control and slab instead of once per node (two divisions fewer per interpolation).
    #[inline(always)]
    pub(crate) fn slab_stencil(&self, v: f64, w: f64) -> Slabs {
        let slab = self.slab();
        let fv = ((v - self.v_min) * self.inv_dv).clamp(0.0, (self.nv - 1) as f64);
        let m = (fv as usize).min(self.nv - 2);
        let c = fv - m as f64;
        let base = |l: usize, m: usize| (l * self.nv + m) * slab;
        if self.nw == 1 {
            return Slabs { offsets: [base(0, m), base(0, m + 1), 0, 0], weights: [1.0 - c, c, 0.0, 0.0], used: 2 };
        }
        let vc = self.v_min + fv * self.dv;
        let (l, d) = axis(w / self.yaw_bound(vc), -1.0, self.dq, self.nw);
        Slabs {
            offsets: [base(l, m), base(l, m + 1), base(l + 1, m), base(l + 1, m + 1)],
            weights: [(1.0 - c) * (1.0 - d), c * (1.0 - d), (1.0 - c) * d, c * d],
            used: 4,
        }
    }

    /// Value and plane gradient of the multilinear interpolant of `f` at a state.
    #[inline(always)]
    pub(super) fn interp(&self, f: &[f64], z: [f64; 2], v: f64, w: f64) -> (f64, [f64; 2]) {
        let (cell, slabs) = self.stencil(z, v, w);
        (self.plane.value(f, cell, &slabs), self.plane.gradient(f, cell, &slabs))
    }
}
