//! The program end to end: outputs, and refusal of bad input.

use std::path::Path;
use std::process::{Command, Output};

fn chauffeur(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_chauffeur")).args(args).output().expect("the program runs")
}

/// A CSV file's header is the one the guide's output reference gives it
/// (docs/guide/src/reference/outputs.md: each header as a `text` block of its own). For
/// `results.csv` the varied keys' columns come first and only the fixed tail is compared.
fn assert_documented(csv: &std::path::Path) {
    let page = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/guide/src/reference/outputs.md"),
    )
    .unwrap();
    let text = std::fs::read_to_string(csv).unwrap();
    let header = text.lines().next().unwrap_or_default();
    let shown = if csv.file_name().is_some_and(|n| n == "results.csv") {
        let fixed = ",captured,capture_time,final_distance,peak_traction_ratio,saturation_time,failure";
        assert!(header.ends_with(fixed), "{}: {header}", csv.display());
        &fixed[1..]
    } else {
        header
    };
    assert!(
        page.contains(&format!("```text\n{shown}\n```")),
        "{}'s header `{shown}` is not in the guide's output reference",
        csv.display()
    );
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const HEADER: &str =
    "t,px,py,phi,vx,vy,phidot,omega1,omega2,tau1,tau2,F1,F2,F3,F3_hat,sr1,sr2,sa,v,eta_dot,ex,ey,segment";

#[test]
fn open_loop_turn_writes_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("turn");
    let o = chauffeur(&["run", "open-loop-turn", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(text.lines().next().unwrap(), HEADER);
    let mut r = csv::Reader::from_path(out.join("trajectory.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    // 6 s at 1 ms: one row per control sample.
    assert_eq!(rows.len(), 6000);
    assert!(rows.iter().all(|x| x.len() == 23 && x[14].is_empty() && x[22].is_empty()));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["captured"], false);
    assert!(summary["capture_time"].is_null());
    assert!(summary["final_distance"].as_f64().unwrap() > 0.0);
    // The resolved scenario carries the defaults.
    assert_eq!(summary["scenario"]["robot"]["mass"], 17.0);
    assert_eq!(summary["scenario"]["numerics"]["control_period"], 0.001);
    assert!(out.join("paths.svg").exists() && out.join("paths.png").exists());
}

#[test]
fn printed_preset_round_trips_through_a_file() {
    let tmp = tempfile::tempdir().unwrap();
    let o = chauffeur(&["scenario", "open-loop-turn"]);
    assert!(o.status.success());
    let file = tmp.path().join("s.toml");
    std::fs::write(&file, &o.stdout).unwrap();
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    assert!(chauffeur(&["run", file.to_str().unwrap(), "--out", a.to_str().unwrap()]).status.success());
    assert!(chauffeur(&["run", "open-loop-turn", "--out", b.to_str().unwrap()]).status.success());
    assert_eq!(std::fs::read(a.join("trajectory.csv")).unwrap(), std::fs::read(b.join("trajectory.csv")).unwrap());
}

fn refused(toml: &str, must_name: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("bad.toml");
    std::fs::write(&file, toml).unwrap();
    let out = tmp.path().join("out");
    let o = chauffeur(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let msg = stderr(&o);
    for word in must_name {
        assert!(msg.contains(word), "message `{msg}` does not name `{word}`");
    }
    assert!(!msg.contains("panicked"));
    assert!(!out.exists(), "no output folder on bad input");
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1, "nothing staged is left behind");
}

const SCHEDULE: &str = "[pursuer.schedule]\nt = [0.0]\ntau1 = [0.5]\ntau2 = [0.5]\n";

#[test]
fn negative_mass_is_refused_naming_the_key() {
    refused(&format!("[robot]\nmass = -3.0\n{SCHEDULE}"), &["robot.mass", "-3", "[0.001, 10 000] kg"]);
}

#[test]
fn unknown_key_is_refused_naming_it() {
    refused(&format!("[robot]\nmasss = 3.0\n{SCHEDULE}"), &["masss", "robot"]);
}

#[test]
fn wrong_type_is_refused_naming_the_key() {
    refused(&format!("[surface]\nmu = \"slippery\"\n{SCHEDULE}"), &["surface.mu", "string"]);
}

#[test]
fn non_finite_and_out_of_range_values_are_refused() {
    refused(&format!("[surface]\nmu = nan\n{SCHEDULE}"), &["surface.mu", "NaN"]);
    refused(&format!("[surface]\nmu = 2.5\n{SCHEDULE}"), &["surface.mu", "[0.01, 2]"]);
    refused(&format!("[numerics]\nplant_step = 0.0003\n{SCHEDULE}"), &["numerics.plant_step", "whole fraction"]);
    refused("[pursuer]\nkind = \"open-loop\"\n", &["pursuer.schedule"]);
    refused(
        "[pursuer.schedule]\nt = [0.0, 1.0]\ntau1 = [0.5]\ntau2 = [0.5, 0.5]\n",
        &["pursuer.schedule", "equal length"],
    );
}

#[test]
fn missing_scenario_file_is_refused() {
    let o = chauffeur(&["run", "/no/such/file.toml", "--out", "/tmp/never-written"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/no/such/file.toml"));
    assert!(!Path::new("/tmp/never-written").exists());
}

#[test]
fn schedule_file_is_loaded_relative_to_the_scenario() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("tau.csv"), "t,tau1,tau2\n0,0.5,0.5\n1,0.5,0.3\n").unwrap();
    std::fs::write(tmp.path().join("s.toml"), "[pursuer]\nschedule_file = \"tau.csv\"\n[game]\ntime_limit = 1.0\n")
        .unwrap();
    let out = tmp.path().join("out");
    let o = chauffeur(&["run", tmp.path().join("s.toml").to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scenario"]["pursuer"]["schedule"]["tau2"][1], 0.3);
    std::fs::write(tmp.path().join("tau.csv"), "t,tau1,tau2\n0,abc,0.5\n").unwrap();
    let o = chauffeur(&[
        "run",
        tmp.path().join("s.toml").to_str().unwrap(),
        "--out",
        tmp.path().join("o2").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("tau1"), "{}", stderr(&o));
}

#[test]
fn a_sweeps_figure_names_its_series_by_their_full_keys() {
    let tmp = tempfile::tempdir().unwrap();
    let results = tmp.path().join("results.csv");
    // Two pursuers over μ, the first failing once (a gap): the figure reads any results file.
    std::fs::write(
        &results,
        "index,pursuer.kind,surface.mu,captured,capture_time\n\
         0,feedback,0.1,false,\n1,feedback,0.5,true,9.2\n2,feedback,1,true,9.1\n\
         3,near-optimal,0.1,true,15.0\n4,near-optimal,0.5,true,7.8\n5,near-optimal,1,true,7.4\n",
    )
    .unwrap();
    let out = tmp.path().join("fig");
    let o = chauffeur(&[
        "plot",
        "results",
        results.to_str().unwrap(),
        "--x",
        "surface.mu",
        "--series",
        "pursuer.kind",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(out.join("results.svg")).unwrap();
    for label in [
        "pursuer.kind = feedback",
        "pursuer.kind = near-optimal",
        "friction coefficient μ (–)",
        "capture time (s)",
        "capture time against friction coefficient μ",
    ] {
        assert!(svg.contains(label), "no `{label}` in the figure");
    }
    // An unknown column is refused, naming it and the columns there are.
    let o =
        chauffeur(&["plot", "results", results.to_str().unwrap(), "--x", "surface.nu", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("surface.nu") && stderr(&o).contains("surface.mu"), "{}", stderr(&o));
}

#[test]
fn traction_figure_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("fig");
    assert!(chauffeur(&["plot", "traction", "--out", out.to_str().unwrap()]).status.success());
    let png = std::fs::read(out.join("fig3_traction.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(out.join("fig3_traction.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("slip angle"));
}

#[test]
fn classical_run_writes_fig1_and_the_phases() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("classical");
    let o = chauffeur(&["run", "classical", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["trajectory.csv", "summary.json", "fig1_paths.svg", "fig1_paths.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let (tc, t0) = (s["capture_time"].as_f64().unwrap(), s["details"]["game_value_at_start"].as_f64().unwrap());
    assert!((tc - t0).abs() < 0.01 * t0);
    assert_eq!(s["details"]["turn_direction"], "right");
    assert!(s["details"]["straight_run_time"].as_f64().unwrap() > 1.0);
    // The segment column is filled for a guided run.
    let mut r = csv::Reader::from_path(out.join("trajectory.csv")).unwrap();
    assert!(r.records().all(|x| matches!(&x.unwrap()[22], "straight" | "curve")));
}

#[test]
fn value_command_writes_a_readable_grid() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("v");
    let o = chauffeur(&["value", "--accuracy", "coarse", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_documented(&out.join("value.csv"));
    assert_documented(&out.join("barrier.csv"));
    let mut r = csv::Reader::from_path(out.join("value.csv")).unwrap();
    assert_eq!(r.headers().unwrap().iter().collect::<Vec<_>>(), ["x", "y", "T"]);
    let n = r.records().map(|x| x.unwrap()[2].parse::<f64>().unwrap()).filter(|t| t.is_finite()).count();
    assert_eq!(n, 201 * 201, "capture guaranteed everywhere for the paper's game");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("value.json")).unwrap()).unwrap();
    assert_eq!(j["isaacs_capture_guaranteed"], true);
    assert!(j["barrier_points"].as_u64().unwrap() > 100);
    assert!(out.join("value.png").exists() && out.join("value.svg").exists() && out.join("barrier.csv").exists());
    // Bad parameters are refused, naming the flag that set them (not the key behind it).
    let o = chauffeur(&["value", "--w2", "3", "--out", tmp.path().join("bad").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--w2: 3"), "{}", stderr(&o));
    assert!(!tmp.path().join("bad").exists());
    // --at's error estimate needs two coarser grids: refused before the solve.
    let o = chauffeur(&["value", "--at=-1,0", "--nodes", "33", "--out", tmp.path().join("bad").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--nodes 33"), "{}", stderr(&o));
    // A grid too coarse for the capture circle, and a turning radius out of its range.
    let o = chauffeur(&["value", "--nodes", "11", "--out", tmp.path().join("bad").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--nodes: 11") && stderr(&o).contains("capture"), "{}", stderr(&o));
    for r in ["1e-300", "1e300"] {
        let o = chauffeur(&["value", "--R", r, "--out", tmp.path().join("bad").to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains("--R") && stderr(&o).contains("[0.001, 1000]"), "{}", stderr(&o));
    }
    assert!(!stderr(&o).contains("solved"), "refused before solving: {}", stderr(&o));
}

#[test]
fn traction_value_writes_the_optimum_its_slices_and_its_play() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("t");
    let o = chauffeur(&["value", "--game", "traction", "--accuracy", "coarse", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("value.json")).unwrap()).unwrap();
    let t = j["value"]["values"][2].as_f64().unwrap();
    // Braking to turn: well under the classical game with the traction's radius (5.49 s).
    assert!(t > 0.0 && t < 0.6 * 5.49, "{t}");
    assert!(j["value"]["error"].as_f64().unwrap() < 0.02 * t);
    let capture = j["play_capture_time"].as_f64().unwrap();
    assert!((capture - t).abs() < 0.02 * t, "play {capture} against T* {t}");
    assert_documented(&out.join("play.csv"));
    assert_documented(&out.join("slices.csv"));
    let mut r = csv::Reader::from_path(out.join("play.csv")).unwrap();
    assert_eq!(r.headers().unwrap().iter().collect::<Vec<_>>(), ["t", "x", "y", "speed", "yaw_rate", "accel", "value"]);
    assert!(r.records().count() > 10);
    let mut r = csv::Reader::from_path(out.join("slices.csv")).unwrap();
    assert_eq!(r.headers().unwrap().iter().collect::<Vec<_>>(), ["speed", "x", "y", "T"]);
    assert!(out.join("speed_profile.png").exists() && out.join("slice_v2.00.svg").exists());
    // Bad input is refused naming what is wrong, with no output.
    for (args, must) in [
        (vec!["--mu", "0"], "surface.mu"),
        (vec!["--speed", "3"], "--speed"),
        (vec!["--scenario", "no-such-file.toml"], "no-such-file.toml"),
        (vec!["--at", "9,0"], "--at"),
    ] {
        let bad = tmp.path().join("bad");
        let mut all = vec!["value", "--game", "traction", "--accuracy", "coarse", "--out", bad.to_str().unwrap()];
        all.extend(args.iter());
        let o = chauffeur(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(must), "{args:?}: {}", stderr(&o));
        assert!(!bad.exists());
    }
}

#[test]
fn a_saved_traction_game_gives_the_solved_run_and_is_refused_where_it_does_not_fit() {
    let tmp = tempfile::tempdir().unwrap();
    let p = |name: &str| tmp.path().join(name).to_str().unwrap().to_string();
    // The grid the traction-optimal run solves (135² × 33 speeds over ±8 m, the coarse preset).
    let o = chauffeur(&[
        "value",
        "--game",
        "traction",
        "--scenario",
        "traction-optimal",
        "--accuracy",
        "coarse",
        "--nodes",
        "135",
        "--extent",
        "8",
        "--out",
        &p("game"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let npz = p("game") + "/game.npz";
    let o = chauffeur(&["run", "traction-optimal", "--game", &npz, "--out", &p("saved")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = chauffeur(&["run", "traction-optimal", "--out", &p("solved")]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The same game bit for bit, so the same run, row for row.
    let read = |dir: &str| std::fs::read_to_string(format!("{dir}/trajectory.csv")).unwrap();
    assert_eq!(read(&p("saved")), read(&p("solved")));
    // A sweep shares it: two starts, no solve.
    std::fs::write(
        tmp.path().join("study.toml"),
        "base = \"traction-optimal\"\n[[vary]]\nkey = \"start.evader\"\nvalues = [[0.0, 0.0], [1.0, 2.0]]\n",
    )
    .unwrap();
    let o = chauffeur(&["sweep", &p("study.toml"), "--game", &npz, "--out", &p("sweep")]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_documented(std::path::Path::new(&(p("sweep") + "/results.csv")));
    let rows = std::fs::read_to_string(p("sweep") + "/results.csv").unwrap();
    assert_eq!(rows.lines().count(), 3, "{rows}");
    // Another surface's robot, or a pursuer that does not play it: refused, naming the key.
    let mu = tmp.path().join("wet.toml");
    let text = String::from_utf8(chauffeur(&["scenario", "traction-optimal"]).stdout).unwrap();
    std::fs::write(&mu, text.replace("mu = 0.3", "mu = 0.5")).unwrap();
    for (scenario, key) in [(mu.to_str().unwrap(), "surface.mu"), ("near-optimal", "pursuer.kind")] {
        let o = chauffeur(&["run", scenario, "--game", &npz, "--out", &p("bad")]);
        assert_eq!(o.status.code(), Some(2), "{scenario}: {}", stderr(&o));
        assert!(stderr(&o).contains(key), "{scenario}: {}", stderr(&o));
        assert!(!tmp.path().join("bad").exists());
    }
    // A variant-B game (coarse preset) is taken too: the pursuer plays its yaw acceleration and
    // captures (measured 3.87 s against its T*_B of 3.93 s at the scenario's start).
    let o = chauffeur(&[
        "value",
        "--game",
        "traction",
        "--variant",
        "wheel-forces",
        "--scenario",
        "traction-optimal",
        "--accuracy",
        "coarse",
        "--out",
        &p("game_b"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = chauffeur(&["run", "traction-optimal", "--game", &(p("game_b") + "/game.npz"), "--out", &p("run_b")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p("run_b") + "/summary.json").unwrap()).unwrap();
    let t = summary["capture_time"].as_f64().expect("captured");
    let value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p("game_b") + "/value.json").unwrap()).unwrap();
    let t_star = value["value"]["values"][2].as_f64().unwrap();
    // As in the library's test of this pursuer: B is no strict lower bound for the plant (the
    // paper's tyre gives more force at the limit than B's friction ellipse), and the slip-angle
    // dynamics B leaves out cost time.
    assert!(t >= 0.9 * t_star && t <= 1.25 * t_star, "{t} against T*_B = {t_star}");
}

/// The reproduction the tests read, and the program's standard output when it made it. The test
/// suite (`scripts/test`) runs `chauffeur reproduce` once into `$CHAUFFEUR_REPRODUCTION/paper`,
/// its output in `$CHAUFFEUR_REPRODUCTION/stdout.txt`, for these tests and the Python package's;
/// without that variable the reproduction is made here, in a temporary folder.
fn reproduction() -> (Option<tempfile::TempDir>, std::path::PathBuf, String) {
    if let Some(dir) = std::env::var_os("CHAUFFEUR_REPRODUCTION") {
        let dir = std::path::PathBuf::from(dir);
        let stdout = std::fs::read_to_string(dir.join("stdout.txt"))
            .unwrap_or_else(|e| panic!("CHAUFFEUR_REPRODUCTION={}: no stdout.txt ({e})", dir.display()));
        return (None, dir.join("paper"), stdout);
    }
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("paper");
    let o = chauffeur(&["reproduce", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    (Some(tmp), out, stdout)
}

/// The README's headline table is the reproduction's `headline.md`, between its two markers
/// (`CHAUFFEUR_WRITE_DOCS=1` puts the reproduction's table there).
fn check_readme_headline(headline: &str) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md");
    let readme = std::fs::read_to_string(&path).unwrap();
    let (begin, end) = ("<!-- headline: made by `chauffeur reproduce` (headline.md) -->\n", "<!-- headline end -->");
    let start = readme.find(begin).expect("the README's headline marker") + begin.len();
    let stop = start + readme[start..].find(end).expect("the README's headline end marker");
    if std::env::var_os("CHAUFFEUR_WRITE_DOCS").is_some() {
        std::fs::write(&path, format!("{}{headline}{}", &readme[..start], &readme[stop..])).unwrap();
        return;
    }
    assert_eq!(
        &readme[start..stop],
        headline,
        "the README's headline table is not the reproduction's headline.md: regenerate it with CHAUFFEUR_WRITE_DOCS=1 cargo test -p chauffeur-cli --test cli reproduce"
    );
}

#[test]
fn reproduce_writes_every_file_well_formed_and_table_one_keeps_the_papers_order() {
    let (_tmp, out, stdout) = reproduction();
    assert!(stdout.contains("Table I"));
    // The summary ends with the headline beyond the paper (the optimum table's base-surface row)
    // and where to look first.
    assert!(stdout.contains("The optimum under the traction limit (μ = 0.3)"), "{stdout}");
    assert!(stdout.contains("\n| 0.3 | "), "{stdout}");
    assert!(stdout.trim_end().ends_with(&format!("Open {} first.", out.join("report.html").display())), "{stdout}");
    let figures = [
        "fig1_paths",
        "fig3_traction",
        "fig4_paths",
        "fig5_paths",
        "fig6_lateral_traction",
        "fig7_speed",
        "fig8_lateral_slip_velocity",
        "fig9_wheel_spin",
        "fig10_torques",
        "beyond_paths",
        "beyond_lateral_traction",
    ];
    for f in figures {
        let png = std::fs::read(out.join(format!("{f}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{f}.png");
        let svg = std::fs::read_to_string(out.join(format!("{f}.svg"))).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{f}.svg is not XML: {e}"));
        assert_eq!(doc.root_element().tag_name().name(), "svg");
    }
    for stage in ["stage1_classical", "stage2_feedback", "stage3_near_optimal"] {
        let d = out.join(stage);
        let mut r = csv::Reader::from_path(d.join("trajectory.csv")).unwrap();
        assert_eq!(r.headers().unwrap().len(), 23);
        assert!(r.records().all(|x| x.is_ok()));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
        assert_eq!(s["captured"], true, "{stage}");
        // Provenance: the program's version and the command line that made it.
        assert_eq!(s["provenance"]["version"], env!("CARGO_PKG_VERSION"), "{stage}");
        assert_eq!(s["provenance"]["command"][1], "reproduce", "{stage}");
        assert!(d.join("view.html").is_file(), "{stage}: its replay page");
    }
    assert_documented(&out.join("table1.csv"));
    assert_documented(&out.join("sensitivity.csv"));
    // The sensitivity table as data: one row per run.
    let mut r = csv::Reader::from_path(out.join("sensitivity.csv")).unwrap();
    assert_eq!(
        r.headers().unwrap().iter().collect::<Vec<_>>(),
        ["preset", "varied", "value", "capture_time", "peak_traction_ratio", "saturation_time"]
    );
    let sens: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert!(sens.len() >= 15, "{} sensitivity rows", sens.len());
    // The replay of the three stages, linked from the report, which says who made it.
    let view = std::fs::read_to_string(out.join("view.html")).unwrap();
    assert_eq!(view.matches("\"name\":").count(), 3, "three runs on the page");
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(report.contains("href=\"view.html\"") && report.contains("Made by chauffeur"));
    let mut r = csv::Reader::from_path(out.join("table1.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    let t = |preset: &str| rows.iter().find(|x| &x[1] == preset).unwrap()[3].parse::<f64>().unwrap();
    let (cl, fb, no) = (t("classical"), t("feedback"), t("near-optimal"));
    assert!(no < cl && cl < fb, "Table I order: near-optimal {no} < classical {cl} < feedback {fb}");
    assert!(std::fs::read_to_string(out.join("table1.md")).unwrap().contains("| Near-optimal P-E | 6.8 |"));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    for external in ["http://", "https://", "<link", "<script", "src=\"/", "url("] {
        assert!(!html.contains(external), "report.html references an external resource: {external}");
    }
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), figures.len());
    // The sensitivity table: a row per pursuer, a column per surface and per model mismatch.
    let sens = std::fs::read_to_string(out.join("sensitivity.md")).unwrap();
    for pursuer in ["| classical |", "| feedback |", "| near-optimal |"] {
        let row = sens.lines().find(|l| l.starts_with(pursuer)).unwrap_or_else(|| panic!("no row {pursuer}"));
        assert_eq!(row.matches('|').count(), 9, "{row}");
    }
    assert!(html.contains("Sensitivity"));
    // The worst-case table: every pursuer, its worst case at least its own evader's time (the
    // own evader is among the finalists re-played; a worst case below it would be a bug).
    let worst = std::fs::read_to_string(out.join("worst_case.md")).unwrap();
    for pursuer in chauffeur::paper::WORST_CASE_PURSUERS {
        let row =
            worst.lines().find(|l| l.starts_with(&format!("| {pursuer} |"))).unwrap_or_else(|| panic!("{pursuer}"));
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let (own, found) = (cells[2].parse::<f64>().unwrap(), cells[4].parse::<f64>().unwrap());
        // The own evader's time is shown to 2 decimals, the worst case to 3.
        assert!(found >= own - 0.005, "{row}");
        assert!(!cells[5].starts_with('-'), "{row}");
    }
    assert!(html.contains("The worst case"));
    // The headline: a row per worst-case pursuer and the optimum's, the same numbers as the
    // worst-case table; the README shows it as it is.
    let headline = std::fs::read_to_string(out.join("headline.md")).unwrap();
    assert_eq!(headline.lines().count(), 2 + chauffeur::paper::WORST_CASE_PURSUERS.len() + 1, "{headline}");
    assert!(headline.contains("| Stage 3: `near-optimal` | 6.8 |"), "{headline}");
    assert!(stdout.contains(&headline), "the summary prints the headline");
    check_readme_headline(&headline);
    // The robustness table: a row per slip pursuer, the undisturbed column its Table I or
    // worst-case own time, and the report names every disturbance a pursuer does not capture
    // under.
    let robust = std::fs::read_to_string(out.join("robustness.md")).unwrap();
    let labels: Vec<&str> = chauffeur::paper::robustness_disturbances().iter().map(|d| d.0).collect();
    assert_eq!(labels[0], "none");
    for pursuer in chauffeur::paper::ROBUSTNESS_PURSUERS {
        let row =
            robust.lines().find(|l| l.starts_with(&format!("| {pursuer} |"))).unwrap_or_else(|| panic!("{pursuer}"));
        let cells: Vec<&str> = row.split('|').map(str::trim).filter(|c| !c.is_empty()).collect();
        assert_eq!(cells.len(), 2 + labels.len(), "{row}");
        let own = worst.lines().find(|l| l.starts_with(&format!("| {pursuer} |"))).unwrap();
        let own: f64 = own.split('|').map(str::trim).nth(2).unwrap().parse().unwrap();
        // Undisturbed is the pursuer's own run: the worst-case table shows it to 2 decimals.
        assert!((cells[1].parse::<f64>().unwrap() - own).abs() <= 0.005, "{row} against {own}");
        for (cell, label) in cells[2..].iter().zip(&labels[1..]) {
            if *cell == "not captured" {
                assert!(
                    html.contains(&format!("{pursuer} with {label}")),
                    "the report does not name {pursuer} with {label}"
                );
            }
        }
        // Against the adversary with every disturbance: at least the own evader's time, or an
        // escape that the report names.
        let (all, worst) = (cells[cells.len() - 2], cells[cells.len() - 1]);
        match (all.parse::<f64>(), worst.parse::<f64>()) {
            (Ok(a), Ok(w)) => assert!(w >= a - 0.0005, "{row}"),
            (Ok(_), Err(_)) => {
                assert!(html.contains(&format!("{pursuer} with all of them against the adversary")), "{row}")
            }
            (Err(_), _) => assert_eq!(worst, "not captured", "{row}"),
        }
    }
    assert!(html.contains("Robustness"));
    // The tables as data: the record the Python package's reproduce() returns.
    let data: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("reproduction.json")).unwrap()).unwrap();
    for key in ["table", "game_value", "sensitivity", "base_mu", "optimum", "beyond", "worst_case", "robustness"] {
        assert!(data.get(key).is_some(), "reproduction.json has no `{key}`");
    }
    assert_eq!(data["worst_case"].as_array().unwrap().len(), chauffeur::paper::WORST_CASE_PURSUERS.len());
}

/// A Python with numpy, if there is one: `CHAUFFEUR_PYTHON` (CI's virtual environment) or
/// `python3`.
fn python_with_numpy() -> Option<String> {
    let candidates = std::env::var("CHAUFFEUR_PYTHON").into_iter().chain(["python3".to_string()]);
    candidates
        .into_iter()
        .find(|py| Command::new(py).args(["-c", "import numpy"]).output().is_ok_and(|o| o.status.success()))
}

#[test]
fn a_saved_game_replaces_the_solve_and_numpy_reads_it() {
    let tmp = tempfile::tempdir().unwrap();
    let v = tmp.path().join("v");
    let o = chauffeur(&["value", "--accuracy", "coarse", "--out", v.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let game = v.join("game.npz");
    // A scenario on the same game (201² nodes): the run from the saved game is the solved one's.
    let scenario = tmp.path().join("coarse.toml");
    std::fs::write(
        &scenario,
        "[pursuer]\nkind = \"classical\"\n[evader]\npolicy = \"optimal\"\n[solver]\nnodes = 201\n",
    )
    .unwrap();
    let (solved, saved) = (tmp.path().join("solved"), tmp.path().join("saved"));
    let o = chauffeur(&["run", scenario.to_str().unwrap(), "--out", solved.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = chauffeur(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        saved.to_str().unwrap(),
        "--game",
        game.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(solved.join("trajectory.csv")).unwrap(),
        std::fs::read(saved.join("trajectory.csv")).unwrap()
    );
    // The same summary, but for its provenance (the command lines differ).
    let summary = |dir: &std::path::Path| {
        let mut j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
        j.as_object_mut().unwrap().remove("provenance").expect("summary.json has its provenance");
        j
    };
    assert_eq!(summary(&solved), summary(&saved));
    // Another game's file is refused, naming the key that differs; nothing is written.
    let bad = tmp.path().join("bad");
    let o = chauffeur(&["run", "classical", "--out", bad.to_str().unwrap(), "--game", game.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("solver.nodes") && stderr(&o).contains("201"), "{}", stderr(&o));
    assert!(!bad.exists());
    // A file that is not a game is refused.
    let o = chauffeur(&["run", "classical", "--out", bad.to_str().unwrap(), "--game", scenario.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("npz"), "{}", stderr(&o));
    // The file is a zip of .npy members that numpy loads.
    let bytes = std::fs::read(&game).unwrap();
    assert_eq!(&bytes[..4], b"PK\x03\x04");
    match python_with_numpy() {
        Some(py) => {
            // The header's checksum is the CRC-32 of the half grid's T (rows y ≥ 0) and the
            // snapshots, as little-endian bytes: any tool can check it.
            let script = "import json, sys, zlib, numpy as np\n\
                d = np.load(sys.argv[1])\n\
                h = json.loads(d['header'].tobytes())\n\
                assert h['format'] == 'chauffeur-game' and h['version'] == 2, h\n\
                half = d['T'][h['ny'] - 1:].astype('<f8').tobytes() + d['phi_snapshots'].astype('<f4').tobytes()\n\
                assert h['checksum'] == 'crc32:%08x' % zlib.crc32(half), h['checksum']\n\
                x, y, T = d['x'], d['y'], d['T']\n\
                assert T.shape == (y.size, x.size) == (201, 201), T.shape\n\
                assert np.array_equal(T, T[::-1, :])\n\
                assert d['phi_snapshots'].shape[1:] == (101, 201)\n\
                i, j = np.argmin(abs(x - 0.0)), np.argmin(abs(y - 0.0))\n\
                assert T[j, i] == 0.0\n\
                print(float(T[np.argmin(abs(y - 0.0)), np.argmin(abs(x + 1.0))]))\n";
            let o = Command::new(py).args(["-c", script, game.to_str().unwrap()]).output().unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            // T at the paper's start (−1, 0), a node of the 201² grid: the game's 8.7 s within 2 %.
            let t: f64 = String::from_utf8_lossy(&o.stdout).trim().parse().unwrap();
            assert!((t - 8.7).abs() < 0.02 * 8.7, "{t}");
        }
        None => eprintln!("no Python with numpy here: the .npz was checked by its zip signature only"),
    }
}

#[test]
fn a_run_too_large_to_write_is_refused_before_it_starts_and_names_print_escaped() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("huge.toml");
    std::fs::write(
        &file,
        format!("[numerics]\ncontrol_period = 1e-5\nplant_step = 1e-5\n[game]\ntime_limit = 3600.0\n{SCHEDULE}"),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = chauffeur(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--max-output-mb") && stderr(&o).contains("MB"), "{}", stderr(&o));
    assert!(!out.exists(), "nothing written");
    // A name with terminal control sequences and a bidirectional override is printed escaped.
    let named = tmp.path().join("named.toml");
    std::fs::write(&named, format!("name = \"x\\u001b[2J\\u202eevil\"\n[game]\ntime_limit = 0.05\n{SCHEDULE}"))
        .unwrap();
    let o = chauffeur(&["run", named.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(!said.contains('\u{1b}') && !said.contains('\u{202e}'), "{said:?}");
    assert!(said.contains("x\\u{1b}[2J\\u{202e}evil"), "{said}");
}

#[test]
fn challenge_writes_a_worst_case_that_re_plays() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ch");
    // Stage 1 (the kinematic pursuer): its runs are cheap, its own game's evader is the
    // classical game's, and a small search still runs CMA-ES generations.
    let o = chauffeur(&[
        "challenge",
        "classical",
        "--budget",
        "60",
        "--without",
        "variant-a",
        "--without",
        "variant-b",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("challenge.json")).unwrap()).unwrap();
    let worst = c["worst_capture_time"].as_f64().unwrap();
    let own = c["own_capture_time"].as_f64().unwrap();
    // The worst case is never below the own evader's: it is among the evaders re-played.
    assert!(worst >= own, "{worst} < {own}");
    assert!(c["evaluations"].as_u64().unwrap() <= 60);
    assert_documented(&out.join("evaders.csv"));
    assert_documented(&out.join("progress.csv"));
    let mut r = csv::Reader::from_path(out.join("evaders.csv")).unwrap();
    assert_eq!(r.headers().unwrap(), vec!["evader", "search_capture_time_s", "capture_time_s", "escaped"]);
    assert!(r.records().count() >= 3);
    for f in ["progress.csv", "progress.svg", "progress.png", "worst/view.html", "worst/trajectory.csv"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    // worst.toml re-plays the worst case as a plain run.
    let again = tmp.path().join("again");
    let o = chauffeur(&["run", out.join("worst.toml").to_str().unwrap(), "--out", again.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(again.join("summary.json")).unwrap()).unwrap();
    let t = s["capture_time"].as_f64().unwrap();
    assert_eq!(t, c["worst_schedule_time"].as_f64().unwrap(), "the schedule re-plays to the bit");
    assert!((t - worst).abs() < 1e-9, "re-played {t} against {worst}");
}

#[test]
fn challenge_refuses_a_bad_budget_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ch");
    let o = chauffeur(&["challenge", "classical", "--budget", "0", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--budget"), "{}", stderr(&o));
    assert!(!out.exists());
}

#[test]
fn region_writes_its_map_with_the_documented_columns() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("region");
    let o = chauffeur(&["region", "--pursuer", "classical", "--nodes", "3", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_documented(&out.join("region.csv"));
    let mut r = csv::Reader::from_path(out.join("region.csv")).unwrap();
    // A 3 × 3 grid of starts: nine rows, each finite where captured.
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 9);
    for row in &rows {
        if &row[2] == "true" {
            assert!(row[3].parse::<f64>().unwrap() >= 0.0, "{row:?}");
        }
    }
}
