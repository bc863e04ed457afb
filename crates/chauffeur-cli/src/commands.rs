//! The program's commands.

use crate::Failure;
use crate::figures::{Chart, Series, Stroke, palette};
use crate::input::load_scenario;
use crate::output::{OutputDir, write_summary, write_trajectory};
use chauffeur::robot::SlipRobot;
use chauffeur::run::run_scenario;
use chauffeur::scenario::{self, Scenario};
use chauffeur::sim::Sample;
use chauffeur::tire::MagicFormula;
use std::path::Path;

fn runtime(e: String) -> Failure {
    Failure::Runtime(e)
}

/// `chauffeur run`.
pub fn run(spec: &str, out: &Path) -> Result<(), Failure> {
    let scenario = load_scenario(spec).map_err(Failure::Input)?;
    let mut samples: Vec<Sample> = Vec::new();
    let summary = run_scenario(&scenario, &mut samples).map_err(|e| Failure::Input(e.to_string()))?;
    let dir = OutputDir::new(out).map_err(runtime)?;
    write_trajectory(&dir.path().join("trajectory.csv"), &samples).map_err(runtime)?;
    write_summary::<()>(&dir.path().join("summary.json"), &summary, &scenario, None).map_err(runtime)?;
    paths_figure(&scenario, &samples)
        .save(dir.path(), "paths")
        .map_err(runtime)?;
    let target = dir.commit().map_err(runtime)?;
    match summary.capture_time {
        Some(t) => println!(
            "{}: captured at {t:.4} s; outputs in {}",
            scenario.name,
            target.display()
        ),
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

/// The paths of both players in the plane.
pub fn paths_figure(scenario: &Scenario, samples: &[Sample]) -> Chart {
    let mut c = Chart::new(format!("Paths: {}", scenario.name), "x (m)", "y (m)").with(Series::new(
        "pursuer (Pc)",
        samples.iter().map(|s| (s.px, s.py)).collect(),
        palette::BLUE,
        Stroke::Dashed,
    ));
    if scenario.evader.speed > 0.0 {
        c = c.with(Series::new(
            "evader",
            samples.iter().map(|s| (s.ex, s.ey)).collect(),
            palette::RED,
            Stroke::Solid,
        ));
    }
    c.equal_aspect = true;
    c
}

/// `chauffeur scenario`.
pub fn print_scenario(name: Option<&str>, list: bool) -> Result<(), Failure> {
    let names = || scenario::PRESETS.iter().map(|p| p.0).collect::<Vec<_>>().join(", ");
    if list || name.is_none() {
        for (n, d) in scenario::PRESETS {
            println!("{n:<20} {d}");
        }
        return Ok(());
    }
    let name = name.unwrap_or_default();
    let s = scenario::preset(name)
        .ok_or_else(|| Failure::Input(format!("unknown preset `{name}` (presets: {})", names())))?;
    let text = toml::to_string(&s).map_err(|e| runtime(e.to_string()))?;
    print!(
        "# chauffeur scenario `{name}`: {}\n# Every key is optional; omitted keys take these defaults.\n\n{text}",
        s.description
    );
    Ok(())
}

/// `chauffeur plot traction`: Fig. 3.
pub fn plot_traction(out: &Path) -> Result<(), Failure> {
    let dir = OutputDir::new(out).map_err(runtime)?;
    traction_figure().save(dir.path(), "fig3_traction").map_err(runtime)?;
    let target = dir.commit().map_err(runtime)?;
    println!("Fig. 3 written to {}", target.display());
    Ok(())
}

/// Fig. 3: total lateral traction of the paper's robot against slip angle, μ = 0.7 and 0.3.
pub fn traction_figure() -> Chart {
    let mut chart = Chart::new(
        "Fig. 3: lateral traction (default Magic Formula, M = 17 kg)",
        "slip angle sa (deg)",
        "lateral traction |F3| (N)",
    );
    for (mu, color) in [(0.7, palette::BLUE), (0.3, palette::RED)] {
        let mut robot = SlipRobot::default();
        robot.surface.mu = mu;
        let d = robot.lateral_peak();
        let mf = MagicFormula::LATERAL;
        let pts = (0..=400)
            .map(|i| {
                let sa = i as f64 / 400.0 * 60f64.to_radians();
                (sa.to_degrees(), mf.force(sa, d))
            })
            .collect();
        chart = chart.with(Series::new(format!("μ = {mu}"), pts, color, Stroke::Solid));
        let sp = mf.peak_slip();
        chart = chart.with(Series::new(
            if mu == 0.7 {
                "peak (μ·M·g)".to_string()
            } else {
                String::new()
            },
            vec![(sp.to_degrees(), mf.peak_force(d))],
            palette::GREY,
            Stroke::Points,
        ));
    }
    chart
}
