//! `chauffeur sweep` and `chauffeur merge`: studies over scenario parameters.
//!
//! A study file names a base scenario and the parameters to vary by their dotted scenario keys.
//! Every run is built and validated before the first one starts; runs go in parallel (rayon);
//! each finished row is appended to `results.csv` at once, so an interrupted sweep resumes where
//! it stopped (`--resume`); when all are done the file is rewritten sorted by run index
//! (atomically), so its content does not depend on the number of threads or the order of
//! completion. `--shard k/n` runs the indices `i` with `i mod n = k − 1`.

use crate::error::Failure;
use crate::error::runtime;
use crate::input::load_scenario;
use chauffeur::study::{Games, Job, Study, header, row, run_job};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Reads a study file and expands and validates every run (no run happens on a bad study). The
/// base is a scenario file beside the study, or else a preset name.
pub fn plan(study_path: &Path) -> Result<(Study, chauffeur::scenario::Scenario, Vec<Job>), String> {
    let text = crate::input::read_text(study_path, crate::input::MAX_TEXT_FILE)?;
    let study: Study = chauffeur::scenario::parse_toml(&text).map_err(|e| format!("{}: {e}", study_path.display()))?;
    let base_spec = {
        let candidate = study_path.parent().unwrap_or(Path::new(".")).join(&study.base);
        // A file beside the study wins; otherwise the name is a preset (a folder of that name, say
        // an earlier output folder, does not shadow it).
        if candidate.is_file() { candidate.to_string_lossy().into_owned() } else { study.base.clone() }
    };
    let base = load_scenario(&base_spec).map_err(|e| format!("base: {e}"))?;
    let jobs = study.expand(&base).map_err(|e| format!("{}: {e}", study_path.display()))?;
    Ok((study, base, jobs))
}

/// Parses `--threads`: 1 to 1024 (each thread has its own stack; more than the machine's cores
/// only slows a sweep down).
pub fn parse_threads(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if (1..=1024).contains(&n) => Ok(n),
        _ => Err(format!("`{s}` is not a number of threads in [1, 1024]")),
    }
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

/// Reads a results file: header and rows keyed by index. A malformed row is refused with its
/// line, except (with `tolerate_cut_tail`, for `--resume`) a last row cut short by an
/// interruption, which is dropped and run again.
fn read_results(path: &Path, tolerate_cut_tail: bool) -> Result<(Vec<String>, Rows), String> {
    let mut r =
        csv::ReaderBuilder::new().flexible(true).from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let header: Vec<String> = r.headers().map_err(|e| e.to_string())?.iter().map(String::from).collect();
    if header.first().map(String::as_str) != Some("index") {
        return Err(format!("{}: not a sweep results file (first column must be `index`)", path.display()));
    }
    let records: Vec<_> = r.records().collect();
    let last = records.len().saturating_sub(1);
    let mut rows = BTreeMap::new();
    for (k, rec) in records.into_iter().enumerate() {
        let line = k + 2;
        let parsed = rec.map_err(|e| e.to_string()).and_then(|rec| {
            if rec.len() != header.len() {
                return Err(format!("{} fields, the header has {}", rec.len(), header.len()));
            }
            let i = rec[0].parse::<usize>().map_err(|_| format!("index `{}` is not a run number", &rec[0]))?;
            Ok((i, rec.iter().map(String::from).collect::<Vec<String>>()))
        });
        match parsed {
            Ok((i, row)) => {
                if let Some(old) = rows.insert(i, row.clone())
                    && old != row
                {
                    return Err(format!(
                        "{} line {line}: run {i} appears twice with different results",
                        path.display()
                    ));
                }
            }
            Err(_) if tolerate_cut_tail && k == last => {}
            Err(e) => return Err(format!("{} line {line}: malformed row: {e}", path.display())),
        }
    }
    Ok((header, rows))
}

/// What a results file was made from, kept beside it (`results.study.json`): `--resume` and
/// `merge` check it, so that rows of another study are never kept or joined.
/// (Its `provenance`, who made it and when, is written beside these fields and not read.)
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct MadeFrom {
    /// The study, as read.
    study: Study,
    /// The base scenario, resolved.
    base: chauffeur::scenario::Scenario,
    /// Runs of the whole study (before sharding).
    runs: usize,
}

impl MadeFrom {
    fn same_study(&self, other: &Self) -> bool {
        (&self.study, &self.base, self.runs) == (&other.study, &other.base, other.runs)
    }
}

fn side_file(results: &Path) -> PathBuf {
    results.with_extension("study.json")
}

fn read_made_from(results: &Path) -> Result<MadeFrom, String> {
    let side = side_file(results);
    let text = std::fs::read_to_string(&side)
        .map_err(|e| format!("{}: {e} (it records which study {} was made from)", side.display(), results.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", side.display()))
}

fn write_made_from(results: &Path, p: &MadeFrom) -> Result<(), String> {
    let side = side_file(results);
    let dir = side.parent().unwrap_or(Path::new("."));
    let tmp = tempfile::NamedTempFile::new_in(dir).map_err(|e| e.to_string())?;
    // Also who made it and when (`provenance`: not compared on resume or merge).
    let text = serde_json::to_string_pretty(&crate::output::with_provenance(p)?).map_err(|e| e.to_string())?;
    std::fs::write(tmp.path(), text + "\n").map_err(|e| e.to_string())?;
    tmp.persist(&side).map_err(|e| e.to_string())?;
    Ok(())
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
    /// Continue an interrupted sweep: keep the rows already in results.csv, run the rest (the
    /// study must be the one the file was made from: results.study.json says).
    #[arg(long, conflicts_with = "overwrite")]
    pub resume: bool,
    /// Start afresh over an existing results.csv (without this or --resume it is refused).
    #[arg(long)]
    pub overwrite: bool,
    /// Run only the k-th of n disjoint parts ("k/n", 1 ≤ k ≤ n).
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Worker threads (default: all cores), 1 to 1024.
    #[arg(long, value_parser = parse_threads)]
    pub threads: Option<usize>,
    /// A saved game (`chauffeur value` writes game.npz): runs whose game it is use it instead
    /// of solving (the classical game: matching game and solver keys; the game under the
    /// traction limit, `value --game traction`: traction-optimal runs with its limits); other
    /// games are solved as usual.
    #[arg(long)]
    pub game: Option<PathBuf>,
    /// Stop after this many new runs (to test resuming; the file stays resumable).
    #[arg(long, hide = true)]
    pub stop_after: Option<usize>,
}

/// `chauffeur sweep`.
pub fn sweep(a: &SweepArgs) -> Result<(), Failure> {
    let (study, base, jobs) = plan(&a.study).map_err(Failure::Input)?;
    let made_from_now = MadeFrom { study: study.clone(), base, runs: jobs.len() };
    let jobs: Vec<Job> = match a.shard {
        Some((k, n)) => jobs.into_iter().filter(|j| j.index % n == k - 1).collect(),
        None => jobs,
    };
    let header = header(&study, &jobs);
    let path = a.out.join("results.csv");
    // One writer per folder, from before the folder is read to the last row written.
    let lock = crate::output::SweepLock::acquire(&a.out).map_err(runtime)?;
    let mut done: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    if path.exists() {
        if a.resume {
            let made_from = read_made_from(&path).map_err(|e| Failure::Input(format!("cannot resume: {e}")))?;
            if !made_from.same_study(&made_from_now) {
                return Err(Failure::Input(format!(
                    "{}: it was made from another study or base scenario than {} (see {}); cannot resume: pass --overwrite to start afresh, or another --out",
                    path.display(),
                    a.study.display(),
                    side_file(&path).display()
                )));
            }
            let (h, rows) = read_results(&path, true).map_err(Failure::Input)?;
            if h != header {
                return Err(Failure::Input(format!(
                    "{}: its columns do not match this study; cannot resume",
                    path.display()
                )));
            }
            done = rows;
        } else if !a.overwrite {
            return Err(Failure::Input(format!(
                "{} exists: pass --resume to continue it, --overwrite to start afresh, or another --out",
                path.display()
            )));
        }
    }
    let pending: Vec<&Job> = jobs.iter().filter(|j| !done.contains_key(&j.index)).collect();
    let pending: Vec<&Job> = match a.stop_after {
        Some(n) => pending.into_iter().take(n).collect(),
        None => pending,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
        .map_err(|e| runtime(e.to_string()))?;
    // Solve each distinct game once, up front (a saved game that matches is not solved again),
    // before any file is written: a study whose game cannot be solved leaves nothing.
    let mut games = Games::default();
    if let Some(path) = a.game.as_deref() {
        match crate::input::load_any_game(path).map_err(Failure::Input)? {
            crate::input::SavedGame::Classical(saved) => games.offer(&saved, pending.iter().copied()),
            crate::input::SavedGame::Traction(saved) => games.offer_traction(&saved, pending.iter().copied()),
        };
    }
    let missing = games.missing(pending.iter().copied()).len();
    if missing > 0 {
        eprintln!("solving {missing} classical game(s)…");
    }
    pool.install(|| games.solve_missing(pending.iter().copied())).map_err(|e| Failure::Input(e.to_string()))?;
    write_made_from(&path, &made_from_now).map_err(runtime)?;
    // Start the file afresh with the rows kept, so appends follow a complete header and rows.
    write_sorted(&path, &header, &done).map_err(runtime)?;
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
                let row = row(&study, job, &run_job(job, &games));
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
    let at = header.len() - chauffeur::study::RESULT_COLUMNS.len();
    // This sweep's runs (a shard's, where the file holds other shards' rows too).
    let mine: Vec<&Vec<String>> = jobs.iter().filter_map(|j| done.get(&j.index)).collect();
    let captured = mine.iter().filter(|r| r.get(at).and_then(|x| x.parse::<bool>().ok()) == Some(true)).count();
    let others = done.len() - mine.len();
    let also = if others > 0 { format!(" (the file holds {others} rows of other shards too)") } else { String::new() };
    println!(
        "{} of {} runs done ({captured} captured); results in {}{also}",
        mine.len(),
        jobs.len(),
        crate::terminal::shown(path.display())
    );
    std::io::stdout().flush().ok();
    drop(lock);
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
    /// Merge parts that do not cover the whole study (by default every run must be there).
    #[arg(long)]
    pub partial: bool,
}

/// `chauffeur merge`.
pub fn merge(a: &MergeArgs) -> Result<(), Failure> {
    let mut header: Option<Vec<String>> = None;
    let mut made_from: Option<MadeFrom> = None;
    let mut rows = BTreeMap::new();
    for p in &a.parts {
        let prov = read_made_from(p).map_err(Failure::Input)?;
        match &made_from {
            Some(first) if !first.same_study(&prov) => {
                return Err(Failure::Input(format!(
                    "{}: a part of another study or base scenario than {}",
                    p.display(),
                    a.parts[0].display()
                )));
            }
            _ => made_from = Some(prov),
        }
        let (h, r) = read_results(p, false).map_err(Failure::Input)?;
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
    let prov = made_from.expect("merge has at least one part");
    let missing: Vec<usize> = (0..prov.runs).filter(|i| !rows.contains_key(i)).collect();
    if !missing.is_empty() && !a.partial {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(Failure::Input(format!(
            "the parts cover {} of the study's {} runs; missing: {}{} (pass --partial to merge them anyway)",
            rows.len(),
            prov.runs,
            shown.join(", "),
            if missing.len() > 10 { ", …" } else { "" }
        )));
    }
    if let Some(parent) = a.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| runtime(e.to_string()))?;
    }
    write_made_from(&a.out, &prov).map_err(runtime)?;
    write_sorted(&a.out, &header, &rows).map_err(runtime)?;
    println!(
        "merged {} runs from {} files into {}",
        rows.len(),
        a.parts.len(),
        crate::terminal::shown(a.out.display())
    );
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

/// A curve of `plot results`: its label and its points.
type Curve = (String, Vec<(f64, f64)>);

/// A results cell as a curve's sort key: a number by its value, before any text.
#[derive(Debug, Clone)]
enum SeriesValue {
    Number(f64),
    Text(String),
}

impl SeriesValue {
    fn of(cell: &str) -> Self {
        cell.parse::<f64>().ok().filter(|v| !v.is_nan()).map_or_else(|| Self::Text(cell.to_string()), Self::Number)
    }
}

impl PartialEq for SeriesValue {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}

impl Eq for SeriesValue {}

impl PartialOrd for SeriesValue {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for SeriesValue {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        match (self, other) {
            (Self::Number(a), Self::Number(b)) => a.total_cmp(b),
            (Self::Number(_), Self::Text(_)) => std::cmp::Ordering::Less,
            (Self::Text(_), Self::Number(_)) => std::cmp::Ordering::Greater,
            (Self::Text(a), Self::Text(b)) => a.cmp(b),
        }
    }
}

pub fn plot_results(a: &PlotResultsArgs) -> Result<(), Failure> {
    use crate::figures::{Chart, Series, Stroke, palette};
    let (header, rows) = read_results(&a.results, true).map_err(Failure::Input)?;
    let col = |name: &str| {
        header.iter().position(|h| h == name).ok_or_else(|| {
            Failure::Input(format!("{}: no column `{name}` (columns: {})", a.results.display(), header.join(", ")))
        })
    };
    let (ix, iy) = (col(&a.x)?, col(&a.y)?);
    let groups: Vec<usize> = a.series.iter().map(|s| col(s)).collect::<Result<_, _>>()?;
    // Curves in the order of their columns' values, numbers by value (−3.8 before −0.5 before
    // 10), the rest as text.
    let mut curves: BTreeMap<Vec<SeriesValue>, Curve> = BTreeMap::new();
    for r in rows.values() {
        // The columns by their full keys, as the user named them (`speed` alone could be the
        // evader's, the pursuer's or the start's).
        let label = groups.iter().map(|&g| format!("{} = {}", header[g], r[g])).collect::<Vec<_>>().join(", ");
        let (Ok(x), y) = (r[ix].parse::<f64>(), r[iy].parse::<f64>().unwrap_or(f64::NAN)) else { continue };
        let order = groups.iter().map(|&g| SeriesValue::of(&r[g])).collect();
        curves.entry(order).or_insert_with(|| (label, Vec::new())).1.push((x, y));
    }
    let colors = [palette::BLUE, palette::RED, palette::GREEN, palette::ORANGE, palette::GREY];
    let strokes = [Stroke::Solid, Stroke::Dashed, Stroke::Points];
    let (lx, ly) = (axis_label(&a.x), axis_label(&a.y));
    // The title names the quantities as the axes do, without their units.
    let name = |label: &str| label.rsplit_once(" (").map_or(label, |(n, _)| n).to_string();
    let mut chart = Chart::new(format!("{} against {}", name(&ly), name(&lx)), lx, ly);
    for (k, (label, mut pts)) in curves.into_values().enumerate() {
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

#[cfg(test)]
mod tests {
    use super::{SeriesValue, plan};
    use std::path::Path;

    #[test]
    fn every_example_study_plans_as_the_program_would_run_it() {
        // `plan` is `chauffeur sweep`'s own path: the file read within its size bound, the base
        // resolved, every run expanded and validated.
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
        let mut studies = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|x| x != "toml") {
                continue;
            }
            let (_, _, jobs) = plan(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(!jobs.is_empty(), "{}", path.display());
            studies += 1;
        }
        assert!(studies >= 6, "{studies} example studies");
    }

    #[test]
    fn curves_are_ordered_by_their_values_numbers_first() {
        let mut cells = vec!["10", "-0.5", "near-optimal", "2", "-3.8", "feedback", "0"];
        cells.sort_by_key(|c| SeriesValue::of(c));
        assert_eq!(cells, ["-3.8", "-0.5", "0", "2", "10", "feedback", "near-optimal"]);
        // A cell that reads as NaN is text, so the order stays total.
        assert_eq!(SeriesValue::of("NaN"), SeriesValue::Text("NaN".into()));
    }
}
