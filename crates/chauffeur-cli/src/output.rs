//! Writing a run's files atomically: everything is written into a fresh staging folder beside
//! the target, then put in place by renames, so a failed run leaves no partial output and an
//! output folder never mixes two runs.
//!
//! * The target must not exist, be empty, or be a folder this program wrote (it holds
//!   [`MARKER`]): then it is replaced whole. Any other non-empty folder is refused unless the
//!   user passes `--replace` ([`set_replace`]), which replaces it whole too.
//! * Replacing is two renames (the old folder aside, the staging folder in) and then the old
//!   folder's removal: at no moment does the target hold files of both runs.
//! * The staging folder is named after the process (`.chauffeur-staging-<pid>-…`). It is removed
//!   when the run fails, on SIGINT/SIGTERM ([`install_signal_cleanup`]), and, after a `kill -9`,
//!   by the next run writing beside it (a staging folder whose process is gone).

use chauffeur::scenario::Scenario;
use chauffeur::sim::RunSummary;
use chauffeur::trajectory::{HEADER, TrajectoryRow};
use serde::Serialize;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// The file that marks a folder as this program's output (its content: the command line).
pub const MARKER: &str = ".chauffeur-output";
const STAGING: &str = ".chauffeur-staging-";
const REPLACED: &str = ".chauffeur-replaced-";

static REPLACE: AtomicBool = AtomicBool::new(false);
/// The staging folders of this process, removed on SIGINT/SIGTERM.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// `--replace`: replace a non-empty output folder that this program did not write.
pub fn set_replace(on: bool) {
    REPLACE.store(on, Ordering::Relaxed);
}

/// On SIGINT or SIGTERM, removes this process's staging folders and sweep locks and exits with
/// 130.
pub fn install_signal_cleanup() {
    let _ = ctrlc::set_handler(|| {
        if let Ok(live) = LIVE.lock() {
            for p in live.iter() {
                let _ = fs::remove_dir_all(p);
            }
        }
        if let Ok(locks) = LOCKS.lock() {
            for p in locks.iter() {
                let _ = fs::remove_file(p);
            }
        }
        eprintln!("interrupted: partial output removed");
        std::process::exit(130);
    });
}

fn forget(path: &Path) {
    if let Ok(mut live) = LIVE.lock() {
        live.retain(|p| p != path);
    }
}

/// Whether the process of a staging folder's name is gone (Linux: no `/proc/<pid>`; elsewhere
/// nothing is assumed gone).
fn owner_gone(name: &str, prefix: &str) -> bool {
    let Some(pid) = name.strip_prefix(prefix).and_then(|rest| rest.split('-').next()) else { return false };
    let Ok(pid) = pid.parse::<u32>() else { return false };
    cfg!(target_os = "linux") && pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists()
}

/// The sweep locks this process holds, removed on SIGINT/SIGTERM.
static LOCKS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The lock file of a sweep folder.
pub const SWEEP_LOCK: &str = ".chauffeur-sweep.lock";

/// A sweep's hold on its output folder: one writer at a time. The lock file is made with
/// `create_new` (atomic on every local file system) and holds the writer's process id, host and
/// start; a second sweep into the folder is refused naming them. A lock whose process is gone
/// (on this host, Linux: no `/proc/<pid>`) was left by a killed sweep and is taken over; elsewhere
/// the message says to remove it by hand if no sweep runs. Dropped, it removes the lock, and the
/// folder too if this sweep created it and left it empty (a refused study leaves nothing).
/// Two sweeps taking over one stale lock at the same instant could both remove it and both
/// proceed; the lock guards against a second sweep started by hand, not against that race.
pub struct SweepLock {
    path: PathBuf,
    folder: Option<PathBuf>,
}

fn host() -> String {
    fs::read_to_string("/etc/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown host".into())
}

impl SweepLock {
    /// Takes the lock of `folder` (created if missing).
    pub fn acquire(folder: &Path) -> Result<Self, String> {
        let created = !folder.exists();
        fs::create_dir_all(folder).map_err(|e| format!("{}: {e}", folder.display()))?;
        let path = folder.join(SWEEP_LOCK);
        let me = format!(
            "pid {} on {} since {}",
            std::process::id(),
            host(),
            humantime::format_rfc3339_seconds(std::time::SystemTime::now())
        );
        let cleanup = |e: String| {
            if created {
                let _ = fs::remove_dir(folder);
            }
            e
        };
        for _ in 0..2 {
            match fs::OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut f) => {
                    use std::io::Write;
                    f.write_all(me.as_bytes()).map_err(|e| cleanup(format!("{}: {e}", path.display())))?;
                    if let Ok(mut locks) = LOCKS.lock() {
                        locks.push(path.clone());
                    }
                    return Ok(Self { path, folder: created.then(|| folder.to_path_buf()) });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = fs::read_to_string(&path).unwrap_or_default();
                    let pid = holder
                        .strip_prefix("pid ")
                        .and_then(|r| r.split(' ').next())
                        .and_then(|p| p.parse::<u32>().ok());
                    let same_host = holder.contains(&format!(" on {} since", host()));
                    let gone = cfg!(target_os = "linux")
                        && same_host
                        && pid.is_some_and(|p| p != std::process::id() && !Path::new(&format!("/proc/{p}")).exists());
                    if gone {
                        eprintln!(
                            "{}: a stale lock ({}) of a sweep that is gone, taken over",
                            crate::terminal::shown(path.display()),
                            crate::terminal::shown(holder.trim())
                        );
                        let _ = fs::remove_file(&path);
                        continue;
                    }
                    return Err(cleanup(format!(
                        "{} is being written by another sweep ({}): wait for it, or use another --out; if no sweep runs, remove {}",
                        folder.display(),
                        crate::terminal::shown(holder.trim()),
                        path.display()
                    )));
                }
                Err(e) => return Err(cleanup(format!("{}: {e}", path.display()))),
            }
        }
        Err(cleanup(format!("{}: the lock could not be taken", path.display())))
    }
}

impl Drop for SweepLock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
        if let Ok(mut locks) = LOCKS.lock() {
            locks.retain(|p| p != &self.path);
        }
        if let Some(folder) = &self.folder {
            // Only if empty: remove_dir refuses a folder with files.
            let _ = fs::remove_dir(folder);
        }
    }
}

/// Removes staging and replaced folders left in `parent` by processes that are gone (killed).
pub fn sweep_stale(parent: &Path) {
    let Ok(entries) = fs::read_dir(parent) else { return };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if owner_gone(&name, STAGING) || owner_gone(&name, REPLACED) {
            let _ = fs::remove_dir_all(e.path());
        }
    }
}

/// An output folder being written.
pub struct OutputDir {
    target: PathBuf,
    staging: tempfile::TempDir,
}

impl OutputDir {
    /// Starts an output folder at `target` (put in place on [`OutputDir::commit`]). Refuses a
    /// non-empty folder this program did not write, unless `--replace` was given.
    pub fn new(target: &Path) -> Result<Self, String> {
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if target.exists() && !target.is_dir() {
            return Err(format!("output path {} exists and is not a folder", target.display()));
        }
        if target.is_dir() && !REPLACE.load(Ordering::Relaxed) {
            let mut entries = fs::read_dir(target).map_err(|e| format!("cannot read {}: {e}", target.display()))?;
            let empty = entries.next().is_none();
            if !empty && !target.join(MARKER).is_file() {
                return Err(format!(
                    "output folder {} exists, is not empty and was not written by chauffeur: choose another --out, or pass --replace to replace it whole",
                    target.display()
                ));
            }
        }
        fs::create_dir_all(&parent).map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
        sweep_stale(&parent);
        let staging = tempfile::Builder::new()
            .prefix(&format!("{STAGING}{}-", std::process::id()))
            .tempdir_in(&parent)
            .map_err(|e| format!("cannot create a staging folder in {}: {e}", parent.display()))?;
        if let Ok(mut live) = LIVE.lock() {
            live.push(staging.path().to_path_buf());
        }
        let command: Vec<String> = std::env::args().collect();
        fs::write(staging.path().join(MARKER), command.join(" ") + "\n")
            .map_err(|e| format!("cannot write in {}: {e}", staging.path().display()))?;
        Ok(Self { target: target.to_path_buf(), staging })
    }

    /// The folder to write into.
    pub fn path(&self) -> &Path {
        self.staging.path()
    }

    /// Puts the written folder in place of the target, replacing it whole.
    pub fn commit(self) -> Result<PathBuf, String> {
        let target = self.target.clone();
        let staged_path = self.staging.path().to_path_buf();
        let parent = staged_path.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
        let aside = if target.exists() {
            let aside = tempfile::Builder::new()
                .prefix(&format!("{REPLACED}{}-", std::process::id()))
                .tempdir_in(&parent)
                .map_err(|e| format!("cannot replace {}: {e}", target.display()))?
                .keep();
            fs::rename(&target, &aside).map_err(|e| format!("cannot replace {}: {e}", target.display()))?;
            Some(aside)
        } else {
            None
        };
        let staged = self.staging.keep();
        if let Err(e) = fs::rename(&staged, &target) {
            // Put the old folder back rather than lose both.
            if let Some(a) = &aside {
                let _ = fs::rename(a, &target);
            }
            let _ = fs::remove_dir_all(&staged);
            forget(&staged_path);
            return Err(format!("cannot move output into {}: {e}", target.display()));
        }
        forget(&staged_path);
        if let Some(a) = aside {
            let _ = fs::remove_dir_all(a);
        }
        Ok(target)
    }
}

/// A row of `trajectory.csv` as its fields ([`TrajectoryRow::values`], full precision; empty
/// where the body has no such quantity).
fn row_fields(s: &TrajectoryRow) -> [String; 23] {
    let values = s.values();
    std::array::from_fn(|k| match values.get(k) {
        Some(v) => v.map(|v| format!("{v}")).unwrap_or_default(),
        None => s.segment.map(|x| x.as_str().to_string()).unwrap_or_default(),
    })
}

/// Writes `trajectory.csv`.
pub fn write_trajectory(path: &Path, samples: &[TrajectoryRow]) -> Result<(), String> {
    use chauffeur::trajectory::RowRecorder;
    let mut w = TrajectoryCsv::create(path)?;
    for s in samples {
        w.record(s);
    }
    w.finish()
}

/// `trajectory.csv` written row by row as a run goes (memory does not grow with the run).
pub struct TrajectoryCsv {
    writer: csv::Writer<std::io::BufWriter<fs::File>>,
    path: PathBuf,
    error: Option<String>,
}

/// A generous bound on the bytes of one `trajectory.csv` row: every column a full-precision
/// number (up to 24 characters with its sign, exponent and separator).
pub const TRAJECTORY_ROW_BYTES: u64 = 24 * HEADER.len() as u64;

impl TrajectoryCsv {
    /// Creates the file and writes its header.
    pub fn create(path: &Path) -> Result<Self, String> {
        let file = fs::File::create(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        let mut writer = csv::Writer::from_writer(std::io::BufWriter::new(file));
        let error = |e: csv::Error| format!("cannot write {}: {e}", path.display());
        writer.write_record(HEADER).map_err(error)?;
        Ok(Self { writer, path: path.to_path_buf(), error: None })
    }

    /// Flushes; the first write error, if any (naming the file: a full disk says where).
    pub fn finish(mut self) -> Result<(), String> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.writer.flush().map_err(|e| format!("cannot write {}: {e}", self.path.display()))
    }
}

impl chauffeur::trajectory::RowRecorder for TrajectoryCsv {
    fn record(&mut self, row: &TrajectoryRow) {
        if self.error.is_none()
            && let Err(e) = self.writer.write_record(row_fields(row))
        {
            self.error = Some(format!("cannot write {}: {e}", self.path.display()));
        }
    }
}

/// Where an output came from: the program's version, the git commit it was built from (when
/// built from a checkout), the date (UTC) and the command line. Every JSON output and the report
/// carry it.
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    /// `chauffeur`.
    pub program: &'static str,
    /// The program's version.
    pub version: &'static str,
    /// The git commit of the build, if built from a checkout.
    pub commit: Option<&'static str>,
    /// When the output was made, RFC 3339, UTC, to the second.
    pub date: String,
    /// The command line.
    pub command: Vec<String>,
}

/// The provenance of outputs made now.
pub fn provenance() -> Provenance {
    Provenance {
        program: "chauffeur",
        version: env!("CARGO_PKG_VERSION"),
        commit: option_env!("CHAUFFEUR_GIT_COMMIT"),
        date: humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string(),
        command: std::env::args().collect(),
    }
}

/// A JSON object with its `provenance` added.
pub fn with_provenance<T: Serialize>(value: &T) -> Result<serde_json::Value, String> {
    let mut v = serde_json::to_value(value).map_err(|e| e.to_string())?;
    if let serde_json::Value::Object(m) = &mut v {
        m.insert("provenance".into(), serde_json::to_value(provenance()).map_err(|e| e.to_string())?);
    }
    Ok(v)
}

/// The content of `summary.json`: the run's summary fields, its details and the scenario.
#[derive(Serialize)]
pub struct SummaryFile<'a, X: Serialize> {
    /// `outcome`, `captured`, `capture_time`, `final_distance`, `min_distance`, `end_time`.
    #[serde(flatten)]
    pub summary: &'a RunSummary,
    /// Extra figures of the run (pursuer-specific).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub details: Option<X>,
    /// The complete resolved scenario.
    pub scenario: &'a Scenario,
}

/// Writes `summary.json`.
pub fn write_summary<X: Serialize>(
    path: &Path,
    s: &RunSummary,
    scenario: &Scenario,
    details: Option<X>,
) -> Result<(), String> {
    let file = SummaryFile { summary: s, details, scenario };
    let text = serde_json::to_string_pretty(&with_provenance(&file)?).map_err(|e| e.to_string())?;
    std::fs::write(path, text + "\n").map_err(|e| e.to_string())
}
