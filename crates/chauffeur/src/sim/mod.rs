//! Simulation: integrators, the pursuer bodies the engine can drive, and the sampled-data loop.

pub mod engine;
pub mod kinematic;
pub mod ode;
pub mod outcome;
pub mod plant;

pub use engine::{
    Action, Control, Diagnostics, EvaderPolicy, F3_HAT, Integrator, Measurement, Pair, Players, Pursuer, Recorder,
    Sample, Segment, Simulation, SimulationSettings, TURN, Vehicle, simulate,
};
pub use kinematic::{Unicycle, UnicycleRecord};
pub use outcome::{Ending, Outcome, RunResult, RunSummary};
pub use plant::{SlipPlant, SlipRecord};
