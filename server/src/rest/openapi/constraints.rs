//! The rules the server enforces that utoipa's derive cannot state, added to the generated
//! document so that a request valid against `openapi.yaml` is one the server accepts: "exactly
//! one of" groups (`oneOf` over which field is set) and a plane's non-zero normal (`not`). Each
//! rule's numbers come from the code that enforces it.
//!
//! What JSON Schema cannot say at all stays in the field descriptions: a pose's rotation being
//! orthonormal, a mesh being closed, the contents of base64 files (PLY, PCD, PNG).

use grasp_core::geometry::Plane;
use serde_json::{Value, json};

/// Adds every rule to `doc`, the generated document as YAML values.
///
/// # Panics
/// When a schema a rule names is missing: the rules follow the DTOs, and a renamed DTO must
/// fail the contract's golden test rather than drop its rule.
pub fn add(doc: &mut serde_norway::Value) {
    for (path, rule) in rules() {
        let node = path
            .iter()
            .try_fold(&mut *doc, |node, key| node.get_mut(*key))
            .unwrap_or_else(|| panic!("the OpenAPI document has no {}", path.join(".")));
        merge(
            node,
            serde_norway::to_value(rule).expect("a JSON value is a YAML value"),
        );
    }
}

/// Merges `rule` into `node` key by key, so that a rule adds to the schema it lands on (the
/// `minItems` of an `items`) instead of replacing what utoipa wrote there (its `type`).
fn merge(node: &mut serde_norway::Value, rule: serde_norway::Value) {
    match (node, rule) {
        (serde_norway::Value::Mapping(node), serde_norway::Value::Mapping(rule)) => {
            for (key, value) in rule {
                match node.get_mut(&key) {
                    Some(existing) => merge(existing, value),
                    None => {
                        node.insert(key, value);
                    }
                }
            }
        }
        (node, rule) => *node = rule,
    }
}

fn schema(name: &'static str) -> Vec<&'static str> {
    vec!["components", "schemas", name]
}

fn property(name: &'static str, field: &'static str) -> Vec<&'static str> {
    vec!["components", "schemas", name, "properties", field]
}

/// Exactly one of `fields` is present and not null (the others absent or null).
fn exactly_one_of(fields: &[&str]) -> Value {
    let alternatives: Vec<Value> = fields
        .iter()
        .map(|f| json!({"required": [f], "properties": {(*f): {"not": {"type": "null"}}}}))
        .collect();
    json!({ "oneOf": alternatives })
}

fn rules() -> Vec<(Vec<&'static str>, Value)> {
    let tiny = Plane::MIN_NORMAL_COMPONENT;
    let far = Plane::MAX_OFFSET;
    let intrinsics = ["fx", "fy", "cx", "cy"];
    let absent_or_null =
        |f: &str| json!({"not": {"required": [f], "properties": {(f): {"not": {"type": "null"}}}}});
    vec![
        (
            schema("Cloud"),
            exactly_one_of(&[
                "points",
                "points_b64",
                "ply_b64",
                "pcd_b64",
                "pointcloud2",
                "depth",
            ]),
        ),
        (
            property("Cloud", "points"),
            json!({"minItems": 1, "items": {"minItems": 3, "maxItems": 3}}),
        ),
        (
            property("Cloud", "normals"),
            json!({"items": {"minItems": 3, "maxItems": 3}}),
        ),
        (
            schema("Depth"),
            json!({
                "allOf": [
                    exactly_one_of(&["png_b64", "u16_b64", "f32_b64"]),
                    // Either the four pinhole numbers or `camera_info`, not both or neither.
                    {"oneOf": [
                        {
                            "required": intrinsics,
                            "properties": intrinsics.iter()
                                .map(|f| (f.to_string(), json!({"type": "number"})))
                                .collect::<serde_json::Map<_, _>>(),
                            "allOf": [absent_or_null("camera_info")],
                        },
                        {
                            "required": ["camera_info"],
                            "properties": {"camera_info": {"not": {"type": "null"}}},
                            "allOf": intrinsics.iter().map(|f| absent_or_null(f)).collect::<Vec<_>>(),
                        },
                    ]},
                ]
            }),
        ),
        (
            schema("RegisterRequest"),
            exactly_one_of(&["model_id", "model_cloud"]),
        ),
        (
            schema("EvaluateRequest"),
            exactly_one_of(&["scene", "cloud"]),
        ),
        (
            schema("EvalObject"),
            exactly_one_of(&["mesh", "object_id", "shape"]),
        ),
        (
            property("Plane", "normal"),
            json!({
                "description": format!(
                    "Any length; some component beyond {tiny:e} in size (not the zero vector)."
                ),
                "not": {"items": {"minimum": -tiny, "maximum": tiny}},
            }),
        ),
        (
            property("Plane", "d"),
            json!({"minimum": -far, "maximum": far}),
        ),
    ]
}
