//! # chauffeur
//!
//! Pursuit–evasion with a two-wheeled robot whose wheels slip: the system of *Near-Optimal
//! Autonomous Pursuit Evasion for Nonholonomic Wheeled Mobile Robot Subject to Wheel Slip*
//! (the paper). This crate is the science: models, controllers and the simulation engine. It
//! does no I/O; the `chauffeur` program writes files and figures.
//!
//! ## Conventions
//!
//! Defined once, in [`frame`]: SI units and radians; φ counter-clockwise from +x; wheel 1 is the
//! **right** wheel; the axle centre `P0` lies `d` behind the centre of mass `Pc`; `F3` acts at
//! `P0` along the body's left axis and opposes lateral slip, so `F3 < 0` in a right turn.
//!
//! ## Where each equation of the paper lives
//!
//! | paper | item | notes |
//! |---|---|---|
//! | eq. (1.1), (1.2) | [`robot::SlipRobot::derivative`] | |
//! | eq. (2) | [`robot::SlipRobot::slip`] | regularised at standstill, `D(v) = √(v² + ε²)` |
//! | eqs. (3)–(5) | [`frame::AxleGeometry::kinematics`] | speeds, not derivatives (docs/paper-notes.md) |
//! | eq. (6) | [`tire::MagicFormula`] | `K1 = D = μ·Fz`, `K2 = C`, `K3 = B`, `K4 = E`; optional friction circle, [`robot::CombinedSlip`] (beyond the paper) |
//! | Fig. 3 | [`tire::MagicFormula::LATERAL`] | coefficients chosen, see [`tire`] |
//! | Sec. II (the game) | [`game`], [`game::solver::ValueFunction`], [`game::strategy`], [`game::kind`] | one semi-Lagrangian tube for every game (`game::tube`), strategies from its snapshots |
//! | Sec. II, "extremely hard" (beyond the paper) | [`game::traction`] | the game under the traction limit, speed (and yaw rate) as states |
//! | Sec. IV (I/O linearization) | [`control::io_linearization`], [`control::feedback`] | derivation in the module docs; sampled-data hold compensation |
//! | eqs. (7)–(16) (extremum seeking) | [`control::near_optimal::ExtremumSeeking`] | bracket of eq. (7) corrected (docs/paper-notes.md); Φ = sin(2πs/α), the smooth form of sgn sin |
//! | eqs. (17)–(21) (speed) | [`control::near_optimal::NearOptimalPursuer`] | sign of eq. (21) corrected (docs/paper-notes.md) |
//! | eqs. (22)–(28) (observer) | [`control::near_optimal::TractionObserver`] | discrete boundary layer |
//! | Sec. V.D (force tracking) | [`control::near_optimal::force_tracking`] | designed here (the paper omits it) |
//! | Sec. VI (presets) | [`scenario::preset`] | `classical`, `feedback`, `near-optimal` |
//!
//! ## Map
//!
//! * [`frame`] — conventions, body frame, wheel kinematics.
//! * [`tire`] — Magic Formula: force, slope, peak, inverse on the stable branch.
//! * [`robot`] — parameters, state, slips, forces and the dynamics of the slip model.
//! * [`sim`] — RK integrators as tableaus, the vehicle/pursuer/evader traits and the
//!   sampled-data loop with capture location.
//! * [`game`] — the classical Homicidal Chauffeur game: solver, strategies, game of kind; and
//!   the game under the traction limit ([`game::traction`]).
//! * [`guidance`] — the game's optimal play as guidance for any pursuer; optimal evasion.
//! * [`control`] — the pursuers' controllers.
//! * [`evader`] — evader policies.
//! * [`scenario`] — the scenario structure, its validation and the presets.
//! * [`trajectory`] — the one row schema of every run.
//! * [`recording`] — what a run leaves: its rows, their details, a study's figures.
//! * [`plan`] — one plan per run: a scenario validated once, its games, plant, controller and
//!   simulation.
//! * [`run`] — running and recording through a plan.
//! * [`mod@env`] — the reinforcement-learning environment's step (observation, reward, ends), one
//!   at a time or batched across threads.
//! * `study`, `paper` — studies and the paper's reproduction (feature `study`).
//!
//! The repository's ARCHITECTURE.md gives the layer order the imports follow (each module uses
//! only lower layers; a test reads the imports). Features: `files` (scenario text, CSV
//! schedules), `archive` (`.npz` games), `study`; all default.
#![warn(missing_docs)]

#[cfg(feature = "study")]
pub mod adversary;
pub mod control;
pub mod env;
pub mod evader;
pub mod frame;
pub mod game;
pub mod guidance;
#[cfg(feature = "study")]
pub mod paper;
pub mod plan;
pub mod recording;
pub mod robot;
pub mod run;
pub mod scenario;
pub mod sim;
#[cfg(feature = "study")]
pub mod study;
pub mod tire;
pub mod trajectory;
