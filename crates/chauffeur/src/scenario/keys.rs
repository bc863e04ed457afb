//! The dotted keys of a scenario, read off the schema itself (its serialized form with every
//! optional part present), so that no other list of key names can fall out of step with it.
//! Validation messages name these keys; a study's varied keys must be among them.

use super::Scenario;
use crate::control::TorqueTable;
use serde_json::Value;

/// A scenario with every optional part given, so that its tree has every key.
pub(crate) fn complete() -> Scenario {
    let mut s = Scenario::default();
    s.pursuer.model.robot = Some(s.robot);
    s.pursuer.model.surface = Some(s.surface);
    s.pursuer.schedule = Some(TorqueTable::default());
    s.pursuer.schedule_file = Some(String::new());
    let g = &mut s.pursuer.near_optimal;
    g.f3_bound = Some(0.0);
    g.alpha = Some(0.0);
    g.esc_gain = Some(0.0);
    g.entry_pole = Some(1.0);
    g.curve_speed = Some(1.0);
    s
}

fn walk(prefix: &str, v: &Value, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, child) in m {
                let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                walk(&key, child, out);
            }
        }
        _ => out.push(prefix.to_string()),
    }
}

/// Every dotted key of a scenario (leaves: numbers, strings, arrays such as `start.evader`),
/// sorted.
pub fn all() -> Vec<String> {
    let mut out = Vec::new();
    walk("", &serde_json::to_value(complete()).expect("a scenario serializes"), &mut out);
    out.sort();
    out
}

/// Whether `key` names a value of a scenario, or a table of them (`surface.lateral`).
pub fn is_key(key: &str) -> bool {
    all().iter().any(|k| k == key || k.strip_prefix(key).is_some_and(|rest| rest.starts_with('.')))
}

/// The keys closest to an unknown one (same last part, or same table), for a helpful message.
pub fn near(key: &str) -> Vec<String> {
    let last = key.rsplit('.').next().unwrap_or(key);
    let table = key.rsplit_once('.').map(|p| p.0).unwrap_or("");
    let all = all();
    let same_last: Vec<String> = all.iter().filter(|k| k.rsplit('.').next() == Some(last)).cloned().collect();
    if !same_last.is_empty() {
        return same_last;
    }
    all.into_iter().filter(|k| !table.is_empty() && k.starts_with(&format!("{table}."))).collect()
}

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
        let text = toml::to_string(&t).expect("serializes");
        let allowed = match super::from_toml(&text).map(|s| s.validate()) {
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
         Made from the code (`chauffeur::scenario::keys::ranges`, which reads each range off the \
         validation itself); a test keeps this file in step. A key left out of a scenario file \
         takes its default; a value outside its range is refused, naming the key, the value and \
         this range. Non-numeric keys (kinds, policies, integrators) are listed with their \
         choices in the README.\n\n| key | default | allowed |\n|---|---|---|\n",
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_keys_are_the_schemas_leaves() {
        let keys = all();
        for k in [
            "robot.mass",
            "surface.mu",
            "surface.lateral.B",
            "start.evader",
            "pursuer.near_optimal.alpha",
            "solver.nodes",
        ] {
            assert!(keys.iter().any(|x| x == k), "{k} missing from {keys:?}");
        }
        assert!(is_key("surface.lateral") && is_key("surface.mu") && !is_key("surface.m") && !is_key("surface.muu"));
    }

    #[test]
    fn every_key_a_validation_message_names_is_a_schema_key() {
        // Break each value in turn (NaN everywhere a number is) and read the key of the refusal.
        let keys = all();
        let tree = serde_json::to_value(complete()).unwrap();
        let mut named = 0;
        for k in keys.iter().filter(|k| !k.starts_with("pursuer.schedule")) {
            let mut t = tree.clone();
            let mut cur = &mut t;
            for part in k.split('.') {
                cur = cur.get_mut(part).unwrap();
            }
            if !cur.is_number() {
                continue;
            }
            *cur = serde_json::json!(-1e300);
            let Ok(s) = serde_json::from_value::<Scenario>(t) else { continue };
            if let Err(e) = s.validate() {
                assert!(keys.contains(&e.key), "validation names `{}`, not a scenario key", e.key);
                named += 1;
            }
        }
        assert!(named > 40, "only {named} values were refused");
    }
}
