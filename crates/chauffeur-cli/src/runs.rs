//! `chauffeur run`: a scenario's run and the files written about it.

use crate::error::{Failure, runtime};
use crate::input::{SavedGame, load_any_game, load_scenario};
use crate::output::{OutputDir, TrajectoryCsv, write_summary, write_trajectory};
use crate::run_figures::{paths_figure, paths_figure_name};
use chauffeur::game::solver::ValueFunction;
use chauffeur::recording::RecordedRun;
use chauffeur::run::{Counterparts, FIGURE_ROWS, record_streaming};
use chauffeur::scenario::{PursuerKind, Scenario};
use std::path::Path;
use std::sync::Arc;

/// Runs a loaded scenario (solving its game if it needs one and none is given), streaming every
/// row into `dir`'s trajectory.csv and keeping at most [`FIGURE_ROWS`] for the figures.
pub fn execute(scenario: Scenario, value: Option<Arc<ValueFunction>>, dir: &Path) -> Result<RecordedRun, Failure> {
    streamed(dir, |csv| record_streaming(scenario, value, csv, FIGURE_ROWS))
}

/// Refuses a run whose `trajectory.csv` could exceed `max_mb` megabytes (10⁶ bytes), before
/// anything runs: a row per control period up to the time limit, at [`TRAJECTORY_ROW_BYTES`]
/// each (`numerics.control_period = 1e-5` over a 3600-s limit would be about 200 GB).
///
/// [`TRAJECTORY_ROW_BYTES`]: crate::output::TRAJECTORY_ROW_BYTES
fn check_output_budget(s: &Scenario, max_mb: f64) -> Result<(), Failure> {
    let rows = (s.game.time_limit / s.numerics.control_period).ceil() + 1.0;
    let mb = rows * crate::output::TRAJECTORY_ROW_BYTES as f64 / 1e6;
    if mb <= max_mb {
        return Ok(());
    }
    Err(Failure::Input(format!(
        "this run's trajectory.csv could take {mb:.0} MB ({rows:.0} rows: game.time_limit = {} s every numerics.control_period = {} s), more than --max-output-mb {max_mb}: shorten the time limit, lengthen the control period, or raise --max-output-mb",
        s.game.time_limit, s.numerics.control_period
    )))
}

/// A run recorded by `record`, its rows streamed into `dir`'s trajectory.csv.
fn streamed(
    dir: &Path,
    record: impl FnOnce(&mut TrajectoryCsv) -> Result<RecordedRun, chauffeur::scenario::ScenarioError>,
) -> Result<RecordedRun, Failure> {
    let mut csv = TrajectoryCsv::create(&dir.join("trajectory.csv")).map_err(runtime)?;
    let run = record(&mut csv).map_err(|e| Failure::Input(e.to_string()))?;
    csv.finish().map_err(runtime)?;
    Ok(run)
}

/// Writes a run's files into `dir`: trajectory.csv, summary.json, the paths figure (with the
/// Stage 1 pursuer's path for a slipping pursuer) and, for Stage 3, Figs. 5–10. The comparison
/// runs come from the caller.
pub fn write_run(dir: &Path, run: &RecordedRun, refs: &Counterparts) -> Result<(), Failure> {
    write_trajectory(&dir.join("trajectory.csv"), &run.samples).map_err(runtime)?;
    write_run_files(dir, run, refs)
}

/// [`write_run`] without trajectory.csv (a run that streamed it, [`execute`]).
pub fn write_run_files(dir: &Path, run: &RecordedRun, refs: &Counterparts) -> Result<(), Failure> {
    // The replay page: the run, with its Stage 1 counterpart where it has one.
    let mut shown = vec![crate::view::ViewRun {
        name: run.scenario.name.clone(),
        scenario: &run.scenario,
        summary: &run.summary,
        rows: &run.samples,
    }];
    if let Some(c) = &refs.classical {
        shown.push(crate::view::ViewRun {
            name: "Stage 1 (kinematic) counterpart".into(),
            scenario: &c.scenario,
            summary: &c.summary,
            rows: &c.samples,
        });
    }
    crate::view::write(&dir.join("view.html"), &run.scenario.name, &shown).map_err(runtime)?;
    write_summary(&dir.join("summary.json"), &run.summary, &run.scenario, Some(&run.details)).map_err(runtime)?;
    let (stem, title) = paths_figure_name(&run.scenario);
    let reference = refs.classical.as_ref().map(|r| r.samples.as_slice());
    paths_figure(&title, &run.scenario, &run.samples, reference).save(dir, stem).map_err(runtime)?;
    if let (PursuerKind::NearOptimal, Some(fb), Some(cl)) = (run.scenario.pursuer.kind, &refs.feedback, &refs.classical)
    {
        for (stem, chart) in crate::run_figures::stage3_figures(run, fb, cl) {
            chart.save(dir, stem).map_err(runtime)?;
        }
    }
    Ok(())
}

/// `chauffeur run`.
pub fn run(spec: &str, out: &Path, game: Option<&Path>, max_output_mb: f64) -> Result<(), Failure> {
    let scenario = load_scenario(spec).map_err(Failure::Input)?;
    check_output_budget(&scenario, max_output_mb)?;
    let saved = game.map(load_any_game).transpose().map_err(Failure::Input)?;
    let (saved, traction) = match saved {
        Some(SavedGame::Classical(v)) => (Some(v), None),
        Some(SavedGame::Traction(v)) => {
            chauffeur::plan::check_traction_game(&scenario, &v).map_err(|e| Failure::Input(format!("--game: {e}")))?;
            (None, Some(v))
        }
        None => (None, None),
    };
    // The output folder first: a folder that would be refused is refused before the run.
    let dir = OutputDir::new(out).map_err(runtime)?;
    if scenario.needs_game() && saved.is_none() {
        eprintln!("solving the classical game ({} nodes a side)…", scenario.solver.nodes);
    }
    let run = match traction {
        Some(game) => {
            streamed(dir.path(), |csv| chauffeur::run::record_traction_streaming(scenario, game, csv, FIGURE_ROWS))?
        }
        None => execute(scenario, saved, dir.path())?,
    };
    let refs = Counterparts::of(&run).map_err(|e| Failure::Input(e.to_string()))?;
    write_run_files(dir.path(), &run, &refs)?;
    let target = dir.commit().map_err(runtime)?;
    let (scenario, summary) = (&run.scenario, &run.summary);
    if let Some(t) = run.details.game_value_at_start {
        println!("{}: game value at the start T = {t:.4} s", crate::terminal::shown(&scenario.name));
    }
    match summary.capture_time {
        Some(t) => println!(
            "{}: captured at {t:.4} s; outputs in {}",
            crate::terminal::shown(&scenario.name),
            crate::terminal::shown(target.display())
        ),
        None => println!(
            "{}: not captured ({}), final distance {:.3} m; outputs in {}",
            crate::terminal::shown(&scenario.name),
            summary.outcome.failure().unwrap_or("time limit"),
            summary.final_distance,
            crate::terminal::shown(target.display())
        ),
    }
    Ok(())
}
