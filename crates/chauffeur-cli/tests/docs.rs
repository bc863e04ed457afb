//! The repository's documents stand alone: every relative link in the README, the top-level
//! documents and `docs/` resolves to a file inside the repository, and none points to a path
//! outside it (a clone has nothing beside it).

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
    out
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
            checked += 1;
        }
    }
    // The README links its documents, licences and figures.
    assert!(checked >= 10, "only {checked} relative links found");
}

#[test]
fn the_link_parser_finds_links_and_images() {
    let t = "see [a](docs/x.md) and ![fig](docs/y.png \"t\") or [web](https://e.org)";
    assert_eq!(link_targets(t), ["docs/x.md", "docs/y.png \"t\"", "https://e.org"]);
}
