//! `chauffeur reproduce`: the library's reproduction ([`chauffeur::paper`]) written out as
//! Table I, Figures 1 and 3–10, the sensitivity and Stage 3 tables and the report. Every number
//! in a caption, table or sentence comes from the reproduction's data; the report's prose is a
//! template (`report.html.j2`) filled from it.

use crate::commands::traction_figure;
use crate::error::Failure;
use crate::error::runtime;
use crate::output::OutputDir;
use crate::run_figures::paths_figure_name;
use crate::run_figures::{paths_figure, stage3_figures};
use crate::runs::write_run;
use base64::Engine;
use chauffeur::control::feedback::BIAS_TIME_CONSTANT;
use chauffeur::control::near_optimal::{ALPHA_FRACTION, F3_BOUND_FACTOR};
use chauffeur::game::solver::ValueFunction;
use chauffeur::paper::{MODEL_MISMATCH, PAPER_LAMBDA_ALPHA, Reproduction, SURFACES, Stage, Variant, stage_scenarios};
use chauffeur::recording::{RecordedRun, curve_window};
use chauffeur::robot::SlipRobot;
use chauffeur::scenario::PursuerKind;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The paper's game value at its start, s (Table I, first row).
const PAPER_GAME_VALUE: f64 = 8.7;

/// One sensitivity entry: capture time or failure.
fn cell(t: Option<f64>) -> String {
    t.map(|t| format!("{t:.2}")).unwrap_or_else(|| "not captured".into())
}

fn capture(t: Option<f64>) -> String {
    t.map(|t| format!("at {t:.3} s")).unwrap_or_else(|| "never (not captured)".into())
}

fn png_data_uri(path: &Path) -> Result<String, Failure> {
    let bytes = std::fs::read(path).map_err(|e| runtime(format!("{}: {e}", path.display())))?;
    Ok(format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes)))
}

/// The report's styles, inserted as they are and allowed by their hash.
const REPORT_STYLE: &str = include_str!("report.css");

/// The report page from its context: autoescaped (every string of a scenario's, and the
/// command line, is text), its styles allowed by their hash and no script at all.
fn render_report(ctx: minijinja::Value) -> Result<String, minijinja::Error> {
    let mut env = crate::html::environment();
    env.add_template("report", include_str!("report.html.j2"))?;
    let ctx = minijinja::context! {
        style => minijinja::Value::from_safe_string(REPORT_STYLE.into()),
        style_hash => minijinja::Value::from_safe_string(crate::html::csp_hash(REPORT_STYLE)),
        ..ctx
    };
    env.get_template("report")?.render(ctx)
}

/// A Markdown table as HTML.
fn md_to_html(md: &str) -> String {
    let mut h = String::from("<table>\n");
    for (i, line) in md.lines().filter(|l| l.starts_with('|') && !l.starts_with("|---")).enumerate() {
        let tag = if i == 0 { "th" } else { "td" };
        h.push_str("<tr>");
        for c in line.trim_matches('|').split('|') {
            let _ = write!(h, "<{tag}>{}</{tag}>", crate::html::escape(c.trim()));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
    h
}

/// The tables of the reproduction, as Markdown (and Table I as CSV).
struct Tables {
    table1_md: String,
    table1_csv: String,
    sensitivity: String,
    limits: String,
    steps: String,
    beyond: String,
    optimum: String,
    worst_case: String,
    headline: String,
    robustness: String,
}

/// A time's excess over a reference as a signed percentage with `decimals` digits, where both are
/// known (empty otherwise).
fn excess(t: Option<f64>, over: f64, decimals: usize) -> String {
    t.filter(|_| over.is_finite()).map(|t| format!("{:+.decimals$} %", (t - over) / over * 100.0)).unwrap_or_default()
}

fn tables(r: &Reproduction) -> Tables {
    let nodes = r.value.grid.nx;
    let mut csv =
        String::from("problem,preset,paper_capture_time_s,our_capture_time_s,difference_s,game_value_at_start_s\n");
    let mut md = String::from(
        "| Problem type | Paper capture time (s) | Our capture time (s) | Difference (s) |\n|---|---|---|---|\n",
    );
    for row in &r.table {
        let ours = row.ours.map(|t| format!("{t:.3}")).unwrap_or_default();
        let diff = row.ours.map(|t| format!("{:+.3}", t - row.paper)).unwrap_or_default();
        let value = r.stage(row.stage).details.game_value_at_start;
        let val = if row.stage == Stage::Classical {
            value.map(|t| format!("{t:.3}")).unwrap_or_default()
        } else {
            String::new()
        };
        let _ = writeln!(csv, "{},{},{},{ours},{diff},{val}", row.problem, row.stage.preset(), row.paper);
        let shown = if ours.is_empty() { "not captured".into() } else { ours.clone() };
        let _ = writeln!(md, "| {} | {} | {shown} | {diff} |", row.problem, row.paper);
    }
    let b = &r.beyond;
    let bt = b.run.summary.capture_time;
    let _ = writeln!(
        md,
        "| Traction-aware P-E (beyond the paper; matched game R = {:.2} m, T_R(start) = {:.3} s) | — | {} | — |",
        b.turn_radius,
        b.game_value,
        bt.map(|t| format!("{t:.3}")).unwrap_or_else(|| "not captured".into())
    );
    let _ = writeln!(
        csv,
        "Traction-aware P-E (beyond the paper),{},,{},,{:.3}",
        chauffeur::paper::BEYOND,
        bt.map(|t| format!("{t:.3}")).unwrap_or_default(),
        b.game_value
    );
    let v = r.game_value.values[2];
    let _ = writeln!(
        md,
        "| Game value T(start), classical game ({nodes}² grid) | {PAPER_GAME_VALUE} | {v:.3} | {:+.3} |",
        v - PAPER_GAME_VALUE
    );
    let _ =
        writeln!(csv, "Game value T(start),classical,{PAPER_GAME_VALUE},{v:.3},{:+.3},{v:.3}", v - PAPER_GAME_VALUE);
    let pct = |m: f64| format!("{:+.0} %", (m - 1.0) * 100.0).replace('-', "−");
    let mut sens = String::from("| pursuer |");
    for mu in SURFACES {
        let _ = write!(sens, " μ = {mu} |");
    }
    for m in MODEL_MISMATCH {
        let _ = write!(sens, " model μ {} |", pct(m));
    }
    sens.push_str("\n|---|");
    sens.push_str(&"---|".repeat(SURFACES.len() + MODEL_MISMATCH.len()));
    sens.push('\n');
    for stage in Stage::ALL {
        let _ = write!(sens, "| {} |", stage.preset());
        for mu in SURFACES {
            let _ =
                write!(sens, " {} |", cell(r.sensitivity(stage, Variant::Surface(mu)).and_then(|x| x.capture_time)));
        }
        for m in MODEL_MISMATCH {
            let c = match r.sensitivity(stage, Variant::ModelMu(m)) {
                Some(x) => cell(x.capture_time),
                None => "—".into(),
            };
            let _ = write!(sens, " {c} |");
        }
        sens.push('\n');
    }
    let beyond_cell = |variant: Variant| {
        cell(r.beyond.sensitivity.iter().find(|x| x.variant == variant).and_then(|x| x.capture_time))
    };
    let _ = write!(sens, "| {} |", chauffeur::paper::BEYOND);
    for mu in SURFACES {
        let _ = write!(sens, " {} |", beyond_cell(Variant::Surface(mu)));
    }
    for m in MODEL_MISMATCH {
        let _ = write!(sens, " {} |", beyond_cell(Variant::ModelMu(m)));
    }
    sens.push('\n');
    let mut beyond = String::from(
        "| surface / belief | matched R (m) | T_R(start) (s) | traction-aware capture (s) | above T_R | near-optimal capture (s) | peak ratio max F3 / (μ·M·g) | least speed (m/s) | at that speed or more: instant turn, T_A (s) | yaw rate built up, T_B (s) | T_B above T_A | capture above T_B |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for x in &r.beyond.sensitivity {
        let (label, stage3) = match x.variant {
            Variant::Surface(mu) => {
                (format!("μ = {mu}"), r.sensitivity(Stage::NearOptimal, x.variant).and_then(|y| y.capture_time))
            }
            Variant::ModelMu(m) => (
                format!("μ = {}, model μ {}", r.base_mu, pct(m)),
                r.sensitivity(Stage::NearOptimal, x.variant).and_then(|y| y.capture_time),
            ),
        };
        let excess = |t: Option<f64>, over: f64| excess(t, over, 1);
        let est = |e: &chauffeur::game::richardson::RichardsonEstimate| {
            if e.values[2].is_finite() {
                match e.extrapolation() {
                    Some((_, err)) => format!("{:.3} ± {err:.3}", e.values[2]),
                    None => format!("{:.3} (no error estimate: {})", e.values[2], e.verdict.describe()),
                }
            } else {
                "not captured".into()
            }
        };
        let top = x.top_speed.as_ref();
        let tb = top.map(|g| g.wheel_forces.values[2]);
        let _ = writeln!(
            beyond,
            "| {label} | {:.2} | {:.3} | {} | {} | {} | {:.2} | {:.3} | {} | {} | {} | {} |",
            x.turn_radius,
            x.game_value,
            x.capture_time.map(|t| format!("{t:.3}")).unwrap_or_else(|| "not captured".into()),
            excess(x.capture_time, x.game_value),
            cell(stage3),
            x.peak_traction_ratio,
            x.least_speed,
            top.map(|g| est(&g.instant_turn)).unwrap_or_default(),
            top.map(|g| est(&g.wheel_forces)).unwrap_or_default(),
            top.map(|g| excess(tb, g.instant_turn.values[2])).unwrap_or_default(),
            tb.map(|t| excess(x.capture_time, t)).unwrap_or_default(),
        );
    }
    let mut limits = String::from(
        "| μ | near-optimal capture (s) | feedback capture (s) | peak ratio max F3 / (μ·M·g), near-optimal | time at the torque bound, near-optimal (s) |\n|---|---|---|---|---|\n",
    );
    for mu in SURFACES {
        let no = r.sensitivity(Stage::NearOptimal, Variant::Surface(mu));
        let fb = r.sensitivity(Stage::Feedback, Variant::Surface(mu));
        let _ = writeln!(
            limits,
            "| {mu} | {} | {} | {:.2} | {:.2} |",
            cell(no.and_then(|x| x.capture_time)),
            cell(fb.and_then(|x| x.capture_time)),
            no.map_or(0.0, |x| x.peak_traction_ratio),
            no.map_or(0.0, |x| x.saturation_time),
        );
    }
    let mut steps = String::from(
        "| stage | capture, default steps (s) | capture, both steps halved (s) | difference (ms) |\n|---|---|---|---|\n",
    );
    for c in &r.step_check {
        let d = c.default_steps.zip(c.halved_steps).map(|(a, b)| format!("{:+.2}", (b - a) * 1e3)).unwrap_or_default();
        let fine = |t: Option<f64>| t.map(|t| format!("{t:.4}")).unwrap_or_else(|| "not captured".into());
        let _ =
            writeln!(steps, "| {} | {} | {} | {d} |", c.stage.preset(), fine(c.default_steps), fine(c.halved_steps));
    }
    let mut optimum = String::from(
        "| μ | T*_A(start) (s) | error estimate (s) | least speed of the optimal play (m/s) | T*_B(start) (s) | error estimate (s) | T_R(start) (s) | Stage 2 (s) | Stage 3 (s) | traction-aware (s) | traction-aware above T*_A | traction-optimal (s) | traction-optimal above T*_A | above T*_B | above T*_B extrapolated |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for o in &r.optimum {
        let variant = Variant::Surface(o.mu);
        let ta = r.beyond.sensitivity.iter().find(|x| x.variant == variant);
        let t = o.value.values[2];
        let tb = o.wheel_forces.values[2];
        let over = |c: Option<f64>, v: f64| excess(c, v, 0);
        let above = over(ta.and_then(|x| x.capture_time), t);
        let above_b = over(o.pursuer_capture, tb);
        let above_b_extrapolated =
            o.wheel_forces.extrapolation().map_or_else(|| "—".into(), |(x, _)| over(o.pursuer_capture, x));
        let _ = writeln!(
            optimum,
            "| {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {above} | {} | {} | {above_b} | {above_b_extrapolated} |",
            o.mu,
            cell(Some(t).filter(|t| t.is_finite())),
            plus_minus(&o.value),
            o.least_speed,
            cell(Some(tb).filter(|t| t.is_finite())),
            plus_minus(&o.wheel_forces),
            ta.map(|x| format!("{:.3}", x.game_value)).unwrap_or_default(),
            cell(r.sensitivity(Stage::Feedback, variant).and_then(|x| x.capture_time)),
            cell(r.sensitivity(Stage::NearOptimal, variant).and_then(|x| x.capture_time)),
            cell(ta.and_then(|x| x.capture_time)),
            cell(o.pursuer_capture),
            over(o.pursuer_capture, t),
        );
    }
    // Each pursuer against the evader's best response, beside the games' values on the surface.
    let mut worst_case = String::from(
        "| pursuer | own game's evader (s) | flee (s) | worst case found (s) | above its own evader | by | runs |\n|---|---|---|---|---|---|---|\n",
    );
    for w in &r.worst_case {
        let above = w.own.map(|o| excess(w.worst, o, 1)).unwrap_or_default();
        let worst = match w.worst {
            Some(t) => format!("{t:.3}"),
            None => "escapes".into(),
        };
        let _ = writeln!(
            worst_case,
            "| {} | {} | {} | {worst} | {above} | {} | {} |",
            w.preset,
            cell(w.own),
            cell(w.flee),
            w.by,
            w.evaluations
        );
    }
    let headline = headline(r);
    let robustness = robustness_table(r);
    Tables {
        table1_md: md,
        table1_csv: csv,
        sensitivity: sens,
        limits,
        steps,
        beyond,
        optimum,
        worst_case,
        headline,
        robustness,
    }
}

/// The robustness table: a row per slip pursuer, a column per disturbance, its capture time
/// against its own evader.
fn robustness_table(r: &Reproduction) -> String {
    let labels: Vec<&str> = chauffeur::paper::robustness_disturbances().iter().map(|d| d.0).collect();
    let mut out = format!(
        "| pursuer | {} | {}: the worst evader in {} runs |\n|---|{}\n",
        labels.join(" | "),
        labels.last().copied().unwrap_or_default(),
        chauffeur::paper::ROBUSTNESS_BUDGET,
        "---|".repeat(labels.len() + 1)
    );
    for row in &r.robustness {
        let cells: Vec<String> = row.capture.iter().map(|t| capture_cell(*t)).collect();
        let _ = writeln!(out, "| {} | {} | {} |", row.preset, cells.join(" | "), capture_cell(row.worst_with_all));
    }
    out
}

fn capture_cell(t: Option<f64>) -> String {
    t.map(|t| format!("{t:.3}")).unwrap_or_else(|| "not captured".into())
}

/// What the robustness table says in words: which pursuer does not capture under which
/// disturbance, and why the wheel encoders' noise matters most to the linearizing laws, with
/// the numbers of this robot and surface.
fn robustness_sentence(r: &Reproduction, s: &chauffeur::scenario::Scenario) -> String {
    let labels: Vec<&str> = chauffeur::paper::robustness_disturbances().iter().map(|d| d.0).collect();
    let failed: Vec<String> = r
        .robustness
        .iter()
        .flat_map(|row| {
            let own = row
                .capture
                .iter()
                .zip(&labels)
                .filter(|(t, _)| t.is_none())
                .map(|(_, l)| format!("{} with {l}", row.preset));
            let all = labels.last().copied().unwrap_or_default();
            let adversary = (row.worst_with_all.is_none() && row.capture.last().is_some_and(Option::is_some))
                .then(|| format!("{} with {all} against the adversary", row.preset));
            own.chain(adversary).collect::<Vec<_>>()
        })
        .collect();
    let mut out = if failed.is_empty() {
        "Every slip pursuer captures under every disturbance.".to_string()
    } else {
        format!("Not captured within the time limit: {}.", failed.join("; "))
    };
    // The encoders' noise as the linearizing law sees it: a slip-ratio error r·σ/v, and the
    // model's longitudinal force at the slip it computes, on the curve's slope B·C·D at zero.
    let v = s.game.pursuer_speed;
    let sr = s.robot.wheel_radius * chauffeur::paper::ENCODER_NOISE / v;
    let lon = s.surface.longitudinal;
    let d = s.surface.mu * s.robot.drive_load_fraction * s.robot.mass * s.robot.gravity / 2.0;
    let _ = write!(
        out,
        " The linearizing law (Stage 2, and Stage 3 on its straights) evaluates the model's wheel forces at the measured slip ratios: at {v} m/s a wheel-spin error of {:.2} rad/s is a slip-ratio error of {sr:.3}, which on the longitudinal curve's slope at zero (B·C·D = {:.0} N per unit slip on μ = {}) is {:.1} N of force against a wheel's peak of {d:.1} N, re-drawn every millisecond.",
        chauffeur::paper::ENCODER_NOISE,
        lon.b * lon.c * d,
        s.surface.mu,
        lon.b * lon.c * d * sr,
    );
    // The odometry's lateral-speed noise as a slip-angle error σ/v on the lateral curve.
    let lat = s.surface.lateral;
    let sa = chauffeur::paper::ODOMETRY_NOISE.1 / v;
    let _ = write!(
        out,
        " Likewise the lateral force at the measured slip angle: a lateral-speed error of {} m/s is a slip-angle error of {sa:.3} rad, on the lateral curve's slope B·C·D = {:.0} N/rad, {:.1} N against the axle's peak of {:.1} N.",
        chauffeur::paper::ODOMETRY_NOISE.1,
        lat.b * lat.c * 2.0 * d,
        lat.b * lat.c * 2.0 * d * sa,
        2.0 * d,
    );
    out
}

/// The project's headline in one table (`headline.md`, which the README shows): every pursuer
/// from the paper's start on the base surface, the paper's time where it has one, ours against
/// the pursuer's own game's evader and against the worst evader the adversary found, and the
/// optimum under the traction limit (variant B) on the same surface.
fn headline(r: &Reproduction) -> String {
    let mut out = format!(
        "| pursuer, from the paper's start on μ = {} | the paper (s) | ours: its own game's evader (s) | ours: the worst evader in {} runs (s) |\n|---|---|---|---|\n",
        r.base_mu,
        chauffeur::paper::WORST_CASE_BUDGET
    );
    for w in &r.worst_case {
        let paper = r.table.iter().find(|t| t.stage.preset() == w.preset).map(|t| format!("{}", t.paper));
        let name = match Stage::ALL.iter().find(|s| s.preset() == w.preset) {
            Some(s) => format!("Stage {}: `{}`", s.index() + 1, w.preset),
            None => format!("`{}` (beyond the paper)", w.preset),
        };
        let worst = w.worst.map(|t| format!("{t:.3}")).unwrap_or_else(|| "escapes".into());
        let _ = writeln!(
            out,
            "| {name} | {} | {} | {worst} |",
            paper.unwrap_or_else(|| "—".into()),
            w.own.map(|t| format!("{t:.3}")).unwrap_or_else(|| "not captured".into())
        );
    }
    if let Some(o) = r.optimum.iter().find(|o| o.mu == r.base_mu) {
        let b = &o.wheel_forces;
        let _ = writeln!(
            out,
            "| the optimum under the traction limit, T*_B (both players optimal; three-grid error {} s) | — | {} | |",
            plus_minus(b),
            if b.values[2].is_finite() { format!("{:.3}", b.values[2]) } else { "not captured".into() }
        );
    }
    out
}

/// The figures at the top level, with their captions: stem, title.
fn top_figures(r: &Reproduction) -> Result<Vec<(&'static str, crate::figures::Chart)>, Failure> {
    let (classical, feedback, near) =
        (r.stage(Stage::Classical), r.stage(Stage::Feedback), r.stage(Stage::NearOptimal));
    let mut out = Vec::new();
    for run in [classical, feedback] {
        let (stem, title) = paths_figure_name(&run.scenario);
        let reference = (run.scenario.pursuer.kind != PursuerKind::Classical).then_some(classical.samples.as_slice());
        out.push((stem, paths_figure(&title, &run.scenario, &run.samples, reference)));
    }
    out.insert(1, ("fig3_traction", traction_figure()));
    out.extend(stage3_figures(near, feedback, classical));
    let beyond = &r.beyond.run;
    let (_, title) = paths_figure_name(&beyond.scenario);
    out.push(("beyond_paths", paths_figure(&title, &beyond.scenario, &beyond.samples, Some(&near.samples))));
    out.push(("beyond_lateral_traction", crate::run_figures::climb_figure(beyond, near)));
    Ok(out)
}

/// A figure's caption, from the chart itself: its title, what each curve is (with its line
/// style) and the axes with their units.
fn caption(chart: &crate::figures::Chart) -> String {
    use crate::figures::Stroke;
    let curves: Vec<String> = chart
        .series
        .iter()
        .filter(|s| !s.label.is_empty())
        .map(|s| {
            let style = match s.stroke {
                Stroke::Solid => "solid",
                Stroke::Dashed => "dashed",
                Stroke::Points => "points",
            };
            format!("{} ({style})", s.label)
        })
        .collect();
    format!(
        "{}. Shown: {}. Horizontal: {}; vertical: {}.",
        chart.title,
        if curves.is_empty() { "the field".to_string() } else { curves.join("; ") },
        chart.x_label,
        chart.y_label
    )
}

/// `sensitivity.csv`: one row per sensitivity run (the table's data, for pandas and plotting):
/// the stage, what is varied (`surface` μ or the controller's `model_mu` factor) and its value,
/// the capture time (s, empty if not captured), the peak traction ratio and the saturation time.
fn write_sensitivity_csv(path: &Path, r: &chauffeur::paper::Reproduction) -> Result<(), String> {
    let mut w = csv::Writer::from_path(path).map_err(|e| e.to_string())?;
    w.write_record(["preset", "varied", "value", "capture_time", "peak_traction_ratio", "saturation_time"])
        .map_err(|e| e.to_string())?;
    for s in &r.sensitivity {
        let (varied, value) = match s.variant {
            chauffeur::paper::Variant::Surface(mu) => ("surface_mu", mu),
            chauffeur::paper::Variant::ModelMu(f) => ("model_mu_factor", f),
        };
        w.write_record([
            s.preset.to_string(),
            varied.to_string(),
            format!("{value}"),
            s.capture_time.map(|t| format!("{t}")).unwrap_or_default(),
            format!("{}", s.peak_traction_ratio),
            format!("{}", s.saturation_time),
        ])
        .map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())
}

/// `chauffeur reproduce`.
pub fn reproduce(out: &Path, game: Option<&Path>, quiet: bool) -> Result<(), Failure> {
    let t0 = Instant::now();
    let say = |line: String| {
        if !quiet {
            println!("{line}");
        }
    };
    let scenarios = stage_scenarios();
    // The output folder first: a folder that would be refused is refused before the work.
    let dir = OutputDir::new(out).map_err(runtime)?;
    let value: Arc<ValueFunction> = match game {
        Some(path) => {
            let v = crate::input::load_game(path).map_err(Failure::Input)?;
            chauffeur::plan::check_game(&scenarios[0], &v).map_err(|e| Failure::Input(format!("--game: {e}")))?;
            say(format!(
                "[1/3] classical game read from {} ({}² nodes)",
                crate::terminal::shown(path.display()),
                v.grid.nx
            ));
            v
        }
        None => {
            let (bar, mut progress) = crate::terminal::solve_bar("[1/3] classical game");
            if quiet {
                bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
            }
            let v = chauffeur::plan::solve_game_with_progress(&scenarios[0], &mut progress)
                .map_err(|e| Failure::Input(e.to_string()))?;
            bar.finish_and_clear();
            say(format!("[1/3] classical game solved on {}² nodes in {:.2} s", v.grid.nx, t0.elapsed().as_secs_f64()));
            v
        }
    };
    let bar = crate::terminal::pace_bar(quiet);
    let pace = |p: &chauffeur::paper::Pace| crate::terminal::show_pace(&bar, p);
    let r = chauffeur::paper::reproduce_with_pace(value, &pace).map_err(|e| runtime(e.to_string()))?;
    bar.finish_and_clear();
    for (k, run) in r.stages.iter().enumerate() {
        say(format!(
            "[2/3] stage {} ({}): captured {}",
            k + 1,
            crate::terminal::shown(&run.scenario.name),
            capture(run.summary.capture_time)
        ));
    }
    say(format!(
        "[2/3] {} sensitivity runs, {} step-halving runs and 2 comparison runs; the traction-aware pursuer on {} surfaces and beliefs; the optimum under the traction limit on {} surfaces; {} pursuers against the adversary; {} slip pursuers under {} disturbances",
        r.sensitivity.len(),
        r.step_check.len(),
        r.beyond.sensitivity.len(),
        r.optimum.len(),
        r.worst_case.len(),
        r.robustness.len(),
        chauffeur::paper::robustness_disturbances().len()
    ));
    let t = tables(&r);
    let p = dir.path();
    for stage in Stage::ALL {
        let d = p.join(format!("stage{}_{}", stage.index() + 1, stage.preset().replace('-', "_")));
        std::fs::create_dir_all(&d).map_err(|e| runtime(e.to_string()))?;
        write_run(&d, r.stage(stage), &r.counterparts(stage))?;
    }
    let figures = top_figures(&r)?;
    for (stem, chart) in &figures {
        chart.save(p, stem).map_err(runtime)?;
    }
    std::fs::write(p.join("table1.csv"), &t.table1_csv).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(p.join("table1.md"), &t.table1_md).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(p.join("sensitivity.md"), &t.sensitivity).map_err(|e| runtime(e.to_string()))?;
    write_sensitivity_csv(&p.join("sensitivity.csv"), &r).map_err(runtime)?;
    // The replay of the three stages, overlaid (view.html; the report links it).
    let shown: Vec<crate::view::ViewRun> = r
        .stages
        .iter()
        .map(|run| crate::view::ViewRun {
            name: run.scenario.name.clone(),
            scenario: &run.scenario,
            summary: &run.summary,
            rows: &run.samples,
        })
        .collect();
    crate::view::write(&p.join("view.html"), "the three stages of Table I", &shown).map_err(runtime)?;
    std::fs::write(p.join("stage3_limits.md"), &t.limits).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(p.join("step_check.md"), &t.steps).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(p.join("beyond_traction_aware.md"), &t.beyond).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(p.join("optimum_traction_limit.md"), &t.optimum).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(p.join("worst_case.md"), &t.worst_case).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(p.join("headline.md"), &t.headline).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(p.join("robustness.md"), &t.robustness).map_err(|e| runtime(e.to_string()))?;
    // The tables as data, the record `pursuit.reproduce()` returns.
    let data = serde_json::to_string_pretty(&r.data()).map_err(|e| runtime(e.to_string()))?;
    std::fs::write(p.join("reproduction.json"), data).map_err(|e| runtime(e.to_string()))?;
    let bd = p.join("beyond_traction_aware");
    std::fs::create_dir_all(&bd).map_err(|e| runtime(e.to_string()))?;
    write_run(&bd, &r.beyond.run, &chauffeur::run::Counterparts::default())?;
    let html = report(&r, &t, &figures, p)?;
    std::fs::write(p.join("report.html"), html).map_err(|e| runtime(e.to_string()))?;
    let target = dir.commit().map_err(runtime)?;
    say(format!("[3/3] outputs in {} ({:.1} s)", crate::terminal::shown(target.display()), t0.elapsed().as_secs_f64()));
    say(format!("\nTable I (capture times)\n\n{}\nSensitivity (capture time, s)\n\n{}", t.table1_md, t.sensitivity));
    say(format!("Every pursuer against its own evader and the worst one found\n\n{}", t.headline));
    // The headline beyond the paper: the optimum under the traction limit on the base surface.
    let mut rows = t.optimum.lines();
    let (head, rule) = (rows.next().unwrap_or(""), rows.next().unwrap_or(""));
    let base = format!("| {} |", r.base_mu);
    if let Some(row) = rows.find(|l| l.starts_with(&base)) {
        say(format!("The optimum under the traction limit (μ = {}):\n\n{head}\n{rule}\n{row}\n", r.base_mu));
    }
    say(format!("Open {} first.", crate::terminal::shown(target.join("report.html").display())));
    Ok(())
}

#[derive(Serialize)]
struct FigureRef {
    stem: &'static str,
    uri: String,
    caption: String,
}

#[derive(Serialize)]
struct ScenarioText {
    name: String,
    toml: String,
}

/// Numbers with a fixed number of decimals, as text for the report.
fn f(x: f64, decimals: usize) -> String {
    format!("{x:.decimals$}")
}

/// The report: the template filled from the reproduction's data.
fn report(
    r: &Reproduction,
    t: &Tables,
    figures: &[(&'static str, crate::figures::Chart)],
    dir: &Path,
) -> Result<String, Failure> {
    let (classical, feedback, near) =
        (r.stage(Stage::Classical), r.stage(Stage::Feedback), r.stage(Stage::NearOptimal));
    let s = &near.scenario;
    let model = SlipRobot::new(s.robot, s.surface);
    let peak = model.lateral_peak();
    let g = &s.pursuer.near_optimal;
    let f3r = g.f3_bound_for(&model);
    let (v_ref, turn_radius) = (s.game.pursuer_speed, s.game.turn_radius);
    let max_f3 = |run: &RecordedRun, window: Option<(f64, f64)>| {
        run.samples
            .iter()
            .filter(|x| window.is_none_or(|w| x.t >= w.0 && x.t <= w.1))
            .filter_map(|x| x.f3)
            .fold(0.0, |m: f64, v| m.max(v.abs()))
    };
    // Stage 1.
    let est = &r.game_value;
    let t1 = classical.summary.capture_time;
    let rel = t1.map(|t| format!("{:+.2} %", (t - est.values[2]) / est.values[2] * 100.0)).unwrap_or_default();
    let n = r.value.grid.nx;
    let coarsened = |k| chauffeur::game::richardson::coarsened_nodes(n, k);
    let grids = format!("{}, {} and {n}", coarsened(2), coarsened(1));
    // Stage 2.
    let t2 = feedback.summary.capture_time;
    let from_rest = match (r.feedback_from_rest, t2) {
        (Some(a), Some(b)) => format!("at {a:.2} s ({:+.2} s)", a - b),
        (a, _) => capture(a),
    };
    // Stage 3.
    let f3_curve = max_f3(near, curve_window(&near.samples));
    let radius = s.robot.mass * v_ref * v_ref / f3_curve.max(1e-9);
    // Stage 3 across surfaces.
    let reached: Vec<String> = SURFACES
        .iter()
        .filter(|&&mu| {
            r.sensitivity(Stage::NearOptimal, Variant::Surface(mu)).is_some_and(|x| x.peak_traction_ratio >= 0.95)
        })
        .map(|mu| format!("{mu}"))
        .collect();
    let short: Vec<String> = SURFACES
        .iter()
        .filter_map(|&mu| {
            let x = r.sensitivity(Stage::NearOptimal, Variant::Surface(mu))?;
            (x.peak_traction_ratio < 0.95).then(|| {
                format!(
                    "on μ = {mu} it stays at {:.0} % of it with a torque at its bound for {:.2} s",
                    x.peak_traction_ratio * 100.0,
                    x.saturation_time
                )
            })
        })
        .collect();
    let mut limits_sentence = format!(
        "The extremum seeking brings |F3| to at least 95 % of the traction peak on μ = {}",
        if reached.is_empty() { "none of the surfaces".into() } else { reached.join(", ") }
    );
    if !short.is_empty() {
        let _ = write!(limits_sentence, "; {}: there the bound, not traction, limits the turn", short.join("; "));
    }
    limits_sentence.push('.');
    let low = SURFACES[0];
    let mut low_model = model;
    low_model.surface.mu = low;
    let nominal = s.robot.mass * v_ref * v_ref / turn_radius;
    if nominal >= low_model.lateral_peak() {
        let gain = match (
            r.sensitivity(Stage::NearOptimal, Variant::Surface(low)).and_then(|x| x.capture_time),
            r.sensitivity(Stage::Feedback, Variant::Surface(low)).and_then(|x| x.capture_time),
        ) {
            (Some(a), Some(b)) => format!(
                "the extremum seeking captures {:.0} ms {} than Stage 2",
                (a - b).abs() * 1e3,
                if a < b { "sooner" } else { "later" }
            ),
            _ => "one of the two does not capture".into(),
        };
        let _ = write!(
            limits_sentence,
            " On μ = {low} the game's {turn_radius} m turning radius is already friction-limited (M·v²/R = {nominal:.1} N against μ·M·g = {:.1} N): the feedback pursuer drives the tyre to the peak as well, and {gain}.",
            low_model.lateral_peak()
        );
    }
    let diff_force = 2.0 * s.pursuer.torque_limit / s.robot.wheel_radius;
    let step_max = r
        .step_check
        .iter()
        .filter_map(|c| c.default_steps.zip(c.halved_steps).map(|(a, b)| (b - a).abs() * 1e3))
        .fold(0.0, f64::max);
    let mismatch_words = MODEL_MISMATCH
        .iter()
        .map(|m| format!("{:.0} % {}", (m - 1.0).abs() * 100.0, if *m < 1.0 { "lower" } else { "higher" }))
        .collect::<Vec<_>>()
        .join(" or ");
    let io = &feedback.scenario.pursuer.gains;
    let lat = s.surface.lateral;
    let lon = s.surface.longitudinal;
    let ms = |x: f64| format!("{}", x * 1e3);
    let numerics = &s.numerics;
    let mut figure_refs = Vec::new();
    for (stem, chart) in figures {
        figure_refs.push(FigureRef {
            stem,
            uri: png_data_uri(&dir.join(format!("{stem}.png")))?,
            caption: caption(chart),
        });
    }
    let scenarios = r
        .stages
        .iter()
        .map(|run| {
            toml::to_string(&run.scenario)
                .map(|toml| ScenarioText { name: run.scenario.name.clone(), toml })
                .map_err(|e| runtime(e.to_string()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let made = crate::output::provenance();
    let made_by = format!(
        "Made by {} {}{} on {}: {}",
        made.program,
        made.version,
        made.commit.map(|c| format!(" (commit {c})")).unwrap_or_default(),
        made.date,
        made.command.join(" ")
    );
    let ctx = minijinja::context! {
        made_by => made_by,
        table1 => minijinja::Value::from_safe_string(md_to_html(&t.table1_md)),
        steps => minijinja::Value::from_safe_string(md_to_html(&t.steps)),
        sensitivity => minijinja::Value::from_safe_string(md_to_html(&t.sensitivity)),
        limits => minijinja::Value::from_safe_string(md_to_html(&t.limits)),
        beyond => minijinja::Value::from_safe_string(md_to_html(&t.beyond)),
        optimum => minijinja::Value::from_safe_string(md_to_html(&t.optimum)),
        worst_case => minijinja::Value::from_safe_string(md_to_html(&t.worst_case)),
        robustness => minijinja::Value::from_safe_string(md_to_html(&t.robustness)),
        robustness_sentence => robustness_sentence(r, s),
        robustness_budget => chauffeur::paper::ROBUSTNESS_BUDGET,
        encoder_noise => f(chauffeur::paper::ENCODER_NOISE, 2),
        gyro_noise => f(chauffeur::paper::GYRO_NOISE, 4),
        heading_noise => f(chauffeur::paper::HEADING_NOISE, 4),
        odometry_position_noise => f(chauffeur::paper::ODOMETRY_NOISE.0, 3),
        odometry_speed_noise => f(chauffeur::paper::ODOMETRY_NOISE.1, 2),
        evader_tracking_noise => f(chauffeur::paper::EVADER_TRACKING_NOISE, 2),
        worst_case_budget => chauffeur::paper::WORST_CASE_BUDGET,
        optimum_start => r.optimum.iter().find(|o| o.mu == r.base_mu).map(|o| f(o.value.values[2], 2)).unwrap_or_else(|| "—".into()),
        optimum_b_start => r.optimum.iter().find(|o| o.mu == r.base_mu).map(|o| match o.wheel_forces.extrapolation() { Some((_, e)) => format!("{} ± {}", f(o.wheel_forces.values[2], 2), f(e, 2)), None => format!("{} (no error estimate: {})", f(o.wheel_forces.values[2], 2), o.wheel_forces.verdict.describe()) }).unwrap_or_else(|| "—".into()),
        beyond_nodes => chauffeur::paper::BEYOND_SENSITIVITY_NODES,
        beyond_capture => r.beyond.run.summary.capture_time.map(|t| f(t, 3)).unwrap_or_else(|| "—".into()),
        beyond_radius => f(r.beyond.turn_radius, 2),
        beyond_value => f(r.beyond.game_value, 3),
        beyond_handover => f(r.beyond.run.scenario.pursuer.near_optimal.handover * 100.0, 0),
        beyond_heading_pole => r.beyond.run.scenario.pursuer.gains.heading_pole,
        s3_heading_pole => s.pursuer.gains.heading_pole,
        nodes => n,
        extent => r.value.grid.extent,
        mu => s.surface.mu,
        peak => f(peak, 1),
        f3r => f(f3r, 1),
        epsilon => s.robot.slip_speed_epsilon,
        load_percent => f(s.robot.drive_load_fraction * 100.0, 0),
        control_ms => ms(numerics.control_period),
        control_half_ms => ms(numerics.control_period / 2.0),
        plant_ms => ms(numerics.plant_step),
        plant_half_ms => ms(numerics.plant_step / 2.0),
        integrator => format!("{:?}", numerics.integrator).to_uppercase(),
        step_max_ms => f(step_max, 2),
        mismatch_count => MODEL_MISMATCH.len(),
        mismatch_words => mismatch_words,
        torque_limit => s.pursuer.torque_limit,
        wheel_radius => s.robot.wheel_radius,
        diff_force => f(diff_force, 0),
        f3_torque => f(diff_force * s.robot.half_track / s.robot.axle_offset, 0),
        limits_sentence => limits_sentence,
        mf => minijinja::context! {
            lat_b => lat.b, lat_c => lat.c, lat_e => lat.e,
            lon_b => lon.b, lon_c => lon.c, lon_e => lon.e,
            peak_deg => f(lat.peak_slip().to_degrees(), 0),
            asymptote => f(lat.force(std::f64::consts::FRAC_PI_2, 1.0), 2),
        },
        io => minijinja::context! {
            speed_pole => io.speed_pole, yaw_rate_pole => io.yaw_rate_pole, heading_pole => io.heading_pole,
            gain_floor => io.gain_floor, bias_ms => ms(BIAS_TIME_CONSTANT),
        },
        no => minijinja::context! {
            f3_factor => F3_BOUND_FACTOR,
            alpha_fraction => ALPHA_FRACTION,
            alpha => f(g.alpha_for(&model), 2),
            esc_gain => f(g.esc_gain_for(&model, v_ref, turn_radius), 3),
            delta_a => g.delta_a,
            speed_gain => g.speed_gain,
            observer_gain => g.observer_gain,
            observer_ms => ms(g.observer_filter),
            force_ms => ms(g.force_time_constant),
            handover_percent => f(g.handover * 100.0, 0),
        },
        s1 => minijinja::context! {
            description => classical.scenario.description,
            value => f(est.values[2], 3),
            extrapolated => est.extrapolation().map_or_else(|| "—".into(), |(x, _)| f(x, 3)),
            error => est.extrapolation().map_or_else(|| est.verdict.describe().into(), |(_, e)| f(e, 3)),
            order => f(est.order, 2),
            grids => grids,
            capture => t1.map(|t| f(t, 3)).unwrap_or_else(|| "—".into()),
            relative => rel,
            paper => Stage::Classical.paper_time(),
        },
        s2 => minijinja::context! {
            description => feedback.scenario.description,
            capture => t2.map(|t| f(t, 2)).unwrap_or_else(|| "—".into()),
            paper => Stage::Feedback.paper_time(),
            speed => feedback.scenario.start.speed,
            f3_max => f(max_f3(feedback, None), 1),
            peak => f(SlipRobot::new(feedback.scenario.robot, feedback.scenario.surface).lateral_peak(), 1),
            from_rest => from_rest,
        },
        s3 => minijinja::context! {
            description => s.description,
            capture => near.summary.capture_time.map(|t| f(t, 2)).unwrap_or_else(|| "—".into()),
            paper => Stage::NearOptimal.paper_time(),
            ratio => f(f3_curve / peak * 100.0, 0),
            peak => f(peak, 1),
            radius => f(radius, 2),
            speed => v_ref,
            turn_radius => turn_radius,
            lambda => g.lambda,
            paper_lambda => PAPER_LAMBDA_ALPHA.0,
            paper_alpha => PAPER_LAMBDA_ALPHA.1,
            paper_gains => capture(r.near_optimal_paper_gains),
        },
        figures => figure_refs,
        scenarios => scenarios,
    };
    render_report(ctx).map_err(|e| runtime(format!("report template: {e}")))
}

/// An estimate's error as a table cell: `±E`, or why there is none.
fn plus_minus(e: &chauffeur::game::richardson::RichardsonEstimate) -> String {
    match e.extrapolation() {
        Some((_, err)) => format!("±{err:.3}"),
        None => format!("no estimate ({})", e.verdict.describe()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What a page made from hostile strings must not hold: markup or handlers of theirs.
    const HOSTILE: &str = "<img src=x onerror=alert(1)><!--<script>alert(2)</script>";

    #[test]
    fn the_report_shows_a_scenarios_strings_as_text() {
        let ctx = minijinja::context! {
            made_by => HOSTILE,
            s1 => minijinja::context! { description => HOSTILE },
            s2 => minijinja::context! { description => HOSTILE },
            s3 => minijinja::context! { description => HOSTILE },
            mf => minijinja::context! {},
            io => minijinja::context! {},
            no => minijinja::context! {},
            scenarios => vec![ScenarioText { name: HOSTILE.into(), toml: format!("name = \"{HOSTILE}\"") }],
        };
        let html = render_report(ctx).unwrap();
        assert!(!html.contains("<img") && !html.contains("<!--<script") && !html.contains("<script"), "{html}");
        assert!(html.contains("&lt;img src=x onerror=alert(1)&gt;"));
        // No script may run at all, and the styles are allowed by their hash only.
        assert!(html.contains(&format!("style-src {}", crate::html::csp_hash(REPORT_STYLE))));
        assert!(!html.contains("unsafe-inline") && !html.contains("script-src"));
    }
}
