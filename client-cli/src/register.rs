//! `grasp-cli register`: the pose of an object model in a scene cloud, with `/register` or gRPC
//! `Register`.
//!
//! The request is built in the REST shape (from the options, or any `/register` body from a
//! file) and sent as it is over REST; over gRPC it is validated into the core's request and sent
//! as the `RegisterRequest` the server turns back into that same request, so both transports
//! register with the same values.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use grasp_api::pb;
use grasp_api::rest::{RegisterRequest, RegisterResponse, TaskFrame};
use grasp_core::registration as core;
use serde_json::Value;

use crate::ServerArgs;
use crate::access::Access;
use crate::transport::{cloud_dto, read_cloud, rest_post};

#[derive(Debug, clap::Args)]
pub struct RegisterArgs {
    /// The scene cloud file (.ply, .pcd, or .json points), in the camera frame; with --request,
    /// it replaces the request's cloud.
    #[arg(long, required_unless_present = "request")]
    pub cloud: Option<PathBuf>,
    /// A library model: door_handle (door_lever), drawer_pull, kettle_handle (kettle).
    #[arg(long, required_unless_present_any = ["model_cloud", "request"])]
    pub model_id: Option<String>,
    /// An inline model, a cloud file in the model's own frame.
    #[arg(long, conflicts_with = "model_id")]
    pub model_cloud: Option<PathBuf>,
    /// The scene holds the object alone: no table removal, no upright prior.
    #[arg(long)]
    pub no_table: bool,
    #[arg(long)]
    pub seed: Option<u64>,
    /// A whole `/register` body (REST JSON: init_pose, matching_epsilon, ICP settings, table,
    /// ...), sent as is over REST and as the same `RegisterRequest` over gRPC; its `cloud` may be
    /// left out when --cloud is given.
    #[arg(long, conflicts_with_all = ["model_id", "model_cloud", "no_table", "seed"])]
    pub request: Option<PathBuf>,
    #[command(flatten)]
    pub server: ServerArgs,
}

pub async fn run(args: &RegisterArgs) -> Result<RegisterResponse> {
    let body = request_body(args)?;
    let url = args.server.url();
    let access = &args.server.access;
    if !args.server.grpc {
        return rest_post(access, url, "/register", &body).await;
    }
    let rest: RegisterRequest = serde_json::from_value(body)?;
    let domain = core::RegisterRequest::try_from(rest)
        .map_err(|e| anyhow!("the request is invalid, so it has no gRPC form: {e}"))?;
    let response = access
        .grpc_client(url)
        .await?
        .register(access.authorize_grpc(pb::RegisterRequest::from(&domain))?)
        .await
        .map_err(|s| Access::refused(&s))?;
    RegisterResponse::try_from(response.into_inner())
        .map_err(|e| anyhow!("graspd's gRPC response: {e}"))
}

/// The `/register` body: the request file with its cloud replaced by --cloud, or one built from
/// the options. Checked against the REST shape here, so a typo is named before anything is sent.
fn request_body(args: &RegisterArgs) -> Result<Value> {
    let body = match &args.request {
        Some(path) => from_file(path, args.cloud.as_deref())?,
        None => {
            let Some(cloud) = &args.cloud else {
                bail!("give --cloud or --request");
            };
            let model_cloud = args
                .model_cloud
                .as_deref()
                .map(|path| read_cloud(path).map(cloud_dto))
                .transpose()?;
            serde_json::to_value(RegisterRequest {
                cloud: cloud_dto(read_cloud(cloud)?),
                model_id: args.model_id.clone(),
                model_cloud,
                init_pose: None,
                matching_epsilon: None,
                icp_max_iterations: None,
                icp_convergence: None,
                table: None,
                no_table: args.no_table,
                no_upright: false,
                seed: args.seed,
            })?
        }
    };
    serde_json::from_value::<RegisterRequest>(body.clone())
        .context("the request is not a /register request body")?;
    Ok(body)
}

fn from_file(path: &Path, cloud: Option<&Path>) -> Result<Value> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let mut body: Value = serde_json::from_slice(&bytes)
        .with_context(|| format!("{} is not JSON", path.display()))?;
    if let Some(cloud) = cloud {
        let cloud = serde_json::to_value(cloud_dto(read_cloud(cloud)?))?;
        body.as_object_mut()
            .ok_or_else(|| anyhow!("the request must be a JSON object"))?
            .insert("cloud".into(), cloud);
    }
    Ok(body)
}

/// The human-readable report: the fit, the model → scene pose as a 4x4 matrix and the task
/// frame.
pub fn report(r: &RegisterResponse) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = write_report(&mut out, r);
    out
}

fn v3(v: [f64; 3]) -> String {
    format!("({:+.4}, {:+.4}, {:+.4})", v[0], v[1], v[2])
}

fn write_report(out: &mut String, r: &RegisterResponse) -> std::fmt::Result {
    writeln!(
        out,
        "model {}: fitness {:.3}, rmse {:.2} mm, {} ICP iterations ({}), {} scene points",
        r.model_id,
        r.fitness,
        r.rmse * 1e3,
        r.iterations,
        if r.converged {
            "converged"
        } else {
            "not converged"
        },
        r.scene_points
    )?;
    writeln!(out, "pose (model -> scene, m):")?;
    for row in r.pose.chunks(4) {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:+9.4}")).collect();
        writeln!(out, "  {}", cells.join(" "))?;
    }
    match &r.task_frame {
        Some(TaskFrame {
            origin,
            rotation_axis,
            force_direction,
        }) => writeln!(
            out,
            "task frame: origin {} m, force direction {}, rotation axis {}",
            v3(*origin),
            v3(*force_direction),
            rotation_axis.map_or_else(|| "none".to_owned(), v3)
        )?,
        None => writeln!(out, "task frame: none (the model has none)")?,
    }
    let total: f64 = r.timings_ms.sum();
    writeln!(out, "server time {total:.1} ms")
}

#[cfg(test)]
mod tests {
    use grasp_api::rest::OrderedMap;

    use super::*;

    fn example(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../examples")
            .join(name)
    }

    #[test]
    fn a_request_file_takes_the_cloud_of_the_cloud_option() {
        let dir = std::env::temp_dir().join(format!("grasp-cli-register-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("register.json");
        std::fs::write(
            &path,
            r#"{"model_id": "drawer_pull", "matching_epsilon": 0.5}"#,
        )
        .unwrap();
        let body = from_file(&path, Some(&example("scene.ply"))).unwrap();
        assert!(body["cloud"]["ply_b64"].is_string());
        assert_eq!(body["matching_epsilon"], 0.5);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_report_shows_the_fit_the_pose_rows_and_the_task_frame() {
        let response = RegisterResponse {
            model_id: "drawer_pull".into(),
            pose: vec![
                1.0, 0.0, 0.0, 0.1, 0.0, 1.0, 0.0, 0.2, 0.0, 0.0, 1.0, 0.6, 0.0, 0.0, 0.0, 1.0,
            ],
            fitness: 0.93,
            rmse: 0.0012,
            iterations: 14,
            converged: true,
            hypotheses: Vec::new(),
            task_frame: Some(TaskFrame {
                origin: [0.0, 0.0, 0.66],
                rotation_axis: None,
                force_direction: [0.0, 0.0, -1.0],
            }),
            scene_points: 5000,
            timings_ms: OrderedMap(vec![("ppf".into(), 10.0), ("icp".into(), 2.5)]),
        };
        let text = report(&response);
        assert!(
            text.contains("model drawer_pull: fitness 0.930, rmse 1.20 mm"),
            "{text}"
        );
        assert!(
            text.contains("  +1.0000   +0.0000   +0.0000   +0.1000"),
            "{text}"
        );
        assert!(text.contains("rotation axis none"), "{text}");
        assert!(text.contains("server time 12.5 ms"), "{text}");
    }
}
