//! The open-loop pursuer: replays a torque schedule, so the plant can be driven and checked before
//! any controller exists.

use crate::frame::Point;
use crate::robot::Torques;
use crate::sim::{Action, Measurement, Pursuer};
use serde::{Deserialize, Serialize};

/// A torque schedule: columns `t` (s, non-decreasing), `tau1`, `tau2` (N·m). Between knots the
/// torques are interpolated linearly; a repeated time makes a step; before the first knot and
/// after the last the end values hold.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueTable {
    /// Knot times, s.
    pub t: Vec<f64>,
    /// Right-wheel torque at the knots, N·m.
    pub tau1: Vec<f64>,
    /// Left-wheel torque at the knots, N·m.
    pub tau2: Vec<f64>,
}

impl TorqueTable {
    #[cfg(feature = "files")]
    /// Parses a torque schedule from CSV text with the columns `t,tau1,tau2` (any order, other
    /// columns ignored; a file's reading is the front end's). An error names the row and column.
    ///
    /// ```
    /// let tab = chauffeur::control::TorqueTable::from_csv("t,tau1,tau2\n0,1,2\n1,3,4\n").unwrap();
    /// assert_eq!(tab.tau2, vec![2.0, 4.0]);
    /// ```
    pub fn from_csv(text: &str) -> Result<Self, String> {
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let headers = r.headers().map_err(|e| e.to_string())?.clone();
        let col = |name: &str| {
            headers
                .iter()
                .position(|h| h.trim() == name)
                .ok_or_else(|| format!("missing column `{name}` (need t,tau1,tau2)"))
        };
        let (it, i1, i2) = (col("t")?, col("tau1")?, col("tau2")?);
        let mut tab = TorqueTable::default();
        for (row, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| e.to_string())?;
            let get = |i: usize, name: &str| -> Result<f64, String> {
                let field = rec.get(i).unwrap_or("").trim();
                field.parse::<f64>().map_err(|_| format!("row {}: `{name}` = \"{field}\" is not a number", row + 2))
            };
            tab.t.push(get(it, "t")?);
            tab.tau1.push(get(i1, "tau1")?);
            tab.tau2.push(get(i2, "tau2")?);
        }
        Ok(tab)
    }

    /// The torques at time `t`. The table must be valid (see the scenario's validation).
    pub fn at(&self, t: f64) -> Torques {
        let n = self.t.len();
        if n == 0 {
            return Torques::default();
        }
        if t <= self.t[0] {
            return Torques { tau1: self.tau1[0], tau2: self.tau2[0] };
        }
        // Last knot with time ≤ t (right-continuous at steps).
        let i = self.t.partition_point(|&ti| ti <= t);
        if i >= n {
            return Torques { tau1: self.tau1[n - 1], tau2: self.tau2[n - 1] };
        }
        let (t0, t1) = (self.t[i - 1], self.t[i]);
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        Torques {
            tau1: self.tau1[i - 1] + w * (self.tau1[i] - self.tau1[i - 1]),
            tau2: self.tau2[i - 1] + w * (self.tau2[i] - self.tau2[i - 1]),
        }
    }
}

/// Replays a [`TorqueTable`], sampled at each control instant.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenLoop {
    /// The schedule.
    pub table: TorqueTable,
}

impl Pursuer<Torques> for OpenLoop {
    fn act(&mut self, m: &Measurement, _evader: Point) -> Action<Torques> {
        Action::input(self.table.at(m.t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_holds_and_steps() {
        let tab = TorqueTable { t: vec![0.0, 1.0, 1.0, 2.0], tau1: vec![0.0, 1.0, -1.0, -1.0], tau2: vec![0.0; 4] };
        assert_eq!(tab.at(-1.0).tau1, 0.0);
        assert!((tab.at(0.5).tau1 - 0.5).abs() < 1e-15);
        assert_eq!(tab.at(1.0).tau1, -1.0);
        assert_eq!(tab.at(5.0).tau1, -1.0);
    }
}
