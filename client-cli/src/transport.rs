//! Sends a plan request over REST or gRPC and returns the response in the REST shape; the file
//! and REST helpers shared with `evaluate`.

use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};
use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use grasp_api::pb;
use grasp_api::proto::enums::WireEnum;
use grasp_api::rest as dto;
use grasp_core::pipeline::PlannerKind;
use grasp_core::task::TaskKind;

use crate::PlanArgs;
use crate::access::Access;
use crate::load::target;

/// The cloud file, as the request will carry it.
pub enum CloudFile {
    Ply(Vec<u8>),
    Pcd(Vec<u8>),
    Points(Vec<[f64; 3]>),
}

pub fn read_cloud(path: &Path) -> Result<CloudFile> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("ply") => Ok(CloudFile::Ply(bytes)),
        Some("pcd") => Ok(CloudFile::Pcd(bytes)),
        Some("json") => {
            #[derive(serde::Deserialize)]
            #[serde(untagged)]
            enum Points {
                Bare(Vec<[f64; 3]>),
                Wrapped { points: Vec<[f64; 3]> },
            }
            let points: Points = serde_json::from_slice(&bytes).with_context(|| {
                format!(
                    "{} is not `[[x, y, z], ...]` or `{{\"points\": [[x, y, z], ...]}}`",
                    path.display()
                )
            })?;
            Ok(CloudFile::Points(match points {
                Points::Bare(p) | Points::Wrapped { points: p } => p,
            }))
        }
        _ => bail!(
            "{}: unknown cloud file type (expected .ply, .pcd or .json)",
            path.display()
        ),
    }
}

pub async fn plan(args: &PlanArgs) -> Result<dto::PlanResponse> {
    let url = args.server.url();
    if args.request.is_some() {
        let body = target::plan_request(args.request.as_deref(), args.cloud.as_deref())?;
        return if args.server.grpc {
            send_grpc(url, &args.server.access, target::grpc_request(&body)?).await
        } else {
            rest_post(&args.server.access, url, "/plan", &body).await
        };
    }
    let Some(path) = &args.cloud else {
        bail!("give --cloud or --request");
    };
    let cloud = read_cloud(path)?;
    if args.server.grpc {
        plan_grpc(url, args, cloud).await
    } else {
        plan_rest(url, args, cloud).await
    }
}

/// The REST form of a cloud file (PLY and PCD bytes as base64, JSON points as they are).
pub fn cloud_dto(cloud: CloudFile) -> dto::Cloud {
    match cloud {
        CloudFile::Ply(b) => dto::Cloud {
            ply_b64: Some(BASE64.encode(b)),
            ..Default::default()
        },
        CloudFile::Pcd(b) => dto::Cloud {
            pcd_b64: Some(BASE64.encode(b)),
            ..Default::default()
        },
        CloudFile::Points(p) => dto::Cloud {
            points: Some(p),
            ..Default::default()
        },
    }
}

async fn plan_rest(url: &str, args: &PlanArgs, cloud: CloudFile) -> Result<dto::PlanResponse> {
    let request = dto::PlanRequest {
        cloud: cloud_dto(cloud),
        header: None,
        task: args.task.clone().map(|kind| dto::Task {
            kind,
            model_id: None,
            theta_max_deg: None,
            tau_min_nm: None,
            applied_force_n: None,
            force_axis: None,
            frame: None,
        }),
        max_grasps: args.max_grasps,
        planner: args.planner.clone(),
        num_points: args.num_points,
        seed: args.seed,
        gripper: None,
        obstacles: Vec::new(),
        workspace: None,
        table: None,
        viewpoint: None,
        clearance: None,
        robot: None,
        prefer_low_energy: None,
        return_rejected: None,
    };
    rest_post(&args.server.access, url, "/plan", &request).await
}

/// POSTs `request` as JSON to `path`; a refusal becomes an error with the server's code and
/// message.
pub async fn rest_post<Req: serde::Serialize, Resp: serde::de::DeserializeOwned>(
    access: &Access,
    url: &str,
    path: &str,
    request: &Req,
) -> Result<Resp> {
    let endpoint = format!("{}{path}", url.trim_end_matches('/'));
    let response = access
        .authorize_rest(access.rest_client(None)?.post(&endpoint).json(request))
        .send()
        .await
        .map_err(|e| anyhow!("cannot reach graspd at {endpoint}: {e}"))?;
    let status = response.status();
    let body = response
        .bytes()
        .await
        .with_context(|| format!("reading the response of {endpoint}"))?;
    if !status.is_success() {
        return Err(match serde_json::from_slice::<dto::ErrorBody>(&body) {
            Ok(dto::ErrorBody { error }) => anyhow!(
                "graspd refused the request ({status}, {}{}): {}",
                error.code,
                error
                    .field
                    .map(|f| format!(", field {f}"))
                    .unwrap_or_default(),
                error.message
            ),
            Err(_) => anyhow!(
                "graspd answered {status}: {}",
                String::from_utf8_lossy(&body)
            ),
        });
    }
    serde_json::from_slice(&body)
        .with_context(|| format!("graspd's response of {endpoint} has an unexpected shape"))
}

async fn plan_grpc(url: &str, args: &PlanArgs, cloud: CloudFile) -> Result<dto::PlanResponse> {
    use pb::cloud::Data;
    let data = match cloud {
        CloudFile::Ply(b) => Data::Ply(b),
        CloudFile::Pcd(b) => Data::Pcd(b),
        // The gRPC contract carries f32 points (sensor precision).
        CloudFile::Points(p) => Data::Points(pb::Points {
            xyz_m: p.iter().flatten().map(|v| *v as f32).collect(),
            normals: vec![],
        }),
    };
    let request = pb::PlanRequest {
        cloud: Some(pb::Cloud { data: Some(data) }),
        task: args
            .task
            .as_deref()
            .map(|kind| {
                Ok::<_, grasp_core::Error>(pb::Task {
                    kind: kind.parse::<TaskKind>()?.to_wire(),
                    ..Default::default()
                })
            })
            .transpose()?,
        max_grasps: args.max_grasps,
        planner: args
            .planner
            .as_deref()
            .map(str::parse::<PlannerKind>)
            .transpose()?
            .map_or(0, WireEnum::to_wire),
        num_points: args.num_points,
        seed: args.seed.unwrap_or(0),
        ..Default::default()
    };
    send_grpc(url, &args.server.access, request).await
}

/// Sends one `Plan` call; the answer in the REST shape.
async fn send_grpc(
    url: &str,
    access: &Access,
    request: pb::PlanRequest,
) -> Result<dto::PlanResponse> {
    let response = access
        .grpc_client(url)
        .await?
        .plan(access.authorize_grpc(request)?)
        .await
        .map_err(|s| Access::refused(&s))?;
    dto::PlanResponse::try_from(response.into_inner())
        .map_err(|e| anyhow!("graspd's gRPC response: {e}"))
}
