//! `chauffeur value --game traction`: the game under the traction limit (variant A or B) for a
//! scenario's robot and surface: `T*` at a state with its three-grid error estimate, slices
//! `T*(x, y, v)` at three speeds (CSV and heat maps), the optimal play from the state and its
//! speed profile (CSV and a chart), value.json.

use crate::error::Failure;
use crate::error::runtime;
use crate::figures::{Chart, HeatMap, Series, Stroke, palette};
use crate::output::OutputDir;
use crate::value_cmd::{AccuracyArg, ValueArgs, VariantArg, add_contours_and_capture_circle};
use chauffeur::game::richardson::RichardsonEstimate;
use chauffeur::game::traction::{
    TractionAccuracy, TractionLimits, TractionPlayPoint, TractionSettings, TractionValue, Variant,
};
use serde::Serialize;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

#[derive(Serialize)]
struct TractionSummary {
    variant: Variant,
    scenario: String,
    mu: f64,
    limits: TractionLimits,
    top_speed_turn_radius: f64,
    settings: TractionSettings,
    solve_seconds: f64,
    steps: usize,
    time_step: f64,
    final_time: f64,
    capture_guaranteed_on_grid: bool,
    state: State,
    value: RichardsonEstimate,
    play_capture_time: Option<f64>,
    play_least_speed: f64,
}

#[derive(Serialize)]
struct State {
    x: f64,
    y: f64,
    speed: f64,
    yaw_rate: f64,
}

/// `chauffeur value --game traction`.
pub fn value(a: &ValueArgs) -> Result<(), Failure> {
    let variant = match a.variant {
        VariantArg::InstantTurn => Variant::InstantTurn,
        VariantArg::WheelForces => Variant::WheelForces,
    };
    let mut scenario = crate::input::load_scenario(&a.scenario).map_err(Failure::Input)?;
    if let Some(mu) = a.mu {
        scenario = scenario.with_surface_mu(mu);
        scenario.validate().map_err(|e| Failure::Input(format!("--mu {mu}: {e}")))?;
    }
    let limits = scenario.traction_limits(variant);
    let preset = match a.accuracy {
        AccuracyArg::Coarse => TractionAccuracy::Coarse,
        AccuracyArg::Standard => TractionAccuracy::Standard,
        AccuracyArg::Fine => TractionAccuracy::Fine,
    };
    let mut settings = TractionSettings::preset(variant, preset);
    if let Some(n) = a.nodes {
        settings.nodes = n;
    }
    if let Some(e) = a.extent {
        settings.extent = e;
    }
    settings.scheme = match a.scheme {
        crate::value_cmd::SchemeArg::Tube => chauffeur::game::traction::Scheme::Tube,
        crate::value_cmd::SchemeArg::Sweep => chauffeur::game::traction::Scheme::Sweep,
    };
    chauffeur::game::traction::validate(variant, &limits, &settings).map_err(|e| Failure::Input(e.to_string()))?;
    let z = a.at.unwrap_or_else(|| chauffeur::plan::reduced_start(&scenario));
    if !(z[0].abs() <= settings.extent && z[1].abs() <= settings.extent) {
        return Err(Failure::Input(format!("--at {},{} lies outside the grid ±{} m", z[0], z[1], settings.extent)));
    }
    let speed = a.speed.unwrap_or(scenario.start.speed.clamp(limits.min_speed, limits.top_speed));
    if !(limits.min_speed..=limits.top_speed).contains(&speed) {
        return Err(Failure::Input(format!(
            "--speed {speed}: allowed a speed in [{}, {}] m/s (the game's least and top speeds)",
            limits.min_speed, limits.top_speed
        )));
    }
    let yaw_rate = a.yaw_rate;
    if !yaw_rate.is_finite() || yaw_rate.abs() > limits.max_yaw_rate {
        return Err(Failure::Input(format!("--yaw-rate {yaw_rate}: allowed |ω| ≤ {} rad/s", limits.max_yaw_rate)));
    }
    let t0 = Instant::now();
    let (bar, mut progress) = crate::terminal::solve_bar("solving");
    let v = TractionValue::solve_with_progress(variant, &limits, &settings, &mut progress)
        .map_err(|e| Failure::Input(e.to_string()))?;
    bar.finish_and_clear();
    let solve_seconds = t0.elapsed().as_secs_f64();
    eprintln!("solved {} nodes in {solve_seconds:.1} s ({} steps)", v.grid.len(), v.steps);
    let mut est = v.richardson_at(z, speed, yaw_rate).map_err(|e| Failure::Input(e.to_string()))?;
    if variant == Variant::WheelForces {
        // Variant B's value is at least variant A's (the same game with the yaw rate free): A's
        // coarse estimate, a few seconds, bounds B's extrapolation from below.
        let a_limits = scenario.traction_limits(Variant::InstantTurn);
        let a_settings = TractionSettings {
            extent: settings.extent,
            ..TractionSettings::preset(Variant::InstantTurn, TractionAccuracy::Coarse)
        };
        let a_speed = speed.clamp(a_limits.min_speed, a_limits.top_speed);
        let a = TractionValue::solve(Variant::InstantTurn, &a_limits, &a_settings)
            .and_then(|a| a.richardson_at(z, a_speed, 0.0))
            .map_err(|e| Failure::Input(e.to_string()))?;
        if let Some((t, err)) = a.extrapolation() {
            est = est.bounded(t - err, f64::INFINITY);
        }
    }
    let t_start = est.values[2];
    let horizon = if t_start.is_finite() { 3.0 * t_start } else { settings.t_max };
    let play = v.play_out(z, speed, yaw_rate, horizon);
    let captured = play.last().filter(|p| p.x.hypot(p.y) <= limits.capture_radius).map(|p| p.t);
    let dir = OutputDir::new(&a.out).map_err(runtime)?;
    let speeds = [limits.min_speed, 0.5 * (limits.min_speed + limits.top_speed), limits.top_speed];
    write_slices(&dir.path().join("slices.csv"), &v, &speeds).map_err(runtime)?;
    for s in speeds {
        slice_map(&v, s, &play).save(dir.path(), &format!("slice_v{s:.2}")).map_err(runtime)?;
    }
    write_play(&dir.path().join("play.csv"), &play).map_err(runtime)?;
    // The solved game, for `run --game` and `sweep --game` of the traction-optimal pursuer.
    let npz = v.to_npz().map_err(|e| runtime(e.to_string()))?;
    std::fs::write(dir.path().join("game.npz"), npz).map_err(|e| runtime(e.to_string()))?;
    speed_chart(&v, &play).save(dir.path(), "speed_profile").map_err(runtime)?;
    let summary = TractionSummary {
        variant,
        scenario: a.scenario.clone(),
        mu: scenario.controller_model().surface.mu,
        limits,
        top_speed_turn_radius: limits.top_speed_turn_radius(),
        settings,
        solve_seconds,
        steps: v.steps,
        time_step: v.time_step,
        final_time: v.final_time,
        capture_guaranteed_on_grid: v.capture_time.iter().all(|t| t.is_finite()),
        state: State { x: z[0], y: z[1], speed, yaw_rate },
        value: est,
        play_capture_time: captured,
        play_least_speed: play.iter().map(|p| p.speed).fold(f64::INFINITY, f64::min),
    };
    let summary = crate::output::with_provenance(&summary).map_err(runtime)?;
    let text = serde_json::to_string_pretty(&summary).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(dir.path().join("value.json"), text + "\n").map_err(|e| runtime(e.to_string()))?;
    let target = dir.commit().map_err(runtime)?;
    if t_start.is_finite() {
        println!(
            "T*({:.3}, {:.3}, v = {speed}) = {:.4} s ({}; grids {:.3}/{:.3}/{:.3} m: {:.4}, {:.4}, {:.4}; observed order {:.2}; {})",
            z[0],
            z[1],
            t_start,
            variant.as_str(),
            est.spacings[0],
            est.spacings[1],
            est.spacings[2],
            est.values[0],
            est.values[1],
            est.values[2],
            est.order,
            crate::terminal::extrapolation(&est),
        );
    } else {
        println!(
            "T*({:.3}, {:.3}, v = {speed}) = ∞: capture is not guaranteed from this state within {} s (the evader escapes; see slices.csv for the region)",
            z[0], z[1], settings.t_max
        );
    }
    println!("traction game written to {}", crate::terminal::shown(target.display()));
    Ok(())
}

fn write_slices(path: &Path, v: &TractionValue, speeds: &[f64]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(w, "speed,x,y,T").map_err(|e| e.to_string())?;
    for &s in speeds {
        for (x, y, t) in v.slice(s) {
            writeln!(w, "{s},{x},{y},{t}").map_err(|e| e.to_string())?;
        }
    }
    w.flush().map_err(|e| e.to_string())
}

fn write_play(path: &Path, play: &[TractionPlayPoint]) -> Result<(), String> {
    let mut w = csv::Writer::from_path(path).map_err(|e| e.to_string())?;
    for p in play {
        w.serialize(p).map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())
}

fn slice_map(v: &TractionValue, speed: f64, play: &[TractionPlayPoint]) -> HeatMap {
    let p = &v.grid.plane;
    let rows = v.slice(speed);
    let finite_max = rows.iter().map(|r| r.2).filter(|t| t.is_finite()).fold(0.0, f64::max);
    let mut map = HeatMap {
        title: format!("T* at pursuer speed {speed:.2} m/s ({}), pursuer frame", v.variant.as_str()),
        x_label: "x: along the pursuer's heading (m)".into(),
        y_label: "y: to the pursuer's left (m)".into(),
        value_label: "T* (s)".into(),
        nx: p.nx,
        ny: 2 * p.ny - 1,
        origin: (-p.extent, -p.extent),
        spacing: p.dx,
        values: rows.iter().map(|r| r.2).collect(),
        vmax: finite_max.max(1e-9),
        overlays: Vec::new(),
    };
    add_contours_and_capture_circle(&mut map, "iso-T* every 0.5 s", 0.5, finite_max, v.limits.capture_radius);
    map.overlays.push(Series::new(
        "optimal play from the state (evader, pursuer frame)",
        play.iter().map(|q| (q.x, q.y)).collect(),
        palette::ORANGE,
        Stroke::Solid,
    ));
    map
}

fn speed_chart(v: &TractionValue, play: &[TractionPlayPoint]) -> Chart {
    let top = v.limits.top_speed;
    let end = play.last().map_or(0.0, |p| p.t);
    Chart::new(
        format!("Optimal play under the traction limit ({}): speed and yaw rate", v.variant.as_str()),
        "time (s)",
        "speed (m/s), yaw rate (rad/s)",
    )
    .with(Series::new("speed v (m/s)", play.iter().map(|p| (p.t, p.speed)).collect(), palette::BLUE, Stroke::Solid))
    .with(Series::new(
        "yaw rate ω (rad/s)",
        play.iter().map(|p| (p.t, p.yaw_rate)).collect(),
        palette::GREEN,
        Stroke::Solid,
    ))
    .with(Series::new(
        "classical game's constant speed",
        vec![(0.0, top), (end, top)],
        palette::GREY,
        Stroke::Dashed,
    ))
}
