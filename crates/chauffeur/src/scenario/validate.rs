//! Range checks of a scenario: every value, naming its dotted key, the value and what is
//! allowed.
//!
//! # Lower bounds
//!
//! No quantity that must be positive is open at zero: each has a smallest value at which it still
//! means something and the computation built on it stays finite (a run divides by a gain, a
//! time constant or a load, and `1/5e-324` is infinite). The bounds, and why:
//!
//! * lengths of the robot and the game, `game.turn_radius`, `game.capture_radius`: 1 mm (a toy
//!   robot's axle is centimetres); speeds `game.pursuer_speed`: 1 mm/s;
//! * `surface.mu` ≥ 0.01 (wet ice is about 0.05); `robot.drive_load_fraction` ≥ 1 % (below, the
//!   drive wheels carry nothing and there is no traction to control); the Magic Formula's `B` ≥ 1
//!   rad⁻¹ (real tyres have 4–20; a smaller one puts the peak past any tyre's slip angle), and at
//!   most 10⁴ rad⁻¹ (a controller's model's slope `B·C·D` must stay finite);
//! * time constants and filters (`observer_filter`, `force_time_constant`) ≥ 10 µs, a tenth of the
//!   plant's step; `numerics.control_period` ≥ 1 µs; `game.time_limit` ≥ 1 ms;
//! * poles, rates and gains (`pursuer.gains.*_pole`, `lambda`, `entry_pole`,
//!   `curve_deceleration`) ≥ 10⁻³ (a millisecond-sampled loop cannot tell a slower one from
//!   none); force levels and boundary layers (`alpha`, `esc_gain`, `speed_gain`,
//!   `strategy.boundary_layer`, `strategy.chase_linear`) ≥ 10⁻⁶ in their units;
//!   `pursuer.torque_limit` and `f3_bound` ≥ 10⁻³ N·m / N; `gain_floor` ≥ 10⁻³;
//!   `curve_speed` ≥ 1 % of the game's speed.
//!
//! Within these bounds a run still ends in finite numbers (the fuzzer tries each range's edges
//! and one ulp beyond them, `tests/fuzz.rs`).

use super::*;
use crate::game::solver::validate as validate_solver;
use crate::tire::MagicFormula;

impl From<crate::game::solver::SolverError> for ScenarioError {
    fn from(e: crate::game::solver::SolverError) -> Self {
        Self { key: e.key.to_string(), value: e.value, allowed: e.allowed.to_string() }
    }
}

fn err(key: &str, value: impl std::fmt::Display, allowed: &str) -> ScenarioError {
    ScenarioError { key: key.into(), value: value.to_string(), allowed: allowed.into() }
}

fn finite(key: &str, x: f64) -> Result<(), ScenarioError> {
    if x.is_finite() { Ok(()) } else { Err(err(key, x, "a finite number")) }
}

fn in_range(key: &str, x: f64, lo: f64, hi: f64, lo_open: bool, allowed: &str) -> Result<(), ScenarioError> {
    let above = if lo_open { x > lo } else { x >= lo };
    if x.is_finite() && above && x <= hi { Ok(()) } else { Err(err(key, x, allowed)) }
}

/// The Magic Formula's smallest stiffness factor `B`, rad⁻¹ (module docs).
pub const MIN_STIFFNESS_FACTOR: f64 = 1.0;

/// Its largest, rad⁻¹: 500 times the stiffest real tyre's. Beyond, the slope `B·C·D` of a
/// controller's model overflows to infinity near 10³⁰⁸ (the fuzzer found `B` = 1.8·10³⁰⁸).
pub const MAX_STIFFNESS_FACTOR: f64 = 1e4;

/// The largest seed of a scenario's noise: 2⁵³, so that it is exact as a JSON or Python float.
pub const MAX_SEED: u64 = 1 << 53;

/// The longest measurement delay, control periods (a second at the default 1 ms).
pub const MAX_DELAY_PERIODS: u64 = 1000;

/// The most knots an evader's heading schedule may have (a run of an hour at a knot per 36 ms).
pub const MAX_SCHEDULE_KNOTS: usize = 100_000;

/// What a pole may be.
const POLE: &str = "a number in [0.001, 10 000] rad/s";
/// Where a start may be.
const PLACE: &str = "a number in [-10 000, 10 000] m";

fn check_magic_formula(key: &str, mf: &MagicFormula) -> Result<(), ScenarioError> {
    if !(mf.b.is_finite() && (MIN_STIFFNESS_FACTOR..=MAX_STIFFNESS_FACTOR).contains(&mf.b)) {
        return Err(err(&format!("{key}.B"), mf.b, "a number in [1, 10 000] rad⁻¹ (real tyres: 4–20)"));
    }
    if !(mf.c.is_finite() && mf.c > 1.0 && mf.c < 2.0) {
        return Err(err(&format!("{key}.C"), mf.c, "a number in (1, 2): the curve must have a peak and stay positive"));
    }
    if !(mf.e.is_finite() && mf.e < 1.0 && mf.e >= -10.0) {
        return Err(err(&format!("{key}.E"), mf.e, "a number in [-10, 1): the curve must be single-peaked"));
    }
    in_range(&format!("{key}.Sv"), mf.sv, -1e4, 1e4, false, "a number in [-10 000, 10 000] N (usually 0)")
}

/// The physically plausible range of each robot parameter, from a toy robot to a car: `(field,
/// lower, upper, lower bound open, allowed)`. Values outside are refused before any run (a
/// 10⁹-m axle offset is a typo, and would need 10¹⁹ substeps a period).
pub(crate) const ROBOT_RANGES: [(&str, f64, f64, bool, &str); 8] = [
    ("mass", 1e-3, 1e4, false, "a number in [0.001, 10 000] kg"),
    ("yaw_inertia", 1e-6, 1e5, false, "a number in [10⁻⁶, 100 000] kg·m²"),
    ("wheel_inertia", 1e-9, 100.0, false, "a number in [10⁻⁹, 100] kg·m²"),
    ("wheel_radius", 1e-3, 2.0, false, "a number in [0.001, 2] m"),
    ("half_track", 1e-3, 5.0, false, "a number in [0.001, 5] m"),
    ("axle_offset", 0.0, 5.0, false, "a number in [0, 5] m"),
    ("gravity", 1e-2, 100.0, false, "a number in [0.01, 100] m/s²"),
    ("slip_speed_epsilon", 1e-6, 1.0, false, "a number in [10⁻⁶, 1] m/s"),
];

fn check_robot(key: &str, r: &RobotParams) -> Result<(), ScenarioError> {
    let k = |f: &str| format!("{key}.{f}");
    let values = [
        r.mass,
        r.yaw_inertia,
        r.wheel_inertia,
        r.wheel_radius,
        r.half_track,
        r.axle_offset,
        r.gravity,
        r.slip_speed_epsilon,
    ];
    for ((field, lo, hi, open, allowed), x) in ROBOT_RANGES.iter().zip(values) {
        in_range(&k(field), x, *lo, *hi, *open, allowed)?;
    }
    in_range(&k("drive_load_fraction"), r.drive_load_fraction, 0.01, 1.0, false, "a number in [0.01, 1]")
}

fn check_surface(key: &str, s: &Surface) -> Result<(), ScenarioError> {
    in_range(&format!("{key}.mu"), s.mu, 0.01, 2.0, false, "a number in [0.01, 2]")?;
    check_magic_formula(&format!("{key}.lateral"), &s.lateral)?;
    check_magic_formula(&format!("{key}.longitudinal"), &s.longitudinal)
}

impl Scenario {
    /// Checks every value; the first problem found is returned.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        check_robot("robot", &self.robot)?;
        check_surface("surface", &self.surface)?;
        let period = self.numerics.control_period;
        in_range("numerics.control_period", period, 1e-6, 0.1, false, "a number in [10⁻⁶, 0.1] s")?;
        self.check_substep_budget()?;
        let s = &self.start;
        for (i, x) in s.pursuer.iter().enumerate() {
            in_range(&format!("start.pursuer[{i}]"), *x, -1e4, 1e4, false, PLACE)?;
        }
        for (i, x) in s.evader.iter().enumerate() {
            in_range(&format!("start.evader[{i}]"), *x, -1e4, 1e4, false, PLACE)?;
        }
        in_range("start.heading", s.heading, -1e3, 1e3, false, "a number in [-1000, 1000] rad")?;
        in_range("start.speed", s.speed, -100.0, 100.0, false, "a number in [-100, 100] m/s")?;
        in_range(
            "pursuer.torque_limit",
            self.pursuer.torque_limit,
            1e-3,
            1e4,
            false,
            "a number in [0.001, 10 000] N·m",
        )?;
        self.validate_pursuer()?;
        self.validate_disturbance()?;
        in_range("evader.speed", self.evader.speed, 0.0, 100.0, false, "a number in [0, 100] m/s")?;
        in_range("evader.heading", self.evader.heading, -1e3, 1e3, false, "a number in [-1000, 1000] rad")?;
        self.validate_evader_schedule()?;
        in_range("game.capture_radius", self.game.capture_radius, 1e-3, 100.0, false, "a number in [0.001, 100] m")?;
        in_range("game.pursuer_speed", self.game.pursuer_speed, 1e-3, 100.0, false, "a number in [0.001, 100] m/s")?;
        in_range("game.turn_radius", self.game.turn_radius, 1e-3, 1e3, false, "a number in [0.001, 1000] m")?;
        if self.needs_game() {
            if self.evader.speed >= self.game.pursuer_speed {
                return Err(err(
                    "evader.speed",
                    self.evader.speed,
                    "below game.pursuer_speed (the game needs w2 < w1)",
                ));
            }
            if self.pursuer.guidance == GuidanceGame::Matched && !self.pursuer.kind.is_guided_slip() {
                return Err(err(
                    "pursuer.guidance",
                    "\"matched\"",
                    "\"paper\" for this pursuer kind (\"matched\" needs a slipping pursuer: feedback or near-optimal)",
                ));
            }
            if self.pursuer.guidance == GuidanceGame::Matched {
                let r = self.matched_turn_radius();
                if !(r.is_finite() && (1e-3..=1e3).contains(&r)) {
                    return Err(err(
                        "pursuer.guidance",
                        format!("\"matched\" (turning radius {r} m)"),
                        &format!(
                            "a model whose lateral peak and torque bound give a turning radius in [0.001, 1000] m, as game.turn_radius (set by game.pursuer_speed, pursuer.torque_limit, {r}.mass, {r}.gravity, {r}.drive_load_fraction, {r}.half_track, {r}.wheel_radius, {r}.axle_offset and {s}.mu)",
                            r = if self.pursuer.model.robot.is_some() { "pursuer.model.robot" } else { "robot" },
                            s = if self.pursuer.model.surface.is_some() { "pursuer.model.surface" } else { "surface" },
                        ),
                    ));
                }
            }
            validate_solver(&self.game_params(), &self.solver)?;
            validate_solver(&self.evader_game_params(), &self.solver)?;
        } else {
            // The solver's keys are checked where this run solves no game too (a study may vary
            // the kind; the file's `[solver]` is still read): against the paper's game with a
            // standing evader, since the evader may outrun a pursuer that plays no game.
            let game = GameParams { evader_speed: 0.0, ..self.paper_game_params() };
            validate_solver(&game, &self.solver)?;
        }
        crate::game::solver::check_resolution(&self.paper_game_params(), &self.solver)?;
        let st = &self.strategy;
        in_range("strategy.boundary_layer", st.boundary_layer, 1e-6, 1.0, false, "a number in [10⁻⁶, 1]")?;
        in_range(
            "strategy.dispersal_band",
            st.dispersal_band,
            1.0,
            100.0,
            false,
            "a number in [1, 100] grid spacings",
        )?;
        in_range("strategy.chase_cone", st.chase_cone, 1e-3, 1.5, false, "a number in [0.001, 1.5] rad")?;
        in_range(
            "strategy.chase_linear",
            st.chase_linear,
            1e-6,
            st.chase_cone,
            false,
            "a number in [10⁻⁶, strategy.chase_cone] rad",
        )?;
        in_range("game.time_limit", self.game.time_limit, 1e-3, 3600.0, false, "a number in [0.001, 3600] s")?;
        let n = &self.numerics;
        in_range(
            "numerics.plant_step",
            n.plant_step,
            0.0,
            n.control_period,
            true,
            "a number in (0, numerics.control_period] s, a whole fraction of it",
        )?;
        let ratio = n.control_period / n.plant_step;
        if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-6 * ratio.max(1.0) {
            return Err(err(
                "numerics.plant_step",
                n.plant_step,
                &format!("a whole fraction of numerics.control_period = {} s", n.control_period),
            ));
        }
        if n.control_period < 1e-6 || ratio > 1e4 {
            return Err(err(
                "numerics.plant_step",
                n.plant_step,
                "at most 10 000 substeps per control period, control period ≥ 1 µs",
            ));
        }
        Ok(())
    }

    fn validate_controller(&self) -> Result<(), ScenarioError> {
        let g = &self.pursuer.gains;
        // Poles beyond 10⁴ rad/s are far past what a 1 ms control period can realise.
        in_range("pursuer.gains.speed_pole", g.speed_pole, 1e-3, 1e4, false, POLE)?;
        in_range("pursuer.gains.yaw_rate_pole", g.yaw_rate_pole, 1e-3, 1e4, false, POLE)?;
        in_range("pursuer.gains.heading_pole", g.heading_pole, 1e-3, 1e4, false, POLE)?;
        in_range("pursuer.gains.gain_floor", g.gain_floor, 1e-3, 1.0, false, "a number in [0.001, 1)")?;
        if g.gain_floor >= 1.0 {
            return Err(err("pursuer.gains.gain_floor", g.gain_floor, "a number in [0.001, 1)"));
        }
        if let Some(r) = &self.pursuer.model.robot {
            check_robot("pursuer.model.robot", r)?;
        }
        if let Some(s) = &self.pursuer.model.surface {
            check_surface("pursuer.model.surface", s)?;
        }
        Ok(())
    }

    /// The slip plant's stiffness is largest at standstill (the slips divide by `√(v² + ε²)`),
    /// so the substeps a control period can need are known before the run: refuse a plant that
    /// would need more than the engine's budget.
    fn check_substep_budget(&self) -> Result<(), ScenarioError> {
        use crate::sim::engine::{EXPONENTIAL_ACCURACY_BUDGET, MAX_SUBSTEPS_PER_PERIOD, STABILITY_BUDGET};
        if self.pursuer.kind == PursuerKind::Classical {
            return Ok(());
        }
        let model = crate::robot::SlipRobot::new(self.robot, self.surface);
        let rest = crate::robot::RobotState::from_array(&[0.0; 8]);
        let (lambda, budget) = match self.numerics.integrator {
            crate::sim::Integrator::Rk4 => (model.stiffness_bound(&rest), STABILITY_BUDGET),
            crate::sim::Integrator::Etdrk4 => (model.explicit_stiffness_bound(&rest), EXPONENTIAL_ACCURACY_BUDGET),
        };
        let needed = self.numerics.control_period * lambda / budget;
        if needed.is_finite() && needed <= MAX_SUBSTEPS_PER_PERIOD as f64 {
            return Ok(());
        }
        Err(err(
            "numerics.control_period",
            self.numerics.control_period,
            &format!(
                "a period the plant can be integrated over in at most {MAX_SUBSTEPS_PER_PERIOD} substeps: this robot and surface have a stiffness of {lambda:.3e} s⁻¹ at standstill (set by robot.mass, robot.yaw_inertia, robot.wheel_inertia, robot.wheel_radius, robot.half_track, robot.axle_offset, robot.gravity, robot.slip_speed_epsilon, robot.drive_load_fraction, surface.mu, surface.lateral.B, surface.lateral.C, surface.longitudinal.B and surface.longitudinal.C), which needs {needed:.3e}; shorten the control period or change those values"
            ),
        ))
    }

    /// The pursuer's keys, whatever its kind uses: a value out of range is refused even where
    /// this run would not read it (a study that varies the kind, a file edited later).
    /// The schedule evader's knots: given where the policy reads them, each step and heading
    /// finite and in range, and few enough to hold.
    fn validate_evader_schedule(&self) -> Result<(), ScenarioError> {
        let e = &self.evader;
        match &e.schedule {
            None if e.policy == EvaderPolicyKind::Schedule => Err(err(
                "evader.schedule",
                "(missing)",
                "a table `{ step = …, headings = [ … ] }` when evader.policy = \"schedule\"",
            )),
            None => Ok(()),
            Some(schedule) => {
                in_range("evader.schedule.step", schedule.step, 1e-4, 3600.0, false, "a number in [0.0001, 3600] s")?;
                let n = schedule.headings.len();
                if n == 0 || n > MAX_SCHEDULE_KNOTS {
                    return Err(err(
                        "evader.schedule.headings",
                        format!("{n} knots"),
                        &format!("1 to {MAX_SCHEDULE_KNOTS} headings"),
                    ));
                }
                for (i, h) in schedule.headings.iter().enumerate() {
                    in_range(
                        &format!("evader.schedule.headings[{i}]"),
                        *h,
                        -1e3,
                        1e3,
                        false,
                        "a number in [-1000, 1000] rad",
                    )?;
                }
                Ok(())
            }
        }
    }

    fn validate_disturbance(&self) -> Result<(), ScenarioError> {
        let d = &self.disturbance;
        for (key, x, hi, unit) in [
            ("disturbance.position_noise", d.position_noise, 10.0, "m"),
            ("disturbance.heading_noise", d.heading_noise, 1.0, "rad"),
            ("disturbance.speed_noise", d.speed_noise, 10.0, "m/s"),
            ("disturbance.yaw_rate_noise", d.yaw_rate_noise, 10.0, "rad/s"),
            ("disturbance.wheel_spin_noise", d.wheel_spin_noise, 100.0, "rad/s"),
            ("disturbance.evader_noise", d.evader_noise, 10.0, "m"),
            ("disturbance.actuator_lag", d.actuator_lag, 10.0, "s"),
        ] {
            in_range(key, x, 0.0, hi, false, &format!("a number in [0, {hi}] {unit}"))?;
        }
        if d.delay_periods > MAX_DELAY_PERIODS {
            return Err(err(
                "disturbance.delay_periods",
                d.delay_periods,
                &format!("a whole number of control periods in [0, {MAX_DELAY_PERIODS}]"),
            ));
        }
        if d.seed > MAX_SEED {
            return Err(err(
                "disturbance.seed",
                d.seed,
                "a whole number in [0, 2⁵³] (exact as a JSON or Python float too)",
            ));
        }
        Ok(())
    }

    fn validate_pursuer(&self) -> Result<(), ScenarioError> {
        use crate::game::traction::{Variant, validate_settings};
        validate_settings(Variant::InstantTurn, &self.traction_game).map_err(traction_game_key)?;
        self.validate_controller()?;
        self.validate_near_optimal_gains()?;
        if let Some(tab) = &self.pursuer.schedule {
            Self::validate_schedule(tab)?;
        }
        match self.pursuer.kind {
            PursuerKind::Classical | PursuerKind::Feedback | PursuerKind::NearOptimal => Ok(()),
            PursuerKind::TractionOptimal => {
                if self.evader.speed >= self.game.pursuer_speed {
                    return Err(err(
                        "evader.speed",
                        self.evader.speed,
                        "below game.pursuer_speed (the game needs w2 < w1)",
                    ));
                }
                use crate::game::traction::{Variant, validate};
                validate(Variant::InstantTurn, &self.traction_limits(Variant::InstantTurn), &self.traction_game)
                    .map_err(traction_game_key)?;
                Ok(())
            }
            PursuerKind::OpenLoop => match &self.pursuer.schedule {
                Some(_) => Ok(()),
                None => Err(err(
                    "pursuer.schedule",
                    "missing",
                    "a table {t, tau1, tau2} or pursuer.schedule_file: the open-loop pursuer (pursuer.kind = \"open-loop\", the default kind) plays a torque schedule",
                )),
            },
        }
    }

    fn validate_near_optimal_gains(&self) -> Result<(), ScenarioError> {
        let g = &self.pursuer.near_optimal;
        if let Some(b) = g.f3_bound {
            in_range("pursuer.near_optimal.f3_bound", b, 1e-3, 1e6, false, "a number in [0.001, 10⁶] N")?;
        }
        in_range("pursuer.near_optimal.lambda", g.lambda, 1e-3, 1e4, false, "a number in [0.001, 10 000] 1/s")?;
        if let Some(a) = g.alpha {
            in_range("pursuer.near_optimal.alpha", a, 1e-6, 1e6, false, "a number in [10⁻⁶, 10⁶] N")?;
        }
        in_range("pursuer.near_optimal.delta_a", g.delta_a, 0.0, 1e3, false, "a number in [0, 1000] m/s²")?;
        if let Some(n) = g.esc_gain {
            in_range("pursuer.near_optimal.esc_gain", n, 1e-6, 1e6, false, "a number in [10⁻⁶, 10⁶] N/s")?;
        }
        in_range("pursuer.near_optimal.speed_gain", g.speed_gain, 1e-6, 1e4, false, "a number in [10⁻⁶, 10 000]")?;
        in_range("pursuer.near_optimal.observer_gain", g.observer_gain, 1.0, 100.0, true, "a number in (1, 100]")?;
        in_range(
            "pursuer.near_optimal.observer_filter",
            g.observer_filter,
            1e-5,
            10.0,
            false,
            "a number in [10⁻⁵, 10] s",
        )?;
        in_range(
            "pursuer.near_optimal.force_time_constant",
            g.force_time_constant,
            1e-5,
            10.0,
            false,
            "a number in [10⁻⁵, 10] s",
        )?;
        if let Some(p) = g.entry_pole {
            in_range("pursuer.near_optimal.entry_pole", p, 1e-3, 200.0, false, "a number in [0.001, 200] rad/s")?;
        }
        if let Some(k) = g.curve_speed {
            in_range("pursuer.near_optimal.curve_speed", k, 0.01, 1.0, false, "a number in [0.01, 1]")?;
        }
        in_range(
            "pursuer.near_optimal.curve_deceleration",
            g.curve_deceleration,
            1e-3,
            100.0,
            false,
            "a number in [0.001, 100] m/s²",
        )?;
        in_range("pursuer.near_optimal.handover", g.handover, 0.0, 0.99, false, "a number in [0, 0.99]")?;
        in_range(
            "pursuer.near_optimal.entry_slip_gain",
            g.entry_slip_gain,
            0.0,
            1e3,
            false,
            "a number in [0, 1000] 1/s",
        )
    }

    fn validate_schedule(tab: &crate::control::TorqueTable) -> Result<(), ScenarioError> {
        if tab.t.is_empty() {
            return Err(err("pursuer.schedule.t", "[]", "at least one knot"));
        }
        if tab.tau1.len() != tab.t.len() || tab.tau2.len() != tab.t.len() {
            return Err(err(
                "pursuer.schedule",
                format!("t: {}, tau1: {}, tau2: {} values", tab.t.len(), tab.tau1.len(), tab.tau2.len()),
                "columns t, tau1 and tau2 of equal length",
            ));
        }
        for (i, w) in tab.t.windows(2).enumerate() {
            if w[1] < w[0] {
                return Err(err(&format!("pursuer.schedule.t[{}]", i + 1), w[1], "non-decreasing times"));
            }
        }
        for (col, v) in [("t", &tab.t), ("tau1", &tab.tau1), ("tau2", &tab.tau2)] {
            for (i, x) in v.iter().enumerate() {
                finite(&format!("pursuer.schedule.{col}[{i}]"), *x)?;
            }
        }
        Ok(())
    }
}

/// A traction solver's refusal of a scenario's `traction_game` grid, under the scenario's key (the
/// solver names its settings `solver.*`, as the `value` command's options).
fn traction_game_key(e: crate::game::SolverError) -> ScenarioError {
    let mut e = ScenarioError::from(e);
    if let Some(rest) = e.key.strip_prefix("solver.") {
        e.key = format!("traction_game.{rest}");
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid() {
        for (name, _) in PRESETS {
            preset(name).unwrap().validate().unwrap();
        }
    }

    #[test]
    fn a_plant_too_stiff_for_the_substep_budget_is_refused_before_it_runs() {
        // Each of these made the substep count of a control period astronomically large (a hang).
        // A mass or gravity of 1e300 is now out of its plausible range, refused by its own key.
        let mut s = preset("open-loop-turn").unwrap();
        s.robot.mass = 1e300;
        assert_eq!(s.validate().unwrap_err().key, "robot.mass");
        let mut s = preset("open-loop-turn").unwrap();
        s.robot.gravity = 1e300;
        assert_eq!(s.validate().unwrap_err().key, "robot.gravity");
        // So is a stiffness factor of 1e300 or 1e9 (B ≤ 10⁴ rad⁻¹).
        for (b, key) in [(1e300, "surface.longitudinal.B"), (1e9, "surface.longitudinal.B")] {
            let mut s = preset("open-loop-turn").unwrap();
            s.surface.longitudinal.b = b;
            assert_eq!(s.validate().unwrap_err().key, key);
        }
        let mut s = preset("open-loop-turn").unwrap();
        s.surface.lateral.b = 1e300;
        assert_eq!(s.validate().unwrap_err().key, "surface.lateral.B");
        // Within the ranges, a plant can still be too stiff: the budget refuses it.
        type Break = fn(&mut Scenario);
        let breaks: [(&str, Break); 1] = [("robot.wheel_inertia = 1e-9 with surface.longitudinal.B = 1e4", |s| {
            s.robot.wheel_inertia = 1e-9;
            s.surface.longitudinal.b = 1e4;
        })];
        for (what, f) in breaks {
            let mut s = preset("open-loop-turn").unwrap();
            f(&mut s);
            let e = s.validate().unwrap_err();
            assert_eq!(e.key, "numerics.control_period", "{what}: {e}");
            assert!(e.allowed.contains("substeps"), "{what}: {e}");
        }
        // Every preset passes, with both integrators.
        for (name, _) in PRESETS {
            let mut s = preset(name).unwrap();
            s.validate().unwrap();
            s.numerics.integrator = crate::sim::Integrator::Etdrk4;
            s.numerics.plant_step = s.numerics.control_period;
            s.validate().unwrap();
        }
    }

    #[test]
    fn a_heading_schedule_is_checked_knot_by_knot() {
        use crate::evader::HeadingSchedule;
        let mut s = preset("near-optimal").unwrap();
        s.evader.policy = EvaderPolicyKind::Schedule;
        assert_eq!(s.validate().unwrap_err().key, "evader.schedule");
        s.evader.schedule = Some(HeadingSchedule { step: 0.1, headings: vec![0.0, 1.0, f64::NAN] });
        let e = s.validate().unwrap_err();
        assert_eq!((e.key.as_str(), e.value.as_str()), ("evader.schedule.headings[2]", "NaN"));
        s.evader.schedule = Some(HeadingSchedule { step: 0.0, headings: vec![0.0] });
        assert_eq!(s.validate().unwrap_err().key, "evader.schedule.step");
        s.evader.schedule = Some(HeadingSchedule { step: 0.1, headings: Vec::new() });
        assert_eq!(s.validate().unwrap_err().key, "evader.schedule.headings");
        s.evader.schedule = Some(HeadingSchedule { step: 0.1, headings: vec![0.5; MAX_SCHEDULE_KNOTS + 1] });
        assert_eq!(s.validate().unwrap_err().key, "evader.schedule.headings");
        s.evader.schedule = Some(HeadingSchedule { step: 0.1, headings: vec![0.5, -0.5] });
        s.validate().unwrap();
        // From text: an unknown key inside the table is named.
        let e = from_toml("[evader]\npolicy = \"schedule\"\nschedule = { step = 0.1, headings = [0.0], knots = 3 }\n")
            .unwrap_err();
        assert!(e.contains("knots"), "{e}");
    }

    #[test]
    fn a_value_is_checked_where_the_run_does_not_use_it() {
        // Stage 1 has no wheel controller, but a NaN pole is still refused by its key.
        let mut s = preset("classical").unwrap();
        s.pursuer.gains.speed_pole = f64::NAN;
        assert_eq!(s.validate().unwrap_err().key, "pursuer.gains.speed_pole");
        let mut s = preset("open-loop-turn").unwrap();
        s.pursuer.near_optimal.observer_gain = 0.5;
        assert_eq!(s.validate().unwrap_err().key, "pursuer.near_optimal.observer_gain");
        let mut s = preset("open-loop-turn").unwrap();
        s.strategy.chase_cone = -1.0;
        assert_eq!(s.validate().unwrap_err().key, "strategy.chase_cone");
    }

    #[test]
    fn the_traction_games_grid_is_refused_under_its_scenario_key() {
        // An even plane (no middle node) on any pursuer, by its own range.
        let mut s = preset("near-optimal").unwrap();
        s.traction_game.nodes = 134;
        assert_eq!(s.validate().unwrap_err().key, "traction_game.nodes");
        // A plane inside the capture circle and a solve too large: checks that need the
        // traction-optimal pursuer's limits.
        let mut s = preset("traction-optimal").unwrap();
        s.traction_game.extent = 0.5 * s.game.capture_radius;
        assert_eq!(s.validate().unwrap_err().key, "traction_game.extent");
        let mut s = preset("traction-optimal").unwrap();
        (s.traction_game.nodes, s.traction_game.speed_nodes) = (4001, 1001);
        assert_eq!(s.validate().unwrap_err().key, "traction_game.nodes");
    }

    #[test]
    fn tables_and_fixed_arrays_are_read_by_their_shape_only() {
        // A table given as an array would be read positionally by serde; a longer fixed array
        // would lose its tail. Both are refused, naming the key.
        let e = from_toml("game = [1.0, 2.0]\n").unwrap_err();
        assert!(e.contains("key `game`") && e.contains("expected a table"), "{e}");
        let e = from_toml("[start]\npursuer = [0.0, 1.0, 99.0]\n").unwrap_err();
        assert!(e.contains("key `start.pursuer`") && e.contains("exactly 2"), "{e}");
        let e = from_toml("[start]\nevader = [0.0]\n").unwrap_err();
        assert!(e.contains("key `start.evader`"), "{e}");
        // A schedule's lists have any length.
        let s = from_toml("[pursuer.schedule]\nt = [0.0, 1.0, 2.0]\ntau1 = [0, 0, 0]\ntau2 = [0, 0, 0]\n").unwrap();
        assert_eq!(s.pursuer.schedule.unwrap().t.len(), 3);
        // The same from a tree (the Python package's dicts, a study's runs).
        let e = from_tree(serde_json::json!({"start": {"evader": [1.0, 2.0, 3.0]}})).unwrap_err();
        assert!(e.contains("start.evader"), "{e}");
    }

    #[test]
    fn a_pursuer_kinds_name_is_the_files() {
        for kind in PursuerKind::ALL {
            assert_eq!(serde_json::to_value(kind).unwrap(), kind.name(), "{kind:?}");
            // Only the kinematic pursuer leaves the slip plant; Stages 2 and 3 are the guided
            // slip pursuers, and with Stage 1 they follow the classical game.
            assert_eq!(kind.drives_slip_plant(), kind != PursuerKind::Classical);
            assert!(!kind.is_guided_slip() || (kind.drives_slip_plant() && kind.follows_classical_game()));
        }
    }

    #[test]
    fn syntax_and_type_errors_give_line_and_column() {
        let e = from_toml("[surface]\nmu = \n").unwrap_err();
        assert!(e.starts_with("line 2, column 6"), "{e}");
        let e = from_toml("name = \"x\"\n[surface]\nmu = \"wet\"\n").unwrap_err();
        assert!(e.starts_with("line 3, column 6: key `surface.mu`"), "{e}");
        assert!(!e.contains('\n'), "one line: {e}");
        // A file that ends where a value must come.
        let e = from_toml("[numerics]\nplant_step =").unwrap_err();
        assert!(e.starts_with("line 2, column 13: ") && e.len() > "line 2, column 13: ".len(), "{e}");
    }

    #[test]
    fn bad_values_name_their_key() {
        let mut s = preset("open-loop-turn").unwrap();
        s.robot.mass = -1.0;
        assert_eq!(s.validate().unwrap_err().key, "robot.mass");
        let mut s = preset("open-loop-turn").unwrap();
        s.numerics.plant_step = 3e-4;
        assert_eq!(s.validate().unwrap_err().key, "numerics.plant_step");
        let mut s = preset("open-loop-turn").unwrap();
        s.surface.mu = f64::NAN;
        assert_eq!(s.validate().unwrap_err().key, "surface.mu");
    }
}
