//! Magic-Formula traction (eq. 6 of the paper).
//!
//! `F(S) = D·sin(C·atan(B·S + E·(atan(B·S) − B·S))) + Sv`, Pacejka's form with the paper's
//! `K1 = D`, `K2 = C`, `K3 = B`, `K4 = E` (docs/paper-notes.md). The peak factor scales with the friction
//! coefficient and the normal load: `D = μ·Fz`. `S` is the slip ratio (longitudinal force) or the
//! slip angle in radians (lateral force).
//!
//! With positive coefficients and `Sv = 0` the formula is odd in `S` and returns a force with the
//! sign of its argument; the plant (see [`crate::frame`]) applies the physical sign.
//!
//! # Default coefficients
//!
//! The paper gives none (Fig. 3 shows only the shape), so the defaults are chosen to match that
//! shape: a peak of `μ·Fz`, reached at a moderate slip, falling slowly beyond it.
//!
//! * **Lateral** ([`MagicFormula::LATERAL`]): `B = 12 rad⁻¹`, `C = 1.3`, `E = −0.5`, `Sv = 0`.
//!   `C = 1.3` is Pacejka's customary lateral shape factor; the large-slip asymptote is
//!   `D·sin(C·π/2) ≈ 0.89·D`, a slow fall. The peak lies at `sa ≈ 0.174 rad (10°)`, typical of a
//!   small rubber-tyred wheel on a slippery floor. On μ = 0.3 with the paper's 17 kg robot the
//!   total peak is `μ·M·g ≈ 50 N`, just inside the paper's bound `F3r = −57 N`.
//! * **Longitudinal** ([`MagicFormula::LONGITUDINAL`]): `B = 12`, `C = 1.5`, `E = 0`, `Sv = 0`:
//!   the peak at a slip ratio of ≈ 0.144, the asymptote `sin(0.75π) ≈ 0.71·D`, the classic shape
//!   of a longitudinal curve that falls more steeply beyond its peak than the lateral one.
//!
//! Both can be replaced in a scenario (`surface.lateral`, `surface.longitudinal`).
//!
//! # Tyre models
//!
//! [`TyreModel`] chooses the curve through the coefficients (`surface.tyre`): the Magic Formula
//! (the default, the paper's), or the linear-saturated curve of [`saturated`], which keeps the
//! Magic Formula's slope at zero and its peak. A new model is one file here and one value of
//! the enum; the plant, the controllers' models and the games reach the curve only through
//! [`TyreModel`].

pub mod saturated;

use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// The traction curve through a [`MagicFormula`]'s coefficients (scenario key `surface.tyre`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TyreModel {
    /// Pacejka's Magic Formula (eq. 6), [`MagicFormula::force`].
    #[default]
    MagicFormula,
    /// `clamp(B·C·D·S, −D, D) + Sv`: the formula's slope at zero and its peak, no fall beyond
    /// ([`saturated`]).
    LinearSaturated,
}

impl TyreModel {
    /// The force, N, at slip `s` on `curve` for peak factor `d`.
    #[inline]
    pub fn force(self, curve: &MagicFormula, s: f64, d: f64) -> f64 {
        match self {
            Self::MagicFormula => curve.force(s, d),
            Self::LinearSaturated => saturated::force_and_slope(curve.stiffness(d), s, d, curve.sv).0,
        }
    }

    /// The force and its slope `dF/dS` at slip `s`.
    #[inline]
    pub fn force_and_slope(self, curve: &MagicFormula, s: f64, d: f64) -> (f64, f64) {
        match self {
            Self::MagicFormula => curve.force_and_slope(s, d),
            Self::LinearSaturated => saturated::force_and_slope(curve.stiffness(d), s, d, curve.sv),
        }
    }

    /// The slip at which the curve first reaches its peak (∞ if it never does).
    pub fn peak_slip(self, curve: &MagicFormula) -> f64 {
        match self {
            Self::MagicFormula => curve.peak_slip(),
            Self::LinearSaturated => saturated::corner_slip(curve.stiffness(1.0), 1.0),
        }
    }
}

/// The shape coefficients of the Magic Formula; the peak factor `D` is supplied per call
/// (it is `μ·Fz`, see [`MagicFormula::peak_factor`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MagicFormula {
    /// Stiffness factor `B` (paper's `K3`), per unit slip (per radian for slip angle). Must be > 0.
    #[serde(rename = "B")]
    pub b: f64,
    /// Shape factor `C` (paper's `K2`), in (1, 2): above 1 the curve has a peak.
    #[serde(rename = "C")]
    pub c: f64,
    /// Curvature factor `E` (paper's `K4`), below 1 so the curve is single-peaked.
    #[serde(rename = "E")]
    pub e: f64,
    /// Vertical shift `Sv`, N (paper's `S_v`). 0 keeps the curve odd; usually 0.
    #[serde(rename = "Sv")]
    pub sv: f64,
}

/// A Magic-Formula table of a scenario file in which any coefficient may be left out: the
/// missing ones take the defaults of the curve it describes ([`MagicFormula::LATERAL`] or
/// [`MagicFormula::LONGITUDINAL`]), so that `[surface.lateral] B = 8` changes only `B`.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct PartialMagicFormula {
    #[serde(rename = "B")]
    b: Option<f64>,
    #[serde(rename = "C")]
    c: Option<f64>,
    #[serde(rename = "E")]
    e: Option<f64>,
    #[serde(rename = "Sv")]
    sv: Option<f64>,
}

impl PartialMagicFormula {
    fn over(self, d: MagicFormula) -> MagicFormula {
        MagicFormula {
            b: self.b.unwrap_or(d.b),
            c: self.c.unwrap_or(d.c),
            e: self.e.unwrap_or(d.e),
            sv: self.sv.unwrap_or(d.sv),
        }
    }
}

/// Deserializes lateral coefficients, the missing ones from [`MagicFormula::LATERAL`].
pub(crate) fn lateral_or_default<'de, D: serde::Deserializer<'de>>(d: D) -> Result<MagicFormula, D::Error> {
    PartialMagicFormula::deserialize(d).map(|p| p.over(MagicFormula::LATERAL))
}

/// Deserializes longitudinal coefficients, the missing ones from [`MagicFormula::LONGITUDINAL`].
pub(crate) fn longitudinal_or_default<'de, D: serde::Deserializer<'de>>(d: D) -> Result<MagicFormula, D::Error> {
    PartialMagicFormula::deserialize(d).map(|p| p.over(MagicFormula::LONGITUDINAL))
}

impl MagicFormula {
    /// Default lateral coefficients (see the module docs for the reasoning).
    pub const LATERAL: MagicFormula = MagicFormula { b: 12.0, c: 1.3, e: -0.5, sv: 0.0 };
    /// Default longitudinal coefficients (see the module docs for the reasoning).
    pub const LONGITUDINAL: MagicFormula = MagicFormula { b: 12.0, c: 1.5, e: 0.0, sv: 0.0 };

    /// The peak factor `D = μ·Fz`, N, for friction coefficient `mu` and normal load `fz` (N).
    pub fn peak_factor(mu: f64, fz: f64) -> f64 {
        mu * fz
    }

    /// The inner argument `z(S) = B·S + E·(atan(B·S) − B·S)`.
    #[inline]
    fn z(&self, s: f64) -> f64 {
        let bs = self.b * s;
        // E = 0 (the default longitudinal shape) needs no second arctangent.
        if self.e == 0.0 { bs } else { bs + self.e * (bs.atan() - bs) }
    }

    /// `dz/dS`.
    fn dz(&self, s: f64) -> f64 {
        let bs = self.b * s;
        self.b * (1.0 - self.e + self.e / (1.0 + bs * bs))
    }

    /// `(sin(C·atan z), cos(C·atan z))`: the shape of the curve and of its slope.
    ///
    /// For `C = 3/2` (the default longitudinal shape) this is computed exactly by identities,
    /// with two square roots and a division instead of an arctangent and a `sin_cos` (which are
    /// most of a run's cost): with `θ = atan z ∈ (−π/2, π/2)`, `cos θ = 1/√(1 + z²)`,
    /// `sin θ = z·cos θ`; the half angle lies in `(−π/4, π/4)`, so `cos(θ/2) = √((1 + cos θ)/2)`
    /// and `sin(θ/2) = sin θ/(2·cos(θ/2))` (no cancellation at small `z`); then
    /// `sin(3θ/2) = sin θ·cos(θ/2) + cos θ·sin(θ/2)` and
    /// `cos(3θ/2) = cos θ·cos(θ/2) − sin θ·sin(θ/2)`. The two forms agree to a few ulps (test).
    #[inline]
    fn shape(&self, z: f64) -> (f64, f64) {
        if self.c != 1.5 {
            return (self.c * z.atan()).sin_cos();
        }
        // cos θ and sin θ without overflowing z² for large |z|.
        let (cos, sin) = if z.abs() <= 1.0 {
            let cos = 1.0 / (1.0 + z * z).sqrt();
            (cos, z * cos)
        } else {
            let q = 1.0 / z.abs();
            let root = (1.0 + q * q).sqrt();
            (q / root, (1.0 / root).copysign(z))
        };
        let ch = (0.5 * (1.0 + cos)).sqrt();
        let sh = sin / (2.0 * ch);
        (sin * ch + cos * sh, cos * ch - sin * sh)
    }

    /// The traction force `F(S)`, N, for peak factor `d` (N).
    pub fn force(&self, s: f64, d: f64) -> f64 {
        d * self.shape(self.z(s)).0 + self.sv
    }

    /// The slope `dF/dS`, N per unit slip, for peak factor `d`.
    pub fn slope(&self, s: f64, d: f64) -> f64 {
        let z = self.z(s);
        d * self.shape(z).1 * self.c / (1.0 + z * z) * self.dz(s)
    }

    /// The force and its slope together (one arctangent and one `sin_cos` fewer than calling
    /// [`MagicFormula::force`] and [`MagicFormula::slope`] apart).
    #[inline]
    pub fn force_and_slope(&self, s: f64, d: f64) -> (f64, f64) {
        let z = self.z(s);
        let (sn, cs) = self.shape(z);
        (d * sn + self.sv, d * cs * self.c / (1.0 + z * z) * self.dz(s))
    }

    /// The slope at zero slip `B·C·D` (the largest slope of the curve for `E ≤ 1`).
    pub fn stiffness(&self, d: f64) -> f64 {
        self.b * self.c * d
    }

    /// Solves `z(S) = target` for `S ≥ 0` (z is strictly increasing for `E < 1`).
    fn solve_z(&self, target: f64) -> f64 {
        // Newton from the linear guess, safeguarded by bisection on a bracket.
        let mut lo = 0.0;
        let mut hi = target / (self.b * (1.0 - self.e).min(1.0)).max(f64::MIN_POSITIVE) + 1.0;
        while self.z(hi) < target {
            hi *= 2.0;
        }
        let mut s = target / self.b;
        for _ in 0..100 {
            let f = self.z(s) - target;
            if f.abs() <= 1e-15 * target.max(1.0) {
                break;
            }
            if f > 0.0 {
                hi = s;
            } else {
                lo = s;
            }
            let step = s - f / self.dz(s);
            s = if step > lo && step < hi { step } else { 0.5 * (lo + hi) };
        }
        s
    }

    /// The slip at the peak of the curve, `S* > 0` (∞ if `C ≤ 1`: no peak).
    pub fn peak_slip(&self) -> f64 {
        if self.c <= 1.0 {
            return f64::INFINITY;
        }
        self.solve_z((FRAC_PI_2 / self.c).tan())
    }

    /// The force at the peak, `D + Sv`, N.
    pub fn peak_force(&self, d: f64) -> f64 {
        d + self.sv
    }

    /// The inverse on the stable (rising) branch: the slip `S` in `[−S*, S*]` with
    /// `F(S) = f`. `None` if `|f − Sv|` exceeds the peak `d` (the force is unreachable).
    pub fn inverse_stable(&self, f: f64, d: f64) -> Option<f64> {
        let q = (f - self.sv) / d;
        if !q.is_finite() || q.abs() > 1.0 {
            return None;
        }
        // sin(C·atan z) = q on the rising branch ⇔ atan z = asin(q)/C.
        let z = (q.abs().asin() / self.c).tan();
        Some(q.signum() * self.solve_z(z))
    }
}

/// A lateral curve's shape `sin(C·atan z(atan q))` as a function of `q = tan(sa)`, the slip
/// angle's tangent (what the plant computes first: `η̇/D(v)`), by piecewise cubic Hermite
/// interpolation: the same function as [`MagicFormula::force`] of `atan q`, without its two
/// arctangents and its sine (three of a model evaluation's four transcendental calls).
///
/// The argument is mapped onto `s = κq/(1 + κ|q|) ∈ (−1, 1)` with `κ = B` (no transcendental
/// call; the curve's bend, `q ≈ 1/B`, falls near `|s| = 1/2`; `q = ±∞` is `s = ±1`, the
/// asymptote), cut into [`ShapeTable::INTERVALS`] equal intervals with a node at `s = 0` (where
/// `q(s)` has a jump in its second derivative). On each interval the cubic matches the shape and
/// its exact derivative `d/ds` at both ends, so its error is at most `Δs⁴/384·max|f⁗|`: for the
/// default lateral curve (`B = 12`) under `3·10⁻¹³` of the peak over `q ∈ ℝ` (measured
/// `1.9·10⁻¹³`), checked against the formula on a dense sweep (tests). Hand-written: an interpolation
/// crate would add a dependency for twenty lines, and this one is tied to the curve's own
/// derivative and map.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeTable {
    /// The curve it tabulates (`Sv` and the peak factor are applied by the caller).
    pub curve: MagicFormula,
    /// Per interval, the cubic's coefficients in the local `t ∈ [0, 1]`.
    coefficients: Vec<[f64; 4]>,
    /// The map's scale `κ`.
    kappa: f64,
}

impl ShapeTable {
    /// Intervals over `s ∈ [−1, 1]` (even, so that `s = 0` is a node).
    pub const INTERVALS: usize = 4096;

    /// The table of a curve: three transcendental calls per node, on half the nodes; the other
    /// half are their mirror images (`cargo bench -p chauffeur --bench plant -- shape_table`).
    pub fn new(curve: &MagicFormula) -> Self {
        let n = Self::INTERVALS;
        let hs = 2.0 / n as f64;
        let kappa = Self::scale(curve);
        // The shape is odd in s and its derivative even: every routine on the way (the map's
        // `atan2`, `z`, `atan`, `sin`; `cos` and `dz` even) is odd or even to the bit, and the
        // nodes `s = −1 + k·2⁻¹¹` are exact, so node n − k is node k mirrored exactly (a test
        // compares with every node evaluated).
        let half: Vec<(f64, f64)> = (0..=n / 2).map(|k| Self::node(curve, kappa, k)).collect();
        let node = |k: usize| if k <= n / 2 { half[k] } else { (-half[n - k].0, half[n - k].1) };
        let mut coefficients = Vec::with_capacity(n);
        let mut left = node(0);
        for k in 0..n {
            let right = node(k + 1);
            let (f0, d0, f1, d1) = (left.0, hs * left.1, right.0, hs * right.1);
            coefficients.push([f0, d0, 3.0 * (f1 - f0) - 2.0 * d0 - d1, 2.0 * (f0 - f1) + d0 + d1]);
            left = right;
        }
        Self { curve: *curve, coefficients, kappa }
    }

    /// The shape and its derivative in `s` at node `k` (`s = −1 + k·2/INTERVALS`).
    fn node(curve: &MagicFormula, kappa: f64, k: usize) -> (f64, f64) {
        let s = -1.0 + k as f64 * (2.0 / Self::INTERVALS as f64);
        let a = kappa * (1.0 - s.abs());
        // sa = atan(s/(κ·(1 − |s|))) = atan2(s, κ·(1 − |s|)), exact at s = ±1 too.
        let sa = s.atan2(a);
        let z = curve.z(sa);
        let (sn, cs) = curve.shape(z);
        let dsa_ds = kappa / (a * a + s * s);
        (sn, cs * curve.c / (1.0 + z * z) * curve.dz(sa) * dsa_ds)
    }

    /// The map's scale `κ`: `s = κ·q/(1 + κ·|q|)` puts the curve's bend (`q ≈ 1/B`) near `|s| = 1/2`.
    fn scale(curve: &MagicFormula) -> f64 {
        curve.b.max(1e-3)
    }

    /// `sin(C·atan z(atan q))`; NaN for a NaN `q`.
    #[inline]
    pub fn shape(&self, q: f64) -> f64 {
        let ([a, b, c, d], t, _) = self.locate(q);
        a + t * (b + t * (c + t * d))
    }

    /// The cubic of the interval holding `q`, the local `t ∈ [0, 1]` there, and `κq`.
    #[inline]
    fn locate(&self, q: f64) -> ([f64; 4], f64, f64) {
        let kq = self.kappa * q;
        let s = kq / (1.0 + kq.abs());
        let s = if kq.is_infinite() { kq.signum() } else { s };
        let x = (s + 1.0) * (0.5 * Self::INTERVALS as f64);
        // A NaN x casts to 0 and stays NaN through t.
        let k = (x as usize).min(Self::INTERVALS - 1);
        (self.coefficients[k], x - k as f64, kq)
    }

    /// The lateral force `D·shape + Sv` at slip-angle tangent `q` for peak factor `d`, N.
    #[inline]
    pub fn force(&self, q: f64, d: f64) -> f64 {
        d * self.shape(q) + self.curve.sv
    }

    /// The lateral force and its slope in the slip angle `dF/dsa` (N/rad, as
    /// [`MagicFormula::force_and_slope`] of `atan q`) at slip-angle tangent `q`: the slope is the
    /// cubic's own derivative, within `3·10⁻¹⁰` of the peak slope `B·C·D` on the default curve
    /// (an interpolant's derivative is an order less accurate than its value; tests).
    #[inline]
    pub fn force_and_slope(&self, q: f64, d: f64) -> (f64, f64) {
        let ([c0, c1, c2, c3], t, kq) = self.locate(q);
        // a² = ds/(κ·dq), a ≤ 1 for every q.
        let a = 1.0 / (1.0 + kq.abs());
        let n = Self::INTERVALS as f64;
        let value = c0 + t * (c1 + t * (c2 + t * c3));
        let d_dt = c1 + t * (2.0 * c2 + 3.0 * t * c3);
        // dF/dsa = D · (dshape/dt)·(dt/ds)·(ds/dq)·(dq/dsa), with dt/ds = n/2, ds/dq = κ·a² and
        // dq/dsa = 1 + q²: the last two as κ·(a² + (q·a)²), whose terms stay below 1 and 1/κ².
        let qa = q * a;
        // (At |κq| = ∞, q·a is 0·∞'s limit 1/κ.)
        let ds_dsa = if kq.is_infinite() { 1.0 / self.kappa } else { self.kappa * (a * a + qa * qa) };
        (d * value + self.curve.sv, d * d_dt * (0.5 * n) * ds_dsa)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_tables_mirrored_nodes_are_the_evaluated_ones_to_the_bit() {
        let curves = [
            MagicFormula::LATERAL,
            MagicFormula::LONGITUDINAL,
            MagicFormula { b: 7.3, c: 1.9, e: 0.6, sv: 0.0 },
            MagicFormula { b: 30.0, c: 1.5, e: -2.0, sv: 1.0 },
            MagicFormula { b: 0.5, c: 0.8, e: 0.0, sv: 0.0 },
        ];
        for curve in curves {
            let kappa = ShapeTable::scale(&curve);
            let n = ShapeTable::INTERVALS;
            // (Node n/2, s = 0, is its own mirror: the table takes it as evaluated.)
            for k in 0..n / 2 {
                let (a, b) = (ShapeTable::node(&curve, kappa, k), ShapeTable::node(&curve, kappa, n - k));
                assert_eq!((a.0.to_bits(), a.1.to_bits()), ((-b.0).to_bits(), b.1.to_bits()), "{curve:?} {k}");
            }
        }
    }

    #[test]
    fn the_linear_saturated_curve_shares_the_formulas_slope_at_zero_and_its_peak() {
        let (mf, d, t) = (MagicFormula::LATERAL, 50.0, TyreModel::LinearSaturated);
        // Slope at zero: the Magic Formula's own (its linear term), to rounding.
        let (f, k) = t.force_and_slope(&mf, 1e-6, d);
        assert_eq!(k, mf.stiffness(d));
        assert!((f - mf.force(1e-6, d)).abs() < 1e-9 * d, "{f}");
        assert!((t.peak_slip(&mf) - 1.0 / (mf.b * mf.c)).abs() < 1e-15);
        // Never above the peak, and at or above the formula below its peak slip (the formula
        // bends under its tangent there).
        for i in 0..=1000 {
            let s = i as f64 * 1e-3;
            let lin = t.force(&mf, s, d);
            assert!(lin <= d);
            if s <= mf.peak_slip() {
                assert!(lin >= mf.force(s, d) - 1e-12 * d, "{s}");
            }
        }
        // The default model is the formula, to the bit.
        assert_eq!(TyreModel::default().force_and_slope(&mf, 0.1, d), mf.force_and_slope(0.1, d));
    }

    #[test]
    fn the_shape_table_is_the_formula_to_a_few_ten_thousand_billionths_of_the_peak() {
        for curve in [
            MagicFormula::LATERAL,
            MagicFormula { b: 20.0, c: 1.9, e: -2.0, sv: 0.0 },
            MagicFormula { b: 5.0, c: 1.1, e: 0.9, sv: 3.0 },
        ] {
            let table = ShapeTable::new(&curve);
            let mut worst: f64 = 0.0;
            // Dense in the slip angle over (−π/2, π/2), where the curve bends, and out to
            // tangents of 10¹²; every interval is visited many times.
            for k in -400_000..=400_000 {
                let sa = k as f64 / 400_000.0 * (0.9999 * FRAC_PI_2);
                let q = sa.tan();
                let exact = curve.force(sa, D) - curve.sv;
                worst = worst.max((table.force(q, D) - curve.sv - exact).abs() / D);
            }
            for q in [1e3, 1e6, 1e12, f64::MAX, f64::INFINITY] {
                for q in [q, -q] {
                    let exact = curve.force(q.atan(), D) - curve.sv;
                    worst = worst.max((table.force(q, D) - curve.sv - exact).abs() / D);
                }
            }
            // The Hermite bound Δs⁴/384·max|f⁗| with Δs = 2/4096 is 1.5·10⁻¹⁶·max|f⁗| in the
            // mapped variable (measured: 1.9·10⁻¹³ for the default curve, 1.3·10⁻¹² for the
            // steepest here, 2·10⁻¹⁴ for the flattest; with κ = 1 instead of B the default
            // curve's was 4·10⁻¹¹).
            assert!(worst < 5e-12, "{curve:?}: {worst:e}");
            if curve == MagicFormula::LATERAL {
                assert!(worst < 3e-13, "the default lateral curve: {worst:e}");
            }
            assert!(table.shape(f64::NAN).is_nan());
            assert_eq!(table.shape(0.0), 0.0);
        }
    }

    #[test]
    fn the_shape_tables_force_and_slope_are_the_formulas_in_the_slip_angle() {
        for curve in [
            MagicFormula::LATERAL,
            MagicFormula { b: 20.0, c: 1.9, e: -2.0, sv: 0.0 },
            MagicFormula { b: 5.0, c: 1.1, e: 0.9, sv: 3.0 },
        ] {
            let table = ShapeTable::new(&curve);
            let peak_slope = curve.stiffness(D);
            let (mut worst_force, mut worst_slope): (f64, f64) = (0.0, 0.0);
            for k in -200_000..=200_000 {
                let sa = k as f64 / 200_000.0 * (0.9999 * FRAC_PI_2);
                let q = sa.tan();
                let (f, dfd) = table.force_and_slope(q, D);
                let (f0, dfd0) = curve.force_and_slope(sa, D);
                assert_eq!(f, table.force(q, D), "the same value as `force`");
                worst_force = worst_force.max((f - f0).abs() / D);
                worst_slope = worst_slope.max((dfd - dfd0).abs() / peak_slope);
            }
            // Far out, to the extremes of f64 (where `1 + q²` overflows): finite, the formula's
            // at `atan q`.
            for q in [1e6, 1e12, 1e200, f64::MAX] {
                for q in [q, -q] {
                    let (f, dfd) = table.force_and_slope(q, D);
                    let (f0, dfd0) = curve.force_and_slope(q.atan(), D);
                    assert!(f.is_finite() && dfd.is_finite(), "{q:e}");
                    worst_force = worst_force.max((f - f0).abs() / D);
                    worst_slope = worst_slope.max((dfd - dfd0).abs() / peak_slope);
                }
            }
            // The value is the table's `force` (tested above); the cubic's derivative loses one
            // power of Δs (Δs³ instead of Δs⁴): measured 9.4·10⁻¹¹ of the peak slope on the
            // default curve, 5.5·10⁻¹⁰ on the steepest here, 5.9·10⁻¹¹ on the flattest.
            assert!(worst_force < 5e-12, "{curve:?}: {worst_force:e}");
            assert!(worst_slope < 2e-9, "{curve:?}: slope {worst_slope:e}");
            if curve == MagicFormula::LATERAL {
                assert!(worst_slope < 3e-10, "the default lateral curve: slope {worst_slope:e}");
            }
        }
    }

    const D: f64 = 0.3 * 17.0 * 9.81;

    #[test]
    fn the_shape_for_c_three_halves_is_the_trigonometric_one_to_a_few_ulps() {
        let mf = MagicFormula::LONGITUDINAL;
        assert_eq!(mf.c, 1.5);
        let mut worst = 0.0_f64;
        for k in -4000..=4000 {
            // z from −10⁶ to 10⁶, densest near 0 (where the slips of a run are).
            let z = (k as f64 / 4000.0).powi(3) * 1e6 * if k % 7 == 0 { 1e-6 } else { 1.0 };
            let (s, c) = mf.shape(z);
            let (s0, c0) = (1.5 * z.atan()).sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        // The values are in [−1, 1]: an absolute bound of 8 ulps of 1.
        assert!(worst <= 8.0 * f64::EPSILON, "{worst:e}");
        // Far out and at infinity: the asymptote sin(3π/4), cos(3π/4), never NaN.
        for z in [1e300, f64::MAX, f64::INFINITY] {
            let (s, c) = mf.shape(z);
            assert!(
                (s - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15
                    && (c + std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15
            );
            let (s, _) = mf.shape(-z);
            assert!((s + std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        }
    }

    #[test]
    fn peak_is_d_at_the_peak_slip_and_the_slope_vanishes_there() {
        for mf in [MagicFormula::LATERAL, MagicFormula::LONGITUDINAL] {
            let sp = mf.peak_slip();
            assert_relative_eq!(mf.force(sp, D), D, max_relative = 1e-12);
            assert!(mf.slope(sp, D).abs() < 1e-9 * D);
            // Falls slowly beyond the peak: above the asymptote D·sin(Cπ/2) everywhere.
            let asym = D * (mf.c * FRAC_PI_2).sin();
            for k in 1..50 {
                let f = mf.force(sp * (1.0 + k as f64), D);
                assert!(f < D && f > asym - 1e-9);
            }
        }
    }

    #[test]
    fn slope_matches_central_difference() {
        let mf = MagicFormula::LATERAL;
        for s in [-0.5, -0.1, 0.0, 0.03, 0.2, 0.9] {
            let h = 1e-6;
            let fd = (mf.force(s + h, D) - mf.force(s - h, D)) / (2.0 * h);
            assert_relative_eq!(mf.slope(s, D), fd, max_relative = 1e-7, epsilon = 1e-6);
        }
        assert_relative_eq!(mf.slope(0.0, D), mf.stiffness(D), max_relative = 1e-14);
    }

    #[test]
    fn force_and_slope_together_equal_them_apart() {
        for mf in [MagicFormula::LATERAL, MagicFormula::LONGITUDINAL] {
            for s in [-0.7, -0.05, 0.0, 0.1, 0.3, 2.0] {
                let (f, k) = mf.force_and_slope(s, D);
                assert!((f - mf.force(s, D)).abs() < 1e-12 && (k - mf.slope(s, D)).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn inverse_on_stable_branch_round_trips() {
        for mf in [MagicFormula::LATERAL, MagicFormula::LONGITUDINAL] {
            let sp = mf.peak_slip();
            for k in -10_i32..=10 {
                let s = sp * k as f64 / 10.0;
                let f = mf.force(s, D);
                let back = mf.inverse_stable(f, D).unwrap();
                // The force always comes back to round-off; the slip too, except at the peak
                // itself (|k| = 10), where F' = 0 leaves it determined only to about √ε.
                assert!((mf.force(back, D) - f).abs() <= 8.0 * f64::EPSILON * D, "{s} -> {back}");
                let tol = if k.abs() == 10 { 1e-7 } else { 1e-9 };
                assert!((back - s).abs() < tol, "{s} -> {back}");
            }
            assert!(mf.inverse_stable(1.01 * D, D).is_none());
        }
    }

    #[test]
    fn default_lateral_peak_for_the_paper_robot_is_mu_m_g() {
        // Two drive wheels carry the whole weight: total peak = μ·M·g ≈ 50 N on μ = 0.3.
        let total = MagicFormula::LATERAL.peak_force(MagicFormula::peak_factor(0.3, 17.0 * 9.81));
        assert!((total - 50.03).abs() < 0.01);
        assert!(total < 57.0, "F3r = −57 N lies beyond the peak");
    }
}
