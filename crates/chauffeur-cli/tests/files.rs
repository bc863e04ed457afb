//! Outputs that cannot be lost or mixed: output folders replaced whole or
//! refused, staging folders swept after a kill, results files that are never truncated by
//! accident, resumed only by their own study, and merged only when complete.

use std::path::Path;
use std::process::{Command, Output, Stdio};

fn chauffeur(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_chauffeur")).args(args).output().expect("the program runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn a_folder_of_another_run_is_replaced_whole_and_a_foreign_one_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = chauffeur(&["run", "classical", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("fig1_paths.svg").is_file());
    // A second run of another kind into the same folder: the old run's figure is gone.
    let o = chauffeur(&["run", "open-loop-turn", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("fig1_paths.svg").exists(), "no figure of the first run is left: {:?}", names(&out));
    assert!(out.join("paths.svg").is_file());
    // A folder of the user's own files is refused, untouched …
    let mine = tmp.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "keep me").unwrap();
    let o = chauffeur(&["run", "open-loop-turn", "--out", mine.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("--replace"), "{}", stderr(&o));
    assert_eq!(names(&mine), ["notes.txt"]);
    // … unless asked, and then replaced whole.
    let o = chauffeur(&["run", "open-loop-turn", "--out", mine.to_str().unwrap(), "--replace"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!mine.join("notes.txt").exists() && mine.join("summary.json").is_file());
    // No staging folder is left beside them.
    assert!(names(tmp.path()).iter().all(|n| !n.starts_with(".chauffeur")), "{:?}", names(tmp.path()));
}

/// Starts a run that takes seconds (an 801² game) into `out` and waits until its staging folder
/// exists (it is made before the game is solved).
fn start_long_run(dir: &Path, out: &Path) -> std::process::Child {
    let scenario = dir.join("long.toml");
    std::fs::write(&scenario, "[pursuer]\nkind = \"near-optimal\"\n[solver]\nnodes = 801\n").unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_chauffeur"))
        .args(["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .stderr(Stdio::null())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while staged(dir) == 0 && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child
}

fn staged(dir: &Path) -> usize {
    names(dir).into_iter().filter(|n| n.starts_with(".chauffeur-staging-")).count()
}

#[test]
fn an_interrupted_run_removes_its_staging_folder_and_a_killed_one_s_is_swept_by_the_next_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    // SIGTERM (as SIGINT): the program removes its staging folder and exits with 130.
    let mut child = start_long_run(tmp.path(), &out);
    assert_eq!(staged(tmp.path()), 1);
    let k = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(k.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    assert_eq!(staged(tmp.path()), 0, "removed on SIGTERM: {:?}", names(tmp.path()));
    assert!(!out.exists());
    // kill -9 leaves it; the next run writing beside it sweeps it.
    let mut child = start_long_run(tmp.path(), &out);
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(staged(tmp.path()), 1, "the killed run left its staging folder (the case to sweep)");
    let o = chauffeur(&["run", "open-loop-turn", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(staged(tmp.path()), 0, "swept: {:?}", names(tmp.path()));
}

const STUDY: &str = r#"
base = "near-optimal"
[[vary]]
key = "solver.nodes"
values = [101]
[[vary]]
key = "surface.mu"
values = [0.3, 0.5, 0.7]
"#;

#[test]
fn a_results_file_is_kept_resumed_by_its_own_study_only_and_merged_only_when_complete() {
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("study.toml");
    std::fs::write(&study, STUDY).unwrap();
    let (s, out) = (study.to_str().unwrap(), tmp.path().join("sweep"));
    let o = chauffeur(&["sweep", s, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let results = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert!(out.join("results.study.json").is_file());
    // Again without --resume: refused, the file untouched.
    let o = chauffeur(&["sweep", s, "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--resume") && stderr(&o).contains("--overwrite"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(out.join("results.csv")).unwrap(), results);
    // The study edited, then resumed: refused (its rows are not this study's).
    std::fs::write(&study, STUDY.replace("0.7]", "0.9]")).unwrap();
    let o = chauffeur(&["sweep", s, "--out", out.to_str().unwrap(), "--resume"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("another study"), "{}", stderr(&o));
    // --overwrite starts afresh.
    let o = chauffeur(&["sweep", s, "--out", out.to_str().unwrap(), "--overwrite"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(out.join("results.csv")).unwrap().contains(",0.9,"));

    // Two shards of three: merge refuses the incomplete set, naming the missing runs.
    std::fs::write(&study, STUDY).unwrap();
    let part = |k: usize| tmp.path().join(format!("part{k}"));
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let o = chauffeur(&["sweep", s, "--out", part(k).to_str().unwrap(), "--shard", &shard]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let csv = |k: usize| part(k).join("results.csv").to_string_lossy().into_owned();
    let merged = tmp.path().join("merged.csv");
    let o = chauffeur(&["merge", &csv(1), &csv(2), "--out", merged.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("missing: 2"), "{}", stderr(&o));
    assert!(!merged.exists());
    let o = chauffeur(&["merge", &csv(1), &csv(2), &csv(3), "--out", merged.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&merged).unwrap(), results);
    // A part of another study is refused.
    let other = tmp.path().join("other.toml");
    std::fs::write(&other, STUDY.replace("0.5,", "0.4,")).unwrap();
    let o = chauffeur(&["sweep", other.to_str().unwrap(), "--out", part(9).to_str().unwrap(), "--shard", "3/3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = chauffeur(&["merge", &csv(1), &csv(2), &csv(9), "--out", merged.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("another study"), "{}", stderr(&o));
    // A malformed row (two fields) is refused by its line.
    let bad = std::fs::read_to_string(csv(3)).unwrap() + "2,true\n";
    std::fs::write(csv(3), bad).unwrap();
    let o = chauffeur(&["merge", &csv(1), &csv(2), &csv(3), "--out", merged.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("line "), "{}", stderr(&o));
}
