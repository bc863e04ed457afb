//! Fixed-step explicit Runge–Kutta integration, with Butcher tableaus as plain data.
//!
//! Hand-written rather than taken from an ODE crate because the engine needs one allocation-free
//! fixed step on a small stack array inside its sampled-data loop, with the step chosen by the
//! loop (held inputs, capture location), which is all this module does.

/// A vector the integrator can advance: a fixed-size array of `f64`.
pub trait OdeVector: Copy {
    /// `self + h·k`.
    fn axpy(&self, h: f64, k: &Self) -> Self;
    /// All components finite.
    fn is_finite(&self) -> bool;
}

impl<const N: usize> OdeVector for [f64; N] {
    #[inline]
    fn axpy(&self, h: f64, k: &Self) -> Self {
        let mut out = *self;
        for (o, ki) in out.iter_mut().zip(k) {
            *o += h * ki;
        }
        out
    }

    fn is_finite(&self) -> bool {
        self.iter().all(|x| x.is_finite())
    }
}

/// `1/n!` for `n = 0, 1, …, 20`.
const INV_FACTORIAL: [f64; 21] = {
    let mut t = [1.0; 21];
    let mut n = 1;
    while n < 21 {
        t[n] = t[n - 1] / n as f64;
        n += 1;
    }
    t
};

/// `φk(z) = Σ_j z^j/(j + k)!` by Horner's rule on 18 terms: below 1e-16 relative for `|z| < 1`.
#[inline]
fn phi_series(z: f64, k: usize) -> f64 {
    (0..18).rev().fold(0.0, |acc, j| acc * z + INV_FACTORIAL[j + k])
}

/// `φ1(z) = (e^z − 1)/z` from `em = expm1(z)` (accurate to round-off for every `z`, → 1 as
/// `z → 0`).
#[inline]
fn phi1_from_expm1(z: f64, em: f64) -> f64 {
    if z.abs() < 1e-8 { 1.0 + 0.5 * z } else { em / z }
}

/// `φ1, φ2, φ3` of the exponential integrators at `z`: `φk(z) = Σ_j z^j/(j + k)!`
/// (closed forms `φ1 = (e^z − 1)/z`, … for `|z| ≥ 1`, the series below, where the closed forms
/// cancel).
#[cfg(test)]
fn phi123(z: f64) -> (f64, f64, f64) {
    let (_, p) = exp_phi123(z, z.exp());
    p
}

/// `φ1, φ2, φ3` at `z` with `e = e^z` already at hand (returned with them).
#[inline]
fn exp_phi123(z: f64, e: f64) -> (f64, (f64, f64, f64)) {
    if z.abs() >= 1.0 {
        let p1 = (e - 1.0) / z;
        let p2 = (e - 1.0 - z) / (z * z);
        let p3 = (e - 1.0 - z - 0.5 * z * z) / (z * z * z);
        (e, (p1, p2, p3))
    } else {
        (e, (phi_series(z, 1), phi_series(z, 2), phi_series(z, 3)))
    }
}

/// One step of the exponential time-differencing RK4 of Cox and Matthews (2002) for `ẏ = f(y)`
/// split as `ẏ = −Λ·y + N(y)` with a diagonal `Λ = diag(rates)` frozen over the step. The linear
/// part is integrated exactly and constant forcing too (through the φ-functions); with
/// `rates = 0` the method is classical RK4. Used for the wheel-spin modes, whose rates
/// `λi = ki·rw²/(Iw·D(vi))` (≈ 1.9·10³ s⁻¹ at 2 m/s) would otherwise force substeps far below the
/// control period. (Lawson's exponential RK4 was tried first: exact on `−Λ·y` but it amplifies
/// the forcing of a stiff mode — the wheel torque — by `e^{λh}`.)
pub fn etdrk4_step<const N: usize>(
    f: &mut impl FnMut(&[f64; N]) -> [f64; N],
    y: &[f64; N],
    h: f64,
    rates: &[f64; N],
) -> [f64; N] {
    let residual = |f: &mut dyn FnMut(&[f64; N]) -> [f64; N], z: &[f64; N]| {
        let mut r = f(z);
        for i in 0..N {
            r[i] += rates[i] * z[i];
        }
        r
    };
    let mut e_half = [1.0; N];
    let mut e_full = [1.0; N];
    let mut q_half = [0.5 * h; N];
    let mut w = [[h / 6.0, h / 3.0, h / 6.0]; N];
    for i in 0..N {
        if rates[i] != 0.0 {
            let zh = -rates[i] * 0.5 * h;
            let z = -rates[i] * h;
            // e^{z/2} from expm1 (it also gives φ1 of the half step), e^z as its square.
            let em = zh.exp_m1();
            e_half[i] = 1.0 + em;
            q_half[i] = 0.5 * h * phi1_from_expm1(zh, em);
            let (e, (p1, p2, p3)) = exp_phi123(z, e_half[i] * e_half[i]);
            e_full[i] = e;
            w[i] = [h * (p1 - 3.0 * p2 + 4.0 * p3), h * (2.0 * p2 - 4.0 * p3), h * (4.0 * p3 - p2)];
        }
    }
    let n0 = residual(f, y);
    let mut a = [0.0; N];
    for i in 0..N {
        a[i] = e_half[i] * y[i] + q_half[i] * n0[i];
    }
    let na = residual(f, &a);
    let mut b = [0.0; N];
    for i in 0..N {
        b[i] = e_half[i] * y[i] + q_half[i] * na[i];
    }
    let nb = residual(f, &b);
    let mut c = [0.0; N];
    for i in 0..N {
        c[i] = e_half[i] * a[i] + q_half[i] * (2.0 * nb[i] - n0[i]);
    }
    let nc = residual(f, &c);
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = e_full[i] * y[i] + w[i][0] * n0[i] + w[i][1] * (na[i] + nb[i]) + w[i][2] * nc[i];
    }
    out
}

/// An explicit Runge–Kutta method with `S` stages: `a` strictly lower triangular.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tableau<const S: usize> {
    /// Name, for reports.
    pub name: &'static str,
    /// Coupling coefficients `a[i][j]`, `j < i`.
    pub a: [[f64; S]; S],
    /// Weights `b[i]`.
    pub b: [f64; S],
    /// Nodes `c[i]`.
    pub c: [f64; S],
    /// Classical order of accuracy.
    pub order: u32,
    /// Where the real negative axis leaves the stability region: a step is stable for
    /// `h·|λ| < stability_limit` on a real eigenvalue `λ < 0`.
    pub stability_limit: f64,
}

/// The classical fourth-order Runge–Kutta method.
pub const RK4: Tableau<4> = Tableau {
    name: "rk4",
    a: [[0.0; 4], [0.5, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]],
    b: [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    c: [0.0, 0.5, 0.5, 1.0],
    order: 4,
    stability_limit: 2.785,
};

/// Kutta's 3/8 rule, also fourth order (a second method to cross-check the first).
pub const RK38: Tableau<4> = Tableau {
    name: "rk38",
    a: [[0.0; 4], [1.0 / 3.0, 0.0, 0.0, 0.0], [-1.0 / 3.0, 1.0, 0.0, 0.0], [1.0, -1.0, 1.0, 0.0]],
    b: [0.125, 0.375, 0.375, 0.125],
    c: [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0],
    order: 4,
    stability_limit: 2.785,
};

/// Heun's second-order method (used in tests to show that order measurement discriminates).
pub const HEUN: Tableau<2> =
    Tableau { name: "heun", a: [[0.0, 0.0], [1.0, 0.0]], b: [0.5, 0.5], c: [0.0, 1.0], order: 2, stability_limit: 2.0 };

impl<const S: usize> Tableau<S> {
    /// One step of size `h` from `(t, y)` of `ẏ = f(t, y)`.
    #[inline]
    pub fn step<V: OdeVector>(&self, f: &mut impl FnMut(f64, &V) -> V, t: f64, y: &V, h: f64) -> V {
        let mut k: [V; S] = [*y; S];
        for i in 0..S {
            let mut yi = *y;
            for (aij, kj) in self.a[i].iter().zip(&k).take(i) {
                if *aij != 0.0 {
                    yi = yi.axpy(h * aij, kj);
                }
            }
            k[i] = f(t + self.c[i] * h, &yi);
        }
        let mut out = *y;
        for (bi, ki) in self.b.iter().zip(&k) {
            out = out.axpy(h * bi, ki);
        }
        out
    }

    /// Integrates from `t0` over `n` equal steps of size `h`.
    pub fn integrate<V: OdeVector>(&self, mut f: impl FnMut(f64, &V) -> V, t0: f64, y0: V, h: f64, n: usize) -> V {
        let mut y = y0;
        for i in 0..n {
            y = self.step(&mut f, t0 + i as f64 * h, &y, h);
        }
        y
    }
}

/// Observed order of convergence from the errors at steps `h` and `h/2`: `log2(e_h / e_{h/2})`.
pub fn observed_order(err_h: f64, err_half: f64) -> f64 {
    (err_h / err_half).log2()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rotating, decaying linear system with a time-dependent forcing: `y = (e^{−t} cos 3t, …)`.
    fn rhs(t: f64, y: &[f64; 2]) -> [f64; 2] {
        [-y[0] - 3.0 * y[1] + t.cos(), 3.0 * y[0] - y[1] + t.sin()]
    }

    fn error_at(tab_err: impl Fn(usize) -> [f64; 2], reference: [f64; 2], n: usize) -> f64 {
        let y = tab_err(n);
        (y[0] - reference[0]).hypot(y[1] - reference[1])
    }

    #[test]
    fn measured_orders_match_the_tableaus() {
        let t_end = 2.0;
        let reference = RK4.integrate(rhs, 0.0, [1.0, 0.0], t_end / 20000.0, 20000);
        for (name, order, run) in [
            (
                "rk4",
                4.0,
                Box::new(|n: usize| RK4.integrate(rhs, 0.0, [1.0, 0.0], t_end / n as f64, n))
                    as Box<dyn Fn(usize) -> [f64; 2]>,
            ),
            ("rk38", 4.0, Box::new(|n: usize| RK38.integrate(rhs, 0.0, [1.0, 0.0], t_end / n as f64, n))),
            ("heun", 2.0, Box::new(|n: usize| HEUN.integrate(rhs, 0.0, [1.0, 0.0], t_end / n as f64, n))),
        ] {
            let e1 = error_at(&run, reference, 50);
            let e2 = error_at(&run, reference, 100);
            let p = observed_order(e1, e2);
            // Asymptotic regime: the observed order is within 0.15 of the classical order.
            assert!((p - order).abs() < 0.15, "{name}: observed order {p}");
        }
    }

    #[test]
    fn etdrk4_is_stable_far_beyond_rk4_and_fourth_order_on_a_stiff_forced_problem() {
        // ẏ = −1000·y + cos t: stiff, forced; ETDRK4 with the exact rate at h = 0.1 (h·λ = 100,
        // far beyond RK4's limit of 2.8) is stable and accurate.
        let rates = [1000.0];
        let exact = |t: f64| {
            let (a, w) = (1000.0f64, 1.0f64);
            (a * t.cos() + w * t.sin()) / (a * a + w * w) + (1.0 - a / (a * a + w * w)) * (-a * t).exp()
        };
        let solve = |n: usize| {
            let h = 1.0 / n as f64;
            let mut y = [1.0];
            for i in 0..n {
                let t0 = i as f64 * h;
                // Time enters through the state's clock: integrate (y, t) with the clock unstiffened.
                let mut z = [y[0], t0];
                let mut f = |z: &[f64; 2]| [-1000.0 * z[0] + z[1].cos(), 1.0];
                z = etdrk4_step(&mut f, &z, h, &[rates[0], 0.0]);
                y = [z[0]];
            }
            (y[0] - exact(1.0)).abs()
        };
        assert!(solve(10) < 1e-6, "stable and accurate at h·λ = 100: {}", solve(10));
        // With no stiff rate it is RK4: fourth order on the non-stiff test problem.
        let run = |n: usize| {
            let h = 2.0 / n as f64;
            let mut z = [1.0, 0.0, 0.0];
            let mut f = |z: &[f64; 3]| {
                let d = rhs(z[2], &[z[0], z[1]]);
                [d[0], d[1], 1.0]
            };
            for _ in 0..n {
                z = etdrk4_step(&mut f, &z, h, &[0.0; 3]);
            }
            z
        };
        let r = run(20000);
        let err = |n: usize| {
            let z = run(n);
            (z[0] - r[0]).hypot(z[1] - r[1])
        };
        let p = observed_order(err(50), err(100));
        assert!((p - 4.0).abs() < 0.15, "order {p}");
        // And for small non-zero rates the series branch of φk matches the closed form.
        // Inside, the series against the closed forms (which cancel only mildly at |z| = 0.7).
        for z in [-0.7, 0.7] {
            let (p1, p2, p3) = phi123(z);
            let e = f64::exp(z);
            let closed = ((e - 1.0) / z, (e - 1.0 - z) / (z * z), (e - 1.0 - z - 0.5 * z * z) / (z * z * z));
            assert!((p1 - closed.0).abs() < 1e-14 && (p2 - closed.1).abs() < 1e-13 && (p3 - closed.2).abs() < 1e-12);
        }
        let (a, b) = (phi123(-0.999_999), phi123(-1.000_001));
        assert!((a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6 && (a.2 - b.2).abs() < 1e-6);
    }

    #[test]
    fn weights_sum_to_one_and_nodes_are_row_sums() {
        for tab in [RK4, RK38] {
            assert!((tab.b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            for i in 0..4 {
                assert!((tab.a[i].iter().sum::<f64>() - tab.c[i]).abs() < 1e-15);
            }
        }
    }
}
