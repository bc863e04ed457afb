//! `view.html`: a self-contained page that replays runs (paths drawn as time advances, markers,
//! the capture circle, the segment, play/pause, speed, a time slider, and the signals with a
//! cursor). The rows and the scenario's numbers are inlined as a JSON data block, the script and
//! styles are inline, and a Content-Security-Policy forbids any fetch and allows only the page's
//! own script and styles (`crate::html`). `chauffeur view RUN_DIR…` writes it
//! from run folders; `run` and `reproduce` write it beside their other files.

use crate::error::Failure;
use crate::error::runtime;
use chauffeur::scenario::Scenario;
use chauffeur::sim::RunSummary;
use chauffeur::trajectory::TrajectoryRow;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// The most rows a run gives the page (more are thinned evenly; a 10-s run keeps all 10 000).
const PAGE_ROWS: usize = 20_000;

/// One run on the page.
pub struct ViewRun<'a> {
    /// The legend's name.
    pub name: String,
    /// Its scenario (capture radius, torque bound, traction peak).
    pub scenario: &'a Scenario,
    /// How it ended.
    pub summary: &'a RunSummary,
    /// Its rows.
    pub rows: &'a [TrajectoryRow],
}

const COLORS: [&str; 5] = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd"];

/// Rounded to a micro-unit (µm, µs, µN): the page's numbers, a third the size of full ones.
fn num(x: f64) -> Value {
    if x.is_finite() { json!((x * 1e6).round() / 1e6) } else { Value::Null }
}

fn column(rows: &[&TrajectoryRow], f: impl Fn(&TrajectoryRow) -> Option<f64>) -> Value {
    let v: Vec<Value> = rows.iter().map(|r| f(r).map(num).unwrap_or(Value::Null)).collect();
    if v.iter().all(Value::is_null) { Value::Null } else { Value::Array(v) }
}

fn run_data(k: usize, r: &ViewRun) -> Value {
    let stride = r.rows.len().div_ceil(PAGE_ROWS).max(1);
    let mut rows: Vec<&TrajectoryRow> = r.rows.iter().step_by(stride).collect();
    if let Some(last) = r.rows.last()
        && rows.last().is_none_or(|l| l.t != last.t)
    {
        rows.push(last);
    }
    let s = r.scenario;
    let slipping = r.rows.iter().any(|row| row.f3.is_some());
    let peak = slipping.then(|| chauffeur::robot::SlipRobot::new(s.robot, s.surface).lateral_peak());
    let outcome = match r.summary.capture_time {
        Some(t) => format!("captured at {t:.3} s"),
        None => format!("not captured ({})", r.summary.outcome.failure().unwrap_or("time limit")),
    };
    let segment: Vec<u8> = rows
        .iter()
        .map(|row| match row.segment {
            None => 0,
            Some(chauffeur::sim::Segment::Straight) => 1,
            Some(chauffeur::sim::Segment::Curve) => 2,
        })
        .collect();
    json!({
        "name": r.name,
        "color": COLORS[k % COLORS.len()],
        "outcome": outcome,
        "capture_radius": s.game.capture_radius,
        "torque_limit": slipping.then_some(s.pursuer.torque_limit),
        "traction_peak": peak,
        "t": column(&rows, |x| Some(x.t)),
        "px": column(&rows, |x| Some(x.px)),
        "py": column(&rows, |x| Some(x.py)),
        "phi": column(&rows, |x| Some(x.phi)),
        "ex": column(&rows, |x| Some(x.ex)),
        "ey": column(&rows, |x| Some(x.ey)),
        "segment": segment,
        "F3": column(&rows, |x| x.f3),
        "F3_hat": column(&rows, |x| x.f3_hat),
        "v": column(&rows, |x| x.v.or(Some((x.vx * x.vx + x.vy * x.vy).sqrt()))),
        "phidot": column(&rows, |x| Some(x.phidot)),
        "tau1": column(&rows, |x| x.tau1),
        "tau2": column(&rows, |x| x.tau2),
    })
}

/// The page's script and styles, inserted as they are and allowed by their hashes.
const SCRIPT: &str = include_str!("view.js");
const STYLE: &str = include_str!("view.css");

/// The page for runs, as HTML text. Every string of the user's (names, outcomes) reaches the
/// page escaped: the title and heading by the template's autoescaping, the rest inside a JSON
/// data block that no string can close, which the script reads as text (never as markup).
pub fn page(title: &str, runs: &[ViewRun]) -> Result<String, String> {
    let data = json!({ "runs": runs.iter().enumerate().map(|(k, r)| run_data(k, r)).collect::<Vec<_>>() });
    let data = crate::html::script_json(&data).map_err(|e| e.to_string())?;
    let mut env = crate::html::environment();
    env.add_template("view", include_str!("view.html.j2")).map_err(|e| e.to_string())?;
    let tpl = env.get_template("view").map_err(|e| e.to_string())?;
    let safe = minijinja::Value::from_safe_string;
    tpl.render(minijinja::context! {
        title => title,
        data => safe(data),
        script => safe(SCRIPT.into()),
        style => safe(STYLE.into()),
        script_hash => safe(crate::html::csp_hash(SCRIPT)),
        style_hash => safe(crate::html::csp_hash(STYLE)),
    })
    .map_err(|e| e.to_string())
}

/// Writes `view.html` for runs into `path` (in a staging folder already, or atomically here).
pub fn write(path: &Path, title: &str, runs: &[ViewRun]) -> Result<(), String> {
    let html = page(title, runs)?;
    std::fs::write(path, html).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Reads a run folder: its scenario and summary (summary.json) and rows (trajectory.csv).
fn read_run(dir: &Path) -> Result<(Scenario, RunSummary, Vec<TrajectoryRow>), String> {
    let what = |e: &dyn std::fmt::Display| format!("{}: {e}", dir.display());
    let text = crate::input::read_text(&dir.join("summary.json"), crate::input::MAX_TEXT_FILE)?;
    let j: Value = serde_json::from_str(&text).map_err(|e| what(&e))?;
    let scenario = chauffeur::scenario::from_tree(j["scenario"].clone()).map_err(|e| what(&e))?;
    let summary: RunSummary = serde_json::from_value(j.clone()).map_err(|e| what(&e))?;
    let mut r = csv::Reader::from_path(dir.join("trajectory.csv")).map_err(|e| what(&e))?;
    let header: Vec<String> = r.headers().map_err(|e| what(&e))?.iter().map(String::from).collect();
    let col = |name: &str| header.iter().position(|h| h == name);
    let mut rows = Vec::new();
    for (line, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| what(&e))?;
        let get = |name: &str| col(name).and_then(|i| rec.get(i)).and_then(|s| s.parse::<f64>().ok());
        let need =
            |name: &str| get(name).ok_or_else(|| what(&format!("trajectory.csv line {}: no `{name}`", line + 2)));
        rows.push(TrajectoryRow {
            t: need("t")?,
            px: need("px")?,
            py: need("py")?,
            phi: need("phi")?,
            vx: get("vx").unwrap_or(0.0),
            vy: get("vy").unwrap_or(0.0),
            phidot: get("phidot").unwrap_or(0.0),
            tau1: get("tau1"),
            tau2: get("tau2"),
            f3: get("F3"),
            f3_hat: get("F3_hat"),
            v: get("v"),
            ex: need("ex")?,
            ey: need("ey")?,
            segment: match col("segment").and_then(|i| rec.get(i)) {
                Some("straight") => Some(chauffeur::sim::Segment::Straight),
                Some("curve") => Some(chauffeur::sim::Segment::Curve),
                _ => None,
            },
            ..Default::default()
        });
    }
    Ok((scenario, summary, rows))
}

/// Options of `chauffeur view`.
#[derive(Debug, Clone, clap::Args)]
pub struct ViewArgs {
    /// Run folders (written by `chauffeur run`), overlaid on one page.
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// The page (default: view.html in the first run folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `chauffeur view`.
pub fn view(a: &ViewArgs) -> Result<(), Failure> {
    let read: Vec<_> = a.runs.iter().map(|d| read_run(d)).collect::<Result<_, _>>().map_err(Failure::Input)?;
    let runs: Vec<ViewRun> =
        read.iter().map(|(s, sum, rows)| ViewRun { name: s.name.clone(), scenario: s, summary: sum, rows }).collect();
    let out = a.out.clone().unwrap_or_else(|| a.runs[0].join("view.html"));
    let title = runs.iter().map(|r| r.name.as_str()).collect::<Vec<_>>().join(", ");
    let html = page(&title, &runs).map_err(runtime)?;
    let dir = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let tmp = tempfile::NamedTempFile::new_in(dir).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(tmp.path(), html).map_err(|e| runtime(e.to_string()))?;
    tmp.persist(&out).map_err(|e| runtime(e.to_string()))?;
    println!("replay page written to {}", crate::terminal::shown(out.display()));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hostile_name_reaches_the_page_as_text_only() {
        let hostile = "<img src=x onerror=alert(1)></script><!--<script>";
        let mut s = chauffeur::scenario::preset("classical").unwrap();
        s.name = hostile.into();
        let summary = RunSummary {
            outcome: chauffeur::sim::Ending::TimeLimit,
            captured: false,
            capture_time: None,
            final_distance: 1.0,
            min_distance: 1.0,
            end_time: 0.0,
        };
        let rows = vec![TrajectoryRow::default(); 3];
        let run = ViewRun { name: s.name.clone(), scenario: &s, summary: &summary, rows: &rows };
        let html = page(hostile, &[run]).unwrap();
        // The one markup of the page's own: two script elements (its data and its code).
        assert_eq!(html.matches("<script").count(), 2, "{html}");
        assert!(!html.contains("<img") && !html.contains("<!--<"), "{html}");
        assert!(html.contains("&lt;img src=x onerror=alert(1)&gt;"));
        assert!(html.contains(&crate::html::csp_hash(SCRIPT)) && !html.contains("unsafe-inline"));
        // The data block still carries the name, for the script to show as text.
        let start = html.find("id=\"data\">").unwrap() + "id=\"data\">".len();
        let end = start + html[start..].find("</script>").unwrap();
        let data: Value = serde_json::from_str(&html[start..end]).unwrap();
        assert_eq!(data["runs"][0]["name"], hostile);
    }
}
