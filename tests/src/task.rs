//! The shipped functional example scenes (`examples/functional/`) as `/plan` requests, and the
//! check that a returned grasp serves its task on the scene's TRUE object (true task frame, true
//! functional part), independent of what the server registered.

use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use grasp_api::pb;
use grasp_api::proto::enums::WireEnum;
use grasp_core::grasp::Grasp;
use grasp_core::gripper::GripperGeometry;
use grasp_core::math::parry::shape::Cuboid;
use grasp_core::math::{Real, pose_from_row_major};
use grasp_core::scene::Scene;
use grasp_core::task::{FunctionalKind, FunctionalTruth, TaskKind};
use grasp_core::task::{TaskDescriptor, assess};
use serde_json::{Value, json};

/// One shipped example.
#[derive(Debug)]
pub struct Example {
    pub kind: FunctionalKind,
    pub ply: Vec<u8>,
    pub scene: Scene,
    pub truth: FunctionalTruth,
}

fn read(name: &str) -> Vec<u8> {
    let path = format!(
        "{}/../examples/functional/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read(&path).unwrap_or_else(|e| panic!("read {path}: {e}"))
}

pub fn example(kind: FunctionalKind) -> Example {
    let name = kind.as_str();
    let text = |f: String| String::from_utf8(read(&f)).expect("utf-8");
    let (scene, _) = Scene::from_json(&text(format!("{name}.json"))).expect("scene file");
    let truth = FunctionalTruth::from_json(&text(format!("{name}.task.json"))).expect("truth file");
    Example {
        kind,
        ply: read(&format!("{name}.ply")),
        scene,
        truth,
    }
}

impl Example {
    /// The table plane of the scene file: the request gives it (the door example's camera sees
    /// more leaf than table; see core's `task::tests`).
    fn table(&self) -> ([f64; 3], f64) {
        let plane = self.scene.table.plane();
        (plane.normal.into_inner().into(), plane.d)
    }

    pub fn rest_request(&self) -> Value {
        let (normal, d) = self.table();
        json!({
            "cloud": {"ply_b64": BASE64.encode(&self.ply)},
            "task": {"kind": self.kind.as_str()},
            "planner": "geometric",
            "table": {"normal": normal, "d": d},
            "max_grasps": 10,
        })
    }

    pub fn grpc_request(&self) -> pb::PlanRequest {
        let (normal, d) = self.table();
        pb::PlanRequest {
            cloud: Some(pb::Cloud {
                data: Some(pb::cloud::Data::Ply(self.ply.clone())),
            }),
            task: Some(pb::Task {
                kind: TaskKind::Functional(self.kind).to_wire(),
                ..Default::default()
            }),
            planner: pb::Planner::Geometric as i32,
            table: Some(pb::Plane {
                normal: Some(pb::Vector3 {
                    x: normal[0],
                    y: normal[1],
                    z: normal[2],
                }),
                offset_m: d,
            }),
            max_grasps: Some(10),
            ..Default::default()
        }
    }

    /// Panics unless the grasp (row-major pose, width) meets eq. 2.13 in the true task frame
    /// with the true functional part inside its closing region.
    pub fn assert_task_valid(&self, pose: &[Real], width: Real) {
        let m: [Real; 16] = pose.try_into().expect("16 numbers");
        let grasp = Grasp {
            pose: pose_from_row_major(&m).expect("a rigid pose"),
            width,
            score: 0.0,
        };
        let region = GripperGeometry::default().closing_region(width);
        let box_pose = grasp.pose * region.pose;
        let cuboid = Cuboid::new(region.half_extents);
        let functional = self.truth.functional_labels();
        let on_part = self
            .scene
            .objects
            .iter()
            .filter(|o| functional.contains(&o.label))
            .any(|o| {
                o.shape
                    .intersects_cuboid(&o.pose, &box_pose, &cuboid)
                    .expect("intersection test")
            });
        let a = assess(
            &grasp,
            &TaskDescriptor::builtin(self.kind),
            &self.truth.task_frame,
            on_part,
        );
        assert_eq!(
            a.failure, None,
            "{:?}: {a:?} for the grasp at {pose:?}",
            self.kind
        );
    }
}
