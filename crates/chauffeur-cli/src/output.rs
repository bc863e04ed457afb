//! Writing a run's files atomically: everything is written into a fresh temporary folder beside
//! the target, then moved into place with renames, so a failed run leaves no partial output.

use chauffeur::run::RunSummary;
use chauffeur::scenario::Scenario;
use chauffeur::trajectory::{HEADER, TrajectoryRow};
use serde::Serialize;
use std::fs;
use std::path::{Path, PathBuf};

/// An output folder being written.
pub struct OutputDir {
    target: PathBuf,
    staging: tempfile::TempDir,
}

impl OutputDir {
    /// Starts an output folder at `target` (created on [`OutputDir::commit`]).
    pub fn new(target: &Path) -> Result<Self, String> {
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if target.exists() && !target.is_dir() {
            return Err(format!("output path {} exists and is not a folder", target.display()));
        }
        fs::create_dir_all(&parent).map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
        let staging = tempfile::Builder::new()
            .prefix(".chauffeur-staging-")
            .tempdir_in(&parent)
            .map_err(|e| format!("cannot create a staging folder in {}: {e}", parent.display()))?;
        Ok(Self { target: target.to_path_buf(), staging })
    }

    /// The folder to write into.
    pub fn path(&self) -> &Path {
        self.staging.path()
    }

    /// Moves the written files into place: the whole folder at once if the target does not exist
    /// yet, else file by file (each rename atomic).
    pub fn commit(self) -> Result<PathBuf, String> {
        let target = self.target.clone();
        if !target.exists() {
            let staged = self.staging.keep();
            fs::rename(&staged, &target).map_err(|e| format!("cannot move output into {}: {e}", target.display()))?;
            return Ok(target);
        }
        move_contents(self.staging.path(), &target)?;
        Ok(target)
    }
}

fn move_contents(from: &Path, to: &Path) -> Result<(), String> {
    for entry in fs::read_dir(from).map_err(|e| e.to_string())? {
        let entry = entry.map_err(|e| e.to_string())?;
        let dest = to.join(entry.file_name());
        if entry.file_type().map_err(|e| e.to_string())?.is_dir() {
            fs::create_dir_all(&dest).map_err(|e| e.to_string())?;
            move_contents(&entry.path(), &dest)?;
        } else {
            fs::rename(entry.path(), &dest).map_err(|e| format!("cannot write {}: {e}", dest.display()))?;
        }
    }
    Ok(())
}

fn opt(x: Option<f64>) -> String {
    x.map(|v| format!("{v}")).unwrap_or_default()
}

/// Writes `trajectory.csv`.
pub fn write_trajectory(path: &Path, samples: &[TrajectoryRow]) -> Result<(), String> {
    let mut w = csv::Writer::from_path(path).map_err(|e| e.to_string())?;
    w.write_record(HEADER).map_err(|e| e.to_string())?;
    for s in samples {
        let rec = [
            format!("{}", s.t),
            format!("{}", s.px),
            format!("{}", s.py),
            format!("{}", s.phi),
            format!("{}", s.vx),
            format!("{}", s.vy),
            format!("{}", s.phidot),
            opt(s.omega1),
            opt(s.omega2),
            opt(s.tau1),
            opt(s.tau2),
            opt(s.f1),
            opt(s.f2),
            opt(s.f3),
            opt(s.f3_hat),
            opt(s.sr1),
            opt(s.sr2),
            opt(s.sa),
            opt(s.v),
            opt(s.eta_dot),
            format!("{}", s.ex),
            format!("{}", s.ey),
            s.segment.map(|x| x.as_str().to_string()).unwrap_or_default(),
        ];
        w.write_record(&rec).map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())
}

/// The content of `summary.json`: the run's summary fields, its details and the scenario.
#[derive(Serialize)]
pub struct SummaryFile<'a, X: Serialize> {
    /// `captured`, `capture_time`, `final_distance`, `min_distance`, `end_time`, `failure`.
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
    let text = serde_json::to_string_pretty(&file).map_err(|e| e.to_string())?;
    std::fs::write(path, text + "\n").map_err(|e| e.to_string())
}
