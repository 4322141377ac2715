//! Sends a plan request over REST or gRPC and returns the response in the REST shape; the file
//! and REST helpers shared with `evaluate`.

use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};
use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use grasp_proto::pb;
use grasp_server::rest::dto;
use grasp_server::rest::ordered::OrderedMap;

use crate::PlanArgs;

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
    let cloud = read_cloud(&args.cloud)?;
    if args.grpc {
        let url = args.server.as_deref().unwrap_or("http://127.0.0.1:50051");
        plan_grpc(url, args, cloud).await
    } else {
        let url = args.server.as_deref().unwrap_or("http://127.0.0.1:8080");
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
    rest_post(url, "/plan", &request).await
}

/// POSTs `request` as JSON to `path`; a refusal becomes an error with the server's code and
/// message.
pub async fn rest_post<Req: serde::Serialize, Resp: serde::de::DeserializeOwned>(
    url: &str,
    path: &str,
    request: &Req,
) -> Result<Resp> {
    let endpoint = format!("{}{path}", url.trim_end_matches('/'));
    let response = reqwest::Client::new()
        .post(&endpoint)
        .json(request)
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
                "graspd refused the request ({status}, {}): {}",
                error.code,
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
            xyz: p.iter().flatten().map(|v| *v as f32).collect(),
        }),
    };
    let request = pb::PlanRequest {
        cloud: Some(pb::Cloud { data: Some(data) }),
        task: args.task.clone().map(|kind| pb::Task {
            kind,
            ..Default::default()
        }),
        max_grasps: args.max_grasps,
        planner: args.planner.clone().unwrap_or_default(),
        num_points: args.num_points,
        seed: args.seed.unwrap_or(0),
        ..Default::default()
    };
    let mut client = pb::grasp_planner_client::GraspPlannerClient::connect(url.to_owned())
        .await
        .map_err(|e| anyhow!("cannot reach graspd at {url}: {e}"))?
        .max_decoding_message_size(usize::MAX);
    let response = client.plan(request).await.map_err(|s| {
        anyhow!(
            "graspd refused the request ({:?}): {}",
            s.code(),
            s.message()
        )
    })?;
    dto_from_pb(response.into_inner())
}

fn array<const N: usize>(what: &str, v: Vec<f64>) -> Result<[f64; N]> {
    let n = v.len();
    v.try_into()
        .map_err(|_| anyhow!("graspd sent {n} numbers for {what}, expected {N}"))
}

/// The gRPC response in the REST shape, so both transports print the same.
pub fn dto_from_pb(r: pb::PlanResponse) -> Result<dto::PlanResponse> {
    let pb::PlanResponse {
        grasps,
        rejected,
        candidates,
        cloud,
        table,
        timings_ms,
        model,
        task_frame,
        object_pose,
        registration,
        no_task_frame_reason,
        rejected_grasps,
    } = r;
    let task_fields = grasp_server::rest::dto_task::task_fields_from_pb(
        task_frame,
        object_pose,
        registration,
        no_task_frame_reason,
    )?;
    let grasps = grasps
        .into_iter()
        .map(|g| {
            let pb::Grasp {
                pose,
                position,
                orientation_wxyz,
                width,
                score,
                base_point,
                joints,
                energy_j,
                duration_s,
                peak_torque_nm,
                trajectory,
                task,
            } = g;
            // proto3 has no null: an empty joint list means no robot check ran.
            let robot = !joints.is_empty();
            Ok(dto::Grasp {
                pose: array("pose", pose)?,
                position: array("position", position)?,
                orientation_wxyz: array("orientation_wxyz", orientation_wxyz)?,
                width,
                score,
                base_point: array("base_point", base_point)?,
                joints: robot.then(|| array("joints", joints)).transpose()?,
                energy_j: robot.then_some(energy_j),
                duration_s: robot.then_some(duration_s),
                peak_torque_nm: robot
                    .then(|| array("peak_torque_nm", peak_torque_nm))
                    .transpose()?,
                trajectory: trajectory.map(dto::Trajectory::try_from).transpose()?,
                task: task.map(grasp_server::rest::dto_task::grasp_task_from_pb),
            })
        })
        .collect::<Result<_>>()?;
    let mut rejected: Vec<(String, u64)> = rejected.into_iter().collect();
    rejected.sort();
    let pb::CloudStats {
        input_points,
        dropped_non_finite,
        after_crop,
        table_inliers,
        after_voxel,
        points_used,
    } = cloud.unwrap_or_default();
    let pb::ModelInfo {
        name,
        version,
        params,
        fallback,
    } = model.unwrap_or_default();
    Ok(dto::PlanResponse {
        grasps,
        rejected: OrderedMap(rejected),
        candidates,
        cloud: dto::CloudStats {
            input_points,
            dropped_non_finite,
            after_crop,
            table_inliers,
            after_voxel,
            points_used,
        },
        table: table
            .map(|pb::Plane { normal, d }| {
                Ok::<_, anyhow::Error>(dto::Plane {
                    normal: array("table.normal", normal)?,
                    d,
                })
            })
            .transpose()?,
        timings_ms: OrderedMap(timings_ms.into_iter().map(|t| (t.stage, t.ms)).collect()),
        model: dto::Model {
            name,
            version,
            params,
            fallback,
        },
        task_frame: task_fields.task_frame,
        object_pose: task_fields.object_pose,
        registration: task_fields.registration,
        no_task_frame_reason: task_fields.no_task_frame_reason,
        rejected_grasps: rejected_grasps
            .into_iter()
            .map(grasp_server::rest::dto_task::rejected_from_pb)
            .collect::<std::result::Result<Vec<_>, _>>()?,
    })
}
