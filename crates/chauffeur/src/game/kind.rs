//! The game of kind (Isaacs): is capture guaranteed from every start?
//!
//! With `γ = w2/w1 < 1`, capture is guaranteed from every start iff
//! `l/R > √(1 − γ²) + γ·arcsin γ − 1` (Isaacs, *Differential Games*, §9.1). For small `γ` the
//! right side is `1 − γ²/2 + γ² − 1 + O(γ⁴) = γ²/2 + O(γ⁴)`.

/// The critical capture-radius ratio `√(1 − γ²) + γ·arcsin γ − 1`.
pub fn critical_capture_ratio(gamma: f64) -> f64 {
    (1.0 - gamma * gamma).sqrt() + gamma * gamma.asin() - 1.0
}

/// Whether capture is guaranteed from every start for speed ratio `γ` and `l/R`.
pub fn capture_guaranteed(gamma: f64, l_over_r: f64) -> bool {
    l_over_r > critical_capture_ratio(gamma)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_gamma_limit_is_half_gamma_squared() {
        for g in [1e-3, 1e-2, 3e-2] {
            let c = critical_capture_ratio(g);
            // Next term of the expansion is γ⁴/24·(…): relative error O(γ²).
            assert!((c / (0.5 * g * g) - 1.0).abs() < g * g, "{g}: {c}");
        }
        assert!(critical_capture_ratio(0.0).abs() < 1e-15);
        // Increasing in γ: a faster evader needs a larger capture radius.
        assert!(critical_capture_ratio(0.5) > critical_capture_ratio(0.25));
    }
}
