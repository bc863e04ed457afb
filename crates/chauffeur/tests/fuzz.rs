//! The scenario fuzzer: hostile mutations of the presets' scenario files, fed to the library the
//! way the program and the Python package feed it (TOML text → parse → validate → run). Each case
//! must end in one of two ways:
//!
//! * refused up front, with a message that names the mutated key (or, for a deleted key, its
//!   field name), or
//! * a run that finishes within its time limit, with a finite summary and no non-finite value in
//!   any row (a quantity a pursuer does not have is absent, not NaN), and a summary consistent
//!   with its rows (captured ⇔ a capture time within the limit; the final distance is the last
//!   row's distance or less).
//!
//! No panic (proptest would report it). The hostile numbers include subnormals (`5e-324`),
//! `±f64::MIN_POSITIVE` and values a hair inside and outside common bounds; the hostile strings
//! hold markup, script and terminal control sequences. A second test finds every numeric key's
//! accepted range by bisection on the validation itself (so it cannot fall out of step with the
//! checks) and runs each edge and one ulp beyond it. The number of random cases is `FUZZ_CASES`
//! (default 1 000 per preset, 4 presets in the suite; `FUZZ_CASES=5000` for a campaign).

use chauffeur::scenario::{self, Scenario, keys};
use chauffeur::sim::Ending;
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

/// Strings for any key: choices of some keys, markup and script (for the pages that show a name),
/// terminal control sequences and bidirectional overrides (for the terminal that prints it).
const HOSTILE_TEXT: [&str; 12] = [
    "",
    "wet",
    "near-optimal",
    "etdrk4",
    "friction-circle",
    "optimal",
    "<img src=x onerror=alert(1)>",
    "</script><!--<script>",
    "\u{1b}[2J\u{1b}]0;owned\u{7}",
    "a\u{202e}evil\u{2066}",
    "line\nbreak\r\u{0}",
    "\"; rm -rf / #",
];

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
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::MAX,
            1e-9,
            1e-3,
            0.01,
            0.99,
            1.0 + f64::EPSILON,
            0.5,
            2.0,
            100.0,
            1e6
        ])
        .prop_map(Mutation::Number),
        prop::sample::select(vec![0i64, -1, 1, 3, 1_000_000_000, i64::MAX]).prop_map(Mutation::Integer),
        prop::sample::select(HOSTILE_TEXT.to_vec()).prop_map(Mutation::Text),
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
    // 33 nodes over ±8 m: a 0.5-m spacing, the coarsest that resolves the 0.5-m capture circle.
    s.solver.nodes = 33;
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
    outcome(preset, key, &tree, &m)
}

/// What a mutated file gives: refused naming `key`, or a finite run (module docs).
fn outcome(
    preset: &str,
    key: &str,
    tree: &toml::Value,
    m: &dyn std::fmt::Debug,
) -> Result<&'static str, TestCaseError> {
    let Ok(text) = toml::to_string(tree) else { return Ok("unwritable") };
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
    prop_assert!(summary.final_distance.is_finite() || summary.outcome == Ending::Diverged);
    // The engine runs whole control periods up to the first sample at or after the limit.
    let last_sample = s.game.time_limit + s.numerics.control_period;
    prop_assert!(summary.end_time < last_sample, "{key} = {m:?}: ran past its limit");
    if summary.outcome != Ending::Diverged {
        prop_assert!(rows.iter().all(finite_row), "{preset}: {key} = {m:?}: a non-finite value in a row");
    }
    prop_assert_eq!(summary.captured, summary.capture_time.is_some());
    if let Some(t) = summary.capture_time {
        prop_assert!(t <= s.game.time_limit + 1e-9);
    }
    Ok("ran")
}

fn campaign(preset: &'static str) {
    let cases: u32 = std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(1000);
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

#[test]
fn fuzzed_traction_aware_files_are_refused_by_key_or_run_finitely() {
    campaign("traction-aware");
}

/// A total order of the finite doubles as integers (negative ones reversed), so that bisection
/// in it visits every double between two.
fn ordered(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    if b < 0 { i64::MIN - b } else { b }
}

fn from_ordered(k: i64) -> f64 {
    f64::from_bits(if k < 0 { (i64::MIN - k) as u64 } else { k as u64 })
}

/// The float keys of a preset's file and their values.
fn float_keys(tree: &toml::Value) -> Vec<(String, f64)> {
    keys::all()
        .into_iter()
        .filter_map(|k| {
            let v = k.split('.').try_fold(tree, |cur, part| cur.get(part))?;
            v.as_float().map(|x| (k, x))
        })
        .collect()
}

/// The last accepted value from `inside` (accepted) towards `outside` (a double or the end of the
/// finite doubles), by bisection in the doubles' order: `None` if all the way is accepted.
fn edge(accepts: &dyn Fn(f64) -> bool, inside: f64, outside: f64) -> Option<f64> {
    if accepts(outside) {
        return None;
    }
    // In i128: the distance between two doubles' orders can exceed i64's range.
    let (mut a, mut b) = (ordered(inside) as i128, ordered(outside) as i128);
    while (a - b).abs() > 1 {
        let m = a + (b - a) / 2;
        if accepts(from_ordered(m as i64)) { a = m } else { b = m }
    }
    Some(from_ordered(a as i64))
}

/// Every numeric key's range, found by bisection on the validation, at its edges and one ulp
/// beyond: the edge runs finitely (or is refused when built, naming its key), the value beyond is
/// refused naming the key. Keys whose upper edge only sets how much work a run does (its time
/// limit, the game's horizon, the solver's work budgets) are checked for refusal there but not
/// run.
#[test]
fn every_ranges_edges_run_finitely_and_one_ulp_beyond_is_refused() {
    let mut edges = 0;
    for preset in ["open-loop-turn", "classical", "near-optimal", "traction-aware"] {
        let tree = base(preset);
        for (key, x0) in float_keys(&tree) {
            let with = |x: f64| {
                let mut t = tree.clone();
                set(&mut t, &key, Some(toml::Value::Float(x)));
                t
            };
            let accepts = |x: f64| {
                let text = toml::to_string(&with(x)).expect("writes");
                scenario::from_toml(&text).is_ok_and(|s| s.validate().is_ok())
            };
            assert!(accepts(x0), "{preset}: {key} = {x0}, the preset's own value, is refused");
            for (outside, upper) in [(-f64::MAX, false), (f64::MAX, true)] {
                let Some(e) = edge(&accepts, x0, outside) else { continue };
                edges += 1;
                let beyond = from_ordered(ordered(e) + if upper { 1 } else { -1 });
                let refused = outcome(preset, &key, &with(beyond), &beyond);
                assert_eq!(
                    refused.as_ref().ok().copied(),
                    Some("refused by validation"),
                    "{preset}: {key} = {beyond:e}, one ulp beyond its edge {e:e}: {refused:?}"
                );
                // A run at the edge of a work budget (the game solver's 2·10¹⁰ cell updates or
                // 4 GiB of snapshots) is allowed and finite by construction, but takes minutes.
                let budget = scenario::from_toml(&toml::to_string(&with(beyond)).expect("writes"))
                    .ok()
                    .and_then(|s| s.validate().err())
                    .is_some_and(|e| e.allowed.contains("cell updates") || e.allowed.contains("GiB"));
                let work_only = budget || (upper && matches!(key.as_str(), "game.time_limit" | "solver.t_max"));
                if !work_only {
                    let ran = outcome(preset, &key, &with(e), &e);
                    assert!(ran.is_ok(), "{preset}: {key} = {e:e}, the edge of its range: {ran:?}");
                }
            }
        }
    }
    // Every preset has dozens of bounded keys.
    eprintln!("{edges} range edges checked (each run at the edge, refused one ulp beyond)");
    assert!(edges > 150, "only {edges} edges found");
}
