//! Simulation: integrators, the pursuer bodies the engine can drive, and the sampled-data loop.

pub mod disturbance;
pub mod engine;
pub mod interface;
pub mod kinematic;
pub mod ode;
pub mod outcome;
pub mod plant;

pub use disturbance::{Disturbances, Disturbed};
pub use engine::{Control, Integrator, Simulation, SimulationSettings, simulate};
pub use interface::{
    Action, Diagnostics, EvaderPolicy, F3_HAT, Measurement, Pair, Players, Pursuer, Recorder, Sample, Segment, TURN,
    Vehicle,
};
pub use kinematic::{Unicycle, UnicycleRecord};
pub use outcome::{Ending, Outcome, RunResult, RunSummary};
pub use plant::{SlipPlant, SlipRecord};
