//! `chauffeur sweep` and `chauffeur merge`.

use std::path::Path;
use std::process::{Command, Output};

fn chauffeur(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_chauffeur")).args(args).output().expect("the program runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A small study: feedback and near-optimal over two surfaces and three seeded evader starts
/// (12 runs), on a coarse game grid to stay quick.
const STUDY: &str = r#"
base = "near-optimal"
[[vary]]
key = "pursuer.kind"
values = ["feedback", "near-optimal"]
[[vary]]
key = "surface.mu"
values = [0.3, 0.7]
[[vary]]
key = "start.evader"
random = { low = [-1.0, -1.0], high = [1.0, 0.5], count = 3, seed = 11 }
[[vary]]
key = "solver.nodes"
values = [201]
"#;

fn study(dir: &Path, text: &str) -> String {
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

fn sweep(study: &str, out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["sweep", study, "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = chauffeur(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::read_to_string(out.join("results.csv")).unwrap()
}

#[test]
fn results_do_not_depend_on_threads_interruption_or_sharding() {
    let tmp = tempfile::tempdir().unwrap();
    let s = study(tmp.path(), STUDY);
    let one = sweep(&s, &tmp.path().join("t1"), &["--threads", "1"]);
    let two = sweep(&s, &tmp.path().join("t2"), &["--threads", "2"]);
    assert_eq!(one, two, "1 and 2 threads");
    assert_eq!(one.lines().count(), 13, "a header and 12 runs");
    assert!(
        one.lines()
            .next()
            .unwrap()
            .starts_with("index,pursuer.kind,surface.mu,start.evader[0],start.evader[1],solver.nodes,captured")
    );
    // Interrupted after 5 runs (and a row cut in half, as a kill mid-write leaves it), then resumed.
    let r = tmp.path().join("resumed");
    sweep(&s, &r, &["--stop-after", "5"]);
    let partial = std::fs::read_to_string(r.join("results.csv")).unwrap();
    assert_eq!(partial.lines().count(), 6);
    std::fs::write(r.join("results.csv"), format!("{partial}7,feedback,0.7")).unwrap();
    let resumed = sweep(&s, &r, &["--resume"]);
    assert_eq!(resumed, one, "resumed equals uninterrupted");
    // Three shards, merged.
    let mut parts = Vec::new();
    for k in 1..=3 {
        let d = tmp.path().join(format!("part{k}"));
        let shard = format!("{k}/3");
        let text = sweep(&s, &d, &["--shard", &shard]);
        assert_eq!(text.lines().count(), 5, "shard {k} holds 4 runs");
        parts.push(d.join("results.csv").to_string_lossy().into_owned());
    }
    let merged = tmp.path().join("merged.csv");
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = chauffeur(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(merged).unwrap(), one, "shards merged equal the whole");
}

fn refused(text: &str, must_name: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let s = study(tmp.path(), text);
    let out = tmp.path().join("out");
    let o = chauffeur(&["sweep", &s, "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let msg = stderr(&o);
    for w in must_name {
        assert!(msg.contains(w), "`{msg}` does not name `{w}`");
    }
    assert!(!out.exists(), "refused before any run: no output");
}

#[test]
fn bad_studies_are_refused_before_any_run_naming_the_key() {
    refused("base = \"feedback\"\n[[vary]]\nkee = \"surface.mu\"\nvalues = [0.3]\n", &["kee"]);
    refused("base = \"feedback\"\n[[vary]]\nkey = \"surface.muu\"\nvalues = [0.3]\n", &["muu"]);
    refused(
        "base = \"feedback\"\n[[vary]]\nkey = \"surface.mu\"\nrange = { start = 0.2, stop = 0.5, count = 0 }\n",
        &["surface.mu", "count"],
    );
    refused("base = \"feedback\"\n[[vary]]\nkey = \"surface.mu\"\nvalues = []\n", &["surface.mu", "empty"]);
    refused("base = \"feedback\"\n[[vary]]\nkey = \"surface.mu\"\nvalues = [\"ice\"]\n", &["surface.mu", "string"]);
    refused("base = \"feedback\"\n[[vary]]\nkey = \"surface.mu\"\nvalues = [3.0]\n", &["surface.mu", "[0.01, 2]"]);
    refused("base = \"nowhere\"\n[[vary]]\nkey = \"surface.mu\"\nvalues = [0.3]\n", &["nowhere"]);
}

#[test]
fn a_folder_named_like_the_base_preset_does_not_shadow_it() {
    // An earlier output folder `feedback/` beside the study: the base is still the preset.
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir(tmp.path().join("feedback")).unwrap();
    let s = study(
        tmp.path(),
        "base = \"feedback\"\n[[vary]]\nkey = \"surface.mu\"\nvalues = [0.3]\n[[vary]]\nkey = \"solver.nodes\"\nvalues = [101]\n",
    );
    let rows = sweep(&s, &tmp.path().join("out"), &[]);
    assert_eq!(rows.lines().count(), 2, "{rows}");
}

/// The same study as JSON (what a notebook or the Python package would hand the library).
const STUDY_JSON: &str = r#"{
  "base": "near-optimal",
  "vary": [
    {"key": "pursuer.kind", "values": ["feedback", "near-optimal"]},
    {"key": "surface.mu", "values": [0.3, 0.7]},
    {"key": "start.evader", "random": {"low": [-1.0, -1.0], "high": [1.0, 0.5], "count": 3, "seed": 11}},
    {"key": "solver.nodes", "values": [201]}
  ]
}"#;

#[test]
fn a_second_front_end_gets_the_programs_rows_from_the_library_alone() {
    use chauffeur::study::{Games, Study, header, row, run_job};
    let tmp = tempfile::tempdir().unwrap();
    let program = sweep(&study(tmp.path(), STUDY), &tmp.path().join("p"), &["--threads", "2"]);
    // The library alone: expand, share the games, run, format.
    let s: Study = serde_json::from_str(STUDY_JSON).unwrap();
    let base = chauffeur::scenario::preset(&s.base).unwrap();
    let jobs = s.expand(&base).unwrap();
    let mut games = Games::default();
    assert_eq!(games.solve_missing(&jobs).unwrap(), 1, "12 runs, one classical game");
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header(&s, &jobs)).unwrap();
    for j in &jobs {
        w.write_record(row(&s, j, &run_job(j, &games))).unwrap();
    }
    let library = String::from_utf8(w.into_inner().unwrap()).unwrap();
    assert_eq!(program, library);
}

#[test]
fn a_second_sweep_into_a_folder_being_written_is_refused_and_the_first_is_intact() {
    let tmp = tempfile::tempdir().unwrap();
    let s = study(tmp.path(), STUDY);
    let out = tmp.path().join("busy");
    let reference = sweep(&s, &tmp.path().join("alone"), &["--threads", "1"]);
    // The first sweep, on one thread so that it is still running when the second starts.
    let mut first = Command::new(env!("CARGO_BIN_EXE_chauffeur"))
        .args(["sweep", &s, "--out", out.to_str().unwrap(), "--threads", "1"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let lock = out.join(".chauffeur-sweep.lock");
    while !lock.exists() {
        assert!(first.try_wait().unwrap().is_none(), "the first sweep ended before it was seen running");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let elsewhere = tmp.path().join("other");
    std::fs::create_dir(&elsewhere).unwrap();
    let other = study(&elsewhere, &STUDY.replace("0.7", "0.5"));
    let o = chauffeur(&["sweep", &other, "--out", out.to_str().unwrap(), "--overwrite"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("being written by another sweep") && stderr(&o).contains("pid "), "{}", stderr(&o));
    let done = first.wait_with_output().unwrap();
    assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    assert_eq!(std::fs::read_to_string(out.join("results.csv")).unwrap(), reference, "the first sweep's rows");
    assert!(!lock.exists(), "the lock is gone with its sweep");
    // A lock left by a process that is gone (a kill -9) is taken over.
    if cfg!(target_os = "linux") {
        let host = std::fs::read_to_string("/etc/hostname").map(|h| h.trim().to_string()).unwrap_or_default();
        if !host.is_empty() {
            std::fs::write(&lock, format!("pid 4000000 on {host} since 2026-01-01T00:00:00Z")).unwrap();
            let o = chauffeur(&["sweep", &s, "--out", out.to_str().unwrap(), "--resume"]);
            assert!(o.status.success(), "{}", stderr(&o));
            assert!(stderr(&o).contains("stale lock"), "{}", stderr(&o));
        }
    }
    // Resuming a finished study as one of three shards counts that shard's runs.
    let o = chauffeur(&["sweep", &s, "--out", out.to_str().unwrap(), "--resume", "--shard", "1/3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.starts_with("4 of 4 runs done") && said.contains("8 rows of other shards"), "{said}");
}
