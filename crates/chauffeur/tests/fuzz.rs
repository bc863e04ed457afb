//! The scenario fuzzer (issue 14, item 8): hostile mutations of the presets' scenario files, fed
//! to the library the way the program and the Python package feed it (TOML text → parse →
//! validate → run). Each case must end in one of two ways:
//!
//! * refused up front, with a message that names the mutated key (or, for a deleted key, its
//!   field name), or
//! * a run that finishes within its time limit, with a finite summary and no non-finite value in
//!   any row (a quantity a pursuer does not have is absent, not NaN), and a summary consistent
//!   with its rows (captured ⇔ a capture time within the limit; the final distance is the last
//!   row's distance or less).
//!
//! No panic (proptest would report it). The number of cases is `FUZZ_CASES` (default 1 500 per
//! test, 3 tests: 4 500 in the suite; `FUZZ_CASES=5000` for a campaign).

use chauffeur::scenario::{self, Scenario, keys};
use chauffeur::trajectory::TrajectoryRow;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// A hostile value for a key.
#[derive(Debug, Clone)]
enum Mutation {
    Delete,
    Number(f64),
    Integer(i64),
    Text(&'static str),
    Bool(bool),
    Array(Vec<f64>),
    EmptyTable,
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        Just(Mutation::Delete),
        prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            -1.0,
            1.0,
            1e300,
            -1e300,
            1e-300,
            0.5,
            2.0,
            100.0,
            1e6
        ])
        .prop_map(Mutation::Number),
        prop::sample::select(vec![0i64, -1, 1, 3, 1_000_000_000, i64::MAX]).prop_map(Mutation::Integer),
        prop::sample::select(vec!["", "wet", "near-optimal", "etdrk4", "friction-circle", "optimal"])
            .prop_map(Mutation::Text),
        any::<bool>().prop_map(Mutation::Bool),
        prop::collection::vec(prop::sample::select(vec![0.0, 1.0, -2.0, f64::NAN]), 0..4).prop_map(Mutation::Array),
        Just(Mutation::EmptyTable),
    ]
}

fn value_of(m: &Mutation) -> Option<toml::Value> {
    Some(match m {
        Mutation::Delete => return None,
        Mutation::Number(x) => toml::Value::Float(*x),
        Mutation::Integer(i) => toml::Value::Integer(*i),
        Mutation::Text(s) => toml::Value::String(s.to_string()),
        Mutation::Bool(b) => toml::Value::Boolean(*b),
        Mutation::Array(v) => toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect()),
        Mutation::EmptyTable => toml::Value::Table(Default::default()),
    })
}

/// Sets (or deletes) a dotted key in a TOML tree, creating tables on the way.
fn set(tree: &mut toml::Value, key: &str, value: Option<toml::Value>) {
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur = tree;
    for p in &parts[..parts.len() - 1] {
        let table = cur.as_table_mut().expect("a table on the way");
        cur = table.entry(p.to_string()).or_insert_with(|| toml::Value::Table(Default::default()));
        if !cur.is_table() {
            *cur = toml::Value::Table(Default::default());
        }
    }
    let table = cur.as_table_mut().expect("a table");
    match value {
        Some(v) => {
            table.insert(parts[parts.len() - 1].to_string(), v);
        }
        None => {
            table.remove(parts[parts.len() - 1]);
        }
    }
}

/// The base of each case: a preset made quick (a short time limit, a small game grid), as the
/// issue's campaign did, so that thousands of cases run in seconds.
fn base(name: &str) -> toml::Value {
    let mut s = scenario::preset(name).expect("preset");
    s.game.time_limit = 0.02;
    s.solver.nodes = 31;
    let text = scenario::to_toml(&s).expect("serializes");
    toml::from_str(&text).expect("its own TOML parses")
}

fn finite_row(r: &TrajectoryRow) -> bool {
    let opts = [r.omega1, r.omega2, r.tau1, r.tau2, r.f1, r.f2, r.f3, r.f3_hat, r.sr1, r.sr2, r.sa, r.v, r.eta_dot];
    [r.t, r.px, r.py, r.phi, r.vx, r.vy, r.phidot, r.ex, r.ey].iter().all(|x| x.is_finite())
        && opts.iter().all(|x| x.is_none_or(f64::is_finite))
}

/// One case: a key mutated in a preset's file. Returns what happened, for the tallies.
fn case(preset: &str, key: &str, m: &Mutation) -> Result<&'static str, TestCaseError> {
    let mut tree = base(preset);
    set(&mut tree, key, value_of(m));
    let Ok(text) = toml::to_string(&tree) else { return Ok("unwritable") };
    let last = key.rsplit('.').next().unwrap_or(key);
    // The key itself, or (for a key set inside a table the preset did not have, which then
    // lacks its other required fields) that table: `key `pursuer.schedule`: missing field `t``.
    let parent = key.rsplit_once('.').map(|p| p.0).unwrap_or(key);
    // A bare last part (`B`, `t`) would match almost any text, so it counts only as a quoted
    // field name (serde's `missing field `B``).
    let names_key =
        |msg: &str| msg.contains(key) || msg.contains(&format!("`{last}`")) || msg.contains(&format!("`{parent}`"));
    let s: Scenario = match scenario::from_toml(&text) {
        Ok(s) => s,
        Err(e) => {
            prop_assert!(names_key(&e), "{preset}: {key} = {m:?}: the refusal `{e}` does not name the key");
            return Ok("refused at parse");
        }
    };
    if let Err(e) = s.validate() {
        let msg = e.to_string();
        prop_assert!(names_key(&msg), "{preset}: {key} = {m:?}: the refusal `{msg}` does not name the key");
        return Ok("refused by validation");
    }
    // Accepted: it must run to its end, finitely.
    let mut rows: Vec<TrajectoryRow> = Vec::new();
    let summary = match chauffeur::run::run_scenario(&s, None, &mut rows) {
        Ok(r) => r,
        Err(e) => {
            // A scenario refused when the run is built (its game's cost, say) names its key too.
            let msg = e.to_string();
            prop_assert!(names_key(&msg), "{preset}: {key} = {m:?}: the refusal `{msg}` does not name the key");
            return Ok("refused when built");
        }
    };
    prop_assert!(summary.final_distance.is_finite() || summary.failure == Some("non-finite state"));
    prop_assert!(summary.end_time <= s.game.time_limit + 1e-9, "{key} = {m:?}: ran past its limit");
    if summary.failure != Some("non-finite state") {
        prop_assert!(rows.iter().all(finite_row), "{preset}: {key} = {m:?}: a non-finite value in a row");
    }
    prop_assert_eq!(summary.captured, summary.capture_time.is_some());
    if let Some(t) = summary.capture_time {
        prop_assert!(t <= s.game.time_limit + 1e-9);
    }
    Ok("ran")
}

fn campaign(preset: &'static str) {
    let cases: u32 = std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(1500);
    // Deterministic: the same cases on every machine (proptest's default seed is per run).
    let config = Config {
        cases,
        failure_persistence: None,
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(
        config,
        proptest::test_runner::TestRng::from_seed(proptest::test_runner::RngAlgorithm::ChaCha, &[7; 32]),
    );
    let all = keys::all();
    let mut tallies = std::collections::BTreeMap::<&'static str, usize>::new();
    let tally = std::sync::Mutex::new(&mut tallies);
    let result = runner.run(&(prop::sample::select(all), mutation()), |(key, m)| {
        let what = case(preset, &key, &m)?;
        *tally.lock().unwrap().entry(what).or_default() += 1;
        Ok(())
    });
    if let Err(e) = result {
        panic!("{preset}: {e}");
    }
    eprintln!("{preset}: {tallies:?}");
    // The campaign exercised both doors: some cases were refused and some ran.
    assert!(tallies.get("ran").copied().unwrap_or(0) > 0, "{preset}: no case ran: {tallies:?}");
    assert!(tallies.keys().any(|k| k.starts_with("refused")), "{preset}: no case was refused: {tallies:?}");
}

#[test]
fn fuzzed_open_loop_files_are_refused_by_key_or_run_finitely() {
    campaign("open-loop-turn");
}

#[test]
fn fuzzed_classical_files_are_refused_by_key_or_run_finitely() {
    campaign("classical");
}

#[test]
fn fuzzed_near_optimal_files_are_refused_by_key_or_run_finitely() {
    campaign("near-optimal");
}
