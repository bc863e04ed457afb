//! The allowed range of every numeric key, read off the validation itself (the table of
//! docs/scenario-keys.md).

use super::Scenario;
use super::keys::{all, complete};
use super::parse::from_toml;

/// A numeric key of a scenario: its default (what a file that leaves it out gets) and what the
/// validation allows.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyRange {
    /// The dotted key.
    pub key: String,
    /// The default value, as TOML writes it (`none` for an optional key).
    pub default: String,
    /// What is allowed, in the validation's own words.
    pub allowed: String,
}

/// The allowed range of every numeric key, read off the validation itself: each key is set to
/// NaN in a complete, valid scenario and the refusal's `allowed` is recorded, so the table
/// cannot fall out of step with the checks (docs/scenario-keys.md is made from it).
pub fn ranges() -> Vec<KeyRange> {
    use crate::scenario::{EvaderPolicyKind, PursuerKind};
    let mut base = complete();
    base.pursuer.kind = PursuerKind::NearOptimal;
    base.evader.policy = EvaderPolicyKind::Optimal;
    base.pursuer.schedule = None;
    base.pursuer.schedule_file = None;
    base.evader.schedule = Some(crate::evader::HeadingSchedule { step: 0.1, headings: vec![0.0, 0.5] });
    let g = &mut base.pursuer.near_optimal;
    (g.f3_bound, g.alpha, g.esc_gain, g.entry_pole) = (Some(50.0), Some(2.3), Some(10.0), Some(10.0));
    g.curve_speed = Some(0.85);
    debug_assert!(base.validate().is_ok(), "the probe's base is valid");
    let tree: toml::Value = toml::from_str(&toml::to_string(&base).expect("serializes")).expect("parses");
    let defaults = serde_json::to_value(Scenario::default()).expect("serializes");
    let mut out = Vec::new();
    for key in all() {
        let Some(v) = lookup_toml(&tree, &key) else { continue };
        let probe = match v {
            toml::Value::Float(_) | toml::Value::Integer(_) => toml::Value::Float(f64::NAN),
            toml::Value::Array(a) if a.iter().all(|x| x.is_float() || x.is_integer()) && !a.is_empty() => {
                let mut a = a.clone();
                a[0] = toml::Value::Float(f64::NAN);
                toml::Value::Array(a)
            }
            _ => continue,
        };
        let integer = v.is_integer();
        let mut t = tree.clone();
        set_toml(&mut t, &key, if integer { toml::Value::Integer(0) } else { probe });
        let mut text = toml::to_string(&t).expect("serializes");
        if integer && matches!(from_toml(&text).map(|s| s.validate()), Ok(Ok(()))) {
            // An integer key whose 0 is allowed (a count that may be none, a seed): its range's
            // other end.
            set_toml(&mut t, &key, toml::Value::Integer(i64::MAX));
            text = toml::to_string(&t).expect("serializes");
        }
        let allowed = match from_toml(&text).map(|s| s.validate()) {
            Ok(Err(e)) if e.key == key || e.key.starts_with(&format!("{key}[")) => e.allowed,
            Ok(Err(e)) => format!("checked with `{}`: {}", e.key, e.allowed),
            Ok(Ok(())) => "any number".to_string(),
            Err(e) => e,
        };
        let default = match lookup_json(&defaults, &key) {
            None | Some(serde_json::Value::Null) => "none".to_string(),
            Some(d) => d.to_string(),
        };
        out.push(KeyRange { key, default, allowed });
    }
    out
}

fn lookup_toml<'a>(v: &'a toml::Value, key: &str) -> Option<&'a toml::Value> {
    key.split('.').try_fold(v, |cur, part| cur.get(part))
}

fn lookup_json<'a>(v: &'a serde_json::Value, key: &str) -> Option<&'a serde_json::Value> {
    key.split('.').try_fold(v, |cur, part| cur.get(part))
}

fn set_toml(v: &mut toml::Value, key: &str, value: toml::Value) {
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur = v;
    for p in &parts[..parts.len() - 1] {
        cur = cur.get_mut(*p).expect("the key's tables exist");
    }
    if let Some(t) = cur.as_table_mut() {
        t.insert(parts[parts.len() - 1].to_string(), value);
    }
}

/// [`ranges`] as a Markdown table (the content of docs/scenario-keys.md).
pub fn ranges_markdown() -> String {
    let mut s = String::from(
        "# Scenario keys: defaults and allowed values\n\n\
         Made from the code (`chauffeur::scenario::ranges::ranges`, which reads each range off the \
         validation itself); a test keeps this file in step. A key left out of a scenario file \
         takes its default; a value outside its range is refused, naming the key, the value and \
         this range. Non-numeric keys (kinds, policies, integrators) are listed with their \
         choices in the guide (\"Writing a scenario\").\n\n| key | default | allowed |\n|---|---|---|\n",
    );
    for r in ranges() {
        s.push_str(&format!(
            "| `{}` | {} | {} |\n",
            r.key,
            r.default.replace('|', "\\|"),
            r.allowed.replace('|', "\\|")
        ));
    }
    s
}
