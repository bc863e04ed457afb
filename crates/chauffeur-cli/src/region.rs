//! `chauffeur region`: the capture time of a pursuer from a grid of evader starts in its frame,
//! on a surface, drawn over the classical game's iso-time contours.

use crate::error::Failure;
use crate::error::runtime;
use crate::figures::{HeatMap, Series, Stroke, contour_segments, palette};
use crate::input::load_scenario;
use crate::output::OutputDir;
use crate::value_cmd::BARRIER_JUMP;
use chauffeur::plan::solve_game;
use chauffeur::study::capture_region;
use indicatif::ProgressBar;
use plotters::style::RGBColor;
use std::io::Write;

/// Options of `chauffeur region`.
#[derive(Debug, Clone, clap::Args)]
pub struct RegionArgs {
    /// The pursuer: a preset (`classical`, `feedback`, `near-optimal`) or a scenario file.
    #[arg(long, default_value = "near-optimal")]
    pub pursuer: String,
    /// Friction coefficient μ of the surface, the plant's and the controller model's (default:
    /// the scenario's).
    #[arg(long)]
    pub mu: Option<f64>,
    /// Half-width of the grid of evader starts, m.
    #[arg(long, default_value_t = 6.0)]
    pub extent: f64,
    /// Starts a side (odd keeps the axes on the grid).
    #[arg(long, default_value_t = 25)]
    pub nodes: usize,
    /// Output folder.
    #[arg(long, default_value = "out/region")]
    pub out: std::path::PathBuf,
    /// A saved classical game (`chauffeur value` writes game.npz) instead of solving it; it must
    /// match the scenario's game and solver keys.
    #[arg(long)]
    pub game: Option<std::path::PathBuf>,
}

/// `chauffeur region`.
pub fn region(a: &RegionArgs) -> Result<(), Failure> {
    let mut base = load_scenario(&a.pursuer).map_err(Failure::Input)?;
    if let Some(mu) = a.mu {
        base = base.with_surface_mu(mu);
    }
    // The arguments are checked before the game is solved (the library checks them again).
    if !(a.extent.is_finite() && a.extent > 0.0 && a.extent <= base.solver.extent) {
        return Err(Failure::Input(format!(
            "--extent {} must lie in (0, {}] (the game grid's solver.extent)",
            a.extent, base.solver.extent
        )));
    }
    if !(3..=201).contains(&a.nodes) {
        return Err(Failure::Input(format!("--nodes {} must lie in [3, 201]", a.nodes)));
    }
    base.validate().map_err(|e| Failure::Input(e.to_string()))?;
    let value = match &a.game {
        Some(path) => {
            let v = crate::input::load_game(path).map_err(Failure::Input)?;
            chauffeur::plan::check_game(&base, &v).map_err(|e| Failure::Input(format!("--game: {e}")))?;
            v
        }
        None => solve_game(&base).map_err(|e| Failure::Input(e.to_string()))?,
    };
    let n = a.nodes;
    let h = 2.0 * a.extent / (n - 1) as f64;
    let bar = ProgressBar::new((n * n) as u64);
    let region = capture_region(&base, Some(value.clone()), a.extent, n, &|| bar.inc(1))
        .map_err(|e| Failure::Input(e.to_string()))?;
    bar.finish_and_clear();
    let (starts, times): (Vec<[f64; 2]>, Vec<Option<f64>>) = region.into_iter().unzip();
    let dir = OutputDir::new(&a.out).map_err(runtime)?;
    {
        let f = std::fs::File::create(dir.path().join("region.csv")).map_err(|e| runtime(e.to_string()))?;
        let mut w = std::io::BufWriter::new(f);
        let io = |e: std::io::Error| runtime(e.to_string());
        writeln!(w, "x,y,captured,capture_time,classical_value").map_err(io)?;
        for (z, t) in starts.iter().zip(&times) {
            let tt = t.map(|t| t.to_string()).unwrap_or_default();
            writeln!(w, "{},{},{},{tt},{}", z[0], z[1], t.is_some(), value.value(*z)).map_err(io)?;
        }
        w.flush().map_err(io)?;
    }
    let tmax = times.iter().flatten().cloned().fold(0.0, f64::max);
    let mut map = HeatMap {
        title: format!("Capture time: {} pursuer on μ = {} (grey: not captured)", base.name, base.surface.mu),
        x_label: "evader start x, along the pursuer's heading (m)".into(),
        y_label: "evader start y, to the pursuer's left (m)".into(),
        value_label: "capture time (s)".into(),
        nx: n,
        ny: n,
        origin: (-a.extent, -a.extent),
        spacing: h,
        values: times.iter().map(|t| t.unwrap_or(f64::NAN)).collect(),
        vmax: tmax.max(1e-9),
        overlays: Vec::new(),
    };
    // The classical game's iso-T contours, every second, on its own grid clipped to the map.
    let g = &value.grid;
    let full = value.full_grid();
    let classical = HeatMap {
        nx: g.nx,
        ny: value.full_rows(),
        origin: (-g.extent, -g.extent),
        spacing: g.dx,
        values: full.iter().map(|p| p.2).collect(),
        ..map.clone()
    };
    let mut contours = Vec::new();
    let mut level = 1.0;
    while level < tmax.max(1.0) + 1.0 {
        contours.extend(contour_segments(&classical, level, BARRIER_JUMP));
        level += 1.0;
    }
    let inside: Vec<(f64, f64)> = contours
        .chunks(2)
        .filter(|c| c.iter().all(|p| p.0.abs() <= a.extent && p.1.abs() <= a.extent))
        .flat_map(|c| c.to_vec())
        .collect();
    map.overlays.push(Series::new("classical game: iso-T every 1 s", inside, RGBColor(255, 255, 255), Stroke::Dashed));
    let l = base.game.capture_radius;
    let circle = (0..=120).map(|k| {
        let t = k as f64 / 120.0 * std::f64::consts::TAU;
        (l * t.cos(), l * t.sin())
    });
    map.overlays.push(Series::new("capture circle", circle.collect(), palette::RED, Stroke::Solid));
    map.save(dir.path(), "region").map_err(runtime)?;
    let target = dir.commit().map_err(runtime)?;
    let captured = times.iter().filter(|t| t.is_some()).count();
    println!(
        "{captured} of {} starts captured; region written to {}",
        starts.len(),
        crate::terminal::shown(target.display())
    );
    Ok(())
}
