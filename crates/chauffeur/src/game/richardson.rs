//! Error estimates of a game's value from three grids: Richardson extrapolation, with the one
//! coarsening rule every game's estimate uses.

use super::SolverError;
use serde::Serialize;

/// The node count of an axis `k` times halved: `(n − 1)/2ᵏ + 1`, made odd (so that an axis
/// with a node at 0 keeps it). An estimate compares a grid with its halves `k = 1` and `k = 2`.
pub fn coarsened_nodes(n: usize, k: u32) -> usize {
    (((n - 1) >> k) + 1) | 1
}

/// The estimate of a value from the finest grid's `(value, spacing)` and `coarse(k)`, the same
/// on the grid halved `k` times ([`coarsened_nodes`]), solved for `k = 2` and then `k = 1`.
pub fn estimate(
    finest: (f64, f64),
    coarse: impl Fn(u32) -> Result<(f64, f64), SolverError>,
) -> Result<RichardsonEstimate, SolverError> {
    let (tq, hq) = coarse(2)?;
    let (tm, hm) = coarse(1)?;
    Ok(richardson([tq, tm, finest.0], [hq, hm, finest.1]))
}

/// A value at a point from two or three grids, with its Richardson error estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RichardsonEstimate {
    /// The values on the grids, coarsest first.
    pub values: [f64; 3],
    /// Spacings of the grids, m.
    pub spacings: [f64; 3],
    /// Observed order `log2((T_h − T_h/2)/(T_h/2 − T_h/4))`, or 1 assumed with two grids.
    pub order: f64,
    /// Extrapolated value.
    pub extrapolated: f64,
    /// Error estimate of the finest value, `|T_fine − T_extrapolated|`.
    pub error: f64,
}

/// Richardson extrapolation from values on grids of spacing `h`, `h/2`, `h/4`. The observed order
/// is clamped to [0.3, 2] (non-asymptotic data would otherwise give nonsense).
pub fn richardson(values: [f64; 3], spacings: [f64; 3]) -> RichardsonEstimate {
    let [a, b, c] = values;
    let ratio = (a - b) / (b - c);
    let order = if ratio.is_finite() && ratio > 0.0 { ratio.log2().clamp(0.3, 2.0) } else { 1.0 };
    let extrapolated = c + (c - b) / (2f64.powf(order) - 1.0);
    RichardsonEstimate { values, spacings, order, extrapolated, error: (c - extrapolated).abs() }
}
