//! A simulated depth camera: one ray per pixel cast against the scene's parry shapes, giving a
//! depth image and a per-pixel instance-label image, and their back-projection to a labeled
//! camera-frame cloud.
//!
//! Pixel (u, v) (u = column, v = row) is sampled by the ray through exactly (u, v) on the image
//! plane, so that back-projection with the depth reader's pinhole formulas
//! x = (u − cx)·z/fx, y = (v − cy)·z/fy returns points on the rendered surfaces.
//!
//! Speed: every shape gets its image-space bounding rectangle (the projection of its camera-frame
//! bounding box) and a ray/bounding-box test, so the exact ray cast only runs for rays that can
//! hit the shape and that would be closer than the current hit.

use grasp_core::cloud::io::{DepthEncoding, DepthImage, Intrinsics};
use grasp_core::error::Result;
use grasp_core::math::parry::bounding_volume::Aabb as ParryAabb;
use grasp_core::math::parry::query::{Ray, RayCast};
use grasp_core::math::{Point, Pose, Real};
use grasp_core::rng::SplitMix64;
use grasp_core::scene::description::{Camera, Scene};
use grasp_core::scene::shape::{Label, ObjectShape, TABLE_LABEL};

use crate::scene::noise::{self, NoiseLevel};

/// A rendered depth image with its ground-truth labels.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthFrame {
    pub width: u32,
    pub height: u32,
    pub intrinsics: Intrinsics,
    /// z of the hit point in the camera frame (m) per pixel, row-major; 0.0 where the sensor
    /// returns nothing (background, dropout), the convention of depth sensors and 16-bit PNGs.
    pub depth: Vec<Real>,
    /// The surface the pixel's ray hits first ([`TABLE_LABEL`] or an object label; `None`:
    /// background). Ground truth: kept where noise dropped or displaced the depth.
    pub labels: Vec<Option<Label>>,
}

/// Camera-frame points of a depth frame with the label of the pixel each came from.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LabeledCloud {
    pub points: Vec<Point>,
    pub labels: Vec<Option<Label>>,
}

impl DepthFrame {
    /// Back-projects every pixel with a positive finite depth (row-major order).
    pub fn back_project(&self) -> LabeledCloud {
        let k = &self.intrinsics;
        let mut cloud = LabeledCloud::default();
        for v in 0..self.height as usize {
            for u in 0..self.width as usize {
                let i = v * self.width as usize + u;
                let z = self.depth[i];
                if z.is_finite() && z > 0.0 {
                    let x = (u as Real - k.cx) * z / k.fx;
                    let y = (v as Real - k.cy) * z / k.fy;
                    cloud.points.push(Point::new(x, y, z));
                    cloud.labels.push(self.labels[i]);
                }
            }
        }
        cloud
    }

    /// The depth as a raw f32 (meters, `depth_scale` 1) image for the depth reader; pixels with
    /// no return stay 0.
    pub fn to_depth_image(&self) -> DepthImage {
        let data = self
            .depth
            .iter()
            .flat_map(|z| (*z as f32).to_le_bytes())
            .collect();
        DepthImage::pinhole(
            DepthEncoding::F32,
            data,
            self.width,
            self.height,
            self.intrinsics,
            1.0,
        )
    }
}

/// Renders `scene` from its camera with the given noise (seeded by `noise_seed`; `NoiseLevel::None`
/// gives the exact render and ignores the seed).
pub fn render(scene: &Scene, level: NoiseLevel, noise_seed: u64) -> Result<DepthFrame> {
    scene.validate()?;
    let (mut frame, cos_incidence) = render_exact(scene);
    noise::apply(
        &mut frame,
        &cos_incidence,
        &level.params(),
        &mut SplitMix64::new(noise_seed),
    );
    Ok(frame)
}

/// A shape prepared for one render: its camera-frame pose, bounding box and pixel rectangle.
struct Target<'a> {
    label: Label,
    shape: &'a ObjectShape,
    pose: Pose,
    aabb: ParryAabb,
    /// Inclusive pixel bounds [u0, u1] × [v0, v1].
    rect: [usize; 4],
}

fn target<'a>(
    label: Label,
    shape: &'a ObjectShape,
    pose: Pose,
    camera: &Camera,
) -> Option<Target<'a>> {
    let aabb = shape.aabb(&pose);
    let (w, h) = (camera.width as usize, camera.height as usize);
    let corners = aabb.vertices();
    let rect = if corners.iter().all(|c| c.z > 1e-9) {
        let (mut umin, mut umax, mut vmin, mut vmax) = (Real::MAX, Real::MIN, Real::MAX, Real::MIN);
        for c in &corners {
            let (u, v) = camera.project(c)?;
            umin = umin.min(u);
            umax = umax.max(u);
            vmin = vmin.min(v);
            vmax = vmax.max(v);
        }
        // The projection of a box in front of the camera lies inside the projections of its
        // corners' hull; one pixel of margin absorbs rounding.
        if umax < -1.0 || vmax < -1.0 || umin > w as Real || vmin > h as Real {
            return None;
        }
        let clamp = |x: Real, n: usize| (x.max(0.0) as usize).min(n - 1);
        [
            clamp(umin.floor() - 1.0, w),
            clamp(umax.ceil() + 1.0, w),
            clamp(vmin.floor() - 1.0, h),
            clamp(vmax.ceil() + 1.0, h),
        ]
    } else if aabb.maxs.z <= 0.0 {
        return None; // entirely behind the camera
    } else {
        [0, w - 1, 0, h - 1] // straddles the camera plane: test every pixel
    };
    Some(Target {
        label,
        shape,
        pose,
        aabb,
        rect,
    })
}

/// The exact depth and labels, and per pixel the |cosine| of the angle between the ray and the
/// surface normal (1 facing the camera, 0 grazing) for the noise model.
fn render_exact(scene: &Scene) -> (DepthFrame, Vec<Real>) {
    let camera = &scene.camera;
    let to_camera = camera.pose.inverse();
    let table_slab = ObjectShape::Box(scene.table.slab());
    let mut targets: Vec<Target> = Vec::with_capacity(scene.objects.len() + 1);
    targets.extend(target(
        TABLE_LABEL,
        &table_slab,
        to_camera * scene.table.slab_pose(),
        camera,
    ));
    for object in &scene.objects {
        targets.extend(target(
            object.label,
            &object.shape,
            to_camera * object.pose,
            camera,
        ));
    }

    let (w, h) = (camera.width as usize, camera.height as usize);
    let mut depth = vec![0.0; w * h];
    let mut labels = vec![None; w * h];
    let mut cos_incidence = vec![0.0; w * h];
    let mut row_targets: Vec<&Target> = Vec::with_capacity(targets.len());
    for v in 0..h {
        row_targets.clear();
        row_targets.extend(targets.iter().filter(|t| t.rect[2] <= v && v <= t.rect[3]));
        if row_targets.is_empty() {
            continue;
        }
        for u in 0..w {
            let dir = camera.pixel_direction(u as Real, v as Real).normalize();
            let ray = Ray::new(Point::origin(), dir);
            let mut best: Option<(Real, Label, Real)> = None;
            for t in row_targets
                .iter()
                .filter(|t| t.rect[0] <= u && u <= t.rect[1])
            {
                let max_toi = best.map_or(Real::MAX, |b| b.0);
                if t.aabb.cast_local_ray(&ray, max_toi, true).is_none() {
                    continue;
                }
                if let Some((toi, normal)) = t.shape.cast_ray(&t.pose, &ray, max_toi) {
                    // A ray starting inside a shape (toi 0) means the camera is inside it: no
                    // meaningful return.
                    if toi > 0.0 {
                        best = Some((toi, t.label, normal.dot(&dir).abs()));
                    }
                }
            }
            if let Some((toi, label, cos)) = best {
                let i = v * w + u;
                depth[i] = toi * dir.z;
                labels[i] = Some(label);
                cos_incidence[i] = cos;
            }
        }
    }
    let frame = DepthFrame {
        width: camera.width,
        height: camera.height,
        intrinsics: camera.intrinsics,
        depth,
        labels,
    };
    (frame, cos_incidence)
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::math::parry::query::PointQuery;
    use grasp_core::math::{Rotation, Vector};
    use grasp_core::scene::shape::ObjectShape;
    use grasp_core::testing::{facing_table, object};

    fn pixel(frame: &DepthFrame, u: usize, v: usize) -> (Real, Option<Label>) {
        let i = v * frame.width as usize + u;
        (frame.depth[i], frame.labels[i])
    }

    #[test]
    fn box_center_pixel_depth_and_labels_are_analytic() {
        let mut scene = facing_table(1.0, 640, 480);
        scene.camera.intrinsics = Intrinsics::SIMULATED_SENSOR;
        let half = Vector::new(0.05, 0.04, 0.05);
        scene.objects.push(object(
            3,
            ObjectShape::cuboid(half).unwrap(),
            Pose::translation(0.0, 0.0, 0.6),
        ));
        let frame = render(&scene, NoiseLevel::None, 0).unwrap();
        let (z, label) = pixel(&frame, 320, 240);
        assert!((z - 0.55).abs() < 1e-9, "center depth {z}");
        assert_eq!(label, Some(3));
        // The front face spans u = 320 ± fx·0.05/0.55 = 320 ± 55.9 and v = 240 ± 44.7.
        assert_eq!(pixel(&frame, 375, 240).1, Some(3));
        assert_eq!(pixel(&frame, 377, 240).1, Some(TABLE_LABEL));
        assert_eq!(pixel(&frame, 320, 284).1, Some(3));
        assert_eq!(pixel(&frame, 320, 286).1, Some(TABLE_LABEL));
        let (z_table, _) = pixel(&frame, 10, 10);
        assert!((z_table - 1.0).abs() < 1e-9, "table depth {z_table}");
        let box_pixels = frame.labels.iter().filter(|l| **l == Some(3)).count();
        // 111 × 89 pixels lie inside the projected front face.
        assert_eq!(box_pixels, 111 * 89);
    }

    #[test]
    fn round_shapes_center_depth_is_analytic() {
        let shapes = [
            (ObjectShape::sphere(0.03).unwrap(), 0.03),
            (ObjectShape::cylinder(0.025, 0.05).unwrap(), 0.025),
            (ObjectShape::capsule(0.02, 0.04).unwrap(), 0.02),
        ];
        for (shape, radius) in shapes {
            let mut scene = facing_table(1.0, 64, 48);
            let kind = shape.kind();
            scene
                .objects
                .push(object(1, shape, Pose::translation(0.0, 0.0, 0.5)));
            let frame = render(&scene, NoiseLevel::None, 0).unwrap();
            let (z, label) = pixel(&frame, 32, 24);
            assert!(
                (z - (0.5 - radius)).abs() < 1e-7,
                "{kind}: center depth {z}"
            );
            assert_eq!(label, Some(1), "{kind}");
        }
    }

    #[test]
    fn back_projected_points_lie_on_the_labeled_surfaces() {
        let mut scene = facing_table(0.9, 320, 240);
        let tilt = |r, p, y| Rotation::from_euler_angles(r, p, y);
        let objects = [
            (
                ObjectShape::cuboid(Vector::new(0.03, 0.02, 0.04)).unwrap(),
                -0.12,
                0.3,
            ),
            (ObjectShape::cylinder(0.03, 0.05).unwrap(), -0.04, 0.9),
            (ObjectShape::sphere(0.035).unwrap(), 0.04, 0.0),
            (ObjectShape::capsule(0.02, 0.04).unwrap(), 0.12, -0.7),
        ];
        for (k, (shape, x, angle)) in objects.into_iter().enumerate() {
            let pose = Pose::from_parts(Vector::new(x, 0.01, 0.7).into(), tilt(angle, 0.4, angle));
            scene.objects.push(object(k as u32 + 1, shape, pose));
        }
        let frame = render(&scene, NoiseLevel::None, 0).unwrap();
        let cloud = frame.back_project();
        let slab = scene.table.slab();
        let slab_pose = scene.table.slab_pose();
        let mut counts = [0usize; 5];
        for (p, label) in cloud.points.iter().zip(&cloud.labels) {
            let label = label.expect("a point with depth has a label");
            let distance = if label == TABLE_LABEL {
                slab.project_point(&slab_pose, p, false).point - p
            } else {
                let o = scene.object(label).unwrap();
                o.shape.as_shape().project_point(&o.pose, p, false).point - p
            }
            .norm();
            assert!(distance < 1e-6, "label {label}: {p:?} is {distance} m off");
            counts[label as usize] += 1;
        }
        assert!(
            counts.iter().all(|c| *c > 100),
            "pixels per label {counts:?}"
        );
        assert_eq!(cloud.points.len(), 320 * 240);
    }

    #[test]
    fn depth_reader_back_projects_like_the_renderer() {
        let mut scene = facing_table(0.8, 40, 30);
        scene.objects.push(object(
            1,
            ObjectShape::sphere(0.05).unwrap(),
            Pose::translation(0.01, -0.02, 0.6),
        ));
        let frame = render(&scene, NoiseLevel::None, 0).unwrap();
        let ours = frame.back_project();
        let image = frame.to_depth_image();
        let read = grasp_core::cloud::io::depth::decode(&image, &Default::default()).unwrap();
        let finite: Vec<_> = read.points.iter().filter(|p| p.z.is_finite()).collect();
        assert_eq!(finite.len(), ours.points.len());
        for (a, b) in ours.points.iter().zip(finite) {
            // The image stores f32 depth: agreement to f32 rounding of ~1 m.
            assert!((a - b).norm() < 1e-6, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn objects_behind_the_camera_are_not_rendered() {
        let mut scene = facing_table(1.0, 32, 24);
        scene.objects.push(object(
            1,
            ObjectShape::sphere(0.05).unwrap(),
            Pose::translation(0.0, 0.0, -0.5),
        ));
        let frame = render(&scene, NoiseLevel::None, 0).unwrap();
        assert!(frame.labels.iter().all(|l| *l == Some(TABLE_LABEL)));
    }

    /// The mesh path of the renderer (BVH ray casts) gives the primitive's image: the same labels
    /// pixel for pixel and the same depth to 1e-9 m, on a tilted box.
    #[test]
    fn a_box_mesh_renders_like_the_box_primitive() {
        let h = Vector::new(0.04, 0.03, 0.05);
        let pose = Pose::from_parts(
            Vector::new(0.02, -0.01, 0.6).into(),
            Rotation::from_euler_angles(0.5, -0.3, 0.8),
        );
        let frames = [
            ObjectShape::cuboid(h).unwrap(),
            grasp_core::scene::shape::box_mesh(h),
        ]
        .map(|shape| {
            let mut scene = facing_table(0.8, 160, 120);
            scene.objects.push(object(1, shape, pose));
            render(&scene, NoiseLevel::None, 0).unwrap()
        });
        assert_eq!(frames[0].labels, frames[1].labels);
        let worst = frames[0]
            .depth
            .iter()
            .zip(&frames[1].depth)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, Real::max);
        assert!(worst < 1e-9, "depth differs by {worst}");
        let on_box = frames[1].labels.iter().filter(|l| **l == Some(1)).count();
        assert!(on_box > 1000, "{on_box} box pixels");
    }
}
