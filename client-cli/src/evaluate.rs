//! `grasp-cli evaluate`: scores a grasp file against a scene file (or a cloud) over REST or gRPC.
//!
//! The grasp file is a JSON array of `{pose, width, score}`, or any object with such a `grasps`
//! array (a `/plan` response as `grasp-cli plan --json` prints it: fields other than pose, width
//! and score are ignored). The scene file is a `graspd-scene/1` file (its objects and table plane
//! are sent as the request's scene, its YCB meshes by id) or an `/evaluate` scene `{"objects": [...], "table": ...}`.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};
use grasp_api::pb;
use grasp_api::rest::{EvalScene, EvaluateRequest, EvaluateResponse, GraspInput, Plane};
use serde_json::{Value, json};

use crate::EvaluateArgs;
use crate::access::Access;
use crate::transport::{self, rest_post};

fn read_json(path: &Path) -> Result<Value> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_slice(&bytes).with_context(|| format!("{} is not JSON", path.display()))
}

/// The grasps of a grasp file (see the module doc).
pub fn grasps_from(value: &Value) -> Result<Vec<GraspInput>> {
    let list = match value {
        Value::Array(list) => list,
        Value::Object(o) => o
            .get("grasps")
            .and_then(Value::as_array)
            .ok_or_else(|| anyhow!("expected a `grasps` array"))?,
        _ => bail!("expected a JSON array of grasps or an object with `grasps`"),
    };
    list.iter()
        .enumerate()
        .map(|(i, g)| {
            let pick = json!({"pose": g["pose"], "width": g["width"], "score": g["score"]});
            serde_json::from_value(pick).with_context(|| format!("grasps[{i}]"))
        })
        .collect()
}

/// The request scene of a scene file (see the module doc).
pub fn scene_from(value: &Value) -> Result<EvalScene> {
    if value.get("format").and_then(Value::as_str) != Some("graspd-scene/1") {
        return serde_json::from_value(value.clone())
            .context("not a graspd-scene/1 file nor an /evaluate scene");
    }
    let objects = value["objects"]
        .as_array()
        .ok_or_else(|| anyhow!("the scene file has no `objects` array"))?
        .iter()
        .map(|o| {
            // A library mesh (`{"kind": "ycb", "id": ...}`) is named, not sent: the server
            // knows it by id (`graspd --ycb-dir`).
            if o["shape"]["kind"] == "ycb" {
                json!({"object_id": o["shape"]["id"], "pose": o["pose"], "label": o["label"], "name": o["name"]})
            } else {
                json!({"shape": o["shape"], "pose": o["pose"], "label": o["label"], "name": o["name"]})
            }
        })
        .collect();
    let table: Option<Plane> = match value["table"].get("plane") {
        Some(plane) => Some(serde_json::from_value(plane.clone()).context("table.plane")?),
        None => None,
    };
    serde_json::from_value(json!({"objects": Value::Array(objects), "table": table}))
        .context("the scene file's objects")
}

pub async fn run(args: &EvaluateArgs) -> Result<EvaluateResponse> {
    let grasps = grasps_from(&read_json(&args.grasps)?)
        .with_context(|| format!("reading grasps from {}", args.grasps.display()))?;
    let (scene, cloud) = match (&args.scene, &args.cloud) {
        (Some(path), None) => (
            Some(scene_from(&read_json(path)?).with_context(|| path.display().to_string())?),
            None,
        ),
        (None, Some(path)) => (
            None,
            Some(transport::cloud_dto(transport::read_cloud(path)?)),
        ),
        _ => bail!("give exactly one of --scene, --cloud"),
    };
    let table = args
        .table
        .as_deref()
        .map(|t| -> Result<Plane> {
            let v: Vec<f64> = t
                .split(',')
                .map(|s| s.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .with_context(|| format!("--table `{t}`"))?;
            match v[..] {
                [nx, ny, nz, d] => Ok(Plane {
                    normal: [nx, ny, nz],
                    d,
                }),
                _ => bail!("--table needs nx,ny,nz,d"),
            }
        })
        .transpose()?;
    let request = EvaluateRequest {
        grasps,
        scene,
        cloud,
        table,
        ground_truth: Vec::new(),
        gripper: None,
        friction_threshold: args.friction_threshold,
    };
    let url = args.server.url();
    if args.server.grpc {
        let message =
            pb::EvaluateRequest::try_from(request).map_err(|e| anyhow!("invalid request: {e}"))?;
        let access = &args.server.access;
        let response = access
            .grpc_client(url)
            .await?
            .evaluate(access.authorize_grpc(message)?)
            .await
            .map_err(|s| Access::refused(&s))?;
        EvaluateResponse::try_from(response.into_inner()).map_err(|e| anyhow!("{e}"))
    } else {
        rest_post(&args.server.access, url, "/evaluate", &request).await
    }
}

/// The human-readable report: the metrics, then one line per verdict.
pub fn report(r: &EvaluateResponse) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = write_report(&mut out, r);
    out
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_owned(), |v| format!("{v:.3}"))
}

fn write_report(out: &mut String, r: &EvaluateResponse) -> std::fmt::Result {
    let m = &r.metrics;
    writeln!(
        out,
        "{} grasps, {} successes ({:.1}%); AP {:.3}; recall {}, F1 {}, coverage {}",
        m.grasps,
        m.successes,
        100.0 * m.success_rate,
        m.ap,
        opt(m.recall),
        opt(m.f1),
        opt(m.coverage)
    )?;
    let p: Vec<String> = m
        .precision_at
        .0
        .iter()
        .map(|(k, v)| format!("P@{k} {v:.3}"))
        .collect();
    writeln!(out, "{}", p.join(", "))?;
    for o in &r.objects {
        writeln!(out, "object {}: {} ({})", o.label, o.name, o.kind)?;
    }
    writeln!(
        out,
        "{:>4}  {:<18} {:>6} {:>6}  object",
        "#", "reason", "mu", "width"
    )?;
    for (i, v) in r.verdicts.iter().enumerate() {
        writeln!(
            out,
            "{i:>4}  {:<18} {:>6} {:>6}  {}",
            v.reason,
            opt(v.quality_mu),
            opt(v.closed_width),
            v.object.map_or_else(|| "-".to_owned(), |o| o.to_string())
        )?;
    }
    let total: f64 = r.timings_ms.sum();
    writeln!(out, "server time {total:.1} ms")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_example_scene_file_becomes_a_request_scene() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scene.json");
        let scene = scene_from(&read_json(&path).unwrap()).unwrap();
        assert!(!scene.objects.is_empty());
        assert!(
            scene
                .objects
                .iter()
                .all(|o| o.shape.is_some() && o.label.is_some())
        );
        assert!(scene.table.is_some());
    }

    #[test]
    fn grasps_come_from_a_list_or_a_plan_response() {
        let g = json!({"pose": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "width": 0.04, "score": 0.9,
                       "position": [0, 0, 0], "joints": null});
        assert_eq!(grasps_from(&json!([g.clone()])).unwrap().len(), 1);
        assert_eq!(grasps_from(&json!({"grasps": [g, g]})).unwrap().len(), 2);
        assert!(grasps_from(&json!({"grasps": [{"pose": [1]}]})).is_err());
    }
}
