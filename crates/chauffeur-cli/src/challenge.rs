//! `chauffeur challenge`: the evader's best response to a scenario's pursuer
//! ([`chauffeur::adversary`]), its search's progress, and its worst case re-played as a run.

use crate::error::{Failure, runtime};
use crate::figures::{Chart, Series, Stroke, palette};
use crate::input::load_scenario;
use crate::output::{OutputDir, TrajectoryCsv, with_provenance};
use chauffeur::adversary::{CandidateGames, Challenge, ChallengeSettings, ScenarioArena, challenge as search};
use chauffeur::plan::GameSet;
use chauffeur::run::{Counterparts, FIGURE_ROWS, record_streaming_with};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Options of `chauffeur challenge`.
#[derive(Debug, Clone, clap::Args)]
pub struct ChallengeArgs {
    /// The pursuer: a preset name or a scenario file (its start, robot, surface and numerics are
    /// kept; its evader policy is replaced by the candidates).
    pub scenario: String,
    /// Friction coefficient μ of the surface, the plant's and the controller model's (default:
    /// the scenario's).
    #[arg(long)]
    pub mu: Option<f64>,
    /// Closed-loop runs in all (the feedback evaders' included).
    #[arg(long, default_value_t = ChallengeSettings::default().budget)]
    pub budget: usize,
    /// The search's seed (the same seed gives the same search).
    #[arg(long, default_value_t = ChallengeSettings::default().seed)]
    pub seed: u64,
    /// Knots of the searched heading schedule.
    #[arg(long, default_value_t = ChallengeSettings::default().knots)]
    pub knots: usize,
    /// Leave out a candidate evader and the solve of its game (repeatable): `classical` (the
    /// classical game at the paper's and the matched radius, a few seconds each), `variant-a`,
    /// `variant-b` (about 15 s on 2 cores). The scenario's own evader and flight are always tried.
    #[arg(long, value_enum)]
    pub without: Vec<Candidate>,
    /// Output folder.
    #[arg(long, default_value = "out/challenge")]
    pub out: std::path::PathBuf,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

/// A candidate evader whose game can be left out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Candidate {
    /// The classical game's evaders.
    Classical,
    /// Variant A's evader.
    VariantA,
    /// Variant B's evader.
    VariantB,
}

/// challenge.json: what was searched and what it found.
#[derive(Serialize)]
struct ChallengeFile<'a> {
    scenario: &'a str,
    surface_mu: f64,
    /// The latest capture found, s (`null`: an escape).
    worst_capture_time: Option<f64>,
    worst_evader: &'a str,
    /// The own game's evader's capture, s.
    own_capture_time: Option<f64>,
    #[serde(flatten)]
    challenge: &'a Challenge,
}

/// `chauffeur challenge`.
pub fn challenge(a: &ChallengeArgs) -> Result<(), Failure> {
    let mut scenario = load_scenario(&a.scenario).map_err(Failure::Input)?;
    if let Some(mu) = a.mu {
        scenario = scenario.with_surface_mu(mu);
    }
    let settings = ChallengeSettings { budget: a.budget, seed: a.seed, knots: a.knots, ..Default::default() };
    let named = |e: chauffeur::scenario::ScenarioError| match e.key.as_str() {
        "budget" | "knots" => Failure::Input(format!("--{}: {e}", e.key)),
        _ => Failure::Input(e.to_string()),
    };
    settings.validate().map_err(named)?;
    scenario.validate().map_err(named)?;
    let dir = OutputDir::new(&a.out).map_err(runtime)?;
    let spinner = indicatif::ProgressBar::new_spinner();
    if a.quiet {
        spinner.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    spinner.enable_steady_tick(std::time::Duration::from_millis(200));
    spinner.set_message("solving the games of the pursuer and of the candidate evaders…");
    let extra = CandidateGames {
        classical: !a.without.contains(&Candidate::Classical),
        variant_a: !a.without.contains(&Candidate::VariantA),
        variant_b: !a.without.contains(&Candidate::VariantB),
    };
    let arena = ScenarioArena::new(&scenario, GameSet::default(), extra).map_err(named)?;
    spinner.finish_and_clear();
    let bar = indicatif::ProgressBar::new(settings.budget as u64);
    if a.quiet {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("searching {bar:30} {pos}/{len} runs, latest capture {msg} ({elapsed})")
    {
        bar.set_style(style);
    }
    bar.enable_steady_tick(std::time::Duration::from_millis(500));
    let c = search(&arena, &settings, &mut |p| {
        bar.set_position(p.evaluations as u64);
        bar.set_message(format!("{:.4} s", p.best));
    })
    .map_err(named)?;
    bar.finish_and_clear();
    write_outputs(dir.path(), &arena, &c)?;
    let target = dir.commit().map_err(runtime)?;
    if !a.quiet {
        let own = c.own_time();
        println!("{} on μ = {}: {} runs", crate::terminal::shown(&scenario.name), scenario.surface.mu, c.evaluations);
        for t in &c.tried {
            println!("  {:38} {}", crate::terminal::shown(&t.evader), shown_time(t.capture_time));
        }
        let versus = match (c.worst_time(), own) {
            (Some(w), Some(o)) => format!(" ({:+.1} % against the own game's evader)", 100.0 * (w / o - 1.0)),
            _ => String::new(),
        };
        println!(
            "worst case: {} by {}{versus}; outputs in {} (open worst/view.html for the run)",
            shown_time(c.worst_time()),
            crate::terminal::shown(c.worst_evader()),
            crate::terminal::shown(target.display())
        );
    }
    Ok(())
}

fn shown_time(t: Option<f64>) -> String {
    match t {
        Some(t) => format!("captured at {t:.4} s"),
        None => "escapes".into(),
    }
}

/// challenge.json, evaders.csv, progress.csv and its figure, worst.toml, and the worst case's
/// run folder `worst/`.
fn write_outputs(dir: &Path, arena: &ScenarioArena, c: &Challenge) -> Result<(), Failure> {
    let s = arena.scenario();
    let io = |e: std::io::Error| runtime(e.to_string());
    let file = ChallengeFile {
        scenario: &s.name,
        surface_mu: s.surface.mu,
        worst_capture_time: c.worst_time(),
        worst_evader: c.worst_evader(),
        own_capture_time: c.own_time(),
        challenge: c,
    };
    let json =
        serde_json::to_string_pretty(&with_provenance(&file).map_err(runtime)?).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(dir.join("challenge.json"), json + "\n").map_err(io)?;
    {
        let mut w = csv::Writer::from_path(dir.join("evaders.csv")).map_err(|e| runtime(e.to_string()))?;
        w.write_record(["evader", "search_capture_time_s", "capture_time_s", "escaped"])
            .map_err(|e| runtime(e.to_string()))?;
        let cell = |t: Option<f64>| t.map(|t| t.to_string()).unwrap_or_default();
        for t in &c.tried {
            let row =
                [t.evader.clone(), cell(t.search_time), cell(t.capture_time), t.capture_time.is_none().to_string()];
            w.write_record(&row).map_err(|e| runtime(e.to_string()))?;
        }
        w.flush().map_err(io)?;
    }
    {
        let mut w = std::io::BufWriter::new(std::fs::File::create(dir.join("progress.csv")).map_err(io)?);
        writeln!(w, "evaluations,latest_capture_s").map_err(io)?;
        for p in &c.progress {
            writeln!(w, "{},{}", p.evaluations, p.best).map_err(io)?;
        }
        w.flush().map_err(io)?;
    }
    // A staircase: the best so far holds until the next generation improves on it.
    let mut steps: Vec<(f64, f64)> = Vec::new();
    for p in &c.progress {
        if let Some(&(_, last)) = steps.last() {
            steps.push((p.evaluations as f64, last));
        }
        steps.push((p.evaluations as f64, p.best));
    }
    let mut chart = Chart::new(
        format!("Adversary against {} on μ = {}: latest capture found", s.name, s.surface.mu),
        "closed-loop runs",
        "latest capture found (s)",
    )
    .with(Series::new("best so far (search numerics)", steps, palette::RED, Stroke::Solid));
    if let Some(own) = c.own_time() {
        let span = c.progress.last().map_or(1.0, |p| p.evaluations as f64);
        chart = chart.with(Series::new(
            "the own game's evader (re-played)",
            vec![(0.0, own), (span, own)],
            palette::GREY,
            Stroke::Dashed,
        ));
    }
    chart.save(dir, "progress").map_err(runtime)?;
    let worst = arena.scenario_against(&c.worst_schedule);
    let text = toml::to_string(&worst).map_err(|e| runtime(e.to_string()))?;
    let header = format!(
        "# The worst case chauffeur challenge found: the evader `{}` as a heading schedule with a\n# knot per control period. `chauffeur run worst.toml` re-plays it.\n",
        c.worst_evader().replace('\n', " ")
    );
    std::fs::write(dir.join("worst.toml"), header + &text).map_err(io)?;
    let run_dir = dir.join("worst");
    std::fs::create_dir(&run_dir).map_err(io)?;
    let mut rows = TrajectoryCsv::create(&run_dir.join("trajectory.csv")).map_err(runtime)?;
    let run = record_streaming_with(worst, arena.games().clone(), &mut rows, FIGURE_ROWS)
        .map_err(|e| Failure::Input(e.to_string()))?;
    rows.finish().map_err(runtime)?;
    let refs = Counterparts::of(&run).map_err(|e| Failure::Input(e.to_string()))?;
    crate::runs::write_run_files(&run_dir, &run, &refs)
}
