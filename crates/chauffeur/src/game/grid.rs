//! The grids of the games' fields and the one multilinear stencil every interpolation of a field
//! uses.
//!
//! The plane is a half grid, `x ∈ [−L, L]`, `y ∈ [0, L]`, mirrored for `y < 0` (every game here
//! is symmetric under the reflection `y → −y`, with the yaw rate's sign turned where there is
//! one). A game with more state axes (the traction game's speed and yaw rate) stacks copies of
//! the plane, *slabs*, one per node of its other axes; a point's stencil is then a plane cell
//! (`HalfGrid::cell`) and the weights of the slabs around it (`Slabs`).
//!
//! **Rounding.** A point's place on an axis is `(z + L)/Δx`. The classical game computes it
//! with a division, the traction game with a multiplication by `1/Δx` (a quarter of its solve
//! time: its inner loop locates a cell for each of up to 252 controls per node); the two differ
//! in the last bit, and the tube's minimum over near-equal controls carries a last-bit change
//! through the march (measured: 2.9·10⁻⁴ s in the classical game's `T` on 401² nodes, 9·10⁻⁴ s in
//! variant A's coarse value). Each game keeps the rounding its saved games, tables and
//! trajectories were computed with ([`Rounding`]); the stencil is the same code for both.
//!
//! **Boundary policy**, for every field and game: beyond the grid's edges the edge values hold
//! (the point is clamped to the grid). Linear extrapolation was tried: it lets decreasing edge
//! values run negative outside, a spurious front enters from the boundary and fills the escape
//! region of the game of kind. The clamped edge perturbs `T` within about 3 m of the edge
//! ([`super::solver`]'s measurements); grids are sized to keep the optimal play away from it.

/// The half grid `x ∈ [−L, L]`, `y ∈ [0, L]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfGrid {
    /// Nodes along x.
    pub nx: usize,
    /// Rows along y ≥ 0.
    pub ny: usize,
    /// Spacing, m.
    pub dx: f64,
    /// Half-width, m.
    pub extent: f64,
    /// How a coordinate is turned into a place on an axis (module docs).
    pub rounding: Rounding,
    inv_dx: f64,
}

/// How a coordinate `u` becomes a place on an axis of spacing `Δx`: `u/Δx` or `u·(1/Δx)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rounding {
    /// `u/Δx` (the classical game).
    Divide,
    /// `u·(1/Δx)` (the traction game).
    Reciprocal,
}

/// Where a point falls on the half grid: the index `k` of its cell's lower-left node, its
/// offsets `(a, b) ∈ [0, 1]²` in the cell along x and `|y|`, and whether it was mirrored from
/// `y < 0` (so that `∂/∂y` turns sign). The cell's nodes are `k`, `k + 1`, `k + nx`,
/// `k + nx + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cell {
    pub k: usize,
    pub a: f64,
    pub b: f64,
    pub mirrored: bool,
}

/// The slabs a point's value is blended from: each slab's first index in the field, its weight,
/// and how many are used (1 for a plane field, 2 for the traction game's speed axis, 4 with its
/// yaw-rate axis too). It does not depend on the plane, so a solver computes it once per control
/// and slab instead of once per node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Slabs {
    pub offsets: [usize; 4],
    pub weights: [f64; 4],
    pub used: usize,
}

/// A field the stencil reads: a slice, or a solver's view of one (the sweeping solver reads its
/// own block's values as it writes them and the other blocks' from the last sweep).
pub(crate) trait Field {
    /// The value at node index `k`.
    fn at(&self, k: usize) -> f64;
}

impl Field for [f64] {
    #[inline(always)]
    fn at(&self, k: usize) -> f64 {
        self[k]
    }
}

impl Slabs {
    /// A field of one plane (the classical game's).
    pub const PLANE: Self = Self { offsets: [0; 4], weights: [1.0, 0.0, 0.0, 0.0], used: 1 };
}

impl HalfGrid {
    /// The half grid of `nodes` a side (odd) over `[−extent, extent]`.
    pub fn new(nodes: usize, extent: f64, rounding: Rounding) -> Self {
        let dx = 2.0 * extent / (nodes - 1) as f64;
        Self { nx: nodes, ny: (nodes - 1) / 2 + 1, dx, extent, rounding, inv_dx: 1.0 / dx }
    }

    /// `u` in spacings (the grid's [`Rounding`]).
    #[inline(always)]
    fn spacings(&self, u: f64) -> f64 {
        match self.rounding {
            Rounding::Divide => u / self.dx,
            Rounding::Reciprocal => u * self.inv_dx,
        }
    }
    /// x of column `i`.
    pub fn x(&self, i: usize) -> f64 {
        -self.extent + i as f64 * self.dx
    }
    /// y of row `j`.
    pub fn y(&self, j: usize) -> f64 {
        j as f64 * self.dx
    }
    /// Index of node `(i, j)`.
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }
    /// Nodes of the half plane.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }
    /// Whether the grid has no nodes (never: the solvers validate their node counts).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cell of `z`, mirrored for `y < 0` and clamped to the grid (the boundary policy of the
    /// module docs).
    #[inline(always)]
    pub(crate) fn cell(&self, z: [f64; 2]) -> Cell {
        let fx = self.spacings(z[0] + self.extent).clamp(0.0, (self.nx - 1) as f64);
        let fy = self.spacings(z[1].abs()).clamp(0.0, (self.ny - 1) as f64);
        // fx, fy ≥ 0 after the clamp: truncation is the floor (and needs no library call).
        let i = (fx as usize).min(self.nx - 2);
        let j = (fy as usize).min(self.ny - 2);
        Cell { k: self.index(i, j), a: fx - i as f64, b: fy - j as f64, mirrored: z[1] < 0.0 }
    }

    /// Whether `z`'s cell has a whole cell of nodes around it (the 4×4 patch of a centred
    /// difference lies on the grid, unclamped; on the first row, `|y| < dx`, the row below is
    /// row 1 by the mirror symmetry).
    #[inline(always)]
    pub(crate) fn interior(&self, z: [f64; 2]) -> bool {
        let (fx, fy) = ((z[0] + self.extent) / self.dx, z[1].abs() / self.dx);
        fx >= 1.0 && fx < (self.nx - 2) as f64 && fy < (self.ny - 2) as f64
    }

    /// The bilinear stencil at `z`: the four node indices and weights.
    pub(crate) fn stencil(&self, z: [f64; 2]) -> ([usize; 4], [f64; 4]) {
        let Cell { k, a, b, .. } = self.cell(z);
        ([k, k + 1, k + self.nx, k + self.nx + 1], [(1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b])
    }

    /// The multilinear interpolant of a field at a point: bilinear in the plane cell, blended
    /// over the slabs. One slab of weight 1 is the plane's bilinear value to the bit.
    #[inline(always)]
    pub(crate) fn value<F: Field + ?Sized>(&self, f: &F, cell: Cell, slabs: &Slabs) -> f64 {
        let (nx, Cell { k, a, b, .. }) = (self.nx, cell);
        let one = |o: usize, wt: f64| {
            let k = o + k;
            let (f00, f10, f01, f11) = (f.at(k), f.at(k + 1), f.at(k + nx), f.at(k + nx + 1));
            wt * ((1.0 - b) * ((1.0 - a) * f00 + a * f10) + b * ((1.0 - a) * f01 + a * f11))
        };
        let (o, w) = (&slabs.offsets, &slabs.weights);
        // The slab count fixed in each arm, so that the sum unrolls.
        match slabs.used {
            1 => one(o[0], w[0]),
            2 => 0.0 + one(o[0], w[0]) + one(o[1], w[1]),
            _ => 0.0 + one(o[0], w[0]) + one(o[1], w[1]) + one(o[2], w[2]) + one(o[3], w[3]),
        }
    }

    /// The interpolant's plane gradient at a point, as [`HalfGrid::value`] (`∂/∂y` negated where
    /// the point is mirrored), m⁻¹ times the field's unit.
    #[inline(always)]
    pub(crate) fn gradient<F: Field + ?Sized>(&self, f: &F, cell: Cell, slabs: &Slabs) -> [f64; 2] {
        let (nx, Cell { k, a, b, mirrored }) = (self.nx, cell);
        let (mut gx, mut gy) = (0.0, 0.0);
        for (&o, &wt) in slabs.offsets[..slabs.used].iter().zip(&slabs.weights[..slabs.used]) {
            let k = o + k;
            let (f00, f10, f01, f11) = (f.at(k), f.at(k + 1), f.at(k + nx), f.at(k + nx + 1));
            gx += wt * ((1.0 - b) * (f10 - f00) + b * (f11 - f01));
            gy += wt * ((1.0 - a) * (f01 - f00) + a * (f11 - f10));
        }
        [self.spacings(gx), self.spacings(gy) * if mirrored { -1.0 } else { 1.0 }]
    }

    /// Whether `z` lies inside the grid.
    pub fn contains(&self, z: [f64; 2]) -> bool {
        z[0].abs() <= self.extent && z[1].abs() <= self.extent
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_interpolant_is_exact_for_bilinear_fields_and_mirrors_across_the_axis() {
        // f = 1 + 2x + 3|y| + 0.5·x·|y| is bilinear in every cell of the half grid, so its
        // interpolant is f itself, and its gradient is (2 + 0.5|y|, ±(3 + 0.5x)).
        let g = HalfGrid::new(21, 2.0, Rounding::Divide);
        let f: Vec<f64> = (0..g.ny)
            .flat_map(|j| (0..g.nx).map(move |i| (i, j)))
            .map(|(i, j)| {
                let (x, y) = (g.x(i), g.y(j));
                1.0 + 2.0 * x + 3.0 * y + 0.5 * x * y
            })
            .collect();
        for z in [[0.33, 0.71], [-1.9, 1.2], [0.33, -0.71], [1.99, -1.99], [0.0, 0.0]] {
            let c = g.cell(z);
            let (x, y) = (z[0], z[1].abs());
            let exact = 1.0 + 2.0 * x + 3.0 * y + 0.5 * x * y;
            assert!((g.value(&f[..], c, &Slabs::PLANE) - exact).abs() < 1e-12, "{z:?}");
            let [gx, gy] = g.gradient(&f[..], c, &Slabs::PLANE);
            let sign = if z[1] < 0.0 { -1.0 } else { 1.0 };
            assert!((gx - (2.0 + 0.5 * y)).abs() < 1e-9 && (gy - sign * (3.0 + 0.5 * x)).abs() < 1e-9, "{z:?}");
        }
        // Beyond the edges the edge value holds.
        let (edge, beyond) = (g.cell([2.0, 1.0]), g.cell([5.0, 1.0]));
        assert_eq!(g.value(&f[..], edge, &Slabs::PLANE), g.value(&f[..], beyond, &Slabs::PLANE));
    }

    #[test]
    fn slabs_blend_planes_linearly() {
        // Two planes, f and f + 10: a half-and-half blend is f + 5 at every point.
        let g = HalfGrid::new(11, 1.0, Rounding::Reciprocal);
        let plane: Vec<f64> = (0..g.len()).map(|n| (n as f64 * 0.37).sin()).collect();
        let mut f = plane.clone();
        f.extend(plane.iter().map(|v| v + 10.0));
        let half = Slabs { offsets: [0, g.len(), 0, 0], weights: [0.5, 0.5, 0.0, 0.0], used: 2 };
        for z in [[0.13, 0.4], [-0.77, -0.2]] {
            let c = g.cell(z);
            let (v, v0) = (g.value(&f[..], c, &half), g.value(&f[..], c, &Slabs::PLANE));
            assert!((v - (v0 + 5.0)).abs() < 1e-12);
            let (gr, g0) = (g.gradient(&f[..], c, &half), g.gradient(&f[..], c, &Slabs::PLANE));
            assert!((gr[0] - g0[0]).abs() < 1e-9 && (gr[1] - g0[1]).abs() < 1e-9);
        }
    }
}
