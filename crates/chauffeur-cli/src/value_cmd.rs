//! `chauffeur value`: the classical game's value function on its grid, as CSV and a heat map.

use crate::error::Failure;
use crate::error::runtime;
use crate::figures::{HeatMap, Series, Stroke, contour_segments, palette};
use crate::output::OutputDir;
use chauffeur::control::classical::play_out;
use chauffeur::game::GameParams;
use chauffeur::game::richardson::RichardsonEstimate;
use chauffeur::game::solver::{Accuracy, SolverSettings, ValueFunction};
use chauffeur::game::strategy::StrategySettings;
use chauffeur::guidance::Guidance;
use serde::Serialize;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// Options of `chauffeur value`.
#[derive(Debug, Clone, clap::Args)]
pub struct ValueArgs {
    /// Pursuer speed w1, m/s.
    #[arg(long, default_value_t = 2.0)]
    pub w1: f64,
    /// Evader speed w2, m/s (below w1).
    #[arg(long, default_value_t = 0.5)]
    pub w2: f64,
    /// Capture radius l, m.
    #[arg(long, default_value_t = 0.5)]
    pub l: f64,
    /// Pursuer's minimum turning radius R, m.
    #[arg(long = "R", default_value_t = 2.0)]
    pub r: f64,
    /// Accuracy preset: coarse (201²), standard (401²), fine (801²).
    #[arg(long, value_enum, default_value_t = AccuracyArg::Standard)]
    pub accuracy: AccuracyArg,
    /// Nodes a side (odd), overriding the preset.
    #[arg(long)]
    pub nodes: Option<usize>,
    /// Half-width of the grid, m (default 8 for the classical game, 5 for the traction game).
    #[arg(long)]
    pub extent: Option<f64>,
    /// A reduced state "x,y" (m; x along the pursuer's heading) at which to report T with a
    /// Richardson error estimate from three grids (N, (N+1)/2, (N+3)/4 nodes).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub at: Option<[f64; 2]>,
    /// Which game: the classical one (fixed turning radius R, constant speed), or the game under
    /// the traction limit of a scenario's robot and surface (speed, and in variant B yaw rate,
    /// as states).
    #[arg(long, value_enum, default_value_t = GameArg::Classical)]
    pub game: GameArg,
    /// Traction game: the variant.
    #[arg(long, value_enum, default_value_t = VariantArg::InstantTurn)]
    pub variant: VariantArg,
    /// Traction game: the scenario (preset name or TOML file) whose pursuer's model of the robot
    /// and surface, torque bound and game speeds set the limits; its start is the default state.
    #[arg(long, default_value = "near-optimal")]
    pub scenario: String,
    /// Traction game: the friction coefficient μ of the surface, the plant's and the controller
    /// model's (default: the scenario's).
    #[arg(long)]
    pub mu: Option<f64>,
    /// Traction game: the pursuer's speed at `--at`, m/s (default: the scenario's start speed).
    #[arg(long)]
    pub speed: Option<f64>,
    /// Traction game, variant B: the pursuer's yaw rate at `--at`, rad/s.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub yaw_rate: f64,
    /// Traction game: how the scheme is solved, `tube` (march the level set to the horizon, the
    /// reference) or `sweep` (Gauss–Seidel sweeps of the stationary scheme).
    #[arg(long, value_enum, default_value_t = SchemeArg::Tube)]
    pub scheme: SchemeArg,
    /// Output folder.
    #[arg(long, default_value = "out/value")]
    pub out: std::path::PathBuf,
}

/// How `chauffeur value --game traction` solves its scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SchemeArg {
    /// March the tube of level sets to the horizon.
    Tube,
    /// Sweep the stationary scheme until it settles.
    Sweep,
}

/// Which game `chauffeur value` solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GameArg {
    /// The classical Homicidal Chauffeur game.
    Classical,
    /// The game under the traction limit.
    Traction,
}

/// The variants on the command line.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum VariantArg {
    /// Variant A: states (x, y, v), the yaw rate chosen instantly within the friction ellipse.
    InstantTurn,
    /// Variant B: states (x, y, v, ω), the two wheel forces as controls.
    WheelForces,
}

/// Accuracy presets on the command line.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum AccuracyArg {
    /// 201² nodes.
    Coarse,
    /// 401² nodes.
    Standard,
    /// 801² nodes.
    Fine,
}

fn parse_point(s: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = s.split(',').collect();
    let bad = || format!("`{s}` is not a point \"x,y\" of two finite numbers");
    if parts.len() != 2 {
        return Err(bad());
    }
    let x: f64 = parts[0].trim().parse().map_err(|_| bad())?;
    let y: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    if x.is_finite() && y.is_finite() { Ok([x, y]) } else { Err(bad()) }
}

#[derive(Serialize)]
struct ValueSummary<'a> {
    game: GameParams,
    settings: SolverSettings,
    solve_seconds: f64,
    steps: usize,
    time_step: f64,
    final_time: f64,
    capture_guaranteed_on_grid: bool,
    isaacs_capture_guaranteed: bool,
    max_capture_time: f64,
    barrier_points: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    at: Option<&'a RichardsonEstimate>,
}

/// Jump of `T` between neighbouring nodes that marks the barrier, s.
pub const BARRIER_JUMP: f64 = 0.5;

/// A solver error in the words of the command line: the flag that set the value, not the
/// scenario key behind it (`--w2 2`, not `game.evader_speed`).
fn flag_error(e: &chauffeur::game::solver::SolverError, a: &ValueArgs) -> String {
    let flag = match e.key {
        "game.pursuer_speed" => "--w1",
        "game.evader_speed" => "--w2",
        "game.capture_radius" => "--l",
        "game.turn_radius" => "--R",
        "solver.extent" => "--extent",
        "solver.nodes" if a.nodes.is_some() => "--nodes",
        "solver.nodes" => "--accuracy",
        _ => return e.to_string(),
    };
    format!(
        "invalid value for {flag}: {} (allowed: {})",
        e.value,
        e.allowed.replace("game.pursuer_speed", "--w1").replace("game.capture_radius", "--l")
    )
}

/// `chauffeur value`.
pub fn value(a: &ValueArgs) -> Result<(), Failure> {
    let game = GameParams { pursuer_speed: a.w1, evader_speed: a.w2, capture_radius: a.l, turn_radius: a.r };
    let preset = match a.accuracy {
        AccuracyArg::Coarse => Accuracy::Coarse,
        AccuracyArg::Standard => Accuracy::Standard,
        AccuracyArg::Fine => Accuracy::Fine,
    };
    let mut settings = SolverSettings::preset(preset);
    if let Some(n) = a.nodes {
        settings.nodes = n;
    }
    settings.extent = a.extent.unwrap_or(8.0);
    chauffeur::game::solver::validate(&game, &settings).map_err(|e| Failure::Input(flag_error(&e, a)))?;
    chauffeur::game::solver::check_resolution(&game, &settings).map_err(|e| Failure::Input(flag_error(&e, a)))?;
    if let Some(z) = a.at {
        if !(z[0].abs() <= settings.extent && z[1].abs() <= settings.extent) {
            return Err(Failure::Input(format!("--at {},{} lies outside the grid ±{} m", z[0], z[1], settings.extent)));
        }
        // The error estimate solves two coarser grids: check the coarsest before the solve, not
        // after it.
        let coarsest =
            SolverSettings { nodes: chauffeur::game::richardson::coarsened_nodes(settings.nodes, 2), ..settings };
        if chauffeur::game::solver::validate(&game, &coarsest).is_err() {
            return Err(Failure::Input(format!(
                "--at needs two coarser grids for its error estimate: --nodes {} is too few (at least 41)",
                settings.nodes
            )));
        }
    }
    let t0 = Instant::now();
    let (bar, mut progress) = crate::terminal::solve_bar("solving");
    let v = Arc::new(
        ValueFunction::solve_with_progress(&game, &settings, &mut progress)
            .map_err(|e| Failure::Input(e.to_string()))?,
    );
    bar.finish_and_clear();
    let solve_seconds = t0.elapsed().as_secs_f64();
    eprintln!("solved {}² nodes in {solve_seconds:.2} s ({} steps)", settings.nodes, v.steps);
    let at = a.at.map(|z| v.richardson_at(z)).transpose().map_err(|e| Failure::Input(e.to_string()))?;
    let dir = OutputDir::new(&a.out).map_err(runtime)?;
    write_value_csv(&dir.path().join("value.csv"), &v).map_err(runtime)?;
    let barrier = v.barrier_points(BARRIER_JUMP);
    let mut w = csv::Writer::from_path(dir.path().join("barrier.csv")).map_err(|e| e.to_string()).map_err(runtime)?;
    w.write_record(["x", "y"]).map_err(|e| runtime(e.to_string()))?;
    for p in &barrier {
        w.write_record([p[0].to_string(), p[1].to_string()]).map_err(|e| runtime(e.to_string()))?;
    }
    w.flush().map_err(|e| runtime(e.to_string()))?;
    let full = v.full_grid();
    let max_t = full.iter().map(|p| p.2).filter(|t| t.is_finite()).fold(0.0, f64::max);
    let map = value_map(&v, &barrier, max_t);
    map.save(dir.path(), "value").map_err(runtime)?;
    let gamma = game.speed_ratio();
    let summary = ValueSummary {
        game,
        settings,
        solve_seconds,
        steps: v.steps,
        time_step: v.time_step,
        final_time: v.final_time,
        capture_guaranteed_on_grid: v.all_captured(),
        isaacs_capture_guaranteed: chauffeur::game::kind::capture_guaranteed(gamma, a.l / a.r),
        max_capture_time: max_t,
        barrier_points: barrier.len(),
        at: at.as_ref(),
    };
    let summary = crate::output::with_provenance(&summary).map_err(runtime)?;
    let text = serde_json::to_string_pretty(&summary).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(dir.path().join("value.json"), text + "\n").map_err(|e| runtime(e.to_string()))?;
    let saved = v.to_npz().map_err(|e| runtime(e.to_string()))?;
    std::fs::write(dir.path().join("game.npz"), saved).map_err(|e| runtime(e.to_string()))?;
    let target = dir.commit().map_err(runtime)?;
    if let (Some(r), Some(z)) = (at, a.at) {
        println!(
            "T({}, {}) = {:.4} s (grids {:.3}/{:.3}/{:.3} m: {:.4}, {:.4}, {:.4}; observed order {:.2}; {})",
            z[0],
            z[1],
            r.values[2],
            r.spacings[0],
            r.spacings[1],
            r.spacings[2],
            r.values[0],
            r.values[1],
            r.values[2],
            r.order,
            crate::terminal::extrapolation(&r),
        );
    }
    println!("value function written to {}", crate::terminal::shown(target.display()));
    Ok(())
}

fn write_value_csv(path: &Path, v: &ValueFunction) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(w, "x,y,T").map_err(|e| e.to_string())?;
    for (x, y, t) in v.full_grid() {
        writeln!(w, "{x},{y},{t}").map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())
}

/// The heat map of `T` with contours, capture circle, barrier and a few optimal paths.
pub fn value_map(v: &Arc<ValueFunction>, barrier: &[[f64; 2]], max_t: f64) -> HeatMap {
    let g = &v.grid;
    let full = v.full_grid();
    let ny = v.full_rows();
    let game = v.game;
    let mut map = HeatMap {
        title: format!(
            "Capture time T (w1 = {}, w2 = {}, l = {}, R = {}), pursuer frame",
            game.pursuer_speed, game.evader_speed, game.capture_radius, game.turn_radius
        ),
        x_label: "x: along the pursuer's heading (m)".into(),
        y_label: "y: to the pursuer's left (m)".into(),
        value_label: "T (s)".into(),
        nx: g.nx,
        ny,
        origin: (-g.extent, -g.extent),
        spacing: g.dx,
        values: full.iter().map(|p| p.2).collect(),
        vmax: max_t.max(1e-9),
        overlays: Vec::new(),
    };
    add_contours_and_capture_circle(&mut map, "iso-T every 1 s", 1.0, max_t, game.capture_radius);
    map.overlays.push(Series::new(
        "barrier (jump > 0.5 s)",
        barrier.iter().map(|p| (p[0], p[1])).collect(),
        RGBColor(0, 0, 0),
        Stroke::Points,
    ));
    let guidance = Guidance::new(v.clone(), StrategySettings::default());
    let starts = [[-1.0, 0.0], [0.0, 3.0], [-4.0, -4.0], [4.0, 5.0]];
    for (k, z0) in starts.iter().enumerate() {
        if !g.contains(*z0) {
            continue;
        }
        let p = play_out(&guidance, *z0, 1e-3, 4.0 * max_t.max(1.0));
        map.overlays.push(Series::new(
            if k == 0 { "optimal play (evader in pursuer frame)" } else { "" },
            p.reduced.iter().step_by(10).map(|z| (z[0], z[1])).collect(),
            palette::ORANGE,
            Stroke::Solid,
        ));
    }
    map
}

/// Draws iso-value contours every `every` s up to `max_t` (not across jumps of the barrier's
/// size) and the capture circle of radius `l` over a map of capture times.
pub fn add_contours_and_capture_circle(map: &mut HeatMap, label: &str, every: f64, max_t: f64, l: f64) {
    let mut contours = Vec::new();
    let mut level = every;
    while level < max_t {
        contours.extend(contour_segments(map, level, BARRIER_JUMP));
        level += every;
    }
    map.overlays.push(Series::new(label, contours, RGBColor(255, 255, 255), Stroke::Dashed));
    let circle = (0..=120).map(|k| {
        let a = k as f64 / 120.0 * std::f64::consts::TAU;
        (l * a.cos(), l * a.sin())
    });
    map.overlays.push(Series::new("capture circle", circle.collect(), palette::RED, Stroke::Solid));
}

use plotters::style::RGBColor;
