//! The linear-saturated traction curve: `F(S) = clamp(k·S, −D, D) + Sv`.
//!
//! Not in the paper: a second tyre model (`surface.tyre = "linear-saturated"`,
//! [`super::TyreModel`]) for the question "how much of a result is the Magic Formula's shape?".
//! Through a Magic Formula's coefficients the curve takes the formula's slope at zero slip (its
//! cornering or longitudinal stiffness `k = B·C·D`) and its peak `D` (so the traction limit
//! `μ·F_z`, and with it every game under the traction limit, is the same), and does not fall
//! beyond the peak: it is flat from the corner slip `S* = D/k = 1/(B·C)` on, where the Magic
//! Formula falls towards `D·sin(C·π/2)`; `E` does not enter. It is the brush model's limit of a
//! stiff contact patch that slides all at once, and the curve many pursuit–evasion and
//! path-following papers assume when they bound the lateral acceleration.

/// The force and its slope `dF/dS` at slip `s` for stiffness `k`, peak factor `d` and shift
/// `sv`: `k·s + Sv` and `k` inside the corner, `±D + Sv` and `0` beyond (NaN for a NaN slip).
#[inline]
pub fn force_and_slope(k: f64, s: f64, d: f64, sv: f64) -> (f64, f64) {
    let f = k * s;
    if f.abs() > d { (d.copysign(f) + sv, 0.0) } else { (f + sv, k) }
}

/// The slip at the corner, `D/k` (∞ for a curve of zero stiffness).
pub fn corner_slip(k: f64, d: f64) -> f64 {
    if k > 0.0 { d / k } else { f64::INFINITY }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curve_is_odd_continuous_at_its_corner_and_flat_beyond() {
        let (k, d) = (780.0, 50.0);
        let corner = corner_slip(k, d);
        for s in [0.3 * corner, corner, 2.0 * corner, 10.0] {
            assert_eq!(force_and_slope(k, -s, d, 0.0).0, -force_and_slope(k, s, d, 0.0).0);
        }
        assert!((force_and_slope(k, corner, d, 0.0).0 - d).abs() < 1e-12 * d);
        assert_eq!(force_and_slope(k, 0.5, 1000.0, 0.0), (390.0, k));
        assert_eq!(force_and_slope(k, 2.0 * corner, d, 1.5), (d + 1.5, 0.0));
        assert!(force_and_slope(k, f64::NAN, d, 0.0).0.is_nan());
        assert_eq!(corner_slip(0.0, d), f64::INFINITY);
    }
}
