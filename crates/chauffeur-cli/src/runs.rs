//! `chauffeur run`: a scenario's run and the files written about it.

use crate::Failure;
use crate::commands::runtime;
use crate::figures::{Chart, Series, Stroke, palette};
use crate::input::{load_game, load_scenario};
use crate::output::{OutputDir, write_summary, write_trajectory};
use chauffeur::game::solver::ValueFunction;
use chauffeur::run::{RunSummary, run_scenario, solve_game, value_at_start};
use chauffeur::scenario::{EvaderPolicyKind, PursuerKind, Scenario};
use chauffeur::sim::{Sample, Segment};
use serde::Serialize;
use std::path::Path;
use std::sync::Arc;

/// A run of a scenario with everything the program writes about it.
pub struct RunOutput {
    /// The scenario.
    pub scenario: Scenario,
    /// The rows.
    pub samples: Vec<Sample>,
    /// The summary.
    pub summary: RunSummary,
    /// Pursuer-specific figures for summary.json.
    pub details: RunDetails,
    /// The solved game the run used, if any.
    pub value: Option<Arc<ValueFunction>>,
}

/// Figures of a run beyond the summary's core fields.
#[derive(Debug, Clone, Default, Serialize)]
pub struct RunDetails {
    /// `T` of the classical game at the start, s (runs that use the game).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub game_value_at_start: Option<f64>,
    /// Contiguous segments of the nominal pursuit.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub phases: Vec<Phase>,
    /// Duration of the first straight run, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub straight_run_time: Option<f64>,
    /// Duration of the first turn, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turn_time: Option<f64>,
    /// Direction of the first turn.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turn_direction: Option<&'static str>,
}

/// A contiguous segment of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Phase {
    /// `straight` or `curve`.
    pub segment: &'static str,
    /// Start, s.
    pub start: f64,
    /// End, s.
    pub end: f64,
}

fn phases(samples: &[Sample], end: f64) -> Vec<Phase> {
    let mut out: Vec<Phase> = Vec::new();
    for s in samples {
        let Some(seg) = s.segment else { continue };
        if out.last().is_none_or(|p| p.segment != seg.as_str()) {
            if let Some(p) = out.last_mut() {
                p.end = s.t;
            }
            out.push(Phase { segment: seg.as_str(), start: s.t, end });
        }
    }
    out
}

/// Runs a loaded scenario (solving its game if it needs one and none is given).
pub fn execute(scenario: Scenario, value: Option<Arc<ValueFunction>>) -> Result<RunOutput, Failure> {
    let value = match (scenario.needs_game(), value) {
        (true, None) => Some(solve_game(&scenario).map_err(|e| Failure::Input(e.to_string()))?),
        (_, v) => v,
    };
    let mut samples: Vec<Sample> = Vec::new();
    let summary = run_scenario(&scenario, value.clone(), &mut samples).map_err(|e| Failure::Input(e.to_string()))?;
    let end = summary.capture_time.unwrap_or(summary.end_time);
    let mut details = RunDetails {
        game_value_at_start: value.as_ref().map(|v| value_at_start(&scenario, v)),
        phases: phases(&samples, end),
        ..Default::default()
    };
    if let Some(i) = details.phases.iter().position(|p| p.segment == Segment::Curve.as_str()) {
        let p = &details.phases[i];
        details.turn_time = Some(p.end - p.start);
        let yaw = samples.iter().find(|s| s.t >= p.start).map(|s| s.curvature.unwrap_or(s.phidot));
        details.turn_direction = yaw.map(|k| if k > 0.0 { "left" } else { "right" });
        if i == 1 {
            details.straight_run_time = Some(details.phases[0].end - details.phases[0].start);
        }
    }
    Ok(RunOutput { scenario, samples, summary, details, value })
}

/// The Stage 1 (kinematic, optimal) run from the same start with the same game, for comparison.
pub fn classical_counterpart(run: &RunOutput) -> Result<Option<RunOutput>, Failure> {
    if !matches!(run.scenario.pursuer.kind, PursuerKind::Feedback | PursuerKind::NearOptimal) {
        return Ok(None);
    }
    let mut s = run.scenario.clone();
    s.pursuer.kind = PursuerKind::Classical;
    s.evader.policy = EvaderPolicyKind::Optimal;
    execute(s, run.value.clone()).map(Some)
}

/// The figure name and title of a run's paths.
pub fn paths_figure_name(scenario: &Scenario) -> (&'static str, String) {
    match (scenario.name.as_str(), scenario.pursuer.kind) {
        ("classical", _) => ("fig1_paths", "Fig. 1: classical pursuit–evasion paths (Stage 1)".into()),
        ("feedback", _) => {
            ("fig4_paths", "Fig. 4: paths, pursuer on μ = 0.3 by feedback linearization (Stage 2)".into())
        }
        (name, _) => ("paths", format!("Paths: {name}")),
    }
}

/// Writes a run's files into `dir`: trajectory.csv, summary.json and the paths figure (with the
/// Stage 1 pursuer's path for a slipping pursuer).
pub fn write_run(dir: &Path, run: &RunOutput) -> Result<(), Failure> {
    write_trajectory(&dir.join("trajectory.csv"), &run.samples).map_err(runtime)?;
    write_summary(&dir.join("summary.json"), &run.summary, &run.scenario, Some(&run.details)).map_err(runtime)?;
    let reference = classical_counterpart(run)?;
    let (stem, title) = paths_figure_name(&run.scenario);
    let fig = paths_figure(&title, &run.scenario, &run.samples, reference.as_ref().map(|r| r.samples.as_slice()));
    fig.save(dir, stem).map_err(runtime)?;
    if run.scenario.pursuer.kind == PursuerKind::NearOptimal {
        crate::paper::write_stage3_figures(dir, run)?;
    }
    Ok(())
}

/// `chauffeur run`.
pub fn run(spec: &str, out: &Path, game: Option<&Path>) -> Result<(), Failure> {
    let scenario = load_scenario(spec).map_err(Failure::Input)?;
    let saved = game.map(load_game).transpose().map_err(Failure::Input)?;
    if scenario.needs_game() && saved.is_none() {
        eprintln!("solving the classical game ({} nodes a side)…", scenario.solver.nodes);
    }
    let run = execute(scenario, saved)?;
    let dir = OutputDir::new(out).map_err(runtime)?;
    write_run(dir.path(), &run)?;
    let target = dir.commit().map_err(runtime)?;
    let (scenario, summary) = (&run.scenario, &run.summary);
    if let Some(t) = run.details.game_value_at_start {
        println!("{}: game value at the start T = {t:.4} s", scenario.name);
    }
    match summary.capture_time {
        Some(t) => println!("{}: captured at {t:.4} s; outputs in {}", scenario.name, target.display()),
        None => println!(
            "{}: not captured ({}), final distance {:.3} m; outputs in {}",
            scenario.name,
            summary.failure.unwrap_or("time limit"),
            summary.final_distance,
            target.display()
        ),
    }
    Ok(())
}

/// The paths of both players in the plane, with the start and the ends of each phase marked,
/// and optionally a reference pursuer path (Stage 1's).
pub fn paths_figure(title: &str, scenario: &Scenario, samples: &[Sample], reference: Option<&[Sample]>) -> Chart {
    let mut c = Chart::new(title, "x (m)", "y (m)").with(Series::new(
        "pursuer (Pc)",
        samples.iter().map(|s| (s.px, s.py)).collect(),
        palette::BLUE,
        Stroke::Dashed,
    ));
    if scenario.evader.speed > 0.0 {
        c = c.with(Series::new("evader", samples.iter().map(|s| (s.ex, s.ey)).collect(), palette::RED, Stroke::Solid));
    }
    if let Some(r) = reference {
        c = c.with(Series::new(
            "Stage 1 pursuer (kinematic)",
            r.iter().map(|s| (s.px, s.py)).collect(),
            palette::GREEN,
            Stroke::Solid,
        ));
    }
    // Phase changes: where the pursuer switches between straight and curve, both players.
    let marks: Vec<&Sample> =
        samples.windows(2).filter(|w| w[0].segment != w[1].segment).map(|w| &w[1]).chain(samples.first()).collect();
    if marks.len() > 1 || samples.first().is_some_and(|s| s.segment.is_some()) {
        c = c.with(Series::new(
            "start and phase changes",
            marks.iter().flat_map(|s| [(s.px, s.py), (s.ex, s.ey)]).collect(),
            palette::GREY,
            Stroke::Points,
        ));
    }
    c.equal_aspect = true;
    c
}
