//! The shape of a scenario tree checked against the schema before it is deserialized: serde
//! would read a table from an array positionally (`game = [1.0, 2.0]`) and a fixed-size array
//! from a longer one by dropping the rest (`start.pursuer = [0, 1, 99]`). Here a key whose
//! schema value is a table must be given a table, and a fixed-size array (a non-empty array in
//! the schema, such as `start.evader`) exactly as many elements. Lists of any length (a torque
//! schedule's `t`, `tau1`, `tau2`: empty in the schema) are left to the deserializer.

use serde_json::Value;

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Object(_) => "a table",
        Value::Array(_) => "an array",
        Value::String(_) => "a string",
        Value::Number(_) => "a number",
        Value::Bool(_) => "a boolean",
        Value::Null => "nothing",
    }
}

/// Checks `given` against `schema` (both trees); the error names the dotted key.
pub(crate) fn check(given: &Value, schema: &Value, prefix: &str) -> Result<(), String> {
    let named = |k: &str| if prefix.is_empty() { k.to_string() } else { format!("{prefix}.{k}") };
    match (schema, given) {
        (Value::Object(s), Value::Object(g)) => {
            for (k, v) in g {
                // Unknown keys are the deserializer's to refuse, by name.
                if let Some(sv) = s.get(k) {
                    check(v, sv, &named(k))?;
                }
            }
            Ok(())
        }
        (Value::Object(s), other) => {
            let mut keys: Vec<&str> = s.keys().map(String::as_str).collect();
            keys.truncate(4);
            let at = if prefix.is_empty() { "the scenario".to_string() } else { format!("key `{prefix}`") };
            Err(format!("{at}: expected a table (of {}, …), found {}", keys.join(", "), kind(other)))
        }
        (Value::Array(s), Value::Array(g)) if !s.is_empty() && s.len() != g.len() => {
            Err(format!("key `{prefix}`: expected an array of exactly {} elements, found {}", s.len(), g.len()))
        }
        _ => Ok(()),
    }
}

/// A TOML tree as a JSON tree for [`check`] (a non-finite float, which JSON lacks, stands as 0:
/// only the shape matters here; the value is checked by the validation).
pub(crate) fn from_toml(v: &toml::Value) -> Value {
    match v {
        toml::Value::Table(t) => Value::Object(t.iter().map(|(k, v)| (k.clone(), from_toml(v))).collect()),
        toml::Value::Array(a) => Value::Array(a.iter().map(from_toml).collect()),
        toml::Value::String(s) => Value::String(s.clone()),
        toml::Value::Integer(i) => Value::from(*i),
        toml::Value::Float(f) => serde_json::Number::from_f64(*f).map(Value::Number).unwrap_or(Value::from(0)),
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Datetime(d) => Value::String(d.to_string()),
    }
}

/// The schema's tree: a scenario with every optional part present.
pub(crate) fn schema() -> Value {
    serde_json::to_value(super::keys::complete()).expect("a scenario serializes")
}
