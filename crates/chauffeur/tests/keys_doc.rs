//! docs/scenario-keys.md and docs/trajectory-columns.md are the tables the code makes
//! (`scenario::ranges::ranges_markdown`, `trajectory::columns_markdown`): regenerate them with
//! `CHAUFFEUR_WRITE_DOCS=1 cargo test -p chauffeur --test keys_doc`.

use chauffeur::scenario::ranges::{ranges, ranges_markdown};

/// Checks (or with `CHAUFFEUR_WRITE_DOCS`, writes) a generated file under docs/.
fn check_generated(name: &str, made: &str) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs").join(name);
    if std::env::var_os("CHAUFFEUR_WRITE_DOCS").is_some() {
        std::fs::write(&path, made).unwrap();
    }
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        on_disk == made,
        "docs/{name} is out of date: CHAUFFEUR_WRITE_DOCS=1 cargo test -p chauffeur --test keys_doc"
    );
}

#[test]
fn the_keys_table_in_the_docs_is_the_code_s() {
    check_generated("scenario-keys.md", &ranges_markdown());
}

#[test]
fn every_numeric_key_has_a_range_of_its_own() {
    let r = ranges();
    assert!(r.len() > 60, "{} numeric keys", r.len());
    for k in &r {
        assert!(!k.allowed.is_empty(), "{}", k.key);
        // A NaN is refused by the key's own check, not waved through or blamed on another key.
        assert!(k.allowed != "any number", "{} accepts NaN", k.key);
    }
    let mu = r.iter().find(|k| k.key == "surface.mu").unwrap();
    assert_eq!((mu.default.as_str(), mu.allowed.as_str()), ("0.3", "a number in [0.01, 2]"));
}

#[test]
fn the_trajectory_columns_in_the_docs_are_the_code_s() {
    check_generated("trajectory-columns.md", &chauffeur::trajectory::columns_markdown());
}
