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

/// Whether three grids' values are in the asymptotic range, where their Richardson
/// extrapolation means something. Outside it the estimate reports no extrapolation
/// ([`RichardsonEstimate::extrapolation`] is `None`) and says why.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The values converge at an order the schemes show (within [`ORDER_RANGE`]) and the
    /// extrapolation lies within the bounds the game gives.
    Asymptotic,
    /// A grid's value is infinite: the state is not reached on that grid.
    Unreached,
    /// The differences between the grids change sign or vanish: no order can be observed.
    NotMonotone,
    /// The observed order is outside [`ORDER_RANGE`]: the grids are too coarse.
    OrderOutOfRange,
    /// The extrapolation lies outside the bounds the game itself gives
    /// ([`RichardsonEstimate::bounded`]).
    OutsideBounds,
}

impl Verdict {
    /// What it means, in a sentence fragment for a terminal or a report.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Asymptotic => "in the asymptotic range",
            Self::Unreached => "a coarser grid does not reach the state (infinite value)",
            Self::NotMonotone => "the grids' differences change sign: no order can be observed",
            Self::OrderOutOfRange => "the observed order is far from the scheme's: the grids are too coarse",
            Self::OutsideBounds => "the extrapolation falls outside the bounds the game gives",
        }
    }
}

/// The observed orders taken as asymptotic: the semi-Lagrangian schemes' error goes as
/// `h + Δx²/h` (order 1 at a fixed Courant number, up to 2 where the interpolation dominates);
/// an order below 0.3 or above 3 means the grids are not yet in that regime.
pub const ORDER_RANGE: (f64, f64) = (0.3, 3.0);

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
    /// Whether the grids are in the asymptotic range: where they are not, `extrapolated` and
    /// `error` are not estimates (read them through [`RichardsonEstimate::extrapolation`]).
    pub verdict: Verdict,
}

impl RichardsonEstimate {
    /// The extrapolated value and its error estimate, if the grids are in the asymptotic range.
    pub fn extrapolation(&self) -> Option<(f64, f64)> {
        (self.verdict == Verdict::Asymptotic).then_some((self.extrapolated, self.error))
    }

    /// The estimate checked against bounds the game gives on its true value: an extrapolation
    /// below `lower` or above `upper` is not asymptotic ([`Verdict::OutsideBounds`]).
    pub fn bounded(mut self, lower: f64, upper: f64) -> Self {
        if self.verdict == Verdict::Asymptotic && !(self.extrapolated >= lower && self.extrapolated <= upper) {
            self.verdict = Verdict::OutsideBounds;
        }
        self
    }
}

/// Richardson extrapolation from values on grids of spacing `h`, `h/2`, `h/4`. The observed order
/// is clamped to [0.3, 2] (non-asymptotic data would otherwise give nonsense).
pub fn richardson(values: [f64; 3], spacings: [f64; 3]) -> RichardsonEstimate {
    let [a, b, c] = values;
    let ratio = (a - b) / (b - c);
    let observed = ratio.log2();
    let order = if ratio.is_finite() && ratio > 0.0 { observed.clamp(0.3, 2.0) } else { 1.0 };
    let extrapolated = c + (c - b) / (2f64.powf(order) - 1.0);
    let verdict = if !values.iter().all(|v| v.is_finite()) {
        Verdict::Unreached
    } else if !(ratio.is_finite() && ratio > 0.0) {
        Verdict::NotMonotone
    } else if !(ORDER_RANGE.0..=ORDER_RANGE.1).contains(&observed) {
        Verdict::OrderOutOfRange
    } else {
        Verdict::Asymptotic
    };
    RichardsonEstimate { values, spacings, order, extrapolated, error: (c - extrapolated).abs(), verdict }
}

#[cfg(test)]
mod tests {
    use super::*;

    const H: [f64; 3] = [0.4, 0.2, 0.1];

    #[test]
    fn a_first_order_sequence_is_asymptotic_and_extrapolates_to_its_limit() {
        // T(h) = 5 + 2h: order 1, limit 5.
        let r = richardson(H.map(|h| 5.0 + 2.0 * h), H);
        assert_eq!(r.verdict, Verdict::Asymptotic);
        assert!((r.order - 1.0).abs() < 1e-12 && (r.extrapolated - 5.0).abs() < 1e-12, "{r:?}");
        let (x, e) = r.extrapolation().unwrap();
        assert!((x - 5.0).abs() < 1e-12 && (e - 0.2).abs() < 1e-12);
        // Within bounds it stays; a bound it breaks says so.
        assert_eq!(r.bounded(4.0, 5.2).verdict, Verdict::Asymptotic);
        assert_eq!(r.bounded(5.1, 6.0).verdict, Verdict::OutsideBounds);
        assert_eq!(r.bounded(5.1, 6.0).extrapolation(), None);
    }

    #[test]
    fn grids_outside_the_asymptotic_range_give_no_extrapolation() {
        // An unreached coarse grid (the traction game's coarse variant B at the paper's start).
        assert_eq!(richardson([f64::INFINITY, 2.2, 2.0], H).verdict, Verdict::Unreached);
        // Differences of opposite signs.
        assert_eq!(richardson([2.0, 2.3, 2.1], H).verdict, Verdict::NotMonotone);
        assert_eq!(richardson([2.0, 2.0, 2.0], H).verdict, Verdict::NotMonotone);
        // Order 5: the first step's change 32 times the second's.
        assert_eq!(richardson([5.0 + 32.0 * 0.01, 5.0 + 0.01, 5.0], H).verdict, Verdict::OrderOutOfRange);
        for r in [richardson([f64::INFINITY, 2.2, 2.0], H), richardson([2.0, 2.3, 2.1], H)] {
            assert_eq!(r.extrapolation(), None);
            // A bound does not make it asymptotic.
            assert_ne!(r.bounded(f64::NEG_INFINITY, f64::INFINITY).verdict, Verdict::Asymptotic);
        }
    }
}
