//! The half grid of the game's fields: `x ∈ [−L, L]`, `y ∈ [0, L]`, mirrored for `y < 0`
//! (`T(x, −y) = T(x, y)`), and the one bilinear stencil every interpolation of a field uses.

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
}

/// Where a point falls on the half grid: the index `k` of its cell's lower-left node and its
/// offsets `(a, b) ∈ [0, 1]²` in the cell along x and `|y|`. The cell's nodes are `k`, `k + 1`,
/// `k + nx`, `k + nx + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cell {
    pub k: usize,
    pub a: f64,
    pub b: f64,
}

impl HalfGrid {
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

    /// The cell of `z`, mirrored for `y < 0` and clamped to the grid (beyond the edges the edge
    /// values hold).
    #[inline(always)]
    pub(crate) fn cell(&self, z: [f64; 2]) -> Cell {
        let fx = ((z[0] + self.extent) / self.dx).clamp(0.0, (self.nx - 1) as f64);
        let fy = (z[1].abs() / self.dx).clamp(0.0, (self.ny - 1) as f64);
        // fx, fy ≥ 0 after the clamp: truncation is the floor (and needs no library call).
        let i = (fx as usize).min(self.nx - 2);
        let j = (fy as usize).min(self.ny - 2);
        Cell { k: self.index(i, j), a: fx - i as f64, b: fy - j as f64 }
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
        let Cell { k, a, b } = self.cell(z);
        ([k, k + 1, k + self.nx, k + self.nx + 1], [(1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b])
    }

    /// Whether `z` lies inside the grid.
    pub fn contains(&self, z: [f64; 2]) -> bool {
        z[0].abs() <= self.extent && z[1].abs() <= self.extent
    }
}
