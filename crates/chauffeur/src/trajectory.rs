//! A run's trajectory in the one schema of `trajectory.csv`, whatever the pursuer's body: rows
//! ([`TrajectoryRow`]) and columns ([`Columns`], one `Vec<f64>` per field).
//!
//! The engine records each body's own [`crate::sim::Vehicle::Record`]; a scenario's run turns it
//! into this row, so that every run writes the same columns (a field a body does not have is
//! `None`: forces and slips of the kinematic pursuer, `F3_hat` of a pursuer without an observer).
//! Units and signs: SI, the conventions of [`crate::frame`].

use crate::sim::{F3_HAT, Sample, Segment, SlipRecord, UnicycleRecord};
use serde::Serialize;

/// A column of `trajectory.csv`: its name, its unit and what it holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// The CSV name (the serialized name of [`TrajectoryRow`]'s field).
    pub name: &'static str,
    /// The SI unit (`""` for a pure number or a label).
    pub unit: &'static str,
    /// What it holds, and for which bodies.
    pub meaning: &'static str,
}

/// The schema of `trajectory.csv`, in column order: the one list the header ([`HEADER`]), the
/// Python package's column names ([`Columns`]) and docs/trajectory-columns.md
/// ([`columns_markdown`]) are made from (tests tie it to [`TrajectoryRow`]'s fields and
/// [`TrajectoryRow::values`]).
pub const COLUMNS: [Column; 23] = {
    const fn c(name: &'static str, unit: &'static str, meaning: &'static str) -> Column {
        Column { name, unit, meaning }
    }
    [
        c("t", "s", "sample time (every control period)"),
        c("px", "m", "pursuer's centre of mass `Pc`, world x"),
        c("py", "m", "pursuer's centre of mass `Pc`, world y"),
        c("phi", "rad", "pursuer's heading, counter-clockwise from world x"),
        c("vx", "m/s", "velocity of `Pc`, world x"),
        c("vy", "m/s", "velocity of `Pc`, world y"),
        c("phidot", "rad/s", "yaw rate"),
        c("omega1", "rad/s", "right wheel's spin rate (slip plant only)"),
        c("omega2", "rad/s", "left wheel's spin rate (slip plant only)"),
        c(
            "tau1",
            "N·m",
            "right wheel's torque, held over the interval that starts at `t`, after the actuator bound (slip plant only)",
        ),
        c("tau2", "N·m", "left wheel's torque, held as `tau1` (slip plant only)"),
        c("F1", "N", "right wheel's longitudinal traction force (slip plant only)"),
        c("F2", "N", "left wheel's longitudinal traction force (slip plant only)"),
        c("F3", "N", "the axle's lateral traction force, physical sign (slip plant only)"),
        c("F3_hat", "N", "the traction observer's estimate of `F3` (pursuers with an observer)"),
        c("sr1", "", "right wheel's slip ratio (slip plant only)"),
        c("sr2", "", "left wheel's slip ratio (slip plant only)"),
        c("sa", "rad", "the axle's slip angle (slip plant only)"),
        c("v", "m/s", "forward speed of the axle centre `P0`"),
        c("eta_dot", "m/s", "lateral slip velocity of the axle centre"),
        c("ex", "m", "evader, world x"),
        c("ey", "m", "evader, world y"),
        c("segment", "", "the controller's segment, `straight` or `curve` (empty if it has none)"),
    ]
};

/// The columns of `trajectory.csv`, in order: the names of [`COLUMNS`].
pub const HEADER: [&str; 23] = {
    let mut h = [""; 23];
    let mut i = 0;
    while i < COLUMNS.len() {
        h[i] = COLUMNS[i].name;
        i += 1;
    }
    h
};

/// docs/trajectory-columns.md: the table of [`COLUMNS`] (a test keeps the file equal to it).
pub fn columns_markdown() -> String {
    let mut out = String::from(
        "# trajectory.csv\n\nMade from the code (`chauffeur::trajectory::COLUMNS`; regenerate with \
         `CHAUFFEUR_WRITE_DOCS=1 cargo test -p chauffeur --test keys_doc`). One row per control \
         sample of a run, whatever the pursuer's body; a column the body does not have is empty \
         (NaN in Python's columns). Signs and frames: `chauffeur::frame`.\n\n\
         | column | unit | meaning |\n|---|---|---|\n",
    );
    for c in COLUMNS {
        let unit = if c.unit.is_empty() { "—" } else { c.unit };
        out.push_str(&format!("| `{}` | {} | {} |\n", c.name, unit, c.meaning));
    }
    out
}

/// One row of `trajectory.csv`: a control sample of any run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
#[allow(missing_docs)]
pub struct TrajectoryRow {
    /// Sample time, s.
    pub t: f64,
    /// Pursuer's reference point and heading: m, m, rad.
    pub px: f64,
    pub py: f64,
    pub phi: f64,
    /// Velocity of the reference point (world frame), m/s, and yaw rate, rad/s.
    pub vx: f64,
    pub vy: f64,
    pub phidot: f64,
    /// Wheel spin rates (1 right, 2 left), rad/s.
    pub omega1: Option<f64>,
    pub omega2: Option<f64>,
    /// Applied wheel torques, N·m.
    pub tau1: Option<f64>,
    pub tau2: Option<f64>,
    /// Traction forces, N.
    #[serde(rename = "F1")]
    pub f1: Option<f64>,
    #[serde(rename = "F2")]
    pub f2: Option<f64>,
    #[serde(rename = "F3")]
    pub f3: Option<f64>,
    /// The observer's estimate of `F3`, N.
    #[serde(rename = "F3_hat")]
    pub f3_hat: Option<f64>,
    /// Slip ratios and slip angle (rad).
    pub sr1: Option<f64>,
    pub sr2: Option<f64>,
    pub sa: Option<f64>,
    /// Forward speed and lateral slip velocity of the axle centre, m/s.
    pub v: Option<f64>,
    pub eta_dot: Option<f64>,
    /// Evader position, m.
    pub ex: f64,
    pub ey: f64,
    /// The controller's segment.
    pub segment: Option<Segment>,
    /// Curvature input of a kinematic pursuer, 1/m (not a CSV column).
    #[serde(skip)]
    pub curvature: Option<f64>,
}

impl TrajectoryRow {
    /// The numeric columns in [`HEADER`] order (all but `segment`), `None` where the body has
    /// no such quantity: what every writer of rows and columns reads, so the order is written
    /// once (a test ties [`HEADER`] to the serialized field names).
    pub fn values(&self) -> [Option<f64>; 22] {
        [
            Some(self.t),
            Some(self.px),
            Some(self.py),
            Some(self.phi),
            Some(self.vx),
            Some(self.vy),
            Some(self.phidot),
            self.omega1,
            self.omega2,
            self.tau1,
            self.tau2,
            self.f1,
            self.f2,
            self.f3,
            self.f3_hat,
            self.sr1,
            self.sr2,
            self.sa,
            self.v,
            self.eta_dot,
            Some(self.ex),
            Some(self.ey),
        ]
    }

    fn common<R>(s: &Sample<R>) -> Self {
        Self {
            t: s.t,
            px: s.px,
            py: s.py,
            phi: s.phi,
            ex: s.ex,
            ey: s.ey,
            segment: s.segment,
            f3_hat: s.diagnostics.get(F3_HAT),
            ..Default::default()
        }
    }
}

impl From<&Sample<SlipRecord>> for TrajectoryRow {
    fn from(s: &Sample<SlipRecord>) -> Self {
        let b = &s.body;
        Self {
            vx: b.vx,
            vy: b.vy,
            phidot: b.phidot,
            omega1: Some(b.omega1),
            omega2: Some(b.omega2),
            tau1: Some(b.tau1),
            tau2: Some(b.tau2),
            f1: Some(b.f1),
            f2: Some(b.f2),
            f3: Some(b.f3),
            sr1: Some(b.sr1),
            sr2: Some(b.sr2),
            sa: Some(b.sa),
            v: Some(b.v),
            eta_dot: Some(b.eta_dot),
            ..Self::common(s)
        }
    }
}

impl From<&Sample<UnicycleRecord>> for TrajectoryRow {
    fn from(s: &Sample<UnicycleRecord>) -> Self {
        let b = &s.body;
        Self {
            vx: b.vx,
            vy: b.vy,
            phidot: b.phidot,
            v: Some(b.v),
            eta_dot: Some(b.eta_dot),
            curvature: Some(b.curvature),
            ..Self::common(s)
        }
    }
}

/// Receives the rows of a scenario's run.
pub trait RowRecorder {
    /// Called once per control sample.
    fn record(&mut self, row: &TrajectoryRow);
    /// Whether it reads the body's fields (velocities, forces, slips); if not, the run skips
    /// computing them and they are left at their defaults (0 or `None`).
    fn needs_body(&self) -> bool {
        true
    }
}

impl RowRecorder for Vec<TrajectoryRow> {
    fn record(&mut self, row: &TrajectoryRow) {
        self.push(*row);
    }
}

impl RowRecorder for () {
    fn record(&mut self, _row: &TrajectoryRow) {}
    fn needs_body(&self) -> bool {
        false
    }
}

/// A run's rows thinned to at most about `capacity` (for figures and details of runs of any
/// length, in bounded memory), every row also passed on to a sink (the program's CSV writer).
///
/// It keeps every `stride`-th row, doubling the stride whenever more than `capacity` are kept,
/// and always the first row, the last, and the rows where the segment changes, so that the
/// phases, the curve window and the turn direction ([`crate::recording::RunDetails`]) read off the
/// kept rows are those of all rows. A run shorter than `capacity` rows keeps them all. Segment
/// changes are kept whole up to half the capacity; a run that switches more often than that (a
/// chattering controller) has its later changes thinned like any row, so memory stays bounded
/// and only such a run's phases are approximate.
pub struct Thinned<'a> {
    sink: &'a mut dyn RowRecorder,
    capacity: usize,
    stride: usize,
    seen: usize,
    changes: usize,
    /// The kept rows: index, whether it is a kept segment change, the row.
    kept: Vec<(usize, bool, TrajectoryRow)>,
    last: Option<TrajectoryRow>,
}

impl<'a> Thinned<'a> {
    /// Keeps at most about `capacity` rows (at least 4), passing every row to `sink`.
    pub fn new(sink: &'a mut dyn RowRecorder, capacity: usize) -> Self {
        let capacity = capacity.max(4);
        Self { sink, capacity, stride: 1, seen: 0, changes: 0, kept: Vec::new(), last: None }
    }

    /// The kept rows in time order, the last row included.
    pub fn into_rows(self) -> Vec<TrajectoryRow> {
        let kept_last = self.kept.last().is_some_and(|k| k.0 + 1 == self.seen);
        let mut rows: Vec<TrajectoryRow> = self.kept.into_iter().map(|k| k.2).collect();
        if let (false, Some(last)) = (kept_last, self.last) {
            rows.push(last);
        }
        rows
    }
}

impl RowRecorder for Thinned<'_> {
    fn record(&mut self, row: &TrajectoryRow) {
        self.sink.record(row);
        let i = self.seen;
        let change = self.last.is_none_or(|l| l.segment != row.segment) && self.changes < self.capacity / 2;
        if change {
            self.changes += 1;
        }
        if change || i % self.stride == 0 {
            self.kept.push((i, change, *row));
        }
        // At most half the capacity is kept changes, so halving the others always makes room.
        while self.kept.len() > self.capacity {
            self.stride *= 2;
            let stride = self.stride;
            self.kept.retain(|k| k.1 || k.0 % stride == 0);
        }
        self.last = Some(*row);
        self.seen += 1;
    }
}

/// The bridge from the engine's body records to rows: a [`RowRecorder`] (a `Vec` of rows,
/// [`Columns`]) as the [`crate::sim::Recorder`] of a stepped [`crate::sim::Simulation`].
pub struct Rows<'a>(pub &'a mut dyn RowRecorder);

impl<R> crate::sim::Recorder<R> for Rows<'_>
where
    for<'s> TrajectoryRow: From<&'s Sample<R>>,
{
    fn record(&mut self, sample: &Sample<R>) {
        self.0.record(&TrajectoryRow::from(sample));
    }
    fn needs_body_record(&self) -> bool {
        self.0.needs_body()
    }
}

/// A trajectory as columns: one `Vec<f64>` per numeric field of [`TrajectoryRow`] (`NaN` where
/// a row has `None`), and the segments. For numpy, dataframes and plotting.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    /// The numeric columns, in [`HEADER`] order (without `segment`): name and values.
    pub numeric: Vec<(&'static str, Vec<f64>)>,
    /// The segment of each row.
    pub segment: Vec<Option<Segment>>,
}

impl Default for Columns {
    fn default() -> Self {
        Self::new()
    }
}

impl Columns {
    /// Empty columns.
    pub fn new() -> Self {
        Self { numeric: HEADER[..HEADER.len() - 1].iter().map(|&n| (n, Vec::new())).collect(), segment: Vec::new() }
    }

    /// A column by its CSV name.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.numeric.iter().find(|c| c.0 == name).map(|c| c.1.as_slice())
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.segment.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.segment.is_empty()
    }

    /// The columns of a list of rows.
    pub fn of(rows: &[TrajectoryRow]) -> Self {
        let mut c = Self::new();
        for col in &mut c.numeric {
            col.1.reserve_exact(rows.len());
        }
        c.segment.reserve_exact(rows.len());
        for r in rows {
            c.record(r);
        }
        c
    }
}

impl RowRecorder for Columns {
    fn record(&mut self, r: &TrajectoryRow) {
        for (col, v) in self.numeric.iter_mut().zip(r.values()) {
            col.1.push(v.unwrap_or(f64::NAN));
        }
        self.segment.push(r.segment);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinned_rows_are_bounded_and_keep_every_segment_change_the_first_and_the_last() {
        // 100 000 rows with segments switching at irregular rows.
        let seg = |i: usize| match i {
            0..=12_344 => Some(Segment::Straight),
            12_345..=50_000 => Some(Segment::Curve),
            50_001..=50_002 => Some(Segment::Straight),
            _ => Some(Segment::Curve),
        };
        let rows: Vec<TrajectoryRow> =
            (0..100_000).map(|i| TrajectoryRow { t: i as f64 * 1e-3, segment: seg(i), ..Default::default() }).collect();
        let mut all: Vec<TrajectoryRow> = Vec::new();
        let mut thinned = Thinned::new(&mut all, 1000);
        for r in &rows {
            thinned.record(r);
        }
        let kept = thinned.into_rows();
        assert_eq!(all.len(), rows.len(), "every row reached the sink");
        assert!(kept.len() <= 1000 + 5, "{} rows kept", kept.len());
        assert!(kept.len() >= 1000 / 2, "the stride doubles only when needed: {}", kept.len());
        assert_eq!(kept.first().unwrap().t, 0.0);
        assert_eq!(kept.last().unwrap().t, rows.last().unwrap().t);
        assert!(kept.windows(2).all(|w| w[0].t < w[1].t), "in time order");
        // The phases read off the kept rows are those of all rows.
        assert_eq!(crate::recording::phases(&kept, 100.0), crate::recording::phases(&rows, 100.0));
        // A segment changing at every row (a chattering controller) stays bounded too.
        let mut sink = ();
        let mut t = Thinned::new(&mut sink, 1000);
        for (i, r) in rows.iter().enumerate() {
            let seg = if i % 2 == 0 { Segment::Straight } else { Segment::Curve };
            t.record(&TrajectoryRow { segment: Some(seg), ..*r });
        }
        let n = t.into_rows().len();
        assert!(n <= 1000 + 1, "{n} rows kept of a chattering run");
        // Fewer rows than the capacity: all kept.
        let mut sink = ();
        let mut t = Thinned::new(&mut sink, 1000);
        for r in &rows[..900] {
            t.record(r);
        }
        assert_eq!(t.into_rows(), rows[..900].to_vec());
    }

    #[test]
    fn the_header_is_the_rows_serialized_field_names_in_order() {
        // serde_json writes a struct's fields in declaration order (only its `Value` map sorts
        // them): read the names back off the text. `curvature`, not a column, is skipped.
        let text = serde_json::to_string(&TrajectoryRow::default()).unwrap();
        let names: Vec<&str> = text
            .trim_matches(|c| c == '{' || c == '}')
            .split(',')
            .map(|kv| kv.split(':').next().unwrap().trim_matches('"'))
            .collect();
        assert_eq!(names, HEADER);
        assert_eq!(Columns::new().numeric.iter().map(|c| c.0).collect::<Vec<_>>(), &HEADER[..22]);
        // `values` follows the same order: in a row whose fields all differ, each value is the
        // one its column's serialized name holds.
        let some = |k: f64| Some(k);
        let r = TrajectoryRow {
            t: 0.5,
            px: 1.5,
            py: 2.5,
            phi: 3.5,
            vx: 4.5,
            vy: 5.5,
            phidot: 6.5,
            omega1: some(7.5),
            omega2: some(8.5),
            tau1: some(9.5),
            tau2: some(10.5),
            f1: some(11.5),
            f2: some(12.5),
            f3: some(13.5),
            f3_hat: some(14.5),
            sr1: some(15.5),
            sr2: some(16.5),
            sa: some(17.5),
            v: some(18.5),
            eta_dot: some(19.5),
            ex: 20.5,
            ey: 21.5,
            ..Default::default()
        };
        let json = serde_json::to_value(r).unwrap();
        for (name, v) in HEADER.iter().zip(r.values()) {
            assert_eq!(json[*name].as_f64(), v, "{name}");
        }
    }
}
