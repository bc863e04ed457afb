//! The library's modules import down a fixed order, never up, and keep no ambient state.
//!
//! The order is ARCHITECTURE.md's layer table (lowest first): a module may use the modules before
//! it and never one after it, so there is no import circle either. The test reads every source
//! file of the library, drops comments and the `#[cfg(test)] mod tests` block at its end (a test
//! may build on anything), and resolves each `crate::…` and `super::…` path (brace groups
//! expanded) to the longest module it names. A module's facade (`mod.rs`) ranks where its own
//! code needs it; its `pub use` re-exports of its children are not dependencies.
//!
//! It also refuses mutable global state: a `static` item holding a cell, a lock, an atomic or a
//! lazily initialised value (`OnceLock`, `LazyLock`), `thread_local!`, `static mut`, or a leaked
//! allocation. State belongs to the value that uses it (a plant's lazily built table is a field
//! of the plant).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The layer order, lowest first. A new module gets its place here and in ARCHITECTURE.md.
const ORDER: &[&str] = &[
    "frame",
    "tire::saturated",
    "tire",
    "robot",
    "game",
    "game::grid",
    "game::kind",
    "game::tube",
    "game::sweep",
    "game::richardson",
    "game::solver",
    "game::strategy",
    "game::traction",
    "game::traction::grid",
    "game::traction::motions",
    "game::traction::value",
    "game::archive",
    "sim::ode",
    "sim::outcome",
    "sim::interface",
    "sim::disturbance",
    "sim::engine",
    "sim::kinematic",
    "sim::plant",
    "sim",
    "evader",
    "guidance",
    "control::io_linearization",
    "control::feedback",
    "control::classical",
    "control::open_loop",
    "control::near_optimal",
    "control::traction_optimal",
    "control",
    "scenario",
    "scenario::presets",
    "scenario::keys",
    "scenario::shape",
    "scenario::parse",
    "scenario::validate",
    "scenario::ranges",
    "trajectory",
    "recording",
    "plan",
    "run",
    "env",
    "adversary::cmaes",
    "adversary",
    "study::games",
    "study",
    "paper",
];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `src/a/b.rs` → `a::b`, `src/a/mod.rs` → `a`, `src/lib.rs` → ``.
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel.iter().map(|c| c.to_string_lossy().into_owned()).collect();
    if parts.last().is_some_and(|l| l == "mod" || l == "lib" || l == "main") {
        parts.pop();
    }
    parts.join("::")
}

/// The code of a file: comments and the trailing test module removed, string literals emptied.
fn code(text: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let all: Vec<&str> = text.lines().collect();
    for (i, line) in all.iter().enumerate() {
        let t = line.trim();
        if t == "#[cfg(test)]" && all.get(i + 1).is_some_and(|n| n.trim().starts_with("mod tests")) {
            break;
        }
        let mut out = String::new();
        let mut in_str = false;
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            if in_str {
                if c == '\\' {
                    chars.next();
                } else if c == '"' {
                    in_str = false;
                    out.push('"');
                }
            } else if c == '"' {
                in_str = true;
                out.push('"');
            } else if c == '/' && chars.peek() == Some(&'/') {
                break;
            } else {
                out.push(c);
            }
        }
        lines.push(out);
    }
    lines
}

/// Expands `a::{b, c::{d}}` at the start of `rest` into paths (`a::b`, `a::c::d`).
fn expand(prefix: &str, rest: &str, out: &mut Vec<String>) {
    let ident_end = rest.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(rest.len());
    let (ident, after) = rest.split_at(ident_end);
    let here = if ident.is_empty() { prefix.to_string() } else { format!("{prefix}::{ident}") };
    if let Some(next) = after.strip_prefix("::") {
        if let Some(group) = next.strip_prefix('{') {
            // Split the group at its top-level commas.
            let (mut depth, mut start) = (0usize, 0usize);
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => {
                        expand(&here, group[start..i].trim(), out);
                        return;
                    }
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        expand(&here, group[start..i].trim(), out);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            return;
        }
        expand(&here, next, out);
    } else {
        out.push(here);
    }
}

/// The modules a file's code refers to (resolved to the longest known module).
fn references(module: &str, is_facade: bool, lines: &[String], known: &[&str]) -> Vec<(usize, String)> {
    // `super` of `a::b` (a/b.rs) is `a`; of the facade `a` (a/mod.rs) the crate root.
    let parent = module.rsplit_once("::").map_or("", |p| p.0);
    let children: Vec<&str> = known
        .iter()
        .filter_map(|k| k.strip_prefix(module).and_then(|r| r.strip_prefix("::")))
        .filter(|r| !r.contains("::"))
        .collect();
    let mut found = Vec::new();
    for (n, line) in lines.iter().enumerate() {
        let t = line.trim_start();
        let reexport = t.starts_with("pub use ") || t.starts_with("pub(crate) use ");
        if t.starts_with("mod ") || t.starts_with("pub mod ") {
            continue;
        }
        let mut paths = Vec::new();
        let bytes = line.as_bytes();
        for (i, _) in line.match_indices("crate::").chain(line.match_indices("super::")) {
            if i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_' || bytes[i - 1] == b':') {
                continue;
            }
            let (root, rest) = if line[i..].starts_with("crate::") {
                (String::new(), &line[i + "crate::".len()..])
            } else {
                (parent.to_string(), &line[i + "super::".len()..])
            };
            let mut here = Vec::new();
            expand(&root, rest, &mut here);
            paths.extend(here.into_iter().map(|p| p.trim_start_matches("::").to_string()));
        }
        // A facade's bare paths into its children are dependencies too (not its re-exports).
        if is_facade && !reexport {
            for child in &children {
                for (i, _) in line.match_indices(&format!("{child}::")) {
                    if i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_' || bytes[i - 1] == b':') {
                        continue;
                    }
                    paths.push(format!("{module}::{child}"));
                }
            }
        }
        for p in paths {
            let target = known
                .iter()
                .filter(|k| p == **k || p.starts_with(&format!("{k}::")))
                .max_by_key(|k| k.len())
                .map(|k| k.to_string());
            if let Some(t) = target {
                found.push((n + 1, t));
            }
        }
    }
    found
}

fn library() -> (PathBuf, Vec<PathBuf>) {
    crate_sources(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"))
}

fn crate_sources(src: &Path) -> (PathBuf, Vec<PathBuf>) {
    let src = src.to_path_buf();
    let mut files = Vec::new();
    sources(&src, &mut files);
    files.sort();
    (src, files)
}

#[test]
fn every_module_has_a_layer_and_imports_only_downward() {
    let (src, files) = library();
    let rank: BTreeMap<&str, usize> = ORDER.iter().enumerate().map(|(i, m)| (*m, i)).collect();
    let mut upward = Vec::new();
    let mut seen = 0;
    for file in &files {
        let module = module_of(&src, file);
        // A module's tests kept in their own file are test code (any import is theirs to make).
        if module.is_empty() || module.ends_with("::tests") {
            continue;
        }
        seen += 1;
        let Some(&mine) = rank.get(module.as_str()) else {
            panic!(
                "{module} ({}) has no place in the layer order: add it to ORDER and ARCHITECTURE.md",
                file.display()
            );
        };
        let is_facade = file.file_name().is_some_and(|n| n == "mod.rs");
        let text = std::fs::read_to_string(file).unwrap();
        for (line, target) in references(&module, is_facade, &code(&text), ORDER) {
            if rank[target.as_str()] > mine {
                upward.push(format!("{}:{line}: {module} uses {target}, which is above it", file.display()));
            }
        }
    }
    assert_eq!(seen, ORDER.len(), "every module in ORDER is a file of the library");
    assert!(upward.is_empty(), "imports up the layer order:\n{}", upward.join("\n"));
}

/// An import circle among a crate's modules, if there is one (a depth-first search).
fn circle(src: &Path) -> Option<Vec<String>> {
    let (src, files) = crate_sources(src);
    let modules: Vec<String> = files.iter().map(|f| module_of(&src, f)).filter(|m| !m.is_empty()).collect();
    let known: Vec<&str> = modules.iter().map(String::as_str).collect();
    let mut edges: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for file in &files {
        let module = module_of(&src, file);
        if module.is_empty() {
            continue;
        }
        let is_facade = file.file_name().is_some_and(|n| n == "mod.rs");
        let text = std::fs::read_to_string(file).unwrap();
        let mut to: Vec<String> =
            references(&module, is_facade, &code(&text), &known).into_iter().map(|r| r.1).collect();
        to.retain(|t| *t != module);
        to.sort();
        to.dedup();
        edges.insert(module, to);
    }
    fn visit(
        m: &str,
        edges: &BTreeMap<String, Vec<String>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(m.to_string(), 1);
        path.push(m.to_string());
        for t in edges.get(m).into_iter().flatten() {
            match state.get(t.as_str()) {
                Some(1) => {
                    let from = path.iter().position(|p| p == t).unwrap();
                    let mut c = path[from..].to_vec();
                    c.push(t.clone());
                    return Some(c);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(t, edges, state, path) {
                        return Some(c);
                    }
                }
            }
        }
        state.insert(m.to_string(), 2);
        path.pop();
        None
    }
    let mut state = BTreeMap::new();
    for m in edges.keys() {
        if !state.contains_key(m.as_str()) {
            if let Some(c) = visit(m, &edges, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn neither_the_library_nor_the_program_has_an_import_circle() {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    assert_eq!(circle(&here.join("src")), None, "the library");
    // The program beside it in the workspace (absent from a packaged crate).
    let program = here.join("../chauffeur-cli/src");
    if program.is_dir() {
        assert_eq!(circle(&program), None, "the program");
    }
}

#[test]
fn the_resolver_sees_uses_paths_groups_and_facades() {
    // The test above can fail: a downward use, an upward use in a group and a facade's bare
    // path into a child are all found, and comments, strings and re-exports are not.
    let lines = code(concat!(
        "use crate::game::{GameParams, solver::ValueFunction};\n",
        "use super::feedback::Reference; // crate::paper\n",
        "let x = \"crate::run\";\n",
        "pub use near_optimal::Thing;\n",
        "let y = near_optimal::f();\n",
        "#[cfg(test)]\nmod tests {\n use crate::study;\n}\n",
    ));
    let got = references("control::traction_optimal", false, &lines, ORDER);
    let targets: Vec<&str> = got.iter().map(|(_, t)| t.as_str()).collect();
    assert_eq!(targets, ["game", "game::solver", "control::feedback"]);
    let got = references("control", true, &lines, ORDER);
    let targets: Vec<&str> = got.iter().map(|(_, t)| t.as_str()).collect();
    assert_eq!(targets, ["game", "game::solver", "control::near_optimal"]);
    // And the circle search finds one: two modules that use each other.
    let dir = std::env::temp_dir().join(format!("chauffeur-layering-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("main.rs"), "mod a;\nmod b;\n").unwrap();
    std::fs::write(dir.join("a.rs"), "use crate::b::f;\n").unwrap();
    std::fs::write(dir.join("b.rs"), "pub fn f() { crate::a::g() }\n").unwrap();
    let found = circle(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(found, Some(vec!["a".to_string(), "b".to_string(), "a".to_string()]));
}

#[test]
fn the_library_keeps_no_global_mutable_state() {
    let (_, files) = library();
    let mut found = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        for (n, line) in code(&text).iter().enumerate() {
            let t = line.trim_start();
            let t = t.strip_prefix("pub ").or_else(|| t.strip_prefix("pub(crate) ")).unwrap_or(t);
            let banned = ["thread_local!", "static mut", "Box::leak", "lazy_static!"];
            let global_static = t.starts_with("static ")
                && ["Mutex", "RwLock", "Atomic", "Cell", "OnceLock", "LazyLock"].iter().any(|k| t.contains(k));
            if global_static || banned.iter().any(|b| t.contains(b)) {
                found.push(format!("{}:{}: {}", file.display(), n + 1, line.trim()));
            }
        }
    }
    assert!(found.is_empty(), "global mutable state in the library:\n{}", found.join("\n"));
}
