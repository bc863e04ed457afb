//! Controllers of the pursuer. Each sees a [`crate::sim::Measurement`] and the evader's position,
//! never the plant's true forces, and returns an input held over one control period.

pub mod open_loop;

pub use open_loop::{OpenLoop, TorqueTable};
