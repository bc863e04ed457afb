//! Constant memory for long runs: the rows stream into trajectory.csv and the
//! run keeps a bounded, thinned set for its figures. Its own test binary, so that the peak
//! memory of the children it waits for is this run's alone.

use std::process::Command;

/// The largest resident set of the children waited for so far, bytes.
fn children_peak_rss() -> u64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) };
    assert_eq!(rc, 0);
    usage.ru_maxrss as u64 * 1024 // kilobytes on Linux
}

#[test]
fn a_long_run_streams_its_rows_in_bounded_memory() {
    let tmp = tempfile::tempdir().unwrap();
    // 600 s of open-loop driving at the default steps (0.1 ms substeps, 1 ms rows): 600 000 rows,
    // which held in memory as before took about 800 MB (a 3600-s run: 4.7 GB).
    let scenario = tmp.path().join("long.toml");
    std::fs::write(
        &scenario,
        "[pursuer]\nkind = \"open-loop\"\n[pursuer.schedule]\nt = [0.0]\ntau1 = [0.3]\ntau2 = [0.2]\n[start]\nevader = [0.0, -50.0]\n[game]\ntime_limit = 600.0\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_chauffeur"))
        .args(["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let peak = children_peak_rss();
    assert!(peak < 100 << 20, "peak resident memory {} MB", peak >> 20);
    // Every row is in the file, in order: one per control period, the last starting 1 ms before
    // the time limit.
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows.len(), 1 + 600_000, "a header and one row per millisecond");
    let t_last: f64 = rows.last().unwrap().split(',').next().unwrap().parse().unwrap();
    assert!((t_last - 599.999).abs() < 1e-6, "{t_last}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["end_time"].as_f64().unwrap(), 600.0);
}
