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
    // Empty: a list of any length (`scenario::shape`).
    s.evader.schedule = Some(crate::evader::HeadingSchedule { step: 1.0, headings: Vec::new() });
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
