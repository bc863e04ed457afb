//! Reading scenarios: a preset name or a TOML file, parsed with the dotted key of any error.

use chauffeur::control::TorqueTable;
use chauffeur::game::solver::ValueFunction;
use chauffeur::game::traction::TractionValue;
use chauffeur::scenario::{self, Scenario};
use std::path::Path;
use std::sync::Arc;

/// Loads a scenario from a preset name or a TOML file, resolves `pursuer.schedule_file` and
/// validates it.
pub fn load_scenario(spec: &str) -> Result<Scenario, String> {
    let s = if let Some(p) = scenario::preset(spec) {
        p
    } else {
        let path = Path::new(spec);
        if !path.exists() {
            let names: Vec<&str> = scenario::PRESETS.iter().map(|p| p.0).collect();
            return Err(format!("`{spec}` is neither a preset nor an existing file (presets: {})", names.join(", ")));
        }
        let text = read_text(path, MAX_TEXT_FILE)?;
        let mut s = parse_scenario(&text).map_err(|e| format!("{spec}: {e}"))?;
        if let Some(file) = s.pursuer.schedule_file.clone() {
            let base = path.parent().unwrap_or(Path::new("."));
            s.pursuer.schedule = Some(
                read_torque_csv(&base.join(&file)).map_err(|e| format!("pursuer.schedule_file = \"{file}\": {e}"))?,
            );
        }
        s
    };
    s.validate().map_err(|e| e.to_string())?;
    Ok(s)
}

/// Parses scenario TOML; errors name the dotted key.
pub fn parse_scenario(text: &str) -> Result<Scenario, String> {
    scenario::from_toml(text)
}

/// The largest scenario or study file read, bytes.
pub const MAX_TEXT_FILE: u64 = 16 << 20;

/// Reads a text file that must be a regular file of at most `max` bytes: `/dev/zero` or a
/// multi-gigabyte file is refused before it is read, not read until memory runs out.
pub fn read_text(path: &Path, max: u64) -> Result<String, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    if !meta.is_file() || meta.len() > max {
        return Err(format!("{} is not a regular file of at most {max} bytes", path.display()));
    }
    std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// The largest torque schedule file read, bytes.
const MAX_SCHEDULE_FILE: u64 = 64 << 20;

/// Reads a torque schedule CSV with columns `t,tau1,tau2`.
pub fn read_torque_csv(path: &Path) -> Result<TorqueTable, String> {
    // 64 MiB is about two million knots.
    let text = read_text(path, MAX_SCHEDULE_FILE)?;
    TorqueTable::from_csv(&text)
}

/// The largest saved game read, bytes (an 801² game with its snapshots is about 100 MB).
const MAX_GAME_FILE: u64 = 4 << 30;

/// Reads a saved classical game (`chauffeur value` writes `game.npz`).
pub fn load_game(path: &Path) -> Result<Arc<ValueFunction>, String> {
    let bytes = read_game_file(path)?;
    ValueFunction::from_npz(&bytes).map(Arc::new).map_err(|e| format!("--game {}: {e}", path.display()))
}

/// A saved game of either kind.
pub enum SavedGame {
    /// The classical game (`chauffeur value`).
    Classical(Arc<ValueFunction>),
    /// The game under the traction limit (`chauffeur value --game traction`).
    Traction(Arc<TractionValue>),
}

/// Reads a saved game of either kind: the classical game, or the game under the traction limit
/// (for the traction-optimal pursuer).
pub fn load_any_game(path: &Path) -> Result<SavedGame, String> {
    let bytes = read_game_file(path)?;
    match ValueFunction::from_npz(&bytes) {
        Ok(v) => Ok(SavedGame::Classical(Arc::new(v))),
        Err(classical) => TractionValue::from_npz(&bytes).map(|v| SavedGame::Traction(Arc::new(v))).map_err(|traction| {
            format!(
                "--game {}: neither a classical game ({classical}) nor a game under the traction limit ({traction})",
                path.display()
            )
        }),
    }
}

fn read_game_file(path: &Path) -> Result<Vec<u8>, String> {
    let what = |e: &dyn std::fmt::Display| format!("--game {}: {e}", path.display());
    let meta = std::fs::metadata(path).map_err(|e| what(&e))?;
    if !meta.is_file() || meta.len() > MAX_GAME_FILE {
        return Err(what(&format!("not a file of at most {MAX_GAME_FILE} bytes")));
    }
    std::fs::read(path).map_err(|e| what(&e))
}
