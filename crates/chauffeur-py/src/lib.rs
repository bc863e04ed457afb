//! `pursuit._native`: the Python binding of the chauffeur library.
//!
//! A thin layer: every computation is the library's ([`chauffeur`]); this crate only converts
//! between Python objects and the library's types, releases the interpreter lock around long
//! calls and maps the library's errors onto the Python exception `pursuit.ScenarioError`
//! (a `ValueError` with the dotted `key`, the `value` and what is `allowed`). The Python package
//! (`crates/chauffeur-py/python/pursuit`) wraps these classes with docstrings, numpy
//! conveniences and the Gymnasium and PettingZoo environments.
//!
//! Conventions are the library's (`chauffeur::frame`): SI units, world frame with headings
//! counter-clockwise from +x, the pursuer's right wheel 1 and left wheel 2.

#![warn(missing_docs)]

use chauffeur::control::TorqueTable;
use chauffeur::frame::{Point, Pose};
use chauffeur::game::solver::ValueFunction;
use chauffeur::plan::{ExternalControl, ScenarioSimulation};
use chauffeur::robot::Torques;
use chauffeur::run::build_simulation;
use chauffeur::scenario::{self, Scenario};
use chauffeur::sim::{EvaderPolicy, Measurement, Pursuer};
use chauffeur::study::{Games, Job, Study};
use chauffeur::trajectory::Columns;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// A float64 numpy array.
type Array<'py> = Bound<'py, PyArray1<f64>>;
/// A trajectory as columns: the names (trajectory.csv's), the numeric arrays and the segments
/// as codes (0 none, 1 straight, 2 curve: [`SEGMENT_NAMES`]).
type ColumnsOut<'py> = (Vec<&'static str>, Vec<Array<'py>>, Bound<'py, PyArray1<u8>>);

/// The segment names by code, as `ColumnsOut` gives them.
const SEGMENT_NAMES: [&str; 3] = ["", "straight", "curve"];

/// The Python exception for bad input: `pursuit.errors.ScenarioError(message, key, value,
/// allowed)`, defined in Python so that it has documented attributes.
fn scenario_error(message: String, key: Option<String>, value: Option<String>, allowed: Option<String>) -> PyErr {
    Python::attach(|py| {
        let made = py
            .import("pursuit.errors")
            .and_then(|m| m.getattr("ScenarioError"))
            .and_then(|cls| cls.call1((message.clone(), key, value, allowed)));
        match made {
            Ok(obj) => PyErr::from_value(obj),
            Err(_) => PyValueError::new_err(message),
        }
    })
}

/// A library validation error, with its key.
fn from_scenario_error(e: scenario::ScenarioError) -> PyErr {
    let message = e.to_string();
    scenario_error(message, Some(e.key), Some(e.value), Some(e.allowed))
}

/// A parse error of the library's (`key `a.b`: message`): the key read off the message.
fn from_parse_error(message: String) -> PyErr {
    let key = message.strip_prefix("key `").and_then(|rest| rest.split_once('`')).map(|(k, _)| k.to_string());
    scenario_error(message, key, None, None)
}

/// Runs a call of the binding with any panic caught at this boundary and raised as a
/// `RuntimeError` carrying its message (a panic would otherwise reach Python as
/// `pyo3_runtime.PanicException`, a `BaseException` that `except Exception` does not catch).
/// The library is written not to panic on any input it accepts; this is the last door.
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            Err(PyRuntimeError::new_err(format!("internal error in chauffeur (please report it): {msg}")))
        }
    }
}

/// A number given by the caller must be finite: `ValueError` naming the argument otherwise.
fn finite_arg(name: &str, x: f64) -> PyResult<f64> {
    if x.is_finite() { Ok(x) } else { Err(PyValueError::new_err(format!("{name} must be finite, got {x}"))) }
}

fn json_error(e: serde_json::Error) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A scenario: every parameter of a run (the TOML scenario file's structure).
#[pyclass(name = "Scenario", module = "pursuit._native", frozen)]
#[derive(Clone)]
struct PyScenario {
    inner: Scenario,
}

#[pymethods]
impl PyScenario {
    /// A named preset (`presets()` lists them), validated.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        match scenario::preset(name) {
            Some(s) => Ok(Self { inner: s }),
            None => {
                let names: Vec<&str> = scenario::PRESETS.iter().map(|p| p.0).collect();
                Err(scenario_error(
                    format!("unknown preset `{name}` (presets: {})", names.join(", ")),
                    None,
                    Some(name.to_string()),
                    Some(names.join(", ")),
                ))
            }
        }
    }

    /// The preset names and their one-line descriptions.
    #[staticmethod]
    fn presets() -> Vec<(&'static str, &'static str)> {
        scenario::PRESETS.to_vec()
    }

    /// From TOML text; `schedule_csv` is the text of `pursuer.schedule_file` when it has one
    /// (the file is read by the caller, relative to the scenario file). Validated.
    #[staticmethod]
    #[pyo3(signature = (text, schedule_csv = None))]
    fn from_toml(text: &str, schedule_csv: Option<&str>) -> PyResult<Self> {
        let mut s = scenario::from_toml(text).map_err(from_parse_error)?;
        attach_schedule(&mut s, schedule_csv)?;
        s.validate().map_err(from_scenario_error)?;
        Ok(Self { inner: s })
    }

    /// From JSON text of the nested structure (a dict's `json.dumps`), validated.
    #[staticmethod]
    #[pyo3(signature = (text, schedule_csv = None))]
    fn from_json(text: &str, schedule_csv: Option<&str>) -> PyResult<Self> {
        let tree: serde_json::Value =
            serde_json::from_str(text).map_err(|e| scenario_error(e.to_string(), None, None, None))?;
        let mut s = chauffeur::scenario::from_tree(tree).map_err(from_parse_error)?;
        attach_schedule(&mut s, schedule_csv)?;
        s.validate().map_err(from_scenario_error)?;
        Ok(Self { inner: s })
    }

    /// The scenario as TOML text (a scenario file).
    fn to_toml(&self) -> PyResult<String> {
        scenario::to_toml(&self.inner).map_err(PyRuntimeError::new_err)
    }

    /// The scenario as JSON text (the nested structure).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(json_error)
    }

    /// Its name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Whether a run of it needs the classical game solved.
    fn needs_game(&self) -> bool {
        self.inner.needs_game()
    }

    /// The pursuer's kind as in the scenario file (`near-optimal`, …).
    #[getter]
    fn pursuer_kind(&self) -> PyResult<String> {
        let v = serde_json::to_value(self.inner.pursuer.kind).map_err(json_error)?;
        Ok(v.as_str().unwrap_or_default().to_string())
    }

    /// The control period, s.
    #[getter]
    fn control_period(&self) -> f64 {
        chauffeur::plan::settings(&self.inner).control_period
    }

    /// The game's time limit, s.
    #[getter]
    fn time_limit(&self) -> f64 {
        chauffeur::plan::settings(&self.inner).time_limit
    }

    /// The bound on each wheel's torque, N·m.
    #[getter]
    fn torque_limit(&self) -> f64 {
        self.inner.pursuer.torque_limit
    }

    /// The capture radius, m.
    #[getter]
    fn capture_radius(&self) -> f64 {
        self.inner.game.capture_radius
    }

    /// The evader's speed, m/s.
    #[getter]
    fn evader_speed(&self) -> f64 {
        self.inner.evader.speed
    }

    /// The classical game's value at the scenario's start, reduced to the pursuer's frame, if
    /// the game `game` is the scenario's; `None` where the start lies outside its grid.
    fn value_at_start(&self, game: &PyGame) -> PyResult<Option<f64>> {
        chauffeur::plan::check_game(&self.inner, &game.inner).map_err(from_scenario_error)?;
        Ok(chauffeur::plan::game_value_at_start(&self.inner, &game.inner))
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, pursuer={:?}, mu={})",
            self.inner.name,
            self.pursuer_kind().unwrap_or_default(),
            self.inner.surface.mu
        )
    }
}

fn attach_schedule(s: &mut Scenario, schedule_csv: Option<&str>) -> PyResult<()> {
    if let (Some(file), Some(text)) = (s.pursuer.schedule_file.clone(), schedule_csv) {
        let table = TorqueTable::from_csv(text).map_err(|e| {
            scenario_error(
                format!("pursuer.schedule_file = \"{file}\": {e}"),
                Some("pursuer.schedule_file".into()),
                Some(file.clone()),
                Some("a CSV file with the columns t,tau1,tau2".into()),
            )
        })?;
        s.pursuer.schedule = Some(table);
    }
    Ok(())
}

/// The classical Homicidal Chauffeur game, solved: the capture time `T(x, y)` in the pursuer's
/// frame and the optimal play.
#[pyclass(name = "Game", module = "pursuit._native", frozen)]
struct PyGame {
    inner: Arc<ValueFunction>,
}

#[pymethods]
impl PyGame {
    /// Solves the game of a scenario (its `game` and `solver` keys). The interpreter lock is
    /// released while it solves; `progress`, if given, is called about ten times a second with
    /// `(steps, max_steps, front_time_s, unreached_nodes, nodes)` of the solve.
    #[staticmethod]
    #[pyo3(signature = (scenario, progress = None))]
    fn solve(py: Python<'_>, scenario: &PyScenario, progress: Option<Bound<'_, PyAny>>) -> PyResult<Self> {
        guarded(|| {
            let s = scenario.inner.clone();
            let Some(cb) = progress else {
                let v = py.detach(move || chauffeur::plan::solve_game(&s)).map_err(from_scenario_error)?;
                return Ok(Self { inner: v });
            };
            let latest: std::sync::Mutex<Option<chauffeur::game::Progress>> = std::sync::Mutex::new(None);
            let finished = AtomicBool::new(false);
            let call = |p: chauffeur::game::Progress| cb.call1((p.steps, p.max_steps, p.time, p.unreached, p.nodes));
            let v = std::thread::scope(|scope| -> PyResult<Arc<ValueFunction>> {
                let worker = scope.spawn(|| {
                    let mut report = |p: &chauffeur::game::Progress| {
                        if let Ok(mut l) = latest.lock() {
                            *l = Some(*p);
                        }
                    };
                    let r = chauffeur::plan::solve_game_with_progress(&s, &mut report);
                    finished.store(true, Ordering::Release);
                    r
                });
                // The callback's errors are kept until the solve ends (it cannot be stopped).
                let mut failed: Option<PyErr> = None;
                while !finished.load(Ordering::Acquire) {
                    py.detach(|| std::thread::sleep(std::time::Duration::from_millis(100)));
                    let p = latest.lock().ok().and_then(|mut l| l.take());
                    if let (Some(p), None) = (p, &failed) {
                        failed = call(p).err();
                    }
                }
                let r = worker.join().map_err(|_| PyRuntimeError::new_err("the solve panicked"))?;
                let last = latest.lock().ok().and_then(|mut l| l.take());
                match (failed, last) {
                    (Some(e), _) => Err(e),
                    (None, Some(p)) => call(p).and(r.map_err(from_scenario_error)),
                    (None, None) => r.map_err(from_scenario_error),
                }
            })?;
            Ok(Self { inner: v })
        })
    }

    /// A game saved by `to_npz` or by `chauffeur value` (`game.npz`).
    #[staticmethod]
    fn from_npz(bytes: &[u8]) -> PyResult<Self> {
        guarded(|| {
            ValueFunction::from_npz(bytes)
                .map(|v| Self { inner: Arc::new(v) })
                .map_err(|e| scenario_error(format!("saved game: {e}"), None, None, None))
        })
    }

    /// The game as `.npz` bytes (the arrays `np.load` reads; the file `chauffeur value` writes).
    fn to_npz<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = self.inner.to_npz().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// `T` at the points `(x[i], y[i])` of the reduced plane (m), s; `inf` where the evader
    /// escapes (outside the solved horizon).
    fn value<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
        y: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (x, y) = (x.as_slice()?, y.as_slice()?);
        if x.len() != y.len() {
            return Err(PyValueError::new_err(format!("x has {} points, y {}", x.len(), y.len())));
        }
        let v = &self.inner;
        let out: Vec<f64> = py.detach(|| x.iter().zip(y).map(|(&a, &b)| v.value([a, b])).collect());
        Ok(PyArray1::from_vec(py, out))
    }

    /// Whether each point lies on the solved grid (outside it, `value` is the edge's clamp).
    fn contains<'py>(&self, x: PyReadonlyArray1<'py, f64>, y: PyReadonlyArray1<'py, f64>) -> PyResult<Vec<bool>> {
        let (x, y) = (x.as_slice()?, y.as_slice()?);
        Ok(x.iter().zip(y).map(|(&a, &b)| self.inner.grid.contains([a, b])).collect())
    }

    /// The optimal play at the points: the pursuer's turn rate over its maximum (−1 right …
    /// 1 left), the evader's heading (rad, the reduced frame) and the segment (`straight` or
    /// `curve`).
    fn play<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
        y: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Array<'py>, Array<'py>, Vec<&'static str>)> {
        let (x, y) = (x.as_slice()?, y.as_slice()?);
        if x.len() != y.len() {
            return Err(PyValueError::new_err(format!("x has {} points, y {}", x.len(), y.len())));
        }
        let settings = chauffeur::game::strategy::StrategySettings::default();
        let plays: Vec<_> = x.iter().zip(y).map(|(&a, &b)| self.inner.play([a, b], &settings)).collect();
        let turn = plays.iter().map(|p| p.turn).collect();
        let heading = plays.iter().map(|p| p.evader_heading()).collect();
        let segment = plays.iter().map(|p| p.segment.as_str()).collect();
        Ok((PyArray1::from_vec(py, turn), PyArray1::from_vec(py, heading), segment))
    }

    /// The full plane of the solution: node abscissae, ordinates (m) and `T` row by row
    /// (`len(y)` rows of `len(x)`), s.
    fn plane<'py>(&self, py: Python<'py>) -> (Array<'py>, Array<'py>, Array<'py>) {
        let (xs, ys, t) = self.inner.full_plane();
        (PyArray1::from_vec(py, xs), PyArray1::from_vec(py, ys), PyArray1::from_vec(py, t))
    }

    /// The game's parameters and solver settings as JSON text.
    fn params_json(&self) -> PyResult<String> {
        serde_json::to_string(&serde_json::json!({"game": self.inner.game, "solver": self.inner.settings}))
            .map_err(json_error)
    }
}

/// A run stepped one control period at a time.
#[pyclass(name = "Simulation", module = "pursuit._native", frozen)]
struct PySimulation {
    sim: Mutex<ScenarioSimulation>,
    rows: Mutex<Option<Columns>>,
    scenario: Scenario,
}

fn lock<T>(m: &Mutex<T>) -> PyResult<std::sync::MutexGuard<'_, T>> {
    m.lock().map_err(|_| PyRuntimeError::new_err("a previous call panicked while holding the simulation"))
}

#[pymethods]
impl PySimulation {
    /// Builds the run of a scenario (solving its game unless `game` gives it; the lock is
    /// released while it solves). `record`: keep every row for `trajectory()`.
    #[new]
    #[pyo3(signature = (scenario, game = None, record = false))]
    fn new(py: Python<'_>, scenario: &PyScenario, game: Option<&PyGame>, record: bool) -> PyResult<Self> {
        guarded(|| {
            let s = scenario.inner.clone();
            let value = game.map(|g| g.inner.clone());
            let sim = py.detach(|| build_simulation(&s, value)).map_err(from_scenario_error)?;
            Ok(Self { sim: Mutex::new(sim), rows: Mutex::new(record.then(Columns::new)), scenario: s })
        })
    }

    /// Back to the start (time 0); the players forget the run; recorded rows are dropped.
    fn reset(&self) -> PyResult<()> {
        lock(&self.sim)?.reset();
        if let Some(c) = lock(&self.rows)?.as_mut() {
            *c = Columns::new();
        }
        Ok(())
    }

    /// Whether the pursuer is the classical game's kinematic body (driven by `turn`) rather
    /// than the slip model (driven by `torques`).
    #[getter]
    fn kinematic(&self) -> PyResult<bool> {
        Ok(lock(&self.sim)?.is_kinematic())
    }

    /// One control period. `torques` (τ1 right, τ2 left, N·m; clipped to the bound by the
    /// plant) or `turn` (the kinematic body's curvature, 1/m) replace the scenario's pursuer;
    /// `evader_heading` (rad, world frame) replaces its evader. Returns whether the run has
    /// ended.
    #[pyo3(signature = (torques = None, evader_heading = None, turn = None))]
    fn step(&self, torques: Option<(f64, f64)>, evader_heading: Option<f64>, turn: Option<f64>) -> PyResult<bool> {
        guarded(|| {
            let mut sim = lock(&self.sim)?;
            let mut rows = lock(&self.rows)?;
            let mut discard = ();
            let recorder: &mut dyn chauffeur::trajectory::RowRecorder = match rows.as_mut() {
                Some(c) => c,
                None => &mut discard,
            };
            if let Some((tau1, tau2)) = torques {
                finite_arg("torques[0] (tau1)", tau1)?;
                finite_arg("torques[1] (tau2)", tau2)?;
            }
            if let Some(h) = evader_heading {
                finite_arg("evader_heading", h)?;
            }
            if let Some(k) = turn {
                finite_arg("turn", k)?;
            }
            let control =
                ExternalControl { torques: torques.map(|(tau1, tau2)| Torques { tau1, tau2 }), turn, evader_heading };
            sim.step(control, recorder).map_err(|e| PyValueError::new_err(e.to_string()))
        })
    }

    /// One step of the reinforcement-learning environment (`chauffeur::env::step`): the
    /// pursuer's normalised torques `action` and/or the evader's heading, `action_repeat`
    /// periods. Returns `(observation, reward, terminated, truncated, distance, summary JSON or
    /// None)`.
    #[pyo3(signature = (action, evader_heading, capture_bonus, action_repeat))]
    fn env_step<'py>(
        &self,
        py: Python<'py>,
        action: Option<(f64, f64)>,
        evader_heading: Option<f64>,
        capture_bonus: f64,
        action_repeat: usize,
    ) -> PyResult<EnvStepOut<'py>> {
        guarded(|| {
            let mut sim = lock(&self.sim)?;
            let options = chauffeur::env::EnvOptions { capture_bonus, action_repeat };
            let out =
                chauffeur::env::step(&mut sim, &self.scenario, action.map(|a| [a.0, a.1]), evader_heading, &options)
                    .map_err(|e| PyValueError::new_err(e.to_string()))?;
            let summary = out.summary.as_ref().map(serde_json::to_string).transpose().map_err(json_error)?;
            Ok((
                PyArray1::from_vec(py, out.observation.to_vec()),
                out.reward,
                out.terminated,
                out.truncated,
                out.distance,
                summary,
            ))
        })
    }

    /// The environments' observation now (`chauffeur::env::observe`): the measurement and the
    /// evader in the pursuer's body frame.
    fn observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let sim = lock(&self.sim)?;
        Ok(PyArray1::from_vec(py, chauffeur::env::observe(&sim).to_vec()))
    }

    /// Steps to the end with the scenario's own players; returns the summary as JSON text.
    fn run_to_end(&self, py: Python<'_>) -> PyResult<String> {
        guarded(|| {
            let mut sim = lock(&self.sim)?;
            let mut rows = lock(&self.rows)?;
            let (sim, rows): (&mut ScenarioSimulation, &mut Option<Columns>) = (&mut sim, &mut rows);
            let summary = py.detach(move || {
                let mut discard = ();
                let recorder: &mut dyn chauffeur::trajectory::RowRecorder = match rows.as_mut() {
                    Some(c) => c,
                    None => &mut discard,
                };
                sim.run(recorder)
            });
            serde_json::to_string(&summary).map_err(json_error)
        })
    }

    /// Time, s.
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(lock(&self.sim)?.time())
    }

    /// The pursuer's sensors: `[t, x, y, φ, forward speed, lateral speed, yaw rate, θ̇1, θ̇2]`
    /// (s, m, m, rad, m/s, m/s, rad/s, rad/s, rad/s; the wheel spins are 0 for a kinematic body).
    fn measurement<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = lock(&self.sim)?.measurement();
        Ok(PyArray1::from_vec(py, measurement_vec(&m).to_vec()))
    }

    /// The evader's position, m.
    fn evader<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let e = lock(&self.sim)?.evader();
        Ok(PyArray1::from_vec(py, vec![e.x, e.y]))
    }

    /// The distance between the pursuer and the evader, m.
    fn distance(&self) -> PyResult<f64> {
        Ok(lock(&self.sim)?.distance())
    }

    /// The summary as JSON text once the run has ended, else `None`.
    fn summary(&self) -> PyResult<Option<String>> {
        let sim = lock(&self.sim)?;
        sim.summary().map(|s| serde_json::to_string(&s).map_err(json_error)).transpose()
    }

    /// The recorded rows as columns (`record=True`): `(names, arrays, segments)`.
    fn trajectory<'py>(&self, py: Python<'py>) -> PyResult<Option<ColumnsOut<'py>>> {
        let rows = lock(&self.rows)?;
        Ok(rows.as_ref().map(|c| columns_out(py, c)))
    }

    /// The scenario of the run.
    #[getter]
    fn scenario(&self) -> PyScenario {
        PyScenario { inner: self.scenario.clone() }
    }
}

/// What `Simulation.env_step` returns.
type EnvStepOut<'py> = (Bound<'py, PyArray1<f64>>, f64, bool, bool, f64, Option<String>);

/// A batch of environments of one scenario (`chauffeur::env::Envs`), stepped by one call across
/// threads into arrays the caller owns: the native half of `pursuit.envs.SlipPursuitVector`.
#[pyclass(name = "Envs", module = "pursuit._native")]
struct PyEnvs {
    envs: Mutex<chauffeur::env::Envs>,
}

/// An outcome as a small code for an `int8` array: −1 still running, then `sim::Ending`'s order.
fn outcome_code(s: &Option<chauffeur::sim::RunSummary>) -> i8 {
    match s.as_ref().map(|s| s.outcome) {
        None => -1,
        Some(chauffeur::sim::Ending::Captured) => 0,
        Some(chauffeur::sim::Ending::TimeLimit) => 1,
        Some(chauffeur::sim::Ending::Diverged) => 2,
    }
}

#[pymethods]
impl PyEnvs {
    /// `count` environments of `scenario` sharing `game` (solved here if needed and not given;
    /// the lock is released while it solves).
    #[new]
    #[pyo3(signature = (scenario, game, count, capture_bonus, action_repeat))]
    fn new(
        py: Python<'_>,
        scenario: &PyScenario,
        game: Option<&PyGame>,
        count: usize,
        capture_bonus: f64,
        action_repeat: usize,
    ) -> PyResult<Self> {
        guarded(|| {
            let s = scenario.inner.clone();
            let value = game.map(|g| g.inner.clone());
            let options = chauffeur::env::EnvOptions { capture_bonus, action_repeat };
            let envs =
                py.detach(|| chauffeur::env::Envs::new(&s, value, count, options)).map_err(from_scenario_error)?;
            Ok(Self { envs: Mutex::new(envs) })
        })
    }

    /// Starts environment `index` afresh, its evader at `evader` (m, world frame) or the
    /// scenario's start; writes its first observation into row `index` of `observations` and
    /// returns the players' distance (m).
    #[pyo3(signature = (index, evader, observations))]
    fn reset(
        &self,
        index: usize,
        evader: Option<(f64, f64)>,
        mut observations: numpy::PyReadwriteArray2<'_, f64>,
    ) -> PyResult<f64> {
        guarded(|| {
            let mut envs = lock(&self.envs)?;
            if index >= envs.len() {
                return Err(PyValueError::new_err(format!("no environment {index} of {}", envs.len())));
            }
            let (obs, distance) = envs.reset(index, evader.map(|e| [e.0, e.1])).map_err(from_scenario_error)?;
            let mut o = observations.as_array_mut();
            if o.shape().len() != 2 || o.shape()[0] != envs.len() || o.shape()[1] < chauffeur::env::OBSERVATION_LEN {
                return Err(PyValueError::new_err(format!("observations must be [{}, 11 or more]", envs.len())));
            }
            for (k, v) in obs.iter().enumerate() {
                o[[index, k]] = *v;
            }
            Ok(distance)
        })
    }

    /// One step of the environments whose `active` entry is true, with their rows of `actions`
    /// (`[N, 2]`, normalised torques), in parallel with the lock released. Writes each stepped
    /// environment's row of `values` (`[N, 14]`: the 11 observations, the reward, the distance,
    /// the capture time or NaN) and of `flags` (`[N, 3]`, `int8`: terminated, truncated, the
    /// outcome: −1 running, 0 captured, 1 time limit, 2 diverged); two arrays, so that a step
    /// crosses the boundary with four. A non-finite action raises `ValueError` naming it before
    /// any environment moves.
    #[pyo3(signature = (actions, active, values, flags))]
    fn step(
        &self,
        py: Python<'_>,
        actions: numpy::PyReadonlyArray2<'_, f64>,
        active: PyReadonlyArray1<'_, bool>,
        mut values: numpy::PyReadwriteArray2<'_, f64>,
        mut flags: numpy::PyReadwriteArray2<'_, i8>,
    ) -> PyResult<()> {
        guarded(|| {
            let mut envs = lock(&self.envs)?;
            let n = envs.len();
            let width = chauffeur::env::OBSERVATION_LEN + 3;
            let (a, on) = (actions.as_array(), active.as_array());
            let (mut v, mut f) = (values.as_array_mut(), flags.as_array_mut());
            if a.shape() != [n, 2] || on.len() != n || v.shape() != [n, width] || f.shape() != [n, 3] {
                return Err(PyValueError::new_err(format!(
                    "actions [{n}, 2], active [{n}], values [{n}, {width}] and flags [{n}, 3] are needed, not {:?}, [{}], {:?} and {:?}",
                    a.shape(),
                    on.len(),
                    v.shape(),
                    f.shape()
                )));
            }
            let acts: Vec<[f64; 2]> = (0..n).map(|i| [a[[i, 0]], a[[i, 1]]]).collect();
            let on: Vec<bool> = on.iter().copied().collect();
            let mut out = vec![None; n];
            let envs: &mut chauffeur::env::Envs = &mut envs;
            py.detach(|| envs.step(&acts, &on, &mut out)).map_err(|e| PyValueError::new_err(e.to_string()))?;
            for (i, step) in out.iter().enumerate() {
                let Some(step) = step else { continue };
                for (k, x) in step.observation.iter().enumerate() {
                    v[[i, k]] = *x;
                }
                let obs = chauffeur::env::OBSERVATION_LEN;
                v[[i, obs]] = step.reward;
                v[[i, obs + 1]] = step.distance;
                v[[i, obs + 2]] = step.summary.as_ref().and_then(|s| s.capture_time).unwrap_or(f64::NAN);
                f[[i, 0]] = i8::from(step.terminated);
                f[[i, 1]] = i8::from(step.truncated);
                f[[i, 2]] = outcome_code(&step.summary);
            }
            Ok(())
        })
    }

    /// The number of environments.
    fn __len__(&self) -> PyResult<usize> {
        Ok(lock(&self.envs)?.len())
    }
}

fn measurement_vec(m: &Measurement) -> [f64; 9] {
    let w = m.wheel_spin.unwrap_or([0.0, 0.0]);
    [
        m.t,
        m.pose.position.x,
        m.pose.position.y,
        m.pose.heading,
        m.forward_speed,
        m.lateral_speed,
        m.yaw_rate,
        w[0],
        w[1],
    ]
}

fn columns_out<'py>(py: Python<'py>, c: &Columns) -> ColumnsOut<'py> {
    columns_into(py, c.clone())
}

/// The columns handed to numpy without a copy (each `Vec` becomes an array's buffer).
fn columns_into<'py>(py: Python<'py>, c: Columns) -> ColumnsOut<'py> {
    let names = c.numeric.iter().map(|(n, _)| *n).collect();
    let arrays = c.numeric.into_iter().map(|(_, v)| PyArray1::from_vec(py, v)).collect();
    let code = |s: &Option<chauffeur::sim::Segment>| match s {
        None => 0u8,
        Some(chauffeur::sim::Segment::Straight) => 1,
        Some(chauffeur::sim::Segment::Curve) => 2,
    };
    debug_assert_eq!(SEGMENT_NAMES[1], chauffeur::sim::Segment::Straight.as_str());
    let segments = PyArray1::from_vec(py, c.segment.iter().map(code).collect());
    (names, arrays, segments)
}

/// Runs a scenario to its end (the program's `chauffeur run` without files): the summary and
/// details as JSON text, and the trajectory's columns. The lock is released while it runs.
#[pyfunction]
#[pyo3(signature = (scenario, game = None))]
fn run<'py>(py: Python<'py>, scenario: &PyScenario, game: Option<&PyGame>) -> PyResult<(String, ColumnsOut<'py>)> {
    let s = scenario.inner.clone();
    let value = game.map(|g| g.inner.clone());
    let run = py.detach(|| chauffeur::run::record(s, value)).map_err(from_scenario_error)?;
    let summary = serde_json::json!({"summary": run.summary, "details": run.details});
    let text = serde_json::to_string(&summary).map_err(json_error)?;
    let columns = py.detach(|| Columns::of(&run.samples));
    Ok((text, columns_into(py, columns)))
}

/// A slip-model pursuer's controller on its own (Stage 2 `feedback`, Stage 3 `near-optimal`,
/// `open-loop`): measurement in, torques out — a baseline policy.
#[pyclass(name = "Controller", module = "pursuit._native", frozen)]
struct PyController {
    inner: Mutex<Box<dyn Pursuer<Torques> + Send>>,
    period: f64,
}

#[pymethods]
impl PyController {
    /// The scenario's pursuer (its game solved unless given).
    #[new]
    #[pyo3(signature = (scenario, game = None))]
    fn new(py: Python<'_>, scenario: &PyScenario, game: Option<&PyGame>) -> PyResult<Self> {
        guarded(|| {
            let s = scenario.inner.clone();
            let value = game.map(|g| g.inner.clone());
            let inner = py.detach(|| chauffeur::run::slip_pursuer(&s, value)).map_err(from_scenario_error)?;
            Ok(Self { inner: Mutex::new(inner), period: chauffeur::plan::settings(&s).control_period })
        })
    }

    /// The torques `(τ1, τ2)`, N·m, for the period starting at the measurement's time, from the
    /// measurement (`Simulation.measurement()`'s layout) and the evader's position (m).
    fn act(&self, measurement: PyReadonlyArray1<'_, f64>, evader: (f64, f64)) -> PyResult<(f64, f64)> {
        guarded(|| {
            let m = measurement.as_slice()?;
            if m.len() != 9 {
                return Err(PyValueError::new_err(format!("a measurement has 9 entries, not {}", m.len())));
            }
            let meas = Measurement {
                t: m[0],
                pose: Pose { position: Point::new(m[1], m[2]), heading: m[3] },
                forward_speed: m[4],
                lateral_speed: m[5],
                yaw_rate: m[6],
                wheel_spin: Some([m[7], m[8]]),
                period: self.period,
                heading_sin_cos: None,
            };
            let a = lock(&self.inner)?.act(&meas, Point::new(evader.0, evader.1));
            Ok((a.input.tau1, a.input.tau2))
        })
    }

    /// Forgets the run (observer, integrals), as at a new run.
    fn reset(&self) -> PyResult<()> {
        lock(&self.inner)?.reset();
        Ok(())
    }
}

/// The scenario's evader policy on its own (the optimal evader of the classical game, by
/// default): its heading from the positions.
#[pyclass(name = "Evader", module = "pursuit._native", frozen)]
struct PyEvader {
    inner: Mutex<Box<dyn EvaderPolicy + Send>>,
}

#[pymethods]
impl PyEvader {
    /// The scenario's evader policy (`evader.policy`; the optimal one plays `game`, solved
    /// unless given).
    #[new]
    #[pyo3(signature = (scenario, game = None))]
    fn new(py: Python<'_>, scenario: &PyScenario, game: Option<&PyGame>) -> PyResult<Self> {
        guarded(|| {
            let s = scenario.inner.clone();
            let value = match game {
                Some(g) => {
                    chauffeur::plan::check_game(&s, &g.inner).map_err(from_scenario_error)?;
                    g.inner.clone()
                }
                None => py.detach(|| chauffeur::plan::solve_game(&s)).map_err(from_scenario_error)?,
            };
            let guidance = chauffeur::plan::guidance(&s, value);
            Ok(Self { inner: Mutex::new(chauffeur::plan::evader_policy(&s, Some(&guidance))) })
        })
    }

    /// The heading, rad (world frame), for the period starting at `t`, from the evader's
    /// position and the pursuer's pose `(x, y, φ)`.
    fn heading(&self, t: f64, evader: (f64, f64), pursuer: (f64, f64, f64)) -> PyResult<f64> {
        guarded(|| {
            let pose = Pose { position: Point::new(pursuer.0, pursuer.1), heading: pursuer.2 };
            Ok(lock(&self.inner)?.heading(t, Point::new(evader.0, evader.1), &pose))
        })
    }

    /// Forgets the run.
    fn reset(&self) -> PyResult<()> {
        lock(&self.inner)?.reset();
        Ok(())
    }
}

/// Runs a study (the study file's structure as JSON text) from `base` (its `base` key names a
/// preset unless `base` is given): the header and the rows as text, exactly `chauffeur
/// sweep`'s `results.csv` in run order. `progress(done, total)` is called about ten times a
/// second from the calling thread; Ctrl-C (or an exception from `progress`) stops the runs not
/// yet started and raises. The lock is released while the runs go, on `threads` threads (all
/// cores by default). `shard = (k, n)` runs only the program's `sweep --shard k/n`.
#[pyfunction]
#[pyo3(signature = (study_json, base = None, threads = None, progress = None, shard = None))]
fn run_study(
    py: Python<'_>,
    study_json: &str,
    base: Option<&PyScenario>,
    threads: Option<usize>,
    progress: Option<Bound<'_, PyAny>>,
    shard: Option<(usize, usize)>,
) -> PyResult<(Vec<String>, Vec<Vec<String>>)> {
    guarded(|| {
        let tree: serde_json::Value =
            serde_json::from_str(study_json).map_err(|e| scenario_error(e.to_string(), None, None, None))?;
        let study: Study =
            serde_json::from_value(tree).map_err(|e| scenario_error(format!("study: {e}"), None, None, None))?;
        let base = match base {
            Some(b) => b.inner.clone(),
            None => PyScenario::preset(&study.base)?.inner,
        };
        let mut jobs = study.expand(&base).map_err(|e| scenario_error(e.to_string(), None, None, None))?;
        if let Some((k, n)) = shard {
            if !(1..=n).contains(&k) {
                return Err(scenario_error(
                    format!("shard {k}/{n} is not a shard k/n with 1 ≤ k ≤ n"),
                    Some("shard".into()),
                    Some(format!("{k}/{n}")),
                    Some("1 ≤ k ≤ n".into()),
                ));
            }
            // The program's `sweep --shard k/n`: the runs whose index is k − 1 modulo n.
            jobs.retain(|j| j.index % n == k - 1);
        }
        let header = chauffeur::study::header(&study, &jobs);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let mut games = Games::default();
        py.detach(|| pool.install(|| games.solve_missing(jobs.iter()))).map_err(from_scenario_error)?;
        let refs: Vec<&Job> = jobs.iter().collect();
        let done = AtomicUsize::new(0);
        let cancel = AtomicBool::new(false);
        let finished = AtomicBool::new(false);
        let total = jobs.len();
        let results = std::thread::scope(|scope| -> PyResult<Vec<Option<chauffeur::study::StudyResult>>> {
            let worker = scope.spawn(|| {
                let on_done = |n: usize| done.store(n, Ordering::Relaxed);
                let r = pool.install(|| chauffeur::study::run_jobs(&refs, &games, &on_done, &cancel));
                finished.store(true, Ordering::Release);
                r
            });
            let mut stop: Option<PyErr> = None;
            while !finished.load(Ordering::Acquire) {
                py.detach(|| std::thread::sleep(std::time::Duration::from_millis(100)));
                if stop.is_some() {
                    continue;
                }
                let checked = py.check_signals().and_then(|_| match &progress {
                    Some(cb) => cb.call1((done.load(Ordering::Relaxed), total)).map(|_| ()),
                    None => Ok(()),
                });
                if let Err(e) = checked {
                    cancel.store(true, Ordering::Relaxed);
                    stop = Some(e);
                }
            }
            let r = worker.join().map_err(|_| PyRuntimeError::new_err("a study run panicked"))?;
            match stop {
                Some(e) => Err(e),
                None => Ok(r),
            }
        })?;
        if let Some(cb) = &progress {
            cb.call1((total, total))?;
        }
        let rows = jobs
            .iter()
            .zip(results)
            .map(|(job, r)| {
                let r = r.expect("every run ran: the study was not cancelled");
                chauffeur::study::row(&study, job, &r)
            })
            .collect();
        Ok((header, rows))
    })
}

/// A study's rows as the text of `chauffeur sweep`'s `results.csv`: the header, then the rows in
/// the order given, written by the same CSV writer as the program's.
#[pyfunction]
fn results_csv(header: Vec<String>, rows: Vec<Vec<String>>) -> PyResult<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| PyValueError::new_err(e.to_string());
    w.write_record(&header).map_err(err)?;
    for r in &rows {
        w.write_record(r).map_err(err)?;
    }
    let bytes = w.into_inner().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The paper's reproduction (`chauffeur reproduce` without files): Table I, the game's value
/// at the start, the sensitivity runs, the traction-aware pursuer's rows (`beyond`: its matched
/// game's value and its top-speed games per surface) and the optimum under the traction limit, as
/// JSON text. Solves the presets' game (401²) unless `game` gives it. Takes a few minutes on 2
/// cores (the games under the traction limit).
#[pyfunction]
#[pyo3(signature = (game = None))]
fn reproduce(py: Python<'_>, game: Option<&PyGame>) -> PyResult<String> {
    guarded(|| {
        let given = game.map(|g| g.inner.clone());
        let r = py
            .detach(|| {
                let value = match given {
                    Some(v) => v,
                    None => chauffeur::plan::solve_game(&chauffeur::paper::stage_scenarios()[0])?,
                };
                chauffeur::paper::reproduce(value)
            })
            .map_err(from_scenario_error)?;
        serde_json::to_string(&r.data()).map_err(json_error)
    })
}

/// The adversary (`chauffeur challenge` without the files): the evader that makes `scenario`'s
/// capture latest, from every feedback evader and a CMA-ES search over heading schedules, each a
/// closed-loop run on the plant. `without` leaves out candidate games (`"classical"`,
/// `"variant-a"`, `"variant-b"`). Returns JSON text: the library's `Challenge`, and `worst` (the
/// scenario that re-plays the worst case, as JSON). `progress(evaluations, latest_capture_s)` is
/// called about ten times a second; Ctrl-C raises once the search ends.
#[pyfunction]
#[pyo3(signature = (scenario, budget = 2000, seed = 0, knots = 24, without = Vec::new(), progress = None))]
fn challenge(
    py: Python<'_>,
    scenario: &PyScenario,
    budget: usize,
    seed: u64,
    knots: usize,
    without: Vec<String>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<String> {
    use chauffeur::adversary::{CandidateGames, ChallengeSettings, ScenarioArena};
    guarded(|| {
        let mut extra = CandidateGames::ALL;
        for w in &without {
            match w.as_str() {
                "classical" => extra.classical = false,
                "variant-a" => extra.variant_a = false,
                "variant-b" => extra.variant_b = false,
                other => {
                    return Err(scenario_error(
                        format!("without: unknown candidate {other:?}"),
                        Some("without".into()),
                        Some(format!("{other:?}")),
                        Some("\"classical\", \"variant-a\" or \"variant-b\"".into()),
                    ));
                }
            }
        }
        let settings = ChallengeSettings { budget, seed, knots, ..Default::default() };
        settings.validate().map_err(from_scenario_error)?;
        let s = scenario.inner.clone();
        let latest: Mutex<Option<(usize, f64)>> = Mutex::new(None);
        let finished = AtomicBool::new(false);
        let found = std::thread::scope(|scope| -> PyResult<_> {
            let worker = scope.spawn(|| {
                let r = ScenarioArena::new(&s, Default::default(), extra).and_then(|arena| {
                    let mut report = |p: chauffeur::adversary::ProgressPoint| {
                        if let Ok(mut l) = latest.lock() {
                            *l = Some((p.evaluations, p.best));
                        }
                    };
                    let c = chauffeur::adversary::challenge(&arena, &settings, &mut report)?;
                    let worst = arena.scenario_against(&c.worst_schedule);
                    Ok((c, worst))
                });
                finished.store(true, Ordering::Release);
                r
            });
            let mut failed: Option<PyErr> = None;
            while !finished.load(Ordering::Acquire) {
                py.detach(|| std::thread::sleep(std::time::Duration::from_millis(100)));
                let p = latest.lock().ok().and_then(|mut l| l.take());
                if failed.is_none() {
                    failed = py.check_signals().err();
                }
                if let (Some(p), Some(cb), None) = (p, &progress, &failed) {
                    failed = cb.call1(p).err();
                }
            }
            let r = worker.join().map_err(|_| PyRuntimeError::new_err("the search panicked"))?;
            match failed {
                Some(e) => Err(e),
                None => r.map_err(from_scenario_error),
            }
        })?;
        let (c, worst) = found;
        let out = serde_json::json!({
            "challenge": c,
            "worst_capture_time": c.worst_time(),
            "worst_evader": c.worst_evader(),
            "own_capture_time": c.own_time(),
            "worst": worst,
        });
        serde_json::to_string(&out).map_err(json_error)
    })
}

/// The library's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_class::<PyGame>()?;
    m.add_class::<PySimulation>()?;
    m.add_class::<PyEnvs>()?;
    m.add_class::<PyController>()?;
    m.add_class::<PyEvader>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(run_study, m)?)?;
    m.add_function(wrap_pyfunction!(results_csv, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(challenge, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add("SEGMENT_NAMES", SEGMENT_NAMES.to_vec())?;
    Ok(())
}
