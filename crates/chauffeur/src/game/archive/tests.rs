//! Tests of the parent module.

use super::*;

fn small() -> ValueFunction {
    ValueFunction::solve(&GameParams::default(), &SolverSettings { nodes: 51, ..SolverSettings::default() }).unwrap()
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

/// An archive's members, by name, in order.
fn members(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
    let mut zip = zip::ZipArchive::new(Cursor::new(bytes)).unwrap();
    (0..zip.len())
        .map(|i| {
            let mut f = zip.by_index(i).unwrap();
            let mut b = Vec::new();
            f.read_to_end(&mut b).unwrap();
            (f.name().trim_end_matches(".npy").to_string(), b)
        })
        .collect()
}

/// An archive of these members.
fn rezip(members: &[(String, Vec<u8>)]) -> Vec<u8> {
    let m: Vec<(&str, Vec<u8>)> = members.iter().map(|(n, b)| (n.as_str(), b.clone())).collect();
    zip_members(&m).unwrap()
}

/// The archive with one member's array replaced (a `.npy` of the same dtype and shape).
fn with_member(bytes: &[u8], name: &str, replace: impl Fn(&[u8]) -> Vec<u8>) -> Vec<u8> {
    let mut m = members(bytes);
    for (n, b) in &mut m {
        if n == name {
            *b = replace(b);
        }
    }
    rezip(&m)
}

fn f64_member(b: &[u8], f: impl Fn(f64) -> f64) -> Vec<u8> {
    let file = npyz::NpyFile::new(b).unwrap();
    let shape = file.shape().to_vec();
    let v: Vec<f64> = file.into_vec().unwrap();
    npy(&shape, &v.into_iter().map(f).collect::<Vec<_>>()).unwrap()
}

fn header_member(b: &[u8], edit: impl Fn(&mut serde_json::Value)) -> Vec<u8> {
    let raw: Vec<u8> = npyz::NpyFile::new(b).unwrap().into_vec().unwrap();
    let mut h: serde_json::Value = serde_json::from_slice(&raw).unwrap();
    edit(&mut h);
    let json = serde_json::to_vec(&h).unwrap();
    npy(&[json.len() as u64], &json).unwrap()
}

#[test]
fn an_edited_or_inconsistent_saved_game_is_refused_naming_what_is_wrong() {
    let good = small().to_npz().unwrap();
    ValueFunction::from_npz(&good).unwrap();
    type Edit = Box<dyn Fn(&[u8]) -> Vec<u8>>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        ("T all NaN", Box::new(|g| with_member(g, "T", |b| f64_member(b, |_| f64::NAN))), "`T` holds NaN"),
        ("T all zero", Box::new(|g| with_member(g, "T", |b| f64_member(b, |_| 0.0))), "no finite positive time"),
        ("T negated", Box::new(|g| with_member(g, "T", |b| f64_member(b, |t| -t))), "a capture time is ≥ 0"),
        (
            "T scaled (still a plausible game)",
            Box::new(|g| with_member(g, "T", |b| f64_member(b, |t| 1.5 * t))),
            "checksum",
        ),
        (
            "snapshots NaN",
            Box::new(|g| {
                with_member(g, "phi_snapshots", |b| {
                    let file = npyz::NpyFile::new(b).unwrap();
                    let shape = file.shape().to_vec();
                    let v: Vec<f32> = file.into_vec().unwrap();
                    npy(&shape, &vec![f32::NAN; v.len()]).unwrap()
                })
            }),
            "not finite",
        ),
        (
            "dx = 0 in the header",
            Box::new(|g| with_member(g, "header", |b| header_member(b, |h| h["dx"] = 0.0.into()))),
            "spacing",
        ),
        (
            "the checksum removed",
            Box::new(|g| {
                with_member(g, "header", |b| {
                    header_member(b, |h| {
                        h.as_object_mut().unwrap().remove("checksum");
                    })
                })
            }),
            "checksum",
        ),
        (
            "version 1",
            Box::new(|g| with_member(g, "header", |b| header_member(b, |h| h["version"] = 1.into()))),
            "version 1",
        ),
        (
            "a second T",
            Box::new(|g| {
                // The zip writer refuses a duplicate name (Python's zipfile does not): write
                // the copy as `Z.npy` and rename it in the archive's bytes.
                let mut m = members(g);
                let t = m.iter().find(|(n, _)| n == "T").unwrap().1.clone();
                m.push(("Z".into(), t));
                let mut bytes = rezip(&m);
                for k in 0..bytes.len() - 5 {
                    if &bytes[k..k + 5] == b"Z.npy" {
                        bytes[k] = b'T';
                    }
                }
                bytes
            }),
            "twice",
        ),
        (
            "an extra member",
            Box::new(|g| {
                let mut m = members(g);
                m.push(("notes".into(), npy(&[1], &[1.0f64]).unwrap()));
                rezip(&m)
            }),
            "unexpected member",
        ),
        ("x shifted", Box::new(|g| with_member(g, "x", |b| f64_member(b, |x| x + 1.0))), "`x[0]`"),
    ];
    for (what, edit, says) in cases {
        let e = ValueFunction::from_npz(&edit(&good)).err().unwrap_or_else(|| panic!("{what}: accepted"));
        let msg = e.to_string();
        assert!(matches!(e, ArchiveError::Content(_)), "{what}: {msg}");
        assert!(msg.contains(says), "{what}: `{msg}` does not say `{says}`");
    }
}

#[test]
fn a_damaged_byte_anywhere_is_refused_or_harmless() {
    // Seeded single-byte damage at random places of a saved game: the reader never panics,
    // and whatever it still accepts reads back as the game that was saved (the byte was in
    // a part no array depends on, such as a zip field the reader does not use).
    use rand::{Rng, SeedableRng};
    let v = small();
    let good = v.to_npz().unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
    let (mut refused, mut harmless) = (0, 0);
    for _ in 0..300 {
        let mut bad = good.clone();
        let k = rng.random_range(0..bad.len());
        bad[k] ^= rng.random_range(1..=255u8);
        match ValueFunction::from_npz(&bad) {
            Err(_) => refused += 1,
            Ok(back) => {
                let same = back.capture_time.iter().zip(&v.capture_time).all(|(a, b)| a.to_bits() == b.to_bits())
                    && back.snapshots == v.snapshots
                    && (back.game, back.settings) == (v.game, v.settings);
                assert!(same, "a damaged byte at {k} was accepted as another game");
                harmless += 1;
            }
        }
    }
    assert!(refused > 250, "{refused} refused, {harmless} harmless");
}

#[test]
fn an_edited_traction_game_is_refused() {
    let good = small_traction(Variant::InstantTurn).to_npz().unwrap();
    TractionValue::from_npz(&good).unwrap();
    let scaled = with_member(&good, "T", |b| f64_member(b, |t| 2.0 * t));
    assert!(TractionValue::from_npz(&scaled).unwrap_err().to_string().contains("checksum"));
    let nan = with_member(&good, "T", |b| f64_member(b, |_| f64::NAN));
    assert!(TractionValue::from_npz(&nan).unwrap_err().to_string().contains("NaN"));
    let speed = with_member(&good, "speed", |b| f64_member(b, |v| v * 0.5));
    assert!(TractionValue::from_npz(&speed).unwrap_err().to_string().contains("`speed[0]`"));
}

fn small_traction(variant: Variant) -> TractionValue {
    use super::super::traction::TractionAccuracy;
    let scenario = crate::scenario::preset("traction-optimal").unwrap();
    let limits = scenario.traction_limits(variant);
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
        assert_eq!((v.variant, v.limits, v.settings, v.steps), (back.variant, back.limits, back.settings, back.steps));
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
