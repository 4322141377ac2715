//! The scene file: a small JSON document with the table, the objects and their poses, the camera
//! and the seed. Poses are row-major 4x4 matrices (DESIGN.md §1); the table also carries its plane
//! `{"normal", "d"}` (n·p + d = 0, n towards the objects) in the scene's frame, the form the
//! `/evaluate` API takes. Cylinder and capsule axes are the object's local y axis.
//!
//! ```json
//! {"format": "graspd-scene/1", "frame": "camera", "seed": 7,
//!  "table": {"pose": [16], "half_extents": [hx, hy, hz], "plane": {"normal": [3], "d": d}},
//!  "camera": {"pose": [16], "width": 640, "height": 480, "fx": 615, "fy": 615, "cx": 320, "cy": 240},
//!  "objects": [{"label": 1, "name": "box_1", "shape": {"kind": "box", "half_extents": [3]},
//!               "pose": [16]}],
//!  "cloud": {...}}
//! ```
//! `cloud` is optional: how a cloud shipped next to the file was made. Besides the primitives a
//! shape is an inline mesh `{"kind": "mesh", "vertices": [[x, y, z], ...], "faces": [[i, j, k],
//! ...]}` or a library mesh by name `{"kind": "ycb", "id": "025_mug"}` ([`MeshResolver`]).

use serde::{Deserialize, Serialize};

use crate::cloud::io::Intrinsics;
use crate::error::{Error, Result};
use crate::math::{Point, Pose, Real, Vector, pose_from_row_major, pose_to_row_major};
use crate::scene::description::{Camera, Scene, SceneFrame, Table};
use crate::scene::shape::{Label, ObjectShape, SceneObject};
use crate::scene::spec::ShapeSpec;

/// The value of the `format` field.
pub const FORMAT: &str = "graspd-scene/1";

/// Most objects a scene file may hold.
pub const MAX_OBJECTS: usize = 1024;

/// Largest disagreement (m, and unit-normal components) accepted between a file's table plane
/// and the plane implied by its table pose.
const PLANE_TOLERANCE: Real = 1e-6;

/// How the cloud stored beside a scene file was produced (free-form provenance).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CloudRecord {
    /// File name of the cloud, relative to the scene file.
    pub file: String,
    /// Frame of the cloud's points ("camera").
    pub frame: String,
    /// `NoiseLevel::as_str` of the render.
    pub noise: String,
    pub noise_seed: u64,
    pub points: usize,
    /// What was done between the render and the file (crop, subsample).
    pub processing: String,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    format: String,
    frame: String,
    seed: u64,
    table: TableDto,
    camera: CameraDto,
    objects: Vec<ObjectDto>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cloud: Option<CloudRecord>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TableDto {
    pose: [Real; 16],
    half_extents: [Real; 3],
    plane: PlaneDto,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlaneDto {
    normal: [Real; 3],
    d: Real,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraDto {
    pose: [Real; 16],
    width: u32,
    height: u32,
    fx: Real,
    fy: Real,
    cx: Real,
    cy: Real,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectDto {
    label: Label,
    name: String,
    shape: ShapeDto,
    pose: [Real; 16],
}

/// A shape as scene files (and the object library's model files) write it.
#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub(crate) enum ShapeDto {
    Box {
        half_extents: [Real; 3],
    },
    Cylinder {
        radius: Real,
        half_height: Real,
    },
    Sphere {
        radius: Real,
    },
    Capsule {
        radius: Real,
        half_height: Real,
    },
    /// Inline triangle mesh in the object's frame (outward faces).
    Mesh {
        vertices: Vec<[Real; 3]>,
        faces: Vec<[u32; 3]>,
    },
    /// A mesh of a library (`{"kind": "ycb", "id": "025_mug"}`), resolved when the file is read;
    /// a YCB mesh inline would be 16 384 triangles.
    Ycb {
        id: String,
    },
}

/// Resolves the library meshes a scene file names (`{"kind": "ycb", "id": ...}`).
pub trait MeshResolver {
    /// The shape of library object `id`, the one the file was written with.
    fn resolve(&self, id: &str) -> Result<ObjectShape>;
}

impl Scene {
    /// The scene file (pretty-printed, newline-terminated; every f64 is printed with the
    /// shortest representation that parses back to the same value).
    pub fn to_json(&self, cloud: Option<&CloudRecord>) -> String {
        let plane = self.table.plane();
        let k = self.camera.intrinsics;
        let file = SceneFile {
            format: FORMAT.into(),
            frame: self.frame.as_str().into(),
            seed: self.seed,
            table: TableDto {
                pose: pose_to_row_major(&self.table.pose),
                half_extents: self.table.half_extents.into(),
                plane: PlaneDto {
                    normal: plane.normal.into_inner().into(),
                    d: plane.d,
                },
            },
            camera: CameraDto {
                pose: pose_to_row_major(&self.camera.pose),
                width: self.camera.width,
                height: self.camera.height,
                fx: k.fx,
                fy: k.fy,
                cx: k.cx,
                cy: k.cy,
            },
            objects: self.objects.iter().map(object_dto).collect(),
            cloud: cloud.cloned(),
        };
        // Serializing plain structs of numbers and strings cannot fail.
        let mut text = serde_json::to_string_pretty(&file).unwrap_or_default();
        text.push('\n');
        text
    }

    /// Parses and validates a scene file without library meshes (a `ycb` shape is an error).
    pub fn from_json(text: &str) -> Result<(Scene, Option<CloudRecord>)> {
        Self::parse_json(text, None)
    }

    /// Parses and validates a scene file, resolving library meshes with `library`.
    pub fn from_json_with(
        text: &str,
        library: &dyn MeshResolver,
    ) -> Result<(Scene, Option<CloudRecord>)> {
        Self::parse_json(text, Some(library))
    }

    fn parse_json(
        text: &str,
        library: Option<&dyn MeshResolver>,
    ) -> Result<(Scene, Option<CloudRecord>)> {
        let file: SceneFile =
            serde_json::from_str(text).map_err(|e| Error::parse("scene json", e.to_string()))?;
        let SceneFile {
            format,
            frame,
            seed,
            table,
            camera,
            objects,
            cloud,
        } = file;
        if format != FORMAT {
            return Err(Error::parse(
                "scene json",
                format!("format is `{format}`, expected `{FORMAT}`"),
            ));
        }
        let frame = match frame.as_str() {
            "table" => SceneFrame::Table,
            "camera" => SceneFrame::Camera,
            other => {
                return Err(Error::Unknown {
                    what: "scene frame",
                    name: other.into(),
                    expected: "table, camera".into(),
                    field: Some("frame".into()),
                });
            }
        };
        if objects.len() > MAX_OBJECTS {
            return Err(Error::invalid(
                "scene objects",
                format!(
                    "{} objects, more than the limit of {MAX_OBJECTS}",
                    objects.len()
                ),
            ));
        }
        let table = parse_table(table)?;
        let CameraDto {
            pose,
            width,
            height,
            fx,
            fy,
            cx,
            cy,
        } = camera;
        let camera = Camera {
            pose: parse_pose("camera pose", &pose)?,
            width,
            height,
            intrinsics: Intrinsics { fx, fy, cx, cy },
        };
        let objects = objects
            .into_iter()
            .map(|o| parse_object(o, library))
            .collect::<Result<Vec<_>>>()?;
        let scene = Scene {
            frame,
            seed,
            table,
            objects,
            camera,
        };
        scene.validate()?;
        Ok((scene, cloud))
    }
}

fn object_dto(o: &SceneObject) -> ObjectDto {
    ObjectDto {
        label: o.label,
        name: o.name.clone(),
        shape: shape_dto(&o.shape),
        pose: pose_to_row_major(&o.pose),
    }
}

/// A shape as the JSON value scene files and object model files hold (the `shape` of an object).
pub fn shape_json(shape: &ObjectShape) -> serde_json::Value {
    // A tagged enum of numbers and strings always serializes.
    serde_json::to_value(shape_dto(shape)).unwrap_or_default()
}

/// A shape in the form scene files (and object model files) write it.
pub(crate) fn shape_dto(shape: &ObjectShape) -> ShapeDto {
    match shape {
        ObjectShape::Box(c) => ShapeDto::Box {
            half_extents: c.half_extents.into(),
        },
        ObjectShape::Cylinder(c) => ShapeDto::Cylinder {
            radius: c.radius,
            half_height: c.half_height,
        },
        ObjectShape::Sphere(b) => ShapeDto::Sphere { radius: b.radius },
        ObjectShape::Capsule(c) => ShapeDto::Capsule {
            radius: c.radius,
            half_height: c.half_height(),
        },
        ObjectShape::Mesh(m) => match m.library_id() {
            Some(id) => ShapeDto::Ycb { id: id.to_string() },
            None => ShapeDto::Mesh {
                vertices: m.vertices().iter().map(|v| v.coords.into()).collect(),
                faces: m.indices().to_vec(),
            },
        },
    }
}

fn parse_object(dto: ObjectDto, library: Option<&dyn MeshResolver>) -> Result<SceneObject> {
    let ObjectDto {
        label,
        name,
        shape,
        pose,
    } = dto;
    let shape = match shape {
        ShapeDto::Ycb { id } => match library {
            Some(library) => library.resolve(&id),
            None => Err(Error::Unsupported {
                what: format!("ycb object `{id}` of `{name}`"),
                reason: "this scene file needs a mesh library to resolve it".into(),
            }),
        },
        other => parse_shape(other),
    }?;
    Ok(SceneObject {
        pose: parse_pose(&format!("pose of object `{name}`"), &pose)?,
        label,
        name,
        shape,
    })
}

/// Builds a shape from its file form, with the constructors' checks and limits.
pub(crate) fn parse_shape(shape: ShapeDto) -> Result<ObjectShape> {
    let spec = match shape {
        ShapeDto::Box { half_extents } => ShapeSpec::Box {
            half_extents: Vector::from(half_extents),
        },
        ShapeDto::Cylinder {
            radius,
            half_height,
        } => ShapeSpec::Cylinder {
            radius,
            half_height,
        },
        ShapeDto::Sphere { radius } => ShapeSpec::Sphere { radius },
        ShapeDto::Capsule {
            radius,
            half_height,
        } => ShapeSpec::Capsule {
            radius,
            half_height,
        },
        ShapeDto::Mesh { vertices, faces } => ShapeSpec::Mesh {
            vertices: vertices.into_iter().map(Point::from).collect(),
            faces,
        },
        ShapeDto::Ycb { id } => {
            return Err(Error::Unsupported {
                what: format!("ycb mesh `{id}` here"),
                reason: "YCB meshes are resolved only in scene files loaded with a mesh \
                         library; send the mesh inline or use an object_id"
                    .into(),
            });
        }
    };
    spec.build()
}

fn parse_table(dto: TableDto) -> Result<Table> {
    let TableDto {
        pose,
        half_extents,
        plane,
    } = dto;
    let table = Table {
        pose: parse_pose("table pose", &pose)?,
        half_extents: Vector::from(half_extents),
    };
    let implied = table.plane();
    let PlaneDto { normal, d } = plane;
    let normal_error = (Vector::from(normal) - implied.normal.into_inner())
        .abs()
        .max();
    if !(normal_error <= PLANE_TOLERANCE && (d - implied.d).abs() <= PLANE_TOLERANCE) {
        return Err(Error::invalid(
            "table plane",
            format!(
                "normal {normal:?}, d {d} disagree with the table pose (normal {:?}, d {})",
                implied.normal.as_ref(),
                implied.d
            ),
        ));
    }
    Ok(table)
}

fn parse_pose(what: &str, m: &[Real; 16]) -> Result<Pose> {
    pose_from_row_major(m).ok_or_else(|| {
        Error::invalid(
            what,
            "not a rigid transform (finite, orthonormal rotation, last row 0 0 0 1)",
        )
    })
}

#[cfg(test)]
mod tests {
    use crate::math::{Pose, Real, Rotation, Vector};
    use crate::scene::shape::box_mesh;
    use crate::scene::{CloudRecord, ObjectShape, Scene};
    use crate::testing;

    /// A table-frame scene with `seed` holding one object of every shape kind, each turned about
    /// two axes.
    fn every_shape(seed: u64) -> Scene {
        let shapes = [
            ObjectShape::cuboid(Vector::new(0.03, 0.02, 0.05)).unwrap(),
            ObjectShape::cylinder(0.03, 0.04).unwrap(),
            ObjectShape::sphere(0.025).unwrap(),
            ObjectShape::capsule(0.02, 0.03).unwrap(),
            box_mesh(Vector::new(0.02, 0.03, 0.01)),
        ];
        let objects = shapes
            .into_iter()
            .enumerate()
            .map(|(i, shape)| {
                let k = i as Real;
                let pose = Pose::from_parts(
                    Vector::new(0.1 * k - 0.2, 0.05 * k, 0.05).into(),
                    Rotation::from_axis_angle(&Vector::z_axis(), 0.7 * k + 0.1)
                        * Rotation::from_axis_angle(&Vector::x_axis(), 0.3 * k),
                );
                testing::object(i as u32 + 1, shape, pose)
            })
            .collect();
        Scene {
            seed,
            ..testing::scene(objects)
        }
    }

    #[test]
    fn round_trip_keeps_the_scene() {
        for seed in [0, 1, 77, u64::MAX] {
            let scene = every_shape(seed).in_camera_frame();
            let record = CloudRecord {
                file: "scene.ply".into(),
                frame: "camera".into(),
                noise: "normal".into(),
                noise_seed: 3,
                points: 10,
                processing: "none".into(),
            };
            let text = scene.to_json(Some(&record));
            let (back, cloud) = Scene::from_json(&text).unwrap();
            assert_eq!(cloud, Some(record));
            assert_eq!(back.seed, seed);
            assert_eq!(back.objects.len(), scene.objects.len());
            // Poses are stored as matrices and held as quaternions: equal to rounding.
            let close = |a: &Pose, b: &Pose| (a.to_homogeneous() - b.to_homogeneous()).abs().max();
            for (a, b) in scene.objects.iter().zip(&back.objects) {
                assert!(close(&a.pose, &b.pose) < 1e-12, "{}", a.name);
                assert_eq!((a.label, &a.name), (b.label, &b.name));
                assert_eq!(format!("{:?}", a.shape), format!("{:?}", b.shape));
            }
            assert!(close(&scene.table.pose, &back.table.pose) < 1e-12);
            assert_eq!(scene.table.half_extents, back.table.half_extents);
            assert_eq!(scene.camera.intrinsics, back.camera.intrinsics);
            assert_eq!(back.frame, scene.frame);
        }
    }

    #[test]
    fn malformed_files_are_errors() {
        let text = every_shape(5).to_json(None);
        assert!(Scene::from_json("{").is_err());
        assert!(Scene::from_json(&text.replace("graspd-scene/1", "other/2")).is_err());
        assert!(Scene::from_json(&text.replace("\"table\",", "\"world\",")).is_err());
        let mut broken: serde_json::Value = serde_json::from_str(&text).unwrap();
        broken["table"]["plane"]["d"] = 0.5.into();
        let e = Scene::from_json(&broken.to_string()).unwrap_err();
        assert!(e.to_string().contains("table plane"), "{e}");
        let mut broken: serde_json::Value = serde_json::from_str(&text).unwrap();
        broken["objects"][0]["pose"][0] = 2.0.into();
        assert!(Scene::from_json(&broken.to_string()).is_err());
        let mut broken: serde_json::Value = serde_json::from_str(&text).unwrap();
        broken["objects"][0]["shape"] = serde_json::json!({"kind": "sphere", "radius": -1.0});
        assert!(Scene::from_json(&broken.to_string()).is_err());
    }
}
