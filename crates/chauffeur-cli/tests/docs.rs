//! The repository's documents stand alone: every relative link in the README, the top-level
//! documents, `docs/` and the guide (`docs/guide/src`, with its includes) resolves to a file
//! inside the repository, none points to a path outside it (a clone has nothing beside it), and
//! the guide's table of contents names every page it has.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

fn documents(root: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> =
        ["README.md", "ARCHITECTURE.md", "BENCHMARKS.md", "CHANGELOG.md"].iter().map(|f| root.join(f)).collect();
    for d in ["docs", "crates/chauffeur", "crates/chauffeur-cli"] {
        for e in std::fs::read_dir(root.join(d)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "md") {
                out.push(p);
            }
        }
    }
    let mut guide = Vec::new();
    files_under(&root.join("docs/guide/src"), &["md"], &mut guide);
    out.extend(guide);
    out
}

/// The files a guide page includes (mdBook's `{{#include path}}`).
fn includes(text: &str) -> Vec<String> {
    text.match_indices("{{#include ")
        .filter_map(|(i, m)| {
            let rest = &text[i + m.len()..];
            rest.find("}}").map(|end| rest[..end].trim().split(':').next().unwrap_or("").to_string())
        })
        .collect()
}

/// The targets of the Markdown links `[text](target)` and images `![alt](target)` of a text.
fn link_targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("](") {
        let after = &rest[i + 2..];
        let end = after.find(')').unwrap_or(after.len());
        out.push(after[..end].trim().to_string());
        rest = &after[end..];
    }
    out
}

#[test]
fn every_link_of_the_documents_resolves_inside_the_repository() {
    let root = root();
    let docs = documents(&root);
    assert!(docs.len() >= 6, "{docs:?}");
    let mut checked = 0;
    for doc in &docs {
        let text = std::fs::read_to_string(doc).unwrap();
        // No path that leaves the repository, in a link or in prose.
        assert!(!text.contains("../shared"), "{} names a path outside the repository", doc.display());
        for target in link_targets(&text) {
            if target.starts_with("http://") || target.starts_with("https://") || target.starts_with('#') {
                continue;
            }
            // A title after the path ("…"), an anchor after '#'.
            let file = target.split_whitespace().next().unwrap_or("").split('#').next().unwrap();
            let path = doc.parent().unwrap().join(file);
            let resolved = path.canonicalize().unwrap_or_else(|e| panic!("{}: link `{target}`: {e}", doc.display()));
            assert!(resolved.starts_with(&root), "{}: link `{target}` leaves the repository", doc.display());
            // The guide's pages link within the guide: the built book has nothing else.
            if doc.starts_with(root.join("docs/guide/src")) {
                assert!(
                    resolved.starts_with(root.join("docs/guide/src")),
                    "{}: link `{target}` leaves the guide (the built book would not have it)",
                    doc.display()
                );
            }
            checked += 1;
        }
        for target in includes(&text) {
            let path = doc.parent().unwrap().join(&target);
            let resolved = path.canonicalize().unwrap_or_else(|e| panic!("{}: include `{target}`: {e}", doc.display()));
            assert!(resolved.starts_with(&root), "{}: include `{target}` leaves the repository", doc.display());
            checked += 1;
        }
    }
    // The README links its documents, licences and figures.
    assert!(checked >= 10, "only {checked} relative links found");
}

#[test]
fn the_guide_s_contents_name_every_page_and_only_pages_it_has() {
    let src = root().join("docs/guide/src");
    let summary = std::fs::read_to_string(src.join("SUMMARY.md")).unwrap();
    let listed: Vec<String> = link_targets(&summary);
    let mut pages = Vec::new();
    files_under(&src, &["md"], &mut pages);
    for page in &pages {
        let rel = page.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
        if rel != "SUMMARY.md" {
            assert!(listed.contains(&rel), "docs/guide/src/{rel} is not in SUMMARY.md");
        }
    }
    for l in &listed {
        assert!(src.join(l).is_file(), "SUMMARY.md lists {l}, which does not exist");
    }
    assert!(listed.len() >= 15, "{listed:?}");
}

#[test]
fn the_include_parser_finds_included_files() {
    assert_eq!(includes("a {{#include ../../x.md}} b {{#include y.rs:3:5}}"), ["../../x.md", "y.rs"]);
}

#[test]
fn the_link_parser_finds_links_and_images() {
    let t = "see [a](docs/x.md) and ![fig](docs/y.png \"t\") or [web](https://e.org)";
    assert_eq!(link_targets(t), ["docs/x.md", "docs/y.png \"t\"", "https://e.org"]);
}

/// Every text file under `dir` (recursively) with one of `exts`.
fn files_under(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if p.is_dir() {
            // Not the build outputs: the Rust target, Python's caches, the built guide.
            if !name.starts_with('.') && !["target", "__pycache__", "book"].contains(&name) {
                files_under(&p, exts, out);
            }
        } else if p.extension().and_then(|x| x.to_str()).is_some_and(|x| exts.contains(&x)) {
            out.push(p);
        }
    }
}

#[test]
fn no_file_tells_its_history_in_place_of_a_reason() {
    // Code and documents say why, not which issue or which round of work made them so: no
    // "issue N" / "issue #N" and no ordinal labels of past work (an ordinal before "session").
    let root = root();
    let mut files = Vec::new();
    for d in ["crates", "scripts", "docs", "examples"] {
        files_under(&root.join(d), &["rs", "py", "pyi", "md", "toml", "sh", "html", "j2"], &mut files);
    }
    files.extend(documents(&root));
    files.push(root.join(".ci/run"));
    files.push(root.join("scripts/test"));
    let ordinals = [
        "first",
        "second",
        "third",
        "fourth",
        "fifth",
        "sixth",
        "seventh",
        "eighth",
        "ninth",
        "tenth",
        "eleventh",
        "twelfth",
        "thirteenth",
        "fourteenth",
        "fifteenth",
    ];
    let mut checked = 0;
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f) else { continue };
        checked += 1;
        let lower = text.to_lowercase();
        let words: Vec<&str> =
            lower.split(|c: char| !c.is_alphanumeric() && c != '#').filter(|w| !w.is_empty()).collect();
        for pair in words.windows(2) {
            let numbered = pair[1].trim_start_matches('#').chars().next().is_some_and(|c| c.is_ascii_digit());
            assert!(!(pair[0] == "issue" && numbered), "{}: \"{} {}\"", f.display(), pair[0], pair[1]);
            assert!(
                !(ordinals.contains(&pair[0]) && ["session", "round", "build", "issue"].contains(&pair[1])),
                "{}: \"{} {}\"",
                f.display(),
                pair[0],
                pair[1]
            );
        }
    }
    assert!(checked > 100, "only {checked} files read");
    // The documents a reader opens first describe the project as it is: no ordinal past the
    // fifth at all there (the labels a diary of work numbers its entries with).
    for doc in documents(&root) {
        let lower = std::fs::read_to_string(&doc).unwrap().to_lowercase();
        for w in lower.split(|c: char| !c.is_alphanumeric()) {
            assert!(!ordinals[5..].contains(&w), "{}: \"{w}\"", doc.display());
        }
    }
}
