//! Test helpers: the shape of a JSON Schema (property names and types, required names), to
//! check the schema literals recordings carry against the ones `schemars` derives.

use serde_json::Value;

/// `s`, or what its `$ref` names in `defs`.
fn resolve<'a>(s: &'a Value, defs: &'a Value) -> &'a Value {
    match s.get("$ref").and_then(Value::as_str) {
        Some(r) => &defs[r.rsplit('/').next().unwrap_or_default()],
        None => s,
    }
}

/// A property's JSON type: `type`, or for an optional (a `type` union or an `anyOf` with
/// `null`) its non-null member.
fn json_type(p: &Value) -> String {
    match &p["type"] {
        Value::String(t) => t.clone(),
        Value::Array(a) => a
            .iter()
            .filter_map(Value::as_str)
            .find(|t| *t != "null")
            .unwrap_or("?")
            .into(),
        _ => p
            .get("anyOf")
            .and_then(Value::as_array)
            .and_then(|a| {
                a.iter()
                    .find_map(|x| x["type"].as_str().filter(|t| *t != "null"))
            })
            .unwrap_or("?")
            .into(),
    }
}

/// The property names and JSON types of the object schema `s`, sorted (`$ref`s resolved in
/// `defs`).
pub(crate) fn properties(s: &Value, defs: &Value) -> Vec<(String, String)> {
    let s = resolve(s, defs);
    let mut v: Vec<(String, String)> = s["properties"]
        .as_object()
        .expect("an object schema with properties")
        .iter()
        .map(|(k, p)| (k.clone(), json_type(resolve(p, defs))))
        .collect();
    v.sort();
    v
}

/// The required property names of `s`, sorted.
pub(crate) fn required(s: &Value) -> Vec<String> {
    let mut v: Vec<String> = s["required"]
        .as_array()
        .expect("a required list")
        .iter()
        .map(|x| x.as_str().expect("required names are strings").to_string())
        .collect();
    v.sort();
    v
}

/// The definitions of a derived schema (`$defs`, or `definitions` in older drafts).
pub(crate) fn defs(derived: &Value) -> Value {
    derived
        .get("$defs")
        .or_else(|| derived.get("definitions"))
        .cloned()
        .unwrap_or(Value::Null)
}
