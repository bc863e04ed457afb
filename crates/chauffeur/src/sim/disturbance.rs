//! The disturbances a real robot has, between the plant and its controller: noise on each
//! measured channel (seeded), a measurement delay of whole control periods, and a first-order lag
//! of the actuators on the torques. Beyond the paper, which assumes exact, instant measurements
//! and torques. All off by default ([`Disturbances::default`]: a run is then the same to the bit).
//!
//! [`Disturbed`] wraps the players of a slip-model run: the pursuer's controller sees the
//! disturbed measurement and evader position and its torques reach the plant through the lag;
//! the evader still sees the pursuer's true pose. The classical game's kinematic pursuer (Stage 1,
//! and the Stage 1 counterpart a slip run is drawn with) has neither sensors nor actuators and
//! runs undisturbed. Per control sample `k` (period `Δ`):
//!
//! * **delay** `d` periods: the controller gets the measurement and evader position taken at
//!   sample `k − d` (the first one until there are `d` earlier), stamped with the current time
//!   and period (its clock is not late, its sensors are);
//! * **noise**: independent zero-mean normal noise of the given standard deviation on each
//!   channel — the position (both axes), the heading, the forward and lateral speeds, the yaw
//!   rate, each wheel's spin rate, the evader's position (both axes) — drawn afresh each sample
//!   from a generator seeded by `disturbance.seed` (the same seed gives the same run);
//! * **actuator lag** `T`: the torque applied over the period is
//!   `τ_k = τ_{k−1} + (1 − e^{−Δ/T})·(u_k − τ_{k−1})`, `u_k` the commanded torque, with
//!   `τ_0 = u_0`: the state of `T·τ̇ = u − τ` one period after each command, held over the
//!   period as the plant holds every input (so a step command reaches `1 − e^{−kΔ/T}` of its
//!   size in its `k`-th period).
//!
//! The generator is SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number
//! generators", OOPSLA 2014) with the Box–Muller transform: written here because the physics
//! alone (`default-features = false`) depends on serde, thiserror and rayon only, and the `rand`
//! crates are the `study` feature's.

use super::interface::{Action, Measurement, Players};
use crate::frame::{Point, Pose};
use crate::robot::Torques;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// The `[disturbance]` section of a scenario: every standard deviation in the channel's unit,
/// 0 for none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Disturbances {
    /// Noise on the measured position of `Pc`, each axis, m.
    pub position_noise: f64,
    /// Noise on the measured heading, rad.
    pub heading_noise: f64,
    /// Noise on the measured forward and lateral speeds, m/s.
    pub speed_noise: f64,
    /// Noise on the measured yaw rate (a gyroscope's), rad/s.
    pub yaw_rate_noise: f64,
    /// Noise on each measured wheel spin rate (an encoder's), rad/s.
    pub wheel_spin_noise: f64,
    /// Noise on the evader's measured position, each axis, m.
    pub evader_noise: f64,
    /// The measurement's delay, whole control periods.
    pub delay_periods: u64,
    /// The actuators' first-order time constant on the torques, s (0: none).
    pub actuator_lag: f64,
    /// The noise generator's seed.
    pub seed: u64,
}

impl Disturbances {
    /// Whether any disturbance is on.
    pub fn any(&self) -> bool {
        self.noisy() || self.delay_periods > 0 || self.actuator_lag > 0.0
    }

    fn noisy(&self) -> bool {
        [
            self.position_noise,
            self.heading_noise,
            self.speed_noise,
            self.yaw_rate_noise,
            self.wheel_spin_noise,
            self.evader_noise,
        ]
        .iter()
        .any(|&s| s > 0.0)
    }
}

/// SplitMix64 with Box–Muller normal draws (see the module's docs for why it is written here).
#[derive(Debug, Clone)]
pub(crate) struct Normal {
    state: u64,
    spare: Option<f64>,
}

impl Normal {
    pub(crate) fn new(seed: u64) -> Self {
        Self { state: seed, spare: None }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1]: the top 53 bits, plus one ulp so that the logarithm stays finite.
    fn unit(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal draw.
    pub(crate) fn sample(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let (u1, u2) = (self.unit(), self.unit());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }

    /// `sigma` times a standard normal draw; no draw for `sigma = 0`.
    fn noise(&mut self, sigma: f64) -> f64 {
        if sigma > 0.0 { sigma * self.sample() } else { 0.0 }
    }
}

/// The players of a slip-model run with [`Disturbances`] between the plant and the pursuer.
pub struct Disturbed<P> {
    inner: P,
    d: Disturbances,
    rng: Normal,
    past: VecDeque<(Measurement, Point)>,
    applied: Option<Torques>,
}

impl<P> Disturbed<P> {
    /// `inner` with the disturbances `d`.
    pub fn new(inner: P, d: Disturbances) -> Self {
        Self { inner, d, rng: Normal::new(d.seed), past: VecDeque::new(), applied: None }
    }

    /// What the controller sees of the true measurement `m` and evader position `evader`.
    fn sensed(&mut self, m: &Measurement, evader: Point) -> (Measurement, Point) {
        self.past.push_back((*m, evader));
        while self.past.len() > self.d.delay_periods as usize + 1 {
            self.past.pop_front();
        }
        let (mut s, mut e) = self.past[0];
        s.t = m.t;
        s.period = m.period;
        if self.d.noisy() {
            let d = self.d;
            let r = &mut self.rng;
            s.pose.position.x += r.noise(d.position_noise);
            s.pose.position.y += r.noise(d.position_noise);
            s.pose.heading += r.noise(d.heading_noise);
            s.forward_speed += r.noise(d.speed_noise);
            s.lateral_speed += r.noise(d.speed_noise);
            s.yaw_rate += r.noise(d.yaw_rate_noise);
            if let Some(w) = s.wheel_spin.as_mut() {
                w[0] += r.noise(d.wheel_spin_noise);
                w[1] += r.noise(d.wheel_spin_noise);
            }
            e.x += r.noise(d.evader_noise);
            e.y += r.noise(d.evader_noise);
            if d.heading_noise > 0.0 {
                // The cached trigonometry belongs to the true heading.
                s.heading_sin_cos = None;
            }
        }
        (s, e)
    }

    /// The torques the actuators apply this period for the commanded `u`.
    fn lagged(&mut self, u: Torques, period: f64) -> Torques {
        let out = match self.applied {
            Some(prev) if self.d.actuator_lag > 0.0 => {
                let a = -(-period / self.d.actuator_lag).exp_m1();
                Torques { tau1: prev.tau1 + a * (u.tau1 - prev.tau1), tau2: prev.tau2 + a * (u.tau2 - prev.tau2) }
            }
            _ => u,
        };
        self.applied = Some(out);
        out
    }
}

impl<P: Players<Torques>> Players<Torques> for Disturbed<P> {
    fn pursue(&mut self, m: &Measurement, evader: Point) -> Action<Torques> {
        let (seen, e) = self.sensed(m, evader);
        let mut action = self.inner.pursue(&seen, e);
        action.input = self.lagged(action.input, m.period);
        action
    }
    fn evade(&mut self, t: f64, evader: Point, pursuer: &Pose) -> f64 {
        self.inner.evade(t, evader, pursuer)
    }
    fn evade_sin_cos(&mut self, t: f64, evader: Point, pursuer: &Pose) -> (f64, f64) {
        self.inner.evade_sin_cos(t, evader, pursuer)
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.rng = Normal::new(self.d.seed);
        self.past.clear();
        self.applied = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_generator_s_draws_have_the_standard_normal_s_moments() {
        let mut g = Normal::new(7);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| g.sample()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let kurt = xs.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / n as f64 / (var * var);
        // Standard errors: 1/√n = 0.0022 for the mean, √(2/n) = 0.0032 for the variance,
        // √(24/n) = 0.011 for the kurtosis (3 for a normal law); four of them each.
        assert!(mean.abs() < 0.009, "{mean}");
        assert!((var - 1.0).abs() < 0.013, "{var}");
        assert!((kurt - 3.0).abs() < 0.044, "{kurt}");
        // Within one, two, three σ: 68.27 %, 95.45 %, 99.73 % (binomial standard errors ≤ 0.1 %).
        for (k, p) in [(1.0, 0.6827), (2.0, 0.9545), (3.0, 0.9973)] {
            let f = xs.iter().filter(|x| x.abs() < k).count() as f64 / n as f64;
            assert!((f - p).abs() < 0.004, "{k} σ: {f}");
        }
        // Seeded: the same seed, the same draws.
        let mut h = Normal::new(7);
        assert_eq!(h.sample().to_bits(), xs[0].to_bits());
    }

    /// Players that remember what the pursuer was shown and command a torque equal to the
    /// measured x position.
    #[derive(Default)]
    struct Seen(Vec<(Measurement, Point)>);

    impl Players<Torques> for Seen {
        fn pursue(&mut self, m: &Measurement, evader: Point) -> Action<Torques> {
            self.0.push((*m, evader));
            let tau = m.pose.position.x;
            Action { input: Torques { tau1: tau, tau2: -tau }, segment: None, diagnostics: Default::default() }
        }
        fn evade(&mut self, _t: f64, _evader: Point, _pursuer: &Pose) -> f64 {
            0.0
        }
        fn reset(&mut self) {
            self.0.clear();
        }
    }

    fn measurement(k: usize) -> Measurement {
        Measurement {
            t: k as f64 * 1e-3,
            pose: Pose { position: Point::new(k as f64, 0.0), heading: 0.1 },
            forward_speed: 2.0,
            lateral_speed: 0.0,
            yaw_rate: 0.0,
            wheel_spin: Some([21.0, 21.0]),
            period: 1e-3,
            heading_sin_cos: Some(0.1f64.sin_cos()),
        }
    }

    #[test]
    fn a_delay_shows_the_controller_the_sample_of_d_periods_before_at_the_current_time() {
        let d = Disturbances { delay_periods: 3, ..Disturbances::default() };
        let mut p = Disturbed::new(Seen::default(), d);
        for k in 0..10 {
            p.pursue(&measurement(k), Point::new(k as f64, 1.0));
        }
        for (k, (m, e)) in p.inner.0.iter().enumerate() {
            let seen = k.saturating_sub(3) as f64;
            assert_eq!((m.pose.position.x, e.x), (seen, seen), "sample {k}");
            assert_eq!(m.t, k as f64 * 1e-3, "its clock is the current one");
        }
        // A reset forgets the past samples.
        p.reset();
        p.pursue(&measurement(5), Point::new(5.0, 1.0));
        assert_eq!(p.inner.0[0].0.pose.position.x, 5.0);
    }

    #[test]
    fn noise_is_seeded_per_channel_and_the_heading_s_cache_is_dropped_with_it() {
        let d = Disturbances { heading_noise: 0.01, wheel_spin_noise: 0.5, seed: 3, ..Disturbances::default() };
        let run = |d: Disturbances| {
            let mut p = Disturbed::new(Seen::default(), d);
            for k in 0..50 {
                p.pursue(&measurement(k), Point::new(0.0, 0.0));
            }
            p.inner.0
        };
        let (a, b) = (run(d), run(d));
        assert!(a.iter().zip(&b).all(|(x, y)| x.0 == y.0), "the same seed, the same noise");
        let other = run(Disturbances { seed: 4, ..d });
        assert!(a.iter().zip(&other).any(|(x, y)| x.0.pose.heading != y.0.pose.heading));
        for (m, _) in &a {
            // Only the noisy channels move; the cached trigonometry of the true heading is gone.
            assert_eq!((m.forward_speed, m.pose.position.y), (2.0, 0.0));
            assert!(m.heading_sin_cos.is_none());
            assert!((m.pose.heading - 0.1).abs() < 0.06 && (m.wheel_spin.unwrap()[0] - 21.0).abs() < 3.0);
        }
        // Standard deviations as asked, within the sampling error of 50 draws (≈ 10 %, four of
        // them).
        let sd = |xs: Vec<f64>| (xs.iter().map(|x| x * x).sum::<f64>() / xs.len() as f64).sqrt();
        let h = sd(a.iter().map(|(m, _)| m.pose.heading - 0.1).collect());
        assert!((h / 0.01 - 1.0).abs() < 0.4, "{h}");
    }

    #[test]
    fn the_lag_is_the_exact_first_order_response_to_a_held_step() {
        let d = Disturbances { actuator_lag: 0.01, ..Disturbances::default() };
        let mut p = Disturbed::new((), d);
        let period = 1e-3;
        assert_eq!(p.lagged(Torques { tau1: 0.0, tau2: 0.0 }, period).tau1, 0.0);
        let mut last = 0.0;
        for k in 1..=30 {
            last = p.lagged(Torques { tau1: 1.0, tau2: -2.0 }, period).tau1;
            // τ(kΔ) of T·τ̇ = 1 − τ from τ(0) = 0: 1 − e^{−kΔ/T}.
            let exact = -(-(k as f64) * period / 0.01).exp_m1();
            assert!((last - exact).abs() < 1e-14, "{k}: {last} against {exact}");
        }
        assert!(last < 1.0);
    }
}
