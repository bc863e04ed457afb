//! `chauffeur sweep` and `chauffeur merge`: studies over scenario parameters.
//!
//! A study file names a base scenario and the parameters to vary by their dotted scenario keys.
//! Every run is built and validated before the first one starts; runs go in parallel (rayon);
//! each finished row is appended to `results.csv` at once, so an interrupted sweep resumes where
//! it stopped (`--resume`); when all are done the file is rewritten sorted by run index
//! (atomically), so its content does not depend on the number of threads or the order of
//! completion. `--shard k/n` runs the indices `i` with `i mod n = k − 1`.

use crate::Failure;
use crate::commands::runtime;
use crate::input::{load_scenario, parse_scenario};
use chauffeur::game::solver::ValueFunction;
use chauffeur::run::{RunStats, run_scenario, solve_game};
use chauffeur::scenario::Scenario;
use indicatif::{ProgressBar, ProgressStyle};
use rand::Rng;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::Deserialize;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// A study file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// The base scenario: a preset name or a scenario file (relative to the study file).
    pub base: String,
    /// How the varied parameters combine: `product` (Cartesian, default) or `zip` (in step).
    #[serde(default)]
    pub combine: Combine,
    /// The parameters to vary.
    pub vary: Vec<Vary>,
}

/// How varied parameters combine.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Combine {
    /// Every combination.
    #[default]
    Product,
    /// The i-th values of all parameters together (equal lengths).
    Zip,
}

/// One varied parameter: exactly one of `values`, `range`, `random`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// Dotted scenario key, e.g. `surface.mu` or `start.evader`.
    pub key: String,
    /// Explicit values (numbers, or arrays such as `[x, y]`).
    pub values: Option<Vec<toml::Value>>,
    /// A linear range, both ends included.
    pub range: Option<Range>,
    /// Seeded uniform random samples.
    pub random: Option<Random>,
}

/// A linear range of numbers.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// First value.
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of values (≥ 1).
    pub count: usize,
}

/// Uniform random samples of a number or a point.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Random {
    /// Lower bounds (a number or one per component).
    pub low: toml::Value,
    /// Upper bounds.
    pub high: toml::Value,
    /// Number of samples (≥ 1).
    pub count: usize,
    /// Seed of the generator (ChaCha8): the same seed gives the same samples everywhere.
    pub seed: u64,
}

fn numbers(v: &toml::Value) -> Option<Vec<f64>> {
    match v {
        toml::Value::Float(x) => Some(vec![*x]),
        toml::Value::Integer(i) => Some(vec![*i as f64]),
        toml::Value::Array(a) => a.iter().map(|x| numbers(x).and_then(|n| (n.len() == 1).then(|| n[0]))).collect(),
        _ => None,
    }
}

impl Vary {
    /// The values of this parameter.
    fn expand(&self) -> Result<Vec<toml::Value>, String> {
        let k = &self.key;
        let given = [self.values.is_some(), self.range.is_some(), self.random.is_some()].iter().filter(|x| **x).count();
        if given != 1 {
            return Err(format!("vary `{k}`: give exactly one of `values`, `range`, `random`"));
        }
        let out: Vec<toml::Value> = if let Some(v) = &self.values {
            v.clone()
        } else if let Some(r) = &self.range {
            if r.count == 0 || !r.start.is_finite() || !r.stop.is_finite() {
                return Err(format!(
                    "vary `{k}`: range needs finite start and stop and count ≥ 1 (count = {})",
                    r.count
                ));
            }
            (0..r.count)
                .map(|i| {
                    let w = if r.count == 1 { 0.0 } else { i as f64 / (r.count - 1) as f64 };
                    // Rounded to 12 significant digits: 0.6, not 0.6000000000000001, in the results.
                    let x = r.start + w * (r.stop - r.start);
                    let scale = 10f64.powi(11 - x.abs().max(1e-300).log10().floor() as i32);
                    toml::Value::Float(if x == 0.0 { 0.0 } else { (x * scale).round() / scale })
                })
                .collect()
        } else {
            let r = self.random.as_ref().expect("one is given");
            let (lo, hi) = (numbers(&r.low), numbers(&r.high));
            let (Some(lo), Some(hi)) = (lo, hi) else {
                return Err(format!("vary `{k}`: random.low and random.high must be numbers or arrays of numbers"));
            };
            if lo.len() != hi.len()
                || r.count == 0
                || lo.iter().zip(&hi).any(|(a, b)| !(a.is_finite() && b.is_finite() && a <= b))
            {
                return Err(format!("vary `{k}`: random needs low ≤ high of equal shape and count ≥ 1"));
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(r.seed);
            let scalar = matches!(r.low, toml::Value::Float(_) | toml::Value::Integer(_));
            (0..r.count)
                .map(|_| {
                    let p: Vec<toml::Value> = lo
                        .iter()
                        .zip(&hi)
                        .map(|(a, b)| toml::Value::Float(a + (b - a) * rng.random::<f64>()))
                        .collect();
                    if scalar { p[0].clone() } else { toml::Value::Array(p) }
                })
                .collect()
        };
        if out.is_empty() {
            return Err(format!("vary `{k}`: no values (an empty list)"));
        }
        Ok(out)
    }
}

/// Sets a dotted key in a TOML table, creating tables on the way.
fn set_key(root: &mut toml::Value, key: &str, value: toml::Value) -> Result<(), String> {
    let mut cur = root;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        let table =
            cur.as_table_mut().ok_or_else(|| format!("key `{key}`: `{}` is not a table", parts[..i].join(".")))?;
        if i + 1 == parts.len() {
            table.insert(p.to_string(), value);
            return Ok(());
        }
        cur = table.entry(p.to_string()).or_insert_with(|| toml::Value::Table(Default::default()));
    }
    Err(format!("key `{key}` is empty"))
}

/// One run of a study: its index, the varied values and the scenario.
#[derive(Debug, Clone)]
pub struct Job {
    /// Run index (0-based).
    pub index: usize,
    /// The varied values, in study order.
    pub values: Vec<toml::Value>,
    /// The scenario.
    pub scenario: Scenario,
}

/// Expands and validates every run of a study (no run happens on a bad study).
pub fn plan(study_path: &Path) -> Result<(Study, Vec<Job>), String> {
    let text = std::fs::read_to_string(study_path).map_err(|e| format!("cannot read {}: {e}", study_path.display()))?;
    let de = toml::Deserializer::new(&text);
    let study: Study = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        format!("{}: key `{path}`: {}", study_path.display(), e.into_inner().message().trim())
    })?;
    if study.vary.is_empty() {
        return Err(format!("{}: `vary` is empty: name at least one parameter", study_path.display()));
    }
    let base_spec = {
        let candidate = study_path.parent().unwrap_or(Path::new(".")).join(&study.base);
        // A file beside the study wins; otherwise the name is a preset (a folder of that name, say
        // an earlier output folder, does not shadow it).
        if candidate.is_file() { candidate.to_string_lossy().into_owned() } else { study.base.clone() }
    };
    let base = load_scenario(&base_spec).map_err(|e| format!("base: {e}"))?;
    let base_toml = toml::Value::try_from(&base).map_err(|e| e.to_string())?;
    let axes: Vec<Vec<toml::Value>> = study.vary.iter().map(|v| v.expand()).collect::<Result<_, _>>()?;
    let combos: Vec<Vec<toml::Value>> = match study.combine {
        Combine::Zip => {
            let n = axes[0].len();
            if let Some((v, a)) = study.vary.iter().zip(&axes).find(|(_, a)| a.len() != n) {
                return Err(format!(
                    "vary `{}`: {} values, but zip needs {n} like `{}`",
                    v.key,
                    a.len(),
                    study.vary[0].key
                ));
            }
            (0..n).map(|i| axes.iter().map(|a| a[i].clone()).collect()).collect()
        }
        Combine::Product => axes.iter().fold(vec![Vec::new()], |acc, axis| {
            acc.iter().flat_map(|c| axis.iter().map(move |v| [c.clone(), vec![v.clone()]].concat())).collect()
        }),
    };
    let mut jobs = Vec::with_capacity(combos.len());
    for (index, values) in combos.into_iter().enumerate() {
        let mut t = base_toml.clone();
        for (v, val) in study.vary.iter().zip(&values) {
            set_key(&mut t, &v.key, val.clone())?;
        }
        let text = toml::to_string(&t).map_err(|e| e.to_string())?;
        let scenario = parse_scenario(&text).map_err(|e| format!("run {index}: {e}"))?;
        scenario.validate().map_err(|e| format!("run {index}: {e}"))?;
        jobs.push(Job { index, values, scenario });
    }
    Ok((study, jobs))
}

fn value_columns(study: &Study, job: &Job) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (v, val) in study.vary.iter().zip(&job.values) {
        match numbers(val) {
            Some(n) if n.len() > 1 || matches!(val, toml::Value::Array(_)) => {
                for (i, x) in n.iter().enumerate() {
                    out.push((format!("{}[{i}]", v.key), format!("{x}")));
                }
            }
            Some(n) => out.push((v.key.clone(), format!("{}", n[0]))),
            None => out.push((v.key.clone(), val.to_string().trim_matches('"').to_string())),
        }
    }
    out
}

const RESULT_COLUMNS: [&str; 6] =
    ["captured", "capture_time", "final_distance", "peak_traction_ratio", "saturation_time", "failure"];

fn header(study: &Study, jobs: &[Job]) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    if let Some(j) = jobs.first() {
        h.extend(value_columns(study, j).into_iter().map(|c| c.0));
    }
    h.extend(RESULT_COLUMNS.iter().map(|s| s.to_string()));
    h
}

/// Runs one job; the game comes from the cache.
fn run_job(study: &Study, job: &Job, games: &HashMap<String, Arc<ValueFunction>>) -> Vec<String> {
    let s = &job.scenario;
    let value = s.needs_game().then(|| games.get(&game_key(s)).cloned()).flatten();
    let mut stats = RunStats::for_scenario(s);
    let mut row = vec![job.index.to_string()];
    row.extend(value_columns(study, job).into_iter().map(|c| c.1));
    match run_scenario(s, value, &mut stats) {
        Ok(r) => {
            row.push(r.captured.to_string());
            row.push(r.capture_time.map(|t| format!("{t}")).unwrap_or_default());
            row.push(format!("{}", r.final_distance));
            row.push(format!("{}", stats.peak_traction_ratio));
            row.push(format!("{}", stats.saturation_time));
            row.push(r.failure.unwrap_or_default().to_string());
        }
        Err(e) => {
            row.extend(["false".into(), String::new(), String::new(), String::new(), String::new(), e.to_string()]);
        }
    }
    row
}

fn game_key(s: &Scenario) -> String {
    format!("{:?}|{:?}", s.game_params(), s.solver)
}

/// Parses `--shard k/n`.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("`{s}` is not a shard k/n with 1 ≤ k ≤ n");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if k >= 1 && k <= n { Ok((k, n)) } else { Err(bad()) }
}

/// Rows of a results file keyed by run index.
type Rows = BTreeMap<usize, Vec<String>>;

/// Reads a results file: header and rows keyed by index.
fn read_results(path: &Path) -> Result<(Vec<String>, Rows), String> {
    let mut r =
        csv::ReaderBuilder::new().flexible(false).from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let header: Vec<String> = r.headers().map_err(|e| e.to_string())?.iter().map(String::from).collect();
    if header.first().map(String::as_str) != Some("index") {
        return Err(format!("{}: not a sweep results file (first column must be `index`)", path.display()));
    }
    let mut rows = BTreeMap::new();
    for rec in r.records() {
        // A row cut short by an interruption is dropped and rerun.
        let Ok(rec) = rec else { continue };
        let Ok(i) = rec[0].parse::<usize>() else { continue };
        rows.insert(i, rec.iter().map(String::from).collect());
    }
    Ok((header, rows))
}

fn write_sorted(path: &Path, header: &[String], rows: &BTreeMap<usize, Vec<String>>) -> Result<(), String> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let tmp = tempfile::NamedTempFile::new_in(dir).map_err(|e| e.to_string())?;
    {
        let mut w = csv::Writer::from_writer(tmp.as_file());
        w.write_record(header).map_err(|e| e.to_string())?;
        for r in rows.values() {
            w.write_record(r).map_err(|e| e.to_string())?;
        }
        w.flush().map_err(|e| e.to_string())?;
    }
    tmp.persist(path).map_err(|e| e.to_string())?;
    Ok(())
}

/// Options of `chauffeur sweep`.
#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// The study file (TOML).
    pub study: PathBuf,
    /// Output folder (results.csv inside).
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Continue an interrupted sweep: keep the rows already in results.csv, run the rest.
    #[arg(long)]
    pub resume: bool,
    /// Run only the k-th of n disjoint parts ("k/n", 1 ≤ k ≤ n).
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// A saved classical game (`chauffeur value` writes game.npz): runs whose game and solver
    /// keys match it use it instead of solving; other games are solved as usual.
    #[arg(long)]
    pub game: Option<PathBuf>,
    /// Stop after this many new runs (to test resuming; the file stays resumable).
    #[arg(long, hide = true)]
    pub stop_after: Option<usize>,
}

/// `chauffeur sweep`.
pub fn sweep(a: &SweepArgs) -> Result<(), Failure> {
    let (study, jobs) = plan(&a.study).map_err(Failure::Input)?;
    let jobs: Vec<Job> = match a.shard {
        Some((k, n)) => jobs.into_iter().filter(|j| j.index % n == k - 1).collect(),
        None => jobs,
    };
    let header = header(&study, &jobs);
    std::fs::create_dir_all(&a.out).map_err(|e| runtime(format!("{}: {e}", a.out.display())))?;
    let path = a.out.join("results.csv");
    let mut done: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    if a.resume && path.exists() {
        let (h, rows) = read_results(&path).map_err(Failure::Input)?;
        if h != header {
            return Err(Failure::Input(format!(
                "{}: its columns do not match this study; cannot resume",
                path.display()
            )));
        }
        done = rows;
    }
    // Start the file afresh with the rows kept, so appends follow a complete header and rows.
    write_sorted(&path, &header, &done).map_err(runtime)?;
    let pending: Vec<&Job> = jobs.iter().filter(|j| !done.contains_key(&j.index)).collect();
    let pending: Vec<&Job> = match a.stop_after {
        Some(n) => pending.into_iter().take(n).collect(),
        None => pending,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
        .map_err(|e| runtime(e.to_string()))?;
    // Solve each distinct game once, up front (a saved game that matches is not solved again).
    let saved = a.game.as_deref().map(crate::input::load_game).transpose().map_err(Failure::Input)?;
    let keys: BTreeSet<String> = pending
        .iter()
        .filter(|j| j.scenario.needs_game())
        .filter(|j| saved.as_ref().is_none_or(|v| chauffeur::run::check_game(&j.scenario, v).is_err()))
        .map(|j| game_key(&j.scenario))
        .collect();
    let firsts: Vec<&Job> =
        keys.iter().filter_map(|k| pending.iter().find(|j| &game_key(&j.scenario) == k).copied()).collect();
    if !firsts.is_empty() {
        eprintln!("solving {} classical game(s)…", firsts.len());
    }
    let mut games: HashMap<String, Arc<ValueFunction>> = pool
        .install(|| {
            firsts.iter().map(|j| solve_game(&j.scenario).map(|v| (game_key(&j.scenario), v))).collect::<Result<_, _>>()
        })
        .map_err(|e| Failure::Input(e.to_string()))?;
    if let Some(v) = saved {
        for j in
            pending.iter().filter(|j| j.scenario.needs_game() && chauffeur::run::check_game(&j.scenario, &v).is_ok())
        {
            games.entry(game_key(&j.scenario)).or_insert_with(|| v.clone());
        }
    }
    let bar = ProgressBar::new(pending.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {per_sec}, {eta} left")
            .map_err(|e| runtime(e.to_string()))?,
    );
    let file = std::fs::OpenOptions::new().append(true).open(&path).map_err(|e| runtime(e.to_string()))?;
    let writer = Mutex::new(csv::WriterBuilder::new().has_headers(false).from_writer(file));
    let results: Vec<Vec<String>> = pool.install(|| {
        pending
            .par_iter()
            .map(|job| {
                let row = run_job(&study, job, &games);
                if let Ok(mut w) = writer.lock() {
                    // Appended and flushed at once: an interruption loses at most the runs in flight.
                    let _ = w.write_record(&row).and_then(|_| w.flush().map_err(csv::Error::from));
                }
                bar.inc(1);
                row
            })
            .collect()
    });
    bar.finish_and_clear();
    drop(writer);
    for r in results {
        if let Ok(i) = r[0].parse::<usize>() {
            done.insert(i, r);
        }
    }
    write_sorted(&path, &header, &done).map_err(runtime)?;
    let captured = done.values().filter(|r| r.get(header.len() - 6).map(String::as_str) == Some("true")).count();
    println!("{} of {} runs done ({captured} captured); results in {}", done.len(), jobs.len(), path.display());
    std::io::stdout().flush().ok();
    Ok(())
}

/// Options of `chauffeur merge`.
#[derive(Debug, Clone, clap::Args)]
pub struct MergeArgs {
    /// The shards' results files.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The merged file.
    #[arg(long, default_value = "out/sweep/results.csv")]
    pub out: PathBuf,
}

/// `chauffeur merge`.
pub fn merge(a: &MergeArgs) -> Result<(), Failure> {
    let mut header: Option<Vec<String>> = None;
    let mut rows = BTreeMap::new();
    for p in &a.parts {
        let (h, r) = read_results(p).map_err(Failure::Input)?;
        match &header {
            Some(h0) if *h0 != h => {
                return Err(Failure::Input(format!(
                    "{}: its columns differ from {}",
                    p.display(),
                    a.parts[0].display()
                )));
            }
            _ => header = Some(h),
        }
        for (i, row) in r {
            if let Some(old) = rows.insert(i, row.clone())
                && old != row
            {
                return Err(Failure::Input(format!("run {i} appears twice with different results ({})", p.display())));
            }
        }
    }
    let header = header.unwrap_or_default();
    if let Some(parent) = a.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| runtime(e.to_string()))?;
    }
    write_sorted(&a.out, &header, &rows).map_err(runtime)?;
    println!("merged {} runs from {} files into {}", rows.len(), a.parts.len(), a.out.display());
    Ok(())
}

/// Options of `chauffeur plot results`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotResultsArgs {
    /// A sweep's results.csv.
    pub results: PathBuf,
    /// Column for the x axis (a varied key).
    #[arg(long)]
    pub x: String,
    /// Column for the y axis.
    #[arg(long, default_value = "capture_time")]
    pub y: String,
    /// Columns whose values make separate curves (repeatable).
    #[arg(long)]
    pub series: Vec<String>,
    /// Output folder (results.svg, results.png).
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
}

/// `chauffeur plot results`: one curve per combination of the `--series` columns; runs that did
/// not capture leave a gap.
/// An axis label with its unit for a results column: the result columns and the common scenario
/// keys by name, any other key as itself (its unit is the scenario's SI unit).
fn axis_label(key: &str) -> String {
    let known = match key {
        "capture_time" => "capture time (s)",
        "final_distance" => "final distance |PE| (m)",
        "saturation_time" => "time with a torque at its bound (s)",
        "peak_traction_ratio" => "peak |F3| over the traction peak μ·M·g (–)",
        "surface.mu" => "friction coefficient μ (–)",
        "evader.speed" => "evader speed w2 (m/s)",
        "game.pursuer_speed" => "pursuer speed w1 (m/s)",
        "game.turn_radius" => "turning radius R (m)",
        "game.capture_radius" => "capture radius l (m)",
        "pursuer.torque_limit" => "torque bound (N·m)",
        "start.evader[0]" => "evader start x (m)",
        "start.evader[1]" => "evader start y (m)",
        "start.speed" => "initial speed (m/s)",
        _ => return format!("{key} (SI units)"),
    };
    known.to_string()
}

pub fn plot_results(a: &PlotResultsArgs) -> Result<(), Failure> {
    use crate::figures::{Chart, Series, Stroke, palette};
    let (header, rows) = read_results(&a.results).map_err(Failure::Input)?;
    let col = |name: &str| {
        header.iter().position(|h| h == name).ok_or_else(|| {
            Failure::Input(format!("{}: no column `{name}` (columns: {})", a.results.display(), header.join(", ")))
        })
    };
    let (ix, iy) = (col(&a.x)?, col(&a.y)?);
    let groups: Vec<usize> = a.series.iter().map(|s| col(s)).collect::<Result<_, _>>()?;
    let mut curves: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for r in rows.values() {
        let short = |h: &str| h.rsplit('.').next().unwrap_or(h).to_string();
        let label = groups.iter().map(|&g| format!("{} = {}", short(&header[g]), r[g])).collect::<Vec<_>>().join(", ");
        let (Ok(x), y) = (r[ix].parse::<f64>(), r[iy].parse::<f64>().unwrap_or(f64::NAN)) else { continue };
        curves.entry(label).or_default().push((x, y));
    }
    let colors = [palette::BLUE, palette::RED, palette::GREEN, palette::ORANGE, palette::GREY];
    let strokes = [Stroke::Solid, Stroke::Dashed, Stroke::Points];
    let (lx, ly) = (axis_label(&a.x), axis_label(&a.y));
    let mut chart = Chart::new(format!("{} against {}", a.y, a.x), lx, ly);
    for (k, (label, mut pts)) in curves.into_iter().enumerate() {
        pts.sort_by(|p, q| p.0.total_cmp(&q.0));
        chart =
            chart.with(Series::new(label, pts, colors[k % colors.len()], strokes[(k / colors.len()) % strokes.len()]));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| runtime(e.to_string()))?;
    let staged = crate::output::OutputDir::new(&a.out.join(".plot")).map_err(runtime)?;
    chart.save(staged.path(), "results").map_err(runtime)?;
    for f in ["results.svg", "results.png"] {
        std::fs::rename(staged.path().join(f), a.out.join(f)).map_err(|e| runtime(e.to_string()))?;
    }
    println!("figure written to {}", a.out.join("results.svg").display());
    Ok(())
}
