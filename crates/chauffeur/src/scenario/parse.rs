//! Scenario text: TOML or a JSON-like tree checked against the schema's shape, then
//! deserialized, errors naming the dotted key.

use super::Scenario;
use super::shape;

/// Parses a scenario from TOML text (not validated: call [`Scenario::validate`]). An error names
/// the dotted key of the offending value (`key `surface.mu`: invalid type: …`).
///
/// ```
/// let s = chauffeur::scenario::from_toml("[surface]\nmu = 0.5\n").unwrap();
/// assert_eq!(s.surface.mu, 0.5);
/// let e = chauffeur::scenario::from_toml("[surface]\nmu = \"wet\"\n").unwrap_err();
/// assert!(e.contains("surface.mu"), "{e}");
/// ```
pub fn from_toml(text: &str) -> Result<Scenario, String> {
    let tree: toml::Value = parse_toml(text)?;
    shape::check(&shape::from_toml(&tree), &shape::schema(), "")?;
    parse_toml(text)
}

/// A scenario from a tree (JSON-like values, as any serde front end gives: a Python dict, a
/// study's base with its varied keys set), its errors naming the dotted key. Not validated.
pub fn from_tree(tree: serde_json::Value) -> Result<Scenario, String> {
    shape::check(&tree, &shape::schema(), "")?;
    serde_path_to_error::deserialize(tree).map_err(|e| {
        let path = e.path().to_string();
        let msg = e.into_inner().to_string();
        if path == "." || path.is_empty() { msg } else { format!("key `{path}`: {msg}") }
    })
}

/// Line and column (both from 1) of a byte offset in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Any serde structure from TOML text, its errors naming the dotted key (scenarios, studies).
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, String> {
    let de = toml::Deserializer::new(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let mut msg = inner.message().trim().replace('\n', " ");
        if msg.is_empty() {
            // The parser says nothing when the text ends where a value must come (`key =`).
            msg = "a value is missing here".to_string();
        }
        let at = inner.span().map(|r| line_column(text, r.start));
        let at = at.map(|(l, c)| format!("line {l}, column {c}: ")).unwrap_or_default();
        if path == "." || path.is_empty() { format!("{at}{msg}") } else { format!("{at}key `{path}`: {msg}") }
    })
}

/// A scenario as TOML text (the structure of a scenario file; [`from_toml`] reads it back equal).
pub fn to_toml(s: &Scenario) -> Result<String, String> {
    toml::to_string(s).map_err(|e| e.to_string())
}
