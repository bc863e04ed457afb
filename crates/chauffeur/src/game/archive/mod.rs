//! A solved game saved and read back exactly, as a NumPy `.npz` archive (bytes in, bytes out:
//! the program or the caller writes the file).
//!
//! # Layout (format version 2)
//!
//! | array | dtype, shape | content |
//! |---|---|---|
//! | `header` | `uint8 [n]` | UTF-8 JSON: `format = "chauffeur-game"`, `version`, the game, the solver settings, the solver's step, the half grid (`nx`, `ny`, `dx`, `extent`), `checksum` |
//! | `x` | `float64 [nx]` | node abscissae, m (along the pursuer's heading) |
//! | `y` | `float64 [2·ny − 1]` | node ordinates from −L to L, m (to the pursuer's left) |
//! | `T` | `float64 [2·ny − 1, nx]` | capture time, s; `T[j, i]` is at `(x[i], y[j])`; `inf` where capture is not guaranteed |
//! | `phi_snapshots` | `float32 [K, ny, nx]` | the tube `φ(·, τk)` on the half grid `y ≥ 0` (`y[ny − 1:]`), as the strategies use it |
//! | `snapshot_times` | `float64 [K]` | `τk`, s |
//!
//! In Python: `d = np.load("game.npz"); json.loads(d["header"].tobytes())`, `d["T"]`.
//!
//! # The game under the traction limit (format `chauffeur-traction-game`, version 2)
//!
//! | array | dtype, shape | content |
//! |---|---|---|
//! | `header` | `uint8 [n]` | UTF-8 JSON: `format`, `version`, `variant`, the `limits`, the solver `settings`, its step, steps and final time, the grid's `nx`, `ny`, `nv`, `nw`, `checksum` |
//! | `x` | `float64 [nx]` | node abscissae, m |
//! | `y` | `float64 [ny]` | node ordinates of the half plane `y ≥ 0`, m (`T` is even in `y`) |
//! | `speed` | `float64 [nv]` | the pursuer's speed at each speed node, m/s |
//! | `q` | `float64 [nw]` | the yaw-rate coordinate `ω/ω_lim(v)` in `[−1, 1]` (`[0]` in variant A) |
//! | `T` | `float64 [nw, nv, ny, nx]` | `T*`, s; `inf` where capture is not guaranteed |
//!
//! ([`TractionValue::to_npz`], [`TractionValue::from_npz`]; the grid is rebuilt from the limits
//! and settings and must have the stored shape.)
//!
//! # What a reader checks
//!
//! A saved game is data from outside: it is checked before any strategy reads it, and refused
//! with what is wrong. The archive holds each member once and no other; the header's grid is
//! the one its settings make (nodes, spacing, extent, the node coordinates stored); `T` is never
//! NaN or negative, is zero on every node inside the capture circle and finite or `+inf`
//! elsewhere; the snapshots are finite and at the settings' interval; and `checksum`, the
//! CRC-32 of the solved arrays' bytes (`T` on the half grid and the snapshots; for the traction
//! game, `T`) written when the game was saved, matches them, so an edited or damaged `T` that
//! still looks like a game is refused too. A file of version 1 (before the checksum) is refused
//! with the advice to solve it again.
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
pub const FORMAT_VERSION: u32 = 2;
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

/// The CRC-32 of arrays' little-endian bytes, as the header writes it (`crc32:` and 8 hex digits).
fn checksum(arrays: &[&[u8]]) -> String {
    let mut h = crc32fast::Hasher::new();
    for a in arrays {
        h.update(a);
    }
    format!("crc32:{:08x}", h.finalize())
}

fn f64_bytes(x: &[f64]) -> Vec<u8> {
    x.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn f32_bytes(x: &[f32]) -> Vec<u8> {
    x.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// The number of entries the archive's central directory declares, from its end record (and the
/// zip64 end record where the 16-bit count says "see zip64"). The zip crate keys members by name,
/// so a second member of the same name is invisible through it: this count is how it is seen.
fn declared_entries(bytes: &[u8]) -> Option<u64> {
    let le16 = |k: usize| bytes.get(k..k + 2).map(|b| u16::from_le_bytes([b[0], b[1]]));
    let le64 = |k: usize| bytes.get(k..k + 8).map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")));
    // The end record is 22 bytes plus a comment of at most 65 535.
    let from = bytes.len().saturating_sub(22 + 65_535);
    let eocd = (from..bytes.len().saturating_sub(21)).rev().find(|&k| bytes[k..k + 4] == [0x50, 0x4b, 0x05, 0x06])?;
    let count = le16(eocd + 10)?;
    if count != u16::MAX {
        return Some(count as u64);
    }
    let locator = eocd.checked_sub(20)?;
    if bytes.get(locator..locator + 4)? != [0x50, 0x4b, 0x06, 0x07] {
        return None;
    }
    let zip64 = usize::try_from(le64(locator + 8)?).ok()?;
    if bytes.get(zip64..zip64 + 4)? != [0x50, 0x4b, 0x06, 0x06] {
        return None;
    }
    le64(zip64 + 32)
}

/// The archive's members are exactly `names` (each `.npy`), each once.
fn check_members(zip: &zip::ZipArchive<Cursor<&[u8]>>, bytes: &[u8], names: &[&str]) -> Result<(), ArchiveError> {
    let seen: Vec<&str> = zip.file_names().collect();
    if declared_entries(bytes) != Some(zip.len() as u64) {
        return Err(content(format!(
            "the archive declares {} entries but names {} members: a member appears twice",
            declared_entries(bytes).map_or("an unreadable number of".into(), |n| n.to_string()),
            zip.len()
        )));
    }
    if let Some(other) = seen.iter().find(|n| !names.iter().any(|m| n.strip_suffix(".npy") == Some(*m))) {
        return Err(content(format!("unexpected member `{other}` (a game holds {})", names.join(", "))));
    }
    Ok(())
}

/// A one-dimensional `f64` member of `n` values (with room for its `.npy` header).
fn read_axis(zip: &mut zip::ZipArchive<Cursor<&[u8]>>, name: &str, n: usize) -> Result<Vec<f64>, ArchiveError> {
    let f = read_member(zip, name, n as u64 * 8 + 4096)?;
    if f.shape() != [n as u64] {
        return Err(content(format!("`{name}` has shape {:?}, not [{n}]", f.shape())));
    }
    f.into_vec().map_err(|e| content(format!("`{name}`: {e}")))
}

/// A stored coordinate array is the grid's, to a rounding of the last bits.
fn check_axis(name: &str, stored: &[f64], grid: impl Fn(usize) -> f64) -> Result<(), ArchiveError> {
    for (i, v) in stored.iter().enumerate() {
        let want = grid(i);
        if !(v.is_finite() && (v - want).abs() <= 1e-9 * want.abs().max(1.0)) {
            return Err(content(format!("`{name}[{i}]` is {v}, not the grid's {want}")));
        }
    }
    Ok(())
}

/// The checks of `T` common to both games: no NaN, no negative time, zero inside the capture
/// circle (`inside(k)` for the k-th value).
fn check_capture_time(t: &[f64], inside: impl Fn(usize) -> bool) -> Result<(), ArchiveError> {
    if let Some(k) = t.iter().position(|v| v.is_nan() || *v < 0.0) {
        return Err(content(format!("`T` holds {} (entry {k}): a capture time is ≥ 0 or inf", t[k])));
    }
    if let Some(k) = (0..t.len()).find(|&k| inside(k) && t[k] != 0.0) {
        return Err(content(format!("`T` is {} at entry {k}, inside the capture circle, where it is 0", t[k])));
    }
    if !t.iter().any(|v| v.is_finite() && *v > 0.0) {
        return Err(content("`T` has no finite positive time: not a solved game"));
    }
    Ok(())
}

fn check_checksum(stored: &str, computed: String) -> Result<(), ArchiveError> {
    if stored != computed {
        return Err(content(format!(
            "the solved arrays' checksum is {computed}, the header says {stored}: the file was edited or damaged"
        )));
    }
    Ok(())
}

fn check_version(format: &str, version: u32, want: &str) -> Result<(), ArchiveError> {
    if format != want {
        return Err(content(format!("header says format `{format}`, not `{want}`")));
    }
    if version != FORMAT_VERSION {
        return Err(content(format!(
            "header says version {version}; this reader takes version {FORMAT_VERSION} (a file of version 1 has no checksum: solve the game again with `chauffeur value`)"
        )));
    }
    Ok(())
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
    checksum: String,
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
    checksum: String,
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
            checksum: checksum(&[&f64_bytes(&self.capture_time)]),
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
        let header: TractionHeader = read_header(&mut zip, TRACTION_FORMAT)?;
        check_members(&zip, bytes, &["header", "x", "y", "speed", "q", "T"])?;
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
        let p = &g.plane;
        let r2 = header.limits.capture_radius * header.limits.capture_radius;
        let plane = p.nx * p.ny;
        check_capture_time(&t, |k| {
            let (i, j) = ((k % plane) % p.nx, (k % plane) / p.nx);
            p.x(i) * p.x(i) + p.y(j) * p.y(j) < r2 * (1.0 - 1e-9)
        })?;
        check_checksum(&header.checksum, checksum(&[&f64_bytes(&t)]))?;
        check_axis("x", &read_axis(&mut zip, "x", p.nx)?, |i| p.x(i))?;
        check_axis("y", &read_axis(&mut zip, "y", p.ny)?, |j| p.y(j))?;
        check_axis("speed", &read_axis(&mut zip, "speed", g.nv)?, |m| g.v(m))?;
        check_axis("q", &read_axis(&mut zip, "q", g.nw)?, |l| if g.nw == 1 { 0.0 } else { -1.0 + l as f64 * g.dq })?;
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

/// A header read from its JSON: the format and version first (so that an old file is told it
/// is old, not that a field is missing), then every field.
fn parse_header<H: serde::de::DeserializeOwned>(raw: &[u8], format: &str) -> Result<H, ArchiveError> {
    let tree: serde_json::Value = serde_json::from_slice(raw).map_err(|e| content(format!("header: {e}")))?;
    let name = tree.get("format").and_then(|f| f.as_str()).unwrap_or("(none)");
    let version = tree.get("version").and_then(|v| v.as_u64()).unwrap_or(0);
    check_version(name, u32::try_from(version).unwrap_or(0), format)?;
    serde_json::from_value(tree).map_err(|e| content(format!("header: {e}")))
}

fn read_header<H: serde::de::DeserializeOwned>(
    zip: &mut zip::ZipArchive<Cursor<&[u8]>>,
    format: &str,
) -> Result<H, ArchiveError> {
    let raw: Vec<u8> = read_member(zip, "header", 1 << 20)?.into_vec().map_err(container)?;
    parse_header(&raw, format)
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
            checksum: String::new(),
        };
        let k = self.snapshots.len();
        let phi: Vec<f32> = self.snapshots.iter().flatten().copied().collect();
        let header = Header { checksum: checksum(&[&f64_bytes(&self.capture_time), &f32_bytes(&phi)]), ..header };
        let json = serde_json::to_vec(&header).map_err(container)?;
        let (x, y, t) = self.full_plane();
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
    /// inconsistent shapes, settings the solver would refuse and arrays that are not a solved
    /// game's or not the ones saved (module docs, "What a reader checks").
    pub fn from_npz(bytes: &[u8]) -> Result<Self, ArchiveError> {
        let mut zip = zip::ZipArchive::new(Cursor::new(bytes)).map_err(container)?;
        check_members(&zip, bytes, &["header", "x", "y", "T", "phi_snapshots", "snapshot_times"])?;
        // Every member's size is checked against the header before it is read.
        let mut member = |name: &str, limit: u64| read_member(&mut zip, name, limit);
        let header: Header = {
            let raw: Vec<u8> = member("header", 1 << 20)?.into_vec().map_err(container)?;
            parse_header(&raw, FORMAT)?
        };
        validate(&header.game, &header.settings).map_err(|e| content(e.to_string()))?;
        let (nx, ny) = (header.nx, header.ny);
        if nx != header.settings.nodes || ny != (nx - 1) / 2 + 1 {
            return Err(content(format!("grid {nx} × {ny} does not match {} nodes a side", header.settings.nodes)));
        }
        let grid = HalfGrid::new(nx, header.settings.extent, super::grid::Rounding::Divide);
        if header.dx.to_bits() != grid.dx.to_bits() || header.extent.to_bits() != grid.extent.to_bits() {
            return Err(content(format!(
                "the header's spacing {} m and extent {} m are not the settings' {} m and {} m",
                header.dx, header.extent, grid.dx, grid.extent
            )));
        }
        if !(header.time_step.is_finite() && header.time_step > 0.0 && header.final_time.is_finite()) {
            return Err(content("the header's time step or final time is not a positive finite number"));
        }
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
        if phi.iter().any(|v| !v.is_finite()) {
            return Err(content("`phi_snapshots` holds a value that is not finite"));
        }
        let r2 = header.game.capture_radius * header.game.capture_radius;
        check_capture_time(&capture_time, |k| {
            let (x, y) = (grid.x(k % nx), grid.y(k / nx));
            x * x + y * y < r2 * (1.0 - 1e-9)
        })?;
        check_checksum(&header.checksum, checksum(&[&f64_bytes(&capture_time), &f32_bytes(&phi)]))?;
        let k = shape[0] as usize;
        let interval = header.settings.snapshot_interval;
        check_axis("snapshot_times", &read_axis(&mut zip, "snapshot_times", k)?, |i| i as f64 * interval)?;
        check_axis("x", &read_axis(&mut zip, "x", nx)?, |i| grid.x(i))?;
        let y = |j: usize| grid.y(j.abs_diff(ny - 1)) * if j < ny - 1 { -1.0 } else { 1.0 };
        check_axis("y", &read_axis(&mut zip, "y", rows)?, y)?;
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
mod tests;
