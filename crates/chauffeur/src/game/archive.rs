//! A solved game saved and read back exactly, as a NumPy `.npz` archive (bytes in, bytes out:
//! the program or the caller writes the file).
//!
//! # Layout (format version 1)
//!
//! | array | dtype, shape | content |
//! |---|---|---|
//! | `header` | `uint8 [n]` | UTF-8 JSON: `format = "chauffeur-game"`, `version`, the game, the solver settings, the solver's step, the half grid (`nx`, `ny`, `dx`, `extent`) |
//! | `x` | `float64 [nx]` | node abscissae, m (along the pursuer's heading) |
//! | `y` | `float64 [2·ny − 1]` | node ordinates from −L to L, m (to the pursuer's left) |
//! | `T` | `float64 [2·ny − 1, nx]` | capture time, s; `T[j, i]` is at `(x[i], y[j])`; `inf` where capture is not guaranteed |
//! | `phi_snapshots` | `float32 [K, ny, nx]` | the tube `φ(·, τk)` on the half grid `y ≥ 0` (`y[ny − 1:]`), as the strategies use it |
//! | `snapshot_times` | `float64 [K]` | `τk`, s |
//!
//! In Python: `d = np.load("game.npz"); json.loads(d["header"].tobytes())`, `d["T"]`.
//!
//! # The game under the traction limit (format `chauffeur-traction-game`, version 1)
//!
//! | array | dtype, shape | content |
//! |---|---|---|
//! | `header` | `uint8 [n]` | UTF-8 JSON: `format`, `version`, `variant`, the `limits`, the solver `settings`, its step, steps and final time, the grid's `nx`, `ny`, `nv`, `nw` |
//! | `x` | `float64 [nx]` | node abscissae, m |
//! | `y` | `float64 [ny]` | node ordinates of the half plane `y ≥ 0`, m (`T` is even in `y`) |
//! | `speed` | `float64 [nv]` | the pursuer's speed at each speed node, m/s |
//! | `q` | `float64 [nw]` | the yaw-rate coordinate `ω/ω_lim(v)` in `[−1, 1]` (`[0]` in variant A) |
//! | `T` | `float64 [nw, nv, ny, nx]` | `T*`, s; `inf` where capture is not guaranteed |
//!
//! ([`TractionValue::to_npz`], [`TractionValue::from_npz`]; the grid is rebuilt from the limits
//! and settings and must have the stored shape.)
//!
//! Reading back gives the same `T` and snapshots bit for bit, hence the same strategies. The
//! mirror symmetry `T(x, −y) = T(x, y)` is written out in `T` (for other tools) and checked on
//! reading. Each array is a `.npy` member written by `npyz`, in a deflated zip written by `zip`.

use super::GameParams;
use super::solver::{HalfGrid, SolverSettings, ValueFunction, validate};
use super::traction::{TractionGrid, TractionLimits, TractionSettings, TractionValue, Variant};
use npyz::WriterBuilder;
use serde::{Deserialize, Serialize};
use std::io::{Cursor, Read, Write};

/// The archive format's name in the header.
pub const FORMAT: &str = "chauffeur-game";
/// The archive format's version; a reader refuses other versions.
pub const FORMAT_VERSION: u32 = 1;
/// The format's name of a saved game under the traction limit (same version rules).
pub const TRACTION_FORMAT: &str = "chauffeur-traction-game";

/// Why a saved game could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    /// Not a zip archive, or a member that is not a `.npy` array.
    #[error("not a readable .npz archive: {0}")]
    Container(String),
    /// A readable archive that is not a chauffeur game of this version, or is inconsistent.
    #[error("not a chauffeur game file of format version {FORMAT_VERSION}: {0}")]
    Content(String),
}

fn container(e: impl std::fmt::Display) -> ArchiveError {
    ArchiveError::Container(e.to_string())
}

fn content(e: impl Into<String>) -> ArchiveError {
    ArchiveError::Content(e.into())
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    format: String,
    version: u32,
    game: GameParams,
    settings: SolverSettings,
    time_step: f64,
    steps: usize,
    final_time: f64,
    nx: usize,
    ny: usize,
    dx: f64,
    extent: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TractionHeader {
    format: String,
    version: u32,
    variant: Variant,
    limits: TractionLimits,
    settings: TractionSettings,
    time_step: f64,
    steps: usize,
    final_time: f64,
    nx: usize,
    ny: usize,
    nv: usize,
    nw: usize,
}

/// The members' bytes as a deflated zip. Deflate level 1: the paper's 401² game (64 MB of
/// arrays) becomes 40.8 MB in 0.84 s; the default level 6 gains 2.5 % of size for 3.3 times the
/// time (BENCHMARKS.md).
fn zip_members(members: &[(&str, Vec<u8>)]) -> Result<Vec<u8>, ArchiveError> {
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .compression_level(Some(1))
        .large_file(true);
    for (name, bytes) in members {
        zip.start_file(format!("{name}.npy"), options).map_err(container)?;
        zip.write_all(bytes).map_err(container)?;
    }
    Ok(zip.finish().map_err(container)?.into_inner())
}

/// A member of an archive read as a `.npy` file, refused beyond `limit` bytes (so a forged
/// shape cannot make the reader allocate more than the archive holds).
fn read_member(
    zip: &mut zip::ZipArchive<Cursor<&[u8]>>,
    name: &str,
    limit: u64,
) -> Result<npyz::NpyFile<Cursor<Vec<u8>>>, ArchiveError> {
    let mut f = zip.by_name(&format!("{name}.npy")).map_err(|e| content(format!("member `{name}`: {e}")))?;
    if f.size() > limit {
        return Err(content(format!("member `{name}` is {} bytes, more than its shape allows", f.size())));
    }
    let mut buf = Vec::with_capacity(f.size() as usize);
    f.read_to_end(&mut buf).map_err(container)?;
    npyz::NpyFile::new(Cursor::new(buf)).map_err(|e| content(format!("member `{name}`: {e}")))
}

impl TractionValue {
    /// The solved game as the bytes of a `.npz` archive (module docs, second table).
    pub fn to_npz(&self) -> Result<Vec<u8>, ArchiveError> {
        let g = &self.grid;
        let p = &g.plane;
        let header = TractionHeader {
            format: TRACTION_FORMAT.into(),
            version: FORMAT_VERSION,
            variant: self.variant,
            limits: self.limits,
            settings: self.settings,
            time_step: self.time_step,
            steps: self.steps,
            final_time: self.final_time,
            nx: p.nx,
            ny: p.ny,
            nv: g.nv,
            nw: g.nw,
        };
        let json = serde_json::to_vec(&header).map_err(container)?;
        let x: Vec<f64> = (0..p.nx).map(|i| p.x(i)).collect();
        let y: Vec<f64> = (0..p.ny).map(|j| p.y(j)).collect();
        let speed: Vec<f64> = (0..g.nv).map(|m| g.v(m)).collect();
        let q: Vec<f64> = (0..g.nw).map(|l| if g.nw == 1 { 0.0 } else { -1.0 + l as f64 * g.dq }).collect();
        let shape = [g.nw as u64, g.nv as u64, p.ny as u64, p.nx as u64];
        zip_members(&[
            ("header", npy(&[json.len() as u64], &json)?),
            ("x", npy(&[x.len() as u64], &x)?),
            ("y", npy(&[y.len() as u64], &y)?),
            ("speed", npy(&[speed.len() as u64], &speed)?),
            ("q", npy(&[q.len() as u64], &q)?),
            ("T", npy(&shape, &self.capture_time)?),
        ])
    }

    /// Reads a game written by [`TractionValue::to_npz`]; refuses other formats and versions,
    /// limits or settings the solver would refuse, and a `T` whose shape is not the grid's.
    pub fn from_npz(bytes: &[u8]) -> Result<Self, ArchiveError> {
        let mut zip = zip::ZipArchive::new(Cursor::new(bytes)).map_err(container)?;
        let header: TractionHeader = {
            let raw: Vec<u8> = read_member(&mut zip, "header", 1 << 20)?.into_vec().map_err(container)?;
            serde_json::from_slice(&raw).map_err(|e| content(format!("header: {e}")))?
        };
        if header.format != TRACTION_FORMAT || header.version != FORMAT_VERSION {
            return Err(content(format!(
                "header says format `{}` version {}, not `{TRACTION_FORMAT}` version {FORMAT_VERSION}",
                header.format, header.version
            )));
        }
        super::traction::validate(header.variant, &header.limits, &header.settings)
            .map_err(|e| content(e.to_string()))?;
        let g = &TractionGrid::new(header.variant, &header.limits, &header.settings);
        let shape = [g.nw as u64, g.nv as u64, g.plane.ny as u64, g.plane.nx as u64];
        if [header.nw, header.nv, header.ny, header.nx].map(|n| n as u64) != shape {
            return Err(content(format!(
                "grid {} × {} × {} × {} does not match the settings' {shape:?}",
                header.nw, header.nv, header.ny, header.nx
            )));
        }
        let t_file = read_member(&mut zip, "T", g.len() as u64 * 8 + 4096)?;
        if t_file.shape() != shape {
            return Err(content(format!("`T` has shape {:?}, not {shape:?}", t_file.shape())));
        }
        let t: Vec<f64> = t_file.into_vec().map_err(|e| content(format!("`T`: {e}")))?;
        if t.iter().any(|v| v.is_nan() || *v < 0.0) {
            return Err(content("`T` holds a NaN or a negative time"));
        }
        if !(header.time_step.is_finite() && header.time_step > 0.0 && header.final_time.is_finite()) {
            return Err(content("the header's time step or final time is not a positive finite number"));
        }
        Ok(TractionValue::from_parts(
            header.variant,
            header.limits,
            header.settings,
            t,
            header.time_step,
            header.steps,
            header.final_time,
        ))
    }
}

fn npy<T: npyz::AutoSerialize + npyz::Serialize>(shape: &[u64], data: &[T]) -> Result<Vec<u8>, ArchiveError> {
    let mut bytes = Vec::new();
    let mut w =
        npyz::WriteOptions::new().default_dtype().shape(shape).writer(&mut bytes).begin_nd().map_err(container)?;
    w.extend(data.iter()).map_err(container)?;
    w.finish().map_err(container)?;
    Ok(bytes)
}

impl ValueFunction {
    /// The solved game as the bytes of a `.npz` archive (module docs).
    pub fn to_npz(&self) -> Result<Vec<u8>, ArchiveError> {
        let g = &self.grid;
        let header = Header {
            format: FORMAT.into(),
            version: FORMAT_VERSION,
            game: self.game,
            settings: self.settings,
            time_step: self.time_step,
            steps: self.steps,
            final_time: self.final_time,
            nx: g.nx,
            ny: g.ny,
            dx: g.dx,
            extent: g.extent,
        };
        let json = serde_json::to_vec(&header).map_err(container)?;
        let (x, y, t) = self.full_plane();
        let k = self.snapshots.len();
        let phi: Vec<f32> = self.snapshots.iter().flatten().copied().collect();
        let times: Vec<f64> = (0..k).map(|i| i as f64 * self.settings.snapshot_interval).collect();
        let members = [
            ("header", npy(&[json.len() as u64], &json)?),
            ("x", npy(&[x.len() as u64], &x)?),
            ("y", npy(&[y.len() as u64], &y)?),
            ("T", npy(&[y.len() as u64, x.len() as u64], &t)?),
            ("phi_snapshots", npy(&[k as u64, g.ny as u64, g.nx as u64], &phi)?),
            ("snapshot_times", npy(&[k as u64], &times)?),
        ];
        zip_members(&members)
    }

    /// Reads a game written by [`ValueFunction::to_npz`]; refuses other formats and versions,
    /// inconsistent shapes and settings the solver would refuse.
    pub fn from_npz(bytes: &[u8]) -> Result<Self, ArchiveError> {
        let mut zip = zip::ZipArchive::new(Cursor::new(bytes)).map_err(container)?;
        // Every member's size is checked against the header before it is read.
        let mut member = |name: &str, limit: u64| read_member(&mut zip, name, limit);
        let header: Header = {
            let raw: Vec<u8> = member("header", 1 << 20)?.into_vec().map_err(container)?;
            serde_json::from_slice(&raw).map_err(|e| content(format!("header: {e}")))?
        };
        if header.format != FORMAT || header.version != FORMAT_VERSION {
            return Err(content(format!("header says format `{}` version {}", header.format, header.version)));
        }
        validate(&header.game, &header.settings).map_err(|e| content(e.to_string()))?;
        let (nx, ny) = (header.nx, header.ny);
        if nx != header.settings.nodes || ny != (nx - 1) / 2 + 1 {
            return Err(content(format!("grid {nx} × {ny} does not match {} nodes a side", header.settings.nodes)));
        }
        let grid = HalfGrid { nx, ny, dx: header.dx, extent: header.extent };
        let rows = 2 * ny - 1;
        // Room for the .npy header of each member.
        let slack = 4096;
        let t_file = member("T", (rows * nx * 8) as u64 + slack)?;
        if t_file.shape() != [rows as u64, nx as u64] {
            return Err(content(format!("`T` has shape {:?}, not [{rows}, {nx}]", t_file.shape())));
        }
        let full: Vec<f64> = t_file.into_vec().map_err(|e| content(format!("`T`: {e}")))?;
        // The half grid is the rows y ≥ 0; the rows below must mirror them.
        let capture_time = full[(ny - 1) * nx..].to_vec();
        for j in 0..ny - 1 {
            let below = &full[(ny - 2 - j) * nx..(ny - 1 - j) * nx];
            let above = &capture_time[(j + 1) * nx..(j + 2) * nx];
            if below.iter().zip(above).any(|(a, b)| a.to_bits() != b.to_bits()) {
                return Err(content("`T` is not mirror-symmetric in y"));
            }
        }
        let max_snapshots = (header.settings.t_max / header.settings.snapshot_interval).ceil() as usize + 2;
        let phi_file = member("phi_snapshots", (max_snapshots * ny * nx * 4) as u64 + slack)?;
        let shape = phi_file.shape().to_vec();
        if shape.len() != 3 || shape[1..] != [ny as u64, nx as u64] || shape[0] == 0 {
            return Err(content(format!("`phi_snapshots` has shape {shape:?}, not [K, {ny}, {nx}]")));
        }
        let phi: Vec<f32> = phi_file.into_vec().map_err(|e| content(format!("`phi_snapshots`: {e}")))?;
        let snapshots = phi.chunks(ny * nx).map(<[f32]>::to_vec).collect();
        Ok(Self {
            game: header.game,
            settings: header.settings,
            grid,
            capture_time,
            snapshots,
            time_step: header.time_step,
            steps: header.steps,
            final_time: header.final_time,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> ValueFunction {
        ValueFunction::solve(&GameParams::default(), &SolverSettings { nodes: 51, ..SolverSettings::default() })
            .unwrap()
    }

    #[test]
    fn a_saved_game_reads_back_bit_for_bit() {
        let v = small();
        let back = ValueFunction::from_npz(&v.to_npz().unwrap()).unwrap();
        let bits = |x: &[f64]| x.iter().map(|t| t.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&v.capture_time), bits(&back.capture_time));
        assert_eq!(v.snapshots.len(), back.snapshots.len());
        for (a, b) in v.snapshots.iter().zip(&back.snapshots) {
            assert!(a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits()));
        }
        assert_eq!((v.game, v.settings, v.grid), (back.game, back.settings, back.grid));
        assert_eq!((v.time_step, v.steps, v.final_time), (back.time_step, back.steps, back.final_time));
    }

    #[test]
    fn a_damaged_or_foreign_file_is_refused_with_a_reason() {
        let bytes = small().to_npz().unwrap();
        assert!(matches!(ValueFunction::from_npz(&bytes[..bytes.len() / 2]), Err(ArchiveError::Container(_))));
        assert!(matches!(ValueFunction::from_npz(b"T,x,y\n1,2,3\n"), Err(ArchiveError::Container(_))));
        // A well-formed archive without a header member.
        let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
        zip.start_file("x.npy", zip::write::SimpleFileOptions::default()).unwrap();
        zip.write_all(&npy(&[2], &[1.0f64, 2.0]).unwrap()).unwrap();
        let other = zip.finish().unwrap().into_inner();
        let err = ValueFunction::from_npz(&other).unwrap_err().to_string();
        assert!(err.contains("header"), "{err}");
    }

    fn small_traction(variant: Variant) -> TractionValue {
        use super::super::traction::TractionAccuracy;
        let scenario = crate::scenario::preset("traction-optimal").unwrap();
        let limits = TractionLimits::from_scenario(&scenario, variant);
        let settings = TractionSettings {
            nodes: 31,
            speed_nodes: 5,
            yaw_nodes: if variant == Variant::InstantTurn { 1 } else { 5 },
            ..TractionSettings::preset(variant, TractionAccuracy::Coarse)
        };
        TractionValue::solve(variant, &limits, &settings).unwrap()
    }

    #[test]
    fn a_saved_traction_game_reads_back_bit_for_bit_with_the_same_play() {
        for variant in [Variant::InstantTurn, Variant::WheelForces] {
            let v = small_traction(variant);
            let back = TractionValue::from_npz(&v.to_npz().unwrap()).unwrap();
            let bits = |x: &[f64]| x.iter().map(|t| t.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&v.capture_time), bits(&back.capture_time));
            assert_eq!(
                (v.variant, v.limits, v.settings, v.steps),
                (back.variant, back.limits, back.settings, back.steps)
            );
            // The same strategies: both players' choices at a few states, bit for bit.
            for (z, speed, w) in [([-1.0, 0.0], 2.0, 0.0), ([1.3, -0.7], 1.1, 0.4), ([0.2, 2.5], 0.6, -0.3)] {
                let (a, b) = (v.play(z, speed, w), back.play(z, speed, w));
                assert_eq!(format!("{a:?}"), format!("{b:?}"));
            }
        }
    }

    #[test]
    fn each_reader_refuses_the_other_games_archive_and_a_forged_shape() {
        let traction = small_traction(Variant::InstantTurn).to_npz().unwrap();
        let classical = small().to_npz().unwrap();
        let e = ValueFunction::from_npz(&traction).unwrap_err().to_string();
        assert!(e.contains("header"), "{e}");
        let e = TractionValue::from_npz(&classical).unwrap_err().to_string();
        assert!(e.contains("header"), "{e}");
        assert!(TractionValue::from_npz(b"not a zip").is_err());
        // A header whose grid does not match its settings.
        let v = small_traction(Variant::InstantTurn);
        let mut forged = v.clone();
        forged.settings.nodes = 33;
        let bytes = forged.to_npz().unwrap();
        let e = TractionValue::from_npz(&bytes).unwrap_err().to_string();
        assert!(e.contains("does not match the settings"), "{e}");
    }
}
