//! The rules the server enforces that utoipa's derive cannot state, added to the generated
//! document so that a request valid against `openapi.yaml` is one the server accepts: "exactly
//! one of" groups (`oneOf` over which field is set), a plane's and a task frame's non-zero
//! vectors (`not`), the ranges and lengths of the core's checks, the camera matrix's fixed
//! entries (`prefixItems` + `const`), fields that go only with others, the integer range of
//! each unsigned field, and the alphabet of base64 fields. Each rule's numbers come from the
//! code that enforces it.
//!
//! What JSON Schema cannot say at all stays in the field descriptions: a pose's rotation being
//! orthonormal, a mesh being closed, the contents of base64 files (PLY, PCD, PNG), products of
//! fields (`trajectory_rate_hz × max_grasps`, a depth image's pixels). The Schemathesis run of
//! `tests/schemathesis` repairs those in its generated requests (its hooks file says how).

use grasp_core::eval::{EvalLimits, MAX_FRICTION_THRESHOLD};
use grasp_core::geometry::Plane;
use grasp_core::gripper::GripperGeometry;
use grasp_core::network::model::SUPPORTED_POINTS;
use grasp_core::pipeline::{
    Limits, MAX_CLEARANCE, MAX_FRAME_ID_BYTES, MAX_TCP_OFFSET, MAX_TRAJECTORY_RATE_BUDGET,
    PlannerKind,
};
use grasp_core::registration::{MAX_ICP_ITERATIONS, MAX_INLINE_MODEL_POINTS};
use grasp_core::robot::{MAX_RETURNED_RATE_HZ, MIN_RETURNED_RATE_HZ, RobotModel};
use grasp_core::scene::shape::MAX_DIMENSION;
use grasp_core::task::{MAX_THETA_MAX_DEG, MIN_DIRECTION_COMPONENT, TaskKind};
use serde_json::{Value, json};

/// Adds every rule to `doc`, the generated document as YAML values.
///
/// # Panics
/// When a schema a rule names is missing: the rules follow the DTOs, and a renamed DTO must
/// fail the contract's golden test rather than drop its rule.
pub fn add(doc: &mut serde_norway::Value) {
    integer_ranges(doc);
    for (path, rule) in rules() {
        let node = path
            .iter()
            .try_fold(&mut *doc, |node, key| match key.parse::<usize>() {
                Ok(index) => node.get_mut(index),
                Err(_) => node.get_mut(*key),
            })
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

/// utoipa writes `u32` and `u64` as `int32` / `int64` with `minimum: 0` and no maximum, and
/// `i64` with neither; serde refuses what does not fit the Rust type, so each gets its type's
/// range, and the unsigned ones the format `uint32` / `uint64` (a tool reading `int32` would
/// take 2³¹ for out of range).
fn integer_ranges(node: &mut serde_norway::Value) {
    match node {
        serde_norway::Value::Mapping(map) => {
            let is_integer = map.get("type").and_then(|t| t.as_str()) == Some("integer")
                || map
                    .get("type")
                    .and_then(|t| t.as_sequence())
                    .is_some_and(|t| t.iter().any(|v| v.as_str() == Some("integer")));
            let unsigned = map.get("minimum").and_then(|m| m.as_f64()) == Some(0.0);
            let range = match map.get("format").and_then(|f| f.as_str()) {
                Some("int32") if is_integer && unsigned => Some((None, json!(u32::MAX))),
                Some("int64") if is_integer && unsigned => Some((None, json!(u64::MAX))),
                Some("int64") if is_integer => Some((Some(json!(i64::MIN)), json!(i64::MAX))),
                _ => None,
            };
            if unsigned && let Some(format) = map.get_mut("format") {
                match format.as_str() {
                    Some("int32") if is_integer => *format = "uint32".into(),
                    Some("int64") if is_integer => *format = "uint64".into(),
                    _ => {}
                }
            }
            if let Some((min, max)) = range {
                if !map.contains_key("maximum") {
                    map.insert("maximum".into(), yaml(max));
                }
                if let Some(min) = min
                    && !map.contains_key("minimum")
                {
                    map.insert("minimum".into(), yaml(min));
                }
            }
            for (_, value) in map.iter_mut() {
                integer_ranges(value);
            }
        }
        serde_norway::Value::Sequence(items) => items.iter_mut().for_each(integer_ranges),
        _ => {}
    }
}

fn yaml(value: Value) -> serde_norway::Value {
    serde_norway::to_value(value).expect("a JSON value is a YAML value")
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

/// Canonical standard base64 with padding, as the server's decoder takes it: whole quads, and
/// a last partial quad whose unused bits are zero.
const BASE64_PATTERN: &str =
    "^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/][AQgw]==|[A-Za-z0-9+/]{2}[AEIMQUYcgkosw048]=)?$";

/// `field` is absent or null.
fn absent_or_null(field: &str) -> Value {
    json!({"not": {"required": [field], "properties": {(field): {"not": {"type": "null"}}}}})
}

/// `field` is present and not null.
fn given(field: &str) -> Value {
    json!({"required": [field], "properties": {(field): {"not": {"type": "null"}}}})
}

/// A base64 string holding `what`.
fn base64(what: &str) -> Value {
    json!({
        "pattern": BASE64_PATTERN,
        "contentEncoding": "base64",
        "description": format!("Base64 (standard alphabet, padded) of {what}."),
    })
}

/// A number in (0, `max`].
fn positive_up_to(max: f64) -> Value {
    json!({"exclusiveMinimum": 0.0, "maximum": max})
}

/// Some component beyond `tiny` in size (not the zero vector); `null` passes where allowed.
fn nonzero_vector(tiny: f64) -> Value {
    json!({
        "not": {"type": "array", "items": {"minimum": -tiny, "maximum": tiny}},
    })
}

fn triples() -> Value {
    json!({"items": {"minItems": 3, "maxItems": 3}})
}

fn rules() -> Vec<(Vec<&'static str>, Value)> {
    let tiny = Plane::MIN_NORMAL_COMPONENT;
    let far = Plane::MAX_OFFSET;
    let intrinsics = ["fx", "fy", "cx", "cy"];
    let plan = Limits::default();
    let eval = EvalLimits::default();
    let ur5 = RobotModel::ur5();
    let size = GripperGeometry::MAX_SIZE;
    let task_params = [
        "model_id",
        "theta_max_deg",
        "tau_min_nm",
        "applied_force_n",
        "force_axis",
        "frame",
    ];
    let mut rules = vec![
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
    ];
    rules.extend(cloud_rules());
    rules.extend([
        (
            property("PlanRequest", "obstacles"),
            json!({"maxItems": plan.max_obstacles}),
        ),
        (
            property("PlanRequest", "clearance"),
            json!({"minimum": 0.0, "maximum": MAX_CLEARANCE}),
        ),
        (
            // The network runs on a few sizes only; the geometric planner (asked for, or `auto`
            // for a functional task) on any.
            schema("PlanRequest"),
            json!({"anyOf": [
                absent_or_null("num_points"),
                {"properties": {"num_points": {"enum": SUPPORTED_POINTS}}},
                {
                    "required": ["planner"],
                    "properties": {"planner": {"const": PlannerKind::Geometric.as_str()}},
                },
                {
                    "required": ["task"],
                    "properties": {
                        "planner": {"enum": [PlannerKind::Auto.as_str(), null]},
                        "task": {
                            "type": "object",
                            "required": ["kind"],
                            "properties": {"kind": {"not": {"const": TaskKind::Pick.as_str()}}},
                        },
                    },
                },
            ]}),
        ),
        (
            property("PlanRequest", "num_points"),
            json!({"description": format!(
                "Points kept by farthest point sampling; default 1024. The network planner runs \
                 on {SUPPORTED_POINTS:?} only."
            )}),
        ),
        (
            // The server checks the half extents, so a size must stay positive when halved:
            // the smallest such number is twice the smallest subnormal.
            property("Obstacle", "size"),
            json!({"items": {"minimum": 2.0 * f64::from_bits(1)}}),
        ),
        (
            property("Header", "frame_id"),
            json!({"maxLength": MAX_FRAME_ID_BYTES}),
        ),
        (
            property("Robot", "base_frame_id"),
            json!({"maxLength": MAX_FRAME_ID_BYTES}),
        ),
        (
            property("Robot", "joint_state"),
            json!({
                "prefixItems": (0..6)
                    .map(|i| json!({
                        "type": "number",
                        "minimum": ur5.joint_min[i],
                        "maximum": ur5.joint_max[i],
                    }))
                    .collect::<Vec<_>>(),
            }),
        ),
        (
            property("Robot", "tcp_offset"),
            positive_up_to(MAX_TCP_OFFSET),
        ),
        (
            property("Robot", "trajectory_rate_hz"),
            json!({
                "minimum": MIN_RETURNED_RATE_HZ,
                "maximum": MAX_RETURNED_RATE_HZ,
                "description": format!(
                    "Its sample rate (Hz), in [{MIN_RETURNED_RATE_HZ}, {MAX_RETURNED_RATE_HZ}]; \
                     default 100. Only with `return_trajectory: true`, and \
                     `trajectory_rate_hz × max_grasps` ≤ {MAX_TRAJECTORY_RATE_BUDGET}."
                ),
            }),
        ),
        (
            schema("Robot"),
            json!({"anyOf": [
                absent_or_null("trajectory_rate_hz"),
                {"required": ["return_trajectory"], "properties": {"return_trajectory": {"const": true}}},
            ]}),
        ),
        (
            property("Gripper", "max_width"),
            positive_up_to(size),
        ),
        (
            property("Gripper", "finger_thickness"),
            positive_up_to(size),
        ),
        (
            property("Gripper", "finger_depth"),
            positive_up_to(size),
        ),
        (
            property("Gripper", "finger_length"),
            positive_up_to(size),
        ),
        (
            property("Gripper", "palm_thickness"),
            positive_up_to(size),
        ),
        (
            property("Gripper", "finger_tip_z"),
            json!({"minimum": -size, "maximum": size}),
        ),
        (
            property("Gripper", "mass"),
            positive_up_to(GripperGeometry::MAX_MASS),
        ),
        (
            property("Task", "theta_max_deg"),
            positive_up_to(MAX_THETA_MAX_DEG),
        ),
        (
            property("Task", "tau_min_nm"),
            json!({"minimum": 0.0}),
        ),
        (
            property("Task", "applied_force_n"),
            json!({"exclusiveMinimum": 0.0}),
        ),
        (
            schema("Task"),
            json!({"allOf": [
                // `pick` takes no task parameters.
                {"anyOf": [
                    {"properties": {"kind": {"not": {"const": TaskKind::Pick.as_str()}}}},
                    {"allOf": task_params.iter().map(|f| absent_or_null(f)).collect::<Vec<_>>()},
                ]},
                // `custom` needs a force axis and a frame or a model to register.
                {"anyOf": [
                    {"properties": {"kind": {"not": {"const": TaskKind::Custom.as_str()}}}},
                    {"allOf": [
                        given("force_axis"),
                        {"anyOf": [given("frame"), given("model_id")]},
                    ]},
                ]},
            ]}),
        ),
        (
            property("TaskFrameInput", "origin"),
            json!({"minItems": 3, "maxItems": 3}),
        ),
        (
            property("TaskFrameInput", "force_direction"),
            json!({"minItems": 3, "maxItems": 3}),
        ),
        (
            property("TaskFrameInput", "force_direction"),
            nonzero_vector(MIN_DIRECTION_COMPONENT),
        ),
        (
            property("TaskFrameInput", "rotation_axis"),
            nonzero_vector(MIN_DIRECTION_COMPONENT),
        ),
        (
            property("EvaluateRequest", "grasps"),
            json!({"maxItems": eval.max_grasps}),
        ),
        (
            property("EvaluateRequest", "ground_truth"),
            json!({"maxItems": eval.max_ground_truth}),
        ),
        (
            property("EvaluateRequest", "friction_threshold"),
            positive_up_to(MAX_FRICTION_THRESHOLD),
        ),
        (
            // A scene's table is `scene.table`; the top-level one goes with `cloud`.
            schema("EvaluateRequest"),
            json!({"anyOf": [absent_or_null("table"), absent_or_null("scene")]}),
        ),
        (
            // Ground truth names an object of the scene: a scene with ground truth has one.
            schema("EvaluateRequest"),
            json!({"allOf": [{"anyOf": [
                absent_or_null("scene"),
                {"properties": {"ground_truth": {"maxItems": 0}}},
                {"properties": {"scene": {"properties": {"objects": {"minItems": 1}}}}},
            ]}]}),
        ),
        (
            property("GraspInput", "width"),
            json!({"minimum": 0.0}),
        ),
        (
            property("GroundTruthGrasp", "width"),
            json!({"minimum": 0.0}),
        ),
        (
            property("EvalScene", "objects"),
            json!({"maxItems": eval.max_objects}),
        ),
        (
            property("EvalObject", "label"),
            json!({"minimum": 1}),
        ),
        (property("Mesh", "vertices"), triples()),
        (
            property("Mesh", "faces"),
            json!({"minItems": 1, "items": {"minItems": 3, "maxItems": 3}}),
        ),
        (
            vec!["components", "schemas", "Shape", "oneOf", "0", "properties", "half_extents"],
            json!({"minItems": 3, "maxItems": 3, "items": positive_up_to(MAX_DIMENSION)}),
        ),
    ]);
    // Each variant refuses unknown fields (serde's `deny_unknown_fields` on the enum).
    for variant in 0..5 {
        rules.push((
            vec![
                "components",
                "schemas",
                "Shape",
                "oneOf",
                ["0", "1", "2", "3", "4"][variant],
            ],
            json!({"additionalProperties": false}),
        ));
    }
    for (variant, fields) in [
        (1, &["radius", "half_height"][..]),
        (2, &["radius"]),
        (3, &["radius", "half_height"]),
    ] {
        for field in fields {
            rules.push((shape_variant(variant, field), positive_up_to(MAX_DIMENSION)));
        }
    }
    rules.extend([
        (shape_variant(4, "vertices"), triples()),
        (
            shape_variant(4, "faces"),
            json!({"minItems": 1, "items": {"minItems": 3, "maxItems": 3}}),
        ),
        (
            property("RegisterRequest", "icp_max_iterations"),
            json!({"minimum": 1, "maximum": MAX_ICP_ITERATIONS}),
        ),
        (
            // `no_table` says there is no table to give.
            schema("RegisterRequest"),
            json!({"anyOf": [
                absent_or_null("table"),
                {"properties": {"no_table": {"const": false}}},
            ]}),
        ),
        (
            property("RegisterRequest", "model_cloud"),
            json!({"description": format!(
                "An inline model in its own frame, in any cloud encoding (`points` may carry \
                 `normals`, outward, one per point; otherwise they are estimated); at most \
                 {MAX_INLINE_MODEL_POINTS} points, with an extent and at least 8 points 0.7 mm apart."
            )}),
        ),
    ]);
    rules
}

/// The `properties.field` of variant `index` of the `Shape` union (box, cylinder, sphere,
/// capsule, mesh, in the enum's order).
fn shape_variant(index: usize, field: &'static str) -> Vec<&'static str> {
    const INDEX: [&str; 5] = ["0", "1", "2", "3", "4"];
    vec![
        "components",
        "schemas",
        "Shape",
        "oneOf",
        INDEX[index],
        "properties",
        field,
    ]
}

/// The encodings of a cloud: base64 alphabets, the depth image's sizes and lens, and which
/// fields go together.
fn cloud_rules() -> Vec<(Vec<&'static str>, Value)> {
    // `items` does not reach the entries `prefixItems` covers, so each states its type.
    let zero = json!({"type": "number", "const": 0.0});
    let positive = json!({"type": "number", "exclusiveMinimum": 0.0});
    let any = json!({"type": "number"});
    vec![
        (
            property("Cloud", "points_b64"),
            base64("little-endian f32 x, y, z, x, y, z, ... (a multiple of 12 bytes)"),
        ),
        (
            property("Cloud", "ply_b64"),
            base64("a PLY file (ascii or binary)"),
        ),
        (
            property("Cloud", "pcd_b64"),
            base64("a PCD file (ascii, binary or binary_compressed)"),
        ),
        (
            // Normals go with explicit points (the files carry their own).
            schema("Cloud"),
            json!({"anyOf": [absent_or_null("normals"), given("points")]}),
        ),
        (
            property("PointCloud2", "data_b64"),
            base64("`row_step × height` bytes"),
        ),
        (
            property("Depth", "png_b64"),
            base64("a 16-bit grayscale PNG of `width` × `height`"),
        ),
        (
            property("Depth", "u16_b64"),
            base64("raw 16-bit unsigned depth, row-major (ROS `16UC1`), `step × height` bytes"),
        ),
        (
            property("Depth", "f32_b64"),
            base64("raw f32 depth, row-major (ROS `32FC1`), `step × height` bytes"),
        ),
        (property("Depth", "width"), json!({"minimum": 1})),
        (property("Depth", "height"), json!({"minimum": 1})),
        (property("Depth", "fx"), json!({"exclusiveMinimum": 0.0})),
        (property("Depth", "fy"), json!({"exclusiveMinimum": 0.0})),
        (
            property("Depth", "depth_scale"),
            json!({"exclusiveMinimum": 0.0}),
        ),
        (
            // `is_bigendian` and `step` describe raw samples, not a PNG.
            schema("Depth"),
            json!({"anyOf": [
                absent_or_null("png_b64"),
                {"allOf": [absent_or_null("is_bigendian"), absent_or_null("step")]},
            ]}),
        ),
        (
            property("CameraInfo", "k"),
            json!({"prefixItems": [
                positive, zero, any, zero, positive, any, zero, zero,
                {"type": "number", "const": 1.0},
            ]}),
        ),
        (
            // The number of coefficients each distortion model has.
            schema("CameraInfo"),
            json!({"oneOf": [
                {"properties": {"distortion_model": {"const": ""}, "d": {"maxItems": 0}}},
                {
                    "required": ["distortion_model", "d"],
                    "properties": {"distortion_model": {"const": "plumb_bob"}, "d": {"minItems": 5, "maxItems": 5}},
                },
                {
                    "required": ["distortion_model", "d"],
                    "properties": {
                        "distortion_model": {"const": "rational_polynomial"},
                        "d": {"minItems": 8, "maxItems": 8},
                    },
                },
            ]}),
        ),
    ]
}
