//! Trigonometry on a short range, for the models' hot paths: the Magic Formula's `sin` and `cos`
//! of `C·atan(z)` (eq. 6), and the integrator stages' headings, a small turn away from the
//! step's start.
//!
//! Written by hand because the library's `sin_cos` is general-purpose: most of its cost is the
//! range reduction that these bounded arguments never need, and on the integrator's critical
//! path its latency showed up (a 10-s Stage 3 run: 10.9 → 9.1 ms with the tyre forces on this
//! routine).

/// `(−1)^k/(2k + 1)!` and `(−1)^k/(2k)!` for `k = 0…12`: the Taylor coefficients of sin and cos.
const SIN_COS_TAYLOR: ([f64; 13], [f64; 13]) = {
    let (mut s, mut c) = ([0.0; 13], [0.0; 13]);
    let mut fact = 1.0; // n!
    let mut n = 0;
    while n <= 25 {
        if n > 0 {
            fact *= n as f64;
        }
        let sign = if (n / 2) % 2 == 0 { 1.0 } else { -1.0 };
        if n % 2 == 1 {
            s[n / 2] = sign / fact;
        } else if n / 2 < 13 {
            c[n / 2] = sign / fact;
        }
        n += 1;
    }
    (s, c)
};

/// Where [`sin_cos_bounded`] uses its series.
const SERIES_LIMIT: f64 = 2.4;

/// `(sin x, cos x)`. For `|x| ≤ 2.4` by the Taylor series to `x²⁵` and `x²⁴` (Horner in `x²`;
/// the first omitted terms are below 2·10⁻¹⁶ there), beyond by the library's `sin_cos`. The Magic
/// Formula's argument `C·atan(z)` lies within `C·π/2`, which is inside the series' range for every
/// `C ≤ 1.5`; it needs none of the range reduction that makes the general routine about three
/// times as costly (the tyre forces are evaluated five times per control sample).
#[inline]
pub fn sin_cos_bounded(x: f64) -> (f64, f64) {
    if x.abs() > SERIES_LIMIT {
        return x.sin_cos();
    }
    // Estrin's scheme in y = x²: a short dependency chain (the Magic Formula sits on the
    // integrator's critical path), rather than Horner's twelve dependent steps.
    let y = x * x;
    let (y2, (ks, kc)) = (y * y, &SIN_COS_TAYLOR);
    let y4 = y2 * y2;
    let y8 = y4 * y4;
    let poly = |k: &[f64; 13]| {
        let a = |i: usize| k[i] + k[i + 1] * y;
        let b0 = a(0) + a(2) * y2;
        let b1 = a(4) + a(6) * y2;
        let b2 = a(8) + a(10) * y2;
        (b0 + b1 * y4) + (b2 + k[12] * y4) * y8
    };
    let (s, c) = (poly(ks), poly(kc));
    (s * x, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounded_sin_cos_matches_the_library_to_round_off() {
        // Across the series' range and either side of its limit (where the library takes over).
        let mut worst: f64 = 0.0;
        for k in -3000..=3000 {
            let x = 3.0 * k as f64 / 3000.0;
            let ((s, c), (s0, c0)) = (sin_cos_bounded(x), x.sin_cos());
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        // A few ulp of numbers ≤ 1: Horner's rounding over terms up to x³/6 ≈ 2.3.
        assert!(worst < 2e-15, "worst {worst:e}");
    }
}
