//! Clouds as ROS delivers them plan the same grasps as the same points in graspd's own encodings,
//! over both transports: an organized 640×480 `sensor_msgs/PointCloud2` of 32-byte points with NaN
//! holes against the packed f32 points, and raw 16UC1 depth with its `sensor_msgs/CameraInfo`
//! against the same depth as a 16-bit PNG.

use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use grasp_api::pb;
use grasp_api::proto::cloud::pb_cloud;
use grasp_core::cloud::io::{CloudInput, depth, f32_blob, pointcloud2};
use grasp_core::math::Point;
use grasp_e2e::{grpc_plan, rest_plan, scene, server};
use serde_json::{Value, json};

const WIDTH: u32 = 640;
const HEIGHT: u32 = 480;
/// The simulated sensor's pinhole (fx = fy, cx, cy in pixels).
const F: f64 = 615.0;
const CX: f64 = 320.0;
const CY: f64 = 240.0;

/// Depth in millimeters of a 6 × 6 × 10 cm box on a table 0.75 m below a camera looking straight
/// down, ray-cast per pixel; 0 (no reading) beyond the 80 cm table and on a scatter of dropouts.
/// The box stands off the optical axis so that two of its sides are seen, not its top alone.
fn depth_mm() -> Vec<u16> {
    let (table, top, half) = (0.75f64, 0.65f64, 0.03f64);
    let (center_x, center_y) = (0.12f64, 0.08f64);
    let mut out = Vec::with_capacity((WIDTH * HEIGHT) as usize);
    for v in 0..HEIGHT {
        for u in 0..WIDTH {
            let (dx, dy) = ((f64::from(u) - CX) / F, (f64::from(v) - CY) / F);
            // Slab test of the ray (dx, dy, 1) t against the box; z = t.
            let slab = |d: f64, c: f64| {
                if d == 0.0 {
                    // A ray parallel to the slab is inside it everywhere or nowhere.
                    if (c - half..=c + half).contains(&0.0) {
                        (f64::NEG_INFINITY, f64::INFINITY)
                    } else {
                        (f64::INFINITY, f64::NEG_INFINITY)
                    }
                } else {
                    let (a, b) = ((c - half) / d, (c + half) / d);
                    (a.min(b), a.max(b))
                }
            };
            let ((x0, x1), (y0, y1)) = (slab(dx, center_x), slab(dy, center_y));
            let enter = x0.max(y0).max(top);
            let exit = x1.min(y1).min(table);
            let z = if enter <= exit {
                enter
            } else if (dx * table).abs() <= 0.4 && (dy * table).abs() <= 0.4 {
                table
            } else {
                0.0
            };
            let dropout = (u * 7 + v * 13) % 97 == 0;
            out.push(if dropout {
                0
            } else {
                (z * 1000.0).round() as u16
            });
        }
    }
    out
}

/// The points of a depth image, row-major, NaN where there is no reading.
fn organized_points(depth_mm: &[u16]) -> Vec<Point> {
    depth_mm
        .iter()
        .enumerate()
        .map(|(i, &mm)| {
            if mm == 0 {
                return Point::new(f64::NAN, f64::NAN, f64::NAN);
            }
            let z = f64::from(mm) * 0.001;
            let (u, v) = ((i % WIDTH as usize) as f64, (i / WIDTH as usize) as f64);
            Point::new((u - CX) * z / F, (v - CY) * z / F, z)
        })
        .collect()
}

fn request(cloud: Value) -> String {
    json!({"cloud": cloud, "seed": 7, "max_grasps": 10, "planner": "geometric"}).to_string()
}

async fn rest_grasps(cloud: Value) -> Vec<Value> {
    let (status, body) = rest_plan(&server(), request(cloud)).await;
    assert_eq!(status, 200, "{body}");
    let grasps = body["grasps"].as_array().expect("grasps").clone();
    assert!(!grasps.is_empty(), "the box has grasps: {body}");
    grasps
}

async fn grpc_grasps(data: pb::cloud::Data) -> Vec<pb::Grasp> {
    let request = pb::PlanRequest {
        seed: 7,
        max_grasps: Some(10),
        planner: pb::Planner::Geometric as i32,
        ..scene::grpc_cloud(data)
    };
    let grasps = grpc_plan(&server(), request).await.expect("plan").grasps;
    assert!(!grasps.is_empty());
    grasps
}

#[tokio::test]
async fn an_organized_pointcloud2_with_holes_plans_as_the_packed_points() {
    let points = organized_points(&depth_mm());
    let cloud = pointcloud2::encode_xyzrgb(&points, WIDTH, HEIGHT).unwrap();
    assert_eq!(cloud.point_step, 32);
    assert!(!cloud.is_dense);
    let finite: Vec<Point> = points.iter().copied().filter(|p| p.z.is_finite()).collect();
    assert!(finite.len() < points.len(), "the cloud has holes");
    let packed = f32_blob::encode(&finite);

    let fields: Vec<Value> = cloud
        .fields
        .iter()
        .map(|f| json!({"name": f.name, "offset": f.offset, "datatype": f.datatype, "count": f.count}))
        .collect();
    let rest_pc2 = rest_grasps(json!({"pointcloud2": {
        "fields": fields,
        "width": cloud.width,
        "height": cloud.height,
        "point_step": cloud.point_step,
        "row_step": cloud.row_step,
        "is_bigendian": false,
        "is_dense": false,
        "data_b64": BASE64.encode(&cloud.data),
    }}))
    .await;
    let rest_packed = rest_grasps(json!({"points_b64": BASE64.encode(&packed)})).await;
    assert_eq!(rest_pc2, rest_packed);

    let wire = pb_cloud(&CloudInput::PointCloud2(cloud))
        .data
        .expect("a cloud");
    let grpc_pc2 = grpc_grasps(wire).await;
    let grpc_packed = grpc_grasps(pb::cloud::Data::PointsF32(packed)).await;
    assert_eq!(grpc_pc2, grpc_packed);
    assert_eq!(grpc_pc2.len(), rest_pc2.len());
}

#[tokio::test]
async fn raw_16uc1_with_camera_info_plans_as_the_png() {
    let mm = depth_mm();
    let meters: Vec<f32> = mm.iter().map(|&v| f32::from(v) * 0.001).collect();
    let png = depth::encode_png16(&meters, WIDTH, HEIGHT, 0.001).unwrap();
    let raw: Vec<u8> = mm.iter().flat_map(|v| v.to_le_bytes()).collect();
    let k = [F, 0.0, CX, 0.0, F, CY, 0.0, 0.0, 1.0];

    let rest_png = rest_grasps(json!({"depth": {
        "png_b64": BASE64.encode(&png), "width": WIDTH, "height": HEIGHT,
        "fx": F, "fy": F, "cx": CX, "cy": CY, "depth_scale": 0.001,
    }}))
    .await;
    // 16UC1 is millimeters by REP 118: no depth_scale needed.
    let rest_raw = rest_grasps(json!({"depth": {
        "u16_b64": BASE64.encode(&raw), "width": WIDTH, "height": HEIGHT,
        "camera_info": {"width": WIDTH, "height": HEIGHT, "distortion_model": "plumb_bob",
                        "d": [0.0, 0.0, 0.0, 0.0, 0.0], "k": k},
    }}))
    .await;
    assert_eq!(rest_raw, rest_png);

    let pinhole = pb::DepthImage {
        data: Some(pb::depth_image::Data::Png16(png)),
        width: WIDTH,
        height: HEIGHT,
        fx: F,
        fy: F,
        cx: CX,
        cy: CY,
        depth_scale: Some(0.001),
        ..Default::default()
    };
    let with_info = pb::DepthImage {
        data: Some(pb::depth_image::Data::Mono16(raw)),
        width: WIDTH,
        height: HEIGHT,
        camera_info: Some(pb::CameraInfo {
            width: WIDTH,
            height: HEIGHT,
            distortion_model: "plumb_bob".into(),
            d: vec![0.0; 5],
            k: k.to_vec(),
        }),
        ..Default::default()
    };
    let grpc_png = grpc_grasps(pb::cloud::Data::Depth(pinhole)).await;
    let grpc_raw = grpc_grasps(pb::cloud::Data::Depth(with_info)).await;
    assert_eq!(grpc_raw, grpc_png);
    assert_eq!(grpc_raw.len(), rest_raw.len());
}

#[tokio::test]
async fn a_camera_info_for_another_resolution_is_refused_naming_the_field() {
    let raw = vec![0u8; 8 * 6 * 2];
    let (status, body) = rest_plan(
        &server(),
        request(json!({"depth": {
            "u16_b64": BASE64.encode(&raw), "width": 8, "height": 6,
            "camera_info": {"width": WIDTH, "height": HEIGHT, "k": [F, 0.0, CX, 0.0, F, CY, 0.0, 0.0, 1.0]},
        }})),
    )
    .await;
    let (code, message) = grasp_e2e::rest_error(status, &body, 400);
    assert_eq!(code, "invalid_argument");
    assert!(
        message.contains("cloud.depth.camera_info") && message.contains("640×480"),
        "{message}"
    );
}
