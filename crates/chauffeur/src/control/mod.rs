//! Controllers of the pursuer. Each sees a [`crate::sim::Measurement`] and the evader's position,
//! never the plant's true forces, and returns an input held over one control period.

pub mod classical;
pub mod feedback;
pub mod io_linearization;
pub mod near_optimal;
pub mod open_loop;
pub mod traction_optimal;

pub use classical::ClassicalPursuer;
pub use feedback::FeedbackPursuer;
pub use io_linearization::IoGains;
pub use near_optimal::{NearOptimalGains, NearOptimalPursuer};
pub use open_loop::{OpenLoop, TorqueTable};
