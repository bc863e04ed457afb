//! The program's commands.

use crate::error::{Failure, runtime};
use crate::figures::{Chart, Series, Stroke, palette};
use crate::output::OutputDir;
use chauffeur::robot::SlipRobot;
use chauffeur::scenario;
use chauffeur::tire::MagicFormula;
use std::path::Path;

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
    println!("# chauffeur scenario `{name}`: {}", s.description);
    println!("# Any key may be left out of a file; a key left out takes its default, which is this");
    println!("# preset's value except for these keys (default in brackets):");
    for (key, default) in differences_from_default(&s) {
        println!("#   {key} [{default}]");
    }
    print!("\n{text}");
    Ok(())
}

/// `chauffeur plot traction`: Fig. 3.
pub fn plot_traction(out: &Path) -> Result<(), Failure> {
    let dir = OutputDir::new(out).map_err(runtime)?;
    traction_figure().save(dir.path(), "fig3_traction").map_err(runtime)?;
    let target = dir.commit().map_err(runtime)?;
    println!("Fig. 3 written to {}", crate::terminal::shown(target.display()));
    Ok(())
}

/// Fig. 3: total lateral traction of the paper's robot against slip angle, μ = 0.7 and 0.3.
pub fn traction_figure() -> Chart {
    let mass = SlipRobot::default().params.mass;
    let mut chart = Chart::new(
        format!("Fig. 3: lateral traction (default Magic Formula, M = {mass} kg)"),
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
            if mu == 0.7 { "peak (μ·M·g)".to_string() } else { String::new() },
            vec![(sp.to_degrees(), mf.peak_force(d))],
            palette::GREY,
            Stroke::Points,
        ));
    }
    chart
}

/// The dotted keys where a scenario differs from the default one, with the default's value
/// (what a file that leaves the key out gets), read off the two serialized trees.
fn differences_from_default(s: &chauffeur::scenario::Scenario) -> Vec<(String, String)> {
    fn flat(prefix: &str, v: &serde_json::Value, out: &mut std::collections::BTreeMap<String, serde_json::Value>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, c) in m {
                    let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                    flat(&key, c, out);
                }
            }
            other => {
                out.insert(prefix.to_string(), other.clone());
            }
        }
    }
    let (mut a, mut d) = (Default::default(), Default::default());
    flat("", &serde_json::to_value(s).unwrap_or_default(), &mut a);
    flat("", &serde_json::to_value(chauffeur::scenario::Scenario::default()).unwrap_or_default(), &mut d);
    a.iter()
        .filter(|(k, v)| d.get(*k) != Some(*v))
        .map(|(k, _)| {
            let shown = match d.get(k) {
                None | Some(serde_json::Value::Null) => "none".to_string(),
                Some(v) => v.to_string(),
            };
            (k.clone(), shown)
        })
        .collect()
}
