//! A tyre model written outside the library: a linear-saturated traction curve on the slip
//! plant, driven by the library's Stage 3 pursuer against the classical game's optimal evader.
//!
//! The curve is `F(S) = D·sat(k·S/D)`: linear with the Magic Formula's slope at zero slip,
//! `k = B·C·D`, up to the same peak `D = μ·F_z`, and flat beyond (no fall past the peak). The
//! library gives the slips at a state (`SlipRobot::slip`) and the rigid-body and wheel dynamics
//! from forces (`SlipRobot::derivative_from_forces`); this file gives the forces and wraps them,
//! with the library plant's sensors and actuators, as a body of the engine ([`Vehicle`]). The controller keeps its Magic-Formula model: a model
//! mismatch, as on a real floor. From the paper's start on μ = 0.3 Stage 3 captures at 7.577 s
//! on these tyres and at 7.582 s on the library's: the curves share their slope and peak, and
//! the saturated one gives a little more beyond the peak, where Stage 3's turns barely go.
//!
//! The library has the same curve as a scenario value, `surface.tyre = "linear-saturated"` (a
//! test below checks they agree); this file shows how a curve of one's own plugs in.
//!
//! `cargo run --release -p chauffeur --example linear_tyre` (a few seconds: most of it solves the
//! classical game). `cargo test` runs it too.

use chauffeur::frame::{Point, Pose};
use chauffeur::game::strategy::StrategySettings;
use chauffeur::guidance::{Guidance, OptimalEvasion};
use chauffeur::plan::{settings, slip_plant, solve_game};
use chauffeur::robot::{Contact, Forces, RobotState, Torques};
use chauffeur::run::slip_pursuer;
use chauffeur::scenario::preset;
use chauffeur::sim::{Measurement, Pair, RunResult, Simulation, SlipPlant, SlipRecord, Vehicle};

/// The linear-saturated curve `D·sat(k·S/D)` of slope `k` at zero slip and peak `D`.
fn saturated(slope: f64, slip: f64, peak: f64) -> f64 {
    (slope * slip).clamp(-peak, peak)
}

/// The library's slip plant with linear-saturated tyres: its sensors, actuators and stiffness
/// bound are the library plant's, its forces this file's.
struct LinearTyrePlant {
    plant: SlipPlant,
}

impl LinearTyrePlant {
    /// The slips and the forces at a state (`F3` opposes the lateral slip).
    fn forces(&self, s: &RobotState) -> (chauffeur::robot::Slip, Forces) {
        let r = self.plant.model();
        let k = r.params.geometry().kinematics(s.phi, s.vx, s.vy, s.phidot);
        let slip = r.slip(&k, s.omega1, s.omega2);
        let (dw, dl) = (r.wheel_peak(), r.lateral_peak());
        let (lon, lat) = (&r.surface.longitudinal, &r.surface.lateral);
        let forces = Forces {
            f1: saturated(lon.stiffness(dw), slip.sr1, dw),
            f2: saturated(lon.stiffness(dw), slip.sr2, dw),
            f3: -saturated(lat.stiffness(dl), slip.sa, dl),
        };
        (slip, forces)
    }
}

impl Vehicle for LinearTyrePlant {
    type State = [f64; 8];
    type Input = Torques;
    type Record = SlipRecord;

    fn derivative(&self, state: &[f64; 8], input: &Torques) -> [f64; 8] {
        let s = RobotState::from_array(state);
        let (_, forces) = self.forces(&s);
        self.plant.model().derivative_from_forces(&s, *input, &forces).to_array()
    }

    fn pose(&self, state: &[f64; 8]) -> Pose {
        self.plant.pose(state)
    }

    fn measure(&self, t: f64, state: &[f64; 8]) -> Measurement {
        self.plant.measure(t, state)
    }

    fn actuate(&self, input: Torques) -> Torques {
        self.plant.actuate(input)
    }

    /// The curves' largest slope is the Magic Formula's at zero slip, so its bound holds.
    fn stiffness_bound(&self, state: &[f64; 8]) -> f64 {
        self.plant.stiffness_bound(state)
    }

    fn record(&self, state: &[f64; 8], input: &Torques) -> SlipRecord {
        let s = RobotState::from_array(state);
        let (slip, forces) = self.forces(&s);
        let kinematics = self.plant.model().params.geometry().kinematics(s.phi, s.vx, s.vy, s.phidot);
        // The slopes are not recorded.
        SlipRecord::new(&s, input, &Contact { kinematics, slip, forces, slopes: [0.0; 3] })
    }
}

/// Stage 3 from the preset's start on μ = 0.3 on the linear-saturated tyres (`linear`) or on the
/// library's own plant, against the classical game's optimal evader; the samples' records and
/// the lateral peak.
fn chase(linear: bool) -> (RunResult<[f64; 8]>, Vec<chauffeur::sim::Sample<SlipRecord>>, f64) {
    let s = preset("near-optimal").expect("a preset");
    let value = solve_game(&s).expect("the preset's game is valid");
    let evader = OptimalEvasion(Guidance::new(value.clone(), StrategySettings::default()));
    let pursuer = slip_pursuer(&s, Some(value)).expect("Stage 3 is a slip pursuer");
    let (library_plant, x0) = slip_plant(&s);
    let start = Point::new(s.start.evader[0], s.start.evader[1]);
    let mut rows = Vec::new();
    let peak = library_plant.model().lateral_peak();
    let r = if linear {
        let plant = LinearTyrePlant { plant: library_plant };
        Simulation::new(plant, Pair { pursuer, evader }, settings(&s), x0.to_array(), start).run(&mut rows)
    } else {
        Simulation::new(library_plant, Pair { pursuer, evader }, settings(&s), x0.to_array(), start).run(&mut rows)
    };
    (r, rows, peak)
}

fn main() {
    for (name, linear) in [("Magic Formula (the library's plant)", false), ("linear-saturated (this file)", true)] {
        let (r, _, _) = chase(linear);
        match r.capture_time() {
            Some(t) => println!("{name}: Stage 3 captures at {t:.4} s"),
            None => println!("{name}: no capture, final distance {:.3} m", r.final_distance),
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn stage3_captures_on_linear_saturated_tyres_whose_lateral_force_never_passes_its_peak() {
        let (r, rows, peak) = super::chase(true);
        assert!(r.capture_time().is_some(), "final distance {}", r.final_distance);
        assert!(r.final_state.iter().all(|x| x.is_finite()));
        // The saturated curve is the bound: |F3| ≤ D at every sample, and the turns reach it.
        let most = rows.iter().map(|s| s.body.f3.abs()).fold(0.0, f64::max);
        assert!(most <= peak * (1.0 + 1e-12), "{most} > {peak}");
        assert!(most > 0.5 * peak, "the turns use the traction: {most} of {peak}");
    }

    #[test]
    fn the_librarys_own_linear_saturated_tyre_is_this_files() {
        // The same curve as a scenario value (`surface.tyre`), with the controller's model kept
        // on the Magic Formula as here: the same run, up to the round-off of the plant's two
        // routes to the body frame (at most one control sample apart at capture).
        use chauffeur::robot::Surface;
        use chauffeur::tire::TyreModel;
        let mut s = chauffeur::scenario::preset("near-optimal").unwrap();
        s.pursuer.model.surface = Some(Surface::default());
        s.surface.tyre = TyreModel::LinearSaturated;
        let library = chauffeur::run::run_scenario(&s, None, &mut ()).unwrap().capture_time.expect("captured");
        let here = super::chase(true).0.capture_time().expect("captured");
        assert!((library - here).abs() <= s.numerics.control_period, "{library} against {here}");
        let magic = chauffeur::run::run_scenario(&chauffeur::scenario::preset("near-optimal").unwrap(), None, &mut ());
        assert_ne!(Some(library), magic.unwrap().capture_time, "the tyre changes the run");
    }
}
