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
    fn weights_sum_to_one_and_nodes_are_row_sums() {
        for tab in [RK4, RK38] {
            assert!((tab.b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            for i in 0..4 {
                assert!((tab.a[i].iter().sum::<f64>() - tab.c[i]).abs() < 1e-15);
            }
        }
    }
}
