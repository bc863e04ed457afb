//! Simulation: integrators, the pursuer bodies the engine can drive, and the sampled-data loop.

pub mod engine;
pub mod kinematic;
pub mod ode;
pub mod plant;

pub use engine::{
    Action, Control, Diagnostics, Ending, EvaderPolicy, F3_HAT, Integrator, Measurement, Outcome, Pair, Players,
    Pursuer, Recorder, RunResult, Sample, Segment, Simulation, SimulationSettings, TURN, Vehicle, simulate,
};
pub use kinematic::{Unicycle, UnicycleRecord};
pub use plant::{SlipPlant, SlipRecord};
