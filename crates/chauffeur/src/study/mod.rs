//! Studies: a base scenario with parameters varied by their dotted scenario keys, expanded into
//! runs, planned so that each distinct classical game is solved once, and run into typed rows.
//!
//! A study is data (it deserializes from the study file's TOML, or from any serde format); the
//! program reads the file, keeps the output bookkeeping (resume, shards, merge) and writes
//! `results.csv`. Everything that decides *what* is run and *what* a row says lives here, so a
//! second front end (a notebook, the Python package) gets the same rows from the library alone.
//!
//! # Expansion
//!
//! Each varied parameter gives a list of values: `values` (as given), `range` (linear, both ends,
//! rounded to 12 significant digits so that 0.6 stays 0.6) or `random` (uniform, ChaCha8 from the
//! seed: the same seed gives the same samples on every machine). `combine = "product"` takes every
//! combination (the last key varying fastest), `zip` the i-th values together. Each run's scenario
//! is the base scenario's tree with the dotted keys set, deserialized and validated again, so
//! every scenario key can be varied and every run is checked before the first one starts.
//!
//! ```
//! use chauffeur::study::{Study, Vary, Values};
//! let study = Study {
//!     vary: vec![Vary::new("surface.mu", Values::List(vec![0.3.into(), 0.7.into()]))],
//!     ..Study::default()
//! };
//! let base = chauffeur::scenario::preset("near-optimal").unwrap();
//! let runs = study.expand(&base).unwrap();
//! assert_eq!(runs.len(), 2);
//! assert_eq!(runs[1].scenario.surface.mu, 0.7);
//! assert_eq!(runs[1].columns(&study)[0], ("surface.mu".to_string(), "0.7".to_string()));
//! ```

use crate::game::solver::ValueFunction;
use crate::plan::solve_game;
use crate::recording::RunStats;
use crate::scenario::Scenario;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::sync::Arc;

/// The most runs a study may expand to (a larger one is refused before anything is built).
pub const MAX_RUNS: usize = 1_000_000;

/// A study: the base scenario and the parameters to vary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// The base scenario: a preset name or a scenario file (resolved by the front end).
    pub base: String,
    /// How the varied parameters combine.
    #[serde(default)]
    pub combine: Combine,
    /// The parameters to vary.
    pub vary: Vec<Vary>,
}

impl Default for Study {
    fn default() -> Self {
        Self { base: "near-optimal".into(), combine: Combine::Product, vary: Vec::new() }
    }
}

/// How varied parameters combine.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Combine {
    /// Every combination.
    #[default]
    Product,
    /// The i-th values of all parameters together (equal lengths).
    Zip,
}

/// One varied parameter: its dotted key and exactly one of `values`, `range`, `random`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// Dotted scenario key, e.g. `surface.mu` or `start.evader`.
    pub key: String,
    /// Explicit values (numbers, strings, or arrays such as `[x, y]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<Value>>,
    /// A linear range, both ends included.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<Range>,
    /// Seeded uniform random samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<Random>,
}

/// The values of a varied parameter, for building a [`Vary`] in code.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Explicit values.
    List(Vec<Value>),
    /// A linear range.
    Range(Range),
    /// Seeded random samples.
    Random(Random),
}

impl Vary {
    /// A varied parameter from its key and values.
    pub fn new(key: impl Into<String>, values: Values) -> Self {
        let mut v = Self { key: key.into(), values: None, range: None, random: None };
        match values {
            Values::List(l) => v.values = Some(l),
            Values::Range(r) => v.range = Some(r),
            Values::Random(r) => v.random = Some(r),
        }
        v
    }
}

/// A linear range of numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// First value.
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of values (≥ 1).
    pub count: usize,
}

/// Uniform random samples of a number or a point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Random {
    /// Lower bounds (a number or one per component).
    pub low: Value,
    /// Upper bounds.
    pub high: Value,
    /// Number of samples (≥ 1).
    pub count: usize,
    /// Seed of the generator (ChaCha8): the same seed gives the same samples everywhere.
    pub seed: u64,
}

/// Why a study cannot be expanded or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// A varied parameter is malformed.
    #[error("vary `{key}`: {reason}")]
    Vary {
        /// Its dotted key.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A run's scenario does not deserialize or validate.
    #[error("run {index}: {reason}")]
    Run {
        /// The run index.
        index: usize,
        /// The scenario's message (it names the dotted key).
        reason: String,
    },
    /// The study as a whole.
    #[error("{0}")]
    Study(String),
}

fn vary_err(key: &str, reason: impl Into<String>) -> StudyError {
    StudyError::Vary { key: key.into(), reason: reason.into() }
}

/// The numbers of a value: a number, or an array of numbers.
fn numbers(v: &Value) -> Option<Vec<f64>> {
    match v {
        Value::Number(n) => n.as_f64().map(|x| vec![x]),
        Value::Array(a) => a.iter().map(|x| numbers(x).and_then(|n| (n.len() == 1).then(|| n[0]))).collect(),
        _ => None,
    }
}

fn number(x: f64) -> Value {
    // Finite by construction (ranges and bounds are checked finite).
    serde_json::Number::from_f64(x).map(Value::Number).unwrap_or(Value::Null)
}

impl Vary {
    /// The values of this parameter.
    pub fn expand(&self) -> Result<Vec<Value>, StudyError> {
        let k = &self.key;
        let given = [self.values.is_some(), self.range.is_some(), self.random.is_some()].iter().filter(|x| **x).count();
        if given != 1 {
            return Err(vary_err(k, "give exactly one of `values`, `range`, `random`"));
        }
        let too_many = |count: usize| {
            (count > MAX_RUNS).then(|| vary_err(k, format!("count = {count} is more than the {MAX_RUNS} runs allowed")))
        };
        let out: Vec<Value> = if let Some(v) = &self.values {
            v.clone()
        } else if let Some(r) = &self.range {
            if r.count == 0 || !r.start.is_finite() || !r.stop.is_finite() {
                return Err(vary_err(
                    k,
                    format!("range needs finite start and stop and count ≥ 1 (count = {})", r.count),
                ));
            }
            if let Some(e) = too_many(r.count) {
                return Err(e);
            }
            (0..r.count)
                .map(|i| {
                    let w = if r.count == 1 { 0.0 } else { i as f64 / (r.count - 1) as f64 };
                    // Rounded to 12 significant digits: 0.6, not 0.6000000000000001, in the results.
                    let x = r.start + w * (r.stop - r.start);
                    let scale = 10f64.powi(11 - x.abs().max(1e-300).log10().floor() as i32);
                    number(if x == 0.0 { 0.0 } else { (x * scale).round() / scale })
                })
                .collect()
        } else {
            let r = self.random.as_ref().expect("one is given");
            let (Some(lo), Some(hi)) = (numbers(&r.low), numbers(&r.high)) else {
                return Err(vary_err(k, "random.low and random.high must be numbers or arrays of numbers"));
            };
            if lo.len() != hi.len()
                || r.count == 0
                || lo.iter().zip(&hi).any(|(a, b)| !(a.is_finite() && b.is_finite() && a <= b))
            {
                return Err(vary_err(k, "random needs low ≤ high of equal shape and count ≥ 1"));
            }
            if let Some(e) = too_many(r.count) {
                return Err(e);
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(r.seed);
            let scalar = matches!(r.low, Value::Number(_));
            (0..r.count)
                .map(|_| {
                    let p: Vec<Value> =
                        lo.iter().zip(&hi).map(|(a, b)| number(a + (b - a) * rng.random::<f64>())).collect();
                    if scalar { p[0].clone() } else { Value::Array(p) }
                })
                .collect()
        };
        if out.is_empty() {
            return Err(vary_err(k, "no values (an empty list)"));
        }
        Ok(out)
    }
}

/// Sets a dotted key in a tree of tables, creating tables on the way.
fn set_key(root: &mut Value, key: &str, value: Value) -> Result<(), String> {
    let mut cur = root;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        let table =
            cur.as_object_mut().ok_or_else(|| format!("key `{key}`: `{}` is not a table", parts[..i].join(".")))?;
        if p.is_empty() {
            return Err(format!("key `{key}` has an empty part"));
        }
        if i + 1 == parts.len() {
            table.insert(p.to_string(), value);
            return Ok(());
        }
        cur = table.entry(p.to_string()).or_insert_with(|| Value::Object(Default::default()));
    }
    Err(format!("key `{key}` is empty"))
}

/// One run of a study: its index, the varied values (in study order) and the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// Run index (0-based).
    pub index: usize,
    /// The varied values, in study order.
    pub values: Vec<Value>,
    /// The scenario, validated.
    pub scenario: Scenario,
}

impl HasScenario for Job {
    fn scenario(&self) -> &Scenario {
        &self.scenario
    }
}

impl Job {
    /// The varied values as result columns `(name, text)`: arrays give one column per component
    /// (`start.evader[0]`, …), strings stand unquoted.
    pub fn columns(&self, study: &Study) -> Vec<(String, String)> {
        let mut out = Vec::new();
        for (v, val) in study.vary.iter().zip(&self.values) {
            match (numbers(val), val) {
                (Some(n), Value::Array(_)) => {
                    out.extend(n.iter().enumerate().map(|(i, x)| (format!("{}[{i}]", v.key), format!("{x}"))));
                }
                (Some(n), _) => out.push((v.key.clone(), format!("{}", n[0]))),
                (None, Value::String(s)) => out.push((v.key.clone(), s.clone())),
                (None, other) => out.push((v.key.clone(), other.to_string())),
            }
        }
        out
    }
}

impl Study {
    /// Expands and validates every run from the base scenario (no run happens on a bad study).
    pub fn expand(&self, base: &Scenario) -> Result<Vec<Job>, StudyError> {
        if self.vary.is_empty() {
            return Err(StudyError::Study("`vary` is empty: name at least one parameter".into()));
        }
        if let Some(v) = self.vary.iter().find(|v| !crate::scenario::keys::is_key(&v.key)) {
            let near = crate::scenario::keys::near(&v.key);
            let hint = if near.is_empty() { String::new() } else { format!(" (did you mean {}?)", near.join(", ")) };
            return Err(vary_err(&v.key, format!("not a scenario key{hint}")));
        }
        // A key varied twice would set one value over the other and give two columns of one name.
        // A table and a key inside it (`surface` and `surface.mu`) overlap the same way.
        for (i, v) in self.vary.iter().enumerate() {
            let overlaps = |a: &str, b: &str| a == b || b.strip_prefix(a).is_some_and(|r| r.starts_with('.'));
            if let Some(w) = self.vary[..i].iter().find(|w| overlaps(&w.key, &v.key) || overlaps(&v.key, &w.key)) {
                return Err(vary_err(&v.key, format!("varied twice (also as `{}`): vary each key once", w.key)));
            }
        }
        let axes: Vec<Vec<Value>> = self.vary.iter().map(Vary::expand).collect::<Result<_, _>>()?;
        let count = match self.combine {
            Combine::Zip => {
                let n = axes[0].len();
                if let Some((v, a)) = self.vary.iter().zip(&axes).find(|(_, a)| a.len() != n) {
                    return Err(vary_err(
                        &v.key,
                        format!("{} values, but zip needs {n} like `{}`", a.len(), self.vary[0].key),
                    ));
                }
                n
            }
            Combine::Product => axes.iter().try_fold(1usize, |acc, a| acc.checked_mul(a.len())).unwrap_or(usize::MAX),
        };
        if count > MAX_RUNS {
            return Err(StudyError::Study(format!(
                "the study expands to {count} runs, more than the {MAX_RUNS} allowed"
            )));
        }
        let base_tree = serde_json::to_value(base).map_err(|e| StudyError::Study(e.to_string()))?;
        let mut jobs = Vec::with_capacity(count);
        for index in 0..count {
            // Product: the last parameter varies fastest.
            let mut rest = index;
            let mut values = vec![Value::Null; axes.len()];
            for (slot, axis) in values.iter_mut().zip(&axes).rev() {
                let i = match self.combine {
                    Combine::Zip => index,
                    Combine::Product => {
                        let i = rest % axis.len();
                        rest /= axis.len();
                        i
                    }
                };
                *slot = axis[i].clone();
            }
            let mut tree = base_tree.clone();
            for (v, val) in self.vary.iter().zip(&values) {
                set_key(&mut tree, &v.key, val.clone()).map_err(|reason| StudyError::Run { index, reason })?;
            }
            let scenario = crate::scenario::from_tree(tree).map_err(|reason| StudyError::Run { index, reason })?;
            scenario.validate().map_err(|e| StudyError::Run { index, reason: e.to_string() })?;
            jobs.push(Job { index, values, scenario });
        }
        Ok(jobs)
    }
}

mod games;

pub use games::{GameKey, Games, HasScenario, TractionKey};

/// The names of the result columns that follow the varied values, in order.
pub const RESULT_COLUMNS: [&str; 6] =
    ["captured", "capture_time", "final_distance", "peak_traction_ratio", "saturation_time", "failure"];

/// What one run of a study reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyResult {
    /// Whether `|PE| ≤ l` within the time limit.
    pub captured: bool,
    /// Capture time, s.
    pub capture_time: Option<f64>,
    /// Distance at the end, m (`None` if the run could not be built).
    pub final_distance: Option<f64>,
    /// Largest `|F3|` over the plant's lateral peak (0 for a kinematic run).
    pub peak_traction_ratio: Option<f64>,
    /// Time with a torque at its bound, s.
    pub saturation_time: Option<f64>,
    /// How the run ended (`None` if the scenario could not be built).
    pub outcome: Option<crate::sim::Ending>,
    /// Why the run did not capture ([`Ending::failure`](crate::sim::Ending::failure), or the
    /// scenario's error).
    pub failure: Option<String>,
}

impl StudyResult {
    /// The result columns as text, in [`RESULT_COLUMNS`] order (empty for `None`).
    pub fn texts(&self) -> [String; 6] {
        let opt = |x: Option<f64>| x.map(|v| format!("{v}")).unwrap_or_default();
        [
            self.captured.to_string(),
            opt(self.capture_time),
            opt(self.final_distance),
            opt(self.peak_traction_ratio),
            opt(self.saturation_time),
            self.failure.clone().unwrap_or_default(),
        ]
    }
}

/// Runs one job with its game from `games` (solved here if missing), keeping only the study's
/// figures (no trajectory).
pub fn run_job(job: &Job, games: &Games) -> StudyResult {
    let s = &job.scenario;
    let mut stats = RunStats::for_scenario(s);
    let outcome = crate::plan::Plan::new(s).and_then(|plan| {
        let shared = crate::plan::GameSet {
            classical: if s.needs_game() { games.get(s) } else { None },
            evader: games.get_evader(s),
            traction: games.get_traction(s),
        };
        let plan = plan.with_lateral_table(games.lateral_table(s));
        let mut sim = plan.simulation(&plan.games(shared)?)?;
        Ok(sim.run_stats(&mut stats))
    });
    match outcome {
        Ok(r) => StudyResult {
            captured: r.captured,
            capture_time: r.capture_time,
            final_distance: Some(r.final_distance),
            peak_traction_ratio: Some(stats.peak_traction_ratio),
            saturation_time: Some(stats.saturation_time),
            outcome: Some(r.outcome),
            failure: r.outcome.failure().map(str::to_string),
        },
        Err(e) => StudyResult {
            captured: false,
            capture_time: None,
            final_distance: None,
            peak_traction_ratio: None,
            saturation_time: None,
            outcome: None,
            failure: Some(e.to_string()),
        },
    }
}

/// Runs jobs in parallel on the current rayon pool, each with its game from `games` (solve them
/// first with [`Games::solve_missing`]). `on_done` is called after each run with the number done
/// so far (a progress bar, a Python callback); once `cancel` is set, runs not yet started are
/// skipped and come back `None` (an interrupted study: Ctrl-C in a notebook). The results are in
/// `jobs` order, whatever the number of threads.
pub fn run_jobs(
    jobs: &[&Job],
    games: &Games,
    on_done: &(dyn Fn(usize) + Sync),
    cancel: &std::sync::atomic::AtomicBool,
) -> Vec<Option<StudyResult>> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let done = AtomicUsize::new(0);
    jobs.par_iter()
        .map(|job| {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            let r = run_job(job, games);
            on_done(done.fetch_add(1, Ordering::Relaxed) + 1);
            Some(r)
        })
        .collect()
}

/// The header of a study's results: `index`, the varied values' columns, [`RESULT_COLUMNS`].
pub fn header(study: &Study, jobs: &[Job]) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    if let Some(j) = jobs.first() {
        h.extend(j.columns(study).into_iter().map(|c| c.0));
    }
    h.extend(RESULT_COLUMNS.iter().map(|s| s.to_string()));
    h
}

/// A results row as text: the index, the varied values, the result.
pub fn row(study: &Study, job: &Job, result: &StudyResult) -> Vec<String> {
    let mut r = vec![job.index.to_string()];
    r.extend(job.columns(study).into_iter().map(|c| c.1));
    r.extend(result.texts());
    r
}

/// An evader start of a capture region, m (pursuer frame), and the capture time from it, s.
pub type RegionPoint = ([f64; 2], Option<f64>);

/// The capture times of a pursuer from a square grid of evader starts in its frame: the
/// pursuer at the origin heading +x, the evader at `(x, y)` for `x, y` in `[−extent, extent]`
/// (`nodes` a side). Runs in parallel on the current rayon pool; `on_run` is called after each
/// run (a progress bar). `None`: not captured, or the run could not be built.
pub fn capture_region(
    base: &Scenario,
    value: Option<Arc<ValueFunction>>,
    extent: f64,
    nodes: usize,
    on_run: &(dyn Fn() + Sync),
) -> Result<Vec<RegionPoint>, StudyError> {
    use rayon::prelude::*;
    if !(extent.is_finite() && extent > 0.0 && extent <= base.solver.extent) {
        return Err(StudyError::Study(format!(
            "the region's extent {extent} must lie in (0, {}] (the game grid's solver.extent)",
            base.solver.extent
        )));
    }
    if !(3..=201).contains(&nodes) {
        return Err(StudyError::Study(format!("the region's nodes {nodes} must lie in [3, 201]")));
    }
    let mut base = base.clone();
    base.start.pursuer = [0.0, 0.0];
    base.start.heading = 0.0;
    base.validate().map_err(|e| StudyError::Run { index: 0, reason: e.to_string() })?;
    let value = match (base.needs_game(), value) {
        (true, None) => Some(solve_game(&base).map_err(|e| StudyError::Study(e.to_string()))?),
        (_, v) => v,
    };
    let evader_value = crate::plan::solve_evader_game(&base).map_err(|e| StudyError::Study(e.to_string()))?;
    let h = 2.0 * extent / (nodes - 1) as f64;
    let starts: Vec<[f64; 2]> =
        (0..nodes * nodes).map(|k| [-extent + (k % nodes) as f64 * h, -extent + (k / nodes) as f64 * h]).collect();
    Ok(starts
        .par_iter()
        .map(|z| {
            let mut s = base.clone();
            s.start.evader = *z;
            let t = crate::run::run_scenario_with(&s, value.clone(), evader_value.clone(), &mut ())
                .ok()
                .and_then(|r| r.capture_time);
            on_run();
            (*z, t)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> Scenario {
        crate::scenario::preset("near-optimal").unwrap()
    }

    #[test]
    fn an_unknown_key_is_refused_with_the_nearest_ones() {
        let s = Study { vary: vec![Vary::new("surface.muu", Values::List(vec![0.3.into()]))], ..Study::default() };
        let e = s.expand(&base()).unwrap_err().to_string();
        assert!(e.contains("surface.muu") && e.contains("surface.mu"), "{e}");
    }

    #[test]
    fn a_key_varied_twice_is_refused() {
        let mu = || Values::List(vec![0.3.into()]);
        for (a, b) in
            [("surface.mu", "surface.mu"), ("surface", "surface.mu"), ("surface.lateral.B", "surface.lateral")]
        {
            let s = Study { vary: vec![Vary::new(a, mu()), Vary::new(b, mu())], ..Study::default() };
            let e = s.expand(&base()).unwrap_err().to_string();
            assert!(e.contains("varied twice") && e.contains(b), "{a}, {b}: {e}");
        }
        // Two keys of one table are two keys.
        let s = Study {
            vary: vec![Vary::new("surface.mu", mu()), Vary::new("surface.lateral.B", Values::List(vec![10.0.into()]))],
            ..Study::default()
        };
        assert_eq!(s.expand(&base()).unwrap().len(), 1);
    }

    #[test]
    fn a_study_too_large_to_hold_is_refused_before_anything_is_built() {
        let r = Range { start: 0.1, stop: 1.0, count: 2000 };
        let s = Study {
            vary: vec![Vary::new("surface.mu", Values::Range(r)), Vary::new("evader.speed", Values::Range(r))],
            ..Study::default()
        };
        let e = s.expand(&base()).unwrap_err().to_string();
        assert!(e.contains("4000000 runs"), "{e}");
        let huge = Random { low: 0.0.into(), high: 1.0.into(), count: usize::MAX, seed: 1 };
        let s = Study { vary: vec![Vary::new("surface.mu", Values::Random(huge))], ..Study::default() };
        assert!(s.expand(&base()).unwrap_err().to_string().contains("count"));
    }

    #[test]
    fn product_varies_the_last_key_fastest_and_zip_goes_in_step() {
        let mus = Values::List(vec![0.3.into(), 0.7.into()]);
        let w2 = Values::List(vec![0.4.into(), 0.5.into()]);
        let mut s =
            Study { vary: vec![Vary::new("surface.mu", mus), Vary::new("evader.speed", w2)], ..Study::default() };
        let pairs =
            |jobs: Vec<Job>| jobs.iter().map(|j| (j.scenario.surface.mu, j.scenario.evader.speed)).collect::<Vec<_>>();
        assert_eq!(pairs(s.expand(&base()).unwrap()), [(0.3, 0.4), (0.3, 0.5), (0.7, 0.4), (0.7, 0.5)]);
        s.combine = Combine::Zip;
        assert_eq!(pairs(s.expand(&base()).unwrap()), [(0.3, 0.4), (0.7, 0.5)]);
    }
}
