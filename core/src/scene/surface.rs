//! Points on the outer surface of a group of objects, for registration model clouds (the model
//! side of PPF, eq. 2.8) and anything else that needs a complete, not single-view, sampling.
//!
//! Rays come from uniformly random directions with origins uniform over the disc that covers the
//! group's bounding sphere, so every direction sees the group's projected area uniformly; for a
//! convex surface this gives a uniform density (Cauchy's surface-area formula). Only the first
//! hit along a ray is kept, so faces buried inside another part (where a handle's neck meets the
//! door leaf) never appear; deep concavities that no outside ray reaches are missed, as they are
//! missed by any camera.

use std::collections::HashMap;

use crate::error::{Error, Result};
use crate::math::parry::query::Ray;
use crate::math::{Point, Real, Vector};
use crate::rng::SplitMix64;
use crate::scene::shape::SceneObject;

/// A surface sample: where, its outward normal, and which object of the group it is on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    pub point: Point,
    pub normal: Vector,
    /// Index into the objects passed to [`sample_surface`].
    pub object: usize,
}

/// Most rays one call may cast: a model cloud needs a few hundred thousand at most.
pub const MAX_RAYS: usize = 5_000_000;

/// Casts `rays` rays at the group and returns the first hits.
pub fn sample_surface(
    objects: &[SceneObject],
    rays: usize,
    rng: &mut SplitMix64,
) -> Result<Vec<SurfacePoint>> {
    if objects.is_empty() {
        return Err(Error::invalid("surface sampling", "no objects to sample"));
    }
    if rays > MAX_RAYS {
        return Err(Error::TooMany {
            what: "surface sampling rays",
            count: rays,
            limit: MAX_RAYS,
        });
    }
    let (mut mins, mut maxs) = (
        Point::from(Vector::repeat(Real::INFINITY)),
        Point::from(Vector::repeat(Real::NEG_INFINITY)),
    );
    for o in objects {
        let b = o.shape.aabb(&o.pose);
        mins = mins.inf(&b.mins);
        maxs = maxs.sup(&b.maxs);
    }
    let center = na_center(&mins, &maxs);
    let radius = 0.5 * (maxs - mins).norm() + 1e-3;
    let mut out = Vec::with_capacity(rays / 2);
    for _ in 0..rays {
        let dir = rng.unit_vector();
        let e1 = perpendicular(&dir);
        let e2 = dir.cross(&e1);
        let r = radius * rng.uniform().sqrt();
        let phi = rng.range(0.0, std::f64::consts::TAU);
        let origin = center - dir * (2.0 * radius) + (e1 * phi.cos() + e2 * phi.sin()) * r;
        let ray = Ray::new(origin, dir);
        let mut best: Option<(Real, Vector, usize)> = None;
        for (i, o) in objects.iter().enumerate() {
            let limit = best.map_or(4.0 * radius, |b| b.0);
            if let Some((t, n)) = o.shape.cast_ray(&o.pose, &ray, limit)
                && best.is_none_or(|b| t < b.0)
            {
                best = Some((t, n, i));
            }
        }
        // t = 0 would be a ray starting inside a shape, which the disc 2r away never does.
        if let Some((t, normal, object)) = best
            && t > 0.0
        {
            out.push(SurfacePoint {
                point: origin + dir * t,
                normal,
                object,
            });
        }
    }
    Ok(out)
}

/// Keeps the first sample of every `spacing`-sized grid cell: an even model cloud whose samples
/// are actual surface points (a voxel centroid would sit inside curved surfaces).
pub fn thin(samples: &[SurfacePoint], spacing: Real) -> Result<Vec<SurfacePoint>> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(Error::invalid(
            "thinning spacing",
            format!("must be positive, got {spacing}"),
        ));
    }
    let mut seen: HashMap<[i64; 3], ()> = HashMap::with_capacity(samples.len());
    Ok(samples
        .iter()
        .filter(|s| {
            let cell = [s.point.x, s.point.y, s.point.z].map(|c| (c / spacing).floor() as i64);
            seen.insert(cell, ()).is_none()
        })
        .copied()
        .collect())
}

fn na_center(a: &Point, b: &Point) -> Point {
    Point::from((a.coords + b.coords) * 0.5)
}

fn perpendicular(v: &Vector) -> Vector {
    let other = if v.x.abs() < 0.9 {
        Vector::x()
    } else {
        Vector::y()
    };
    v.cross(&other).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Pose;
    use crate::scene::shape::ObjectShape;

    fn object(shape: ObjectShape, pose: Pose) -> SceneObject {
        SceneObject {
            label: 1,
            name: "o".into(),
            shape,
            pose,
        }
    }

    #[test]
    fn samples_lie_on_the_surface_with_outward_normals_and_cover_a_sphere_evenly() {
        let center = Vector::new(0.1, 0.2, 0.3);
        let sphere = object(
            ObjectShape::sphere(0.05).unwrap(),
            Pose::translation(0.1, 0.2, 0.3),
        );
        let samples = sample_surface(&[sphere], 20_000, &mut SplitMix64::new(1)).unwrap();
        // The disc covers the sphere's projection entirely: π r² / π R² of the rays hit.
        assert!(samples.len() > 5_000, "{} hits", samples.len());
        let mut octants = [0usize; 8];
        for s in &samples {
            let r = s.point.coords - center;
            assert!((r.norm() - 0.05).abs() < 1e-9);
            assert!(s.normal.dot(&r.normalize()) > 1.0 - 1e-9);
            let o =
                (r.x > 0.0) as usize | ((r.y > 0.0) as usize) << 1 | ((r.z > 0.0) as usize) << 2;
            octants[o] += 1;
        }
        let expected = samples.len() as Real / 8.0;
        for n in octants {
            assert!((n as Real - expected).abs() < 0.1 * expected, "{octants:?}");
        }
    }

    #[test]
    fn buried_faces_are_never_sampled() {
        // A small box half sunk into a big one: no sample may lie inside the big box.
        let big = object(
            ObjectShape::cuboid(Vector::new(0.05, 0.05, 0.05)).unwrap(),
            Pose::identity(),
        );
        let small = object(
            ObjectShape::cuboid(Vector::new(0.02, 0.02, 0.02)).unwrap(),
            Pose::translation(0.05, 0.0, 0.0),
        );
        let samples = sample_surface(&[big, small], 20_000, &mut SplitMix64::new(2)).unwrap();
        assert!(samples.iter().any(|s| s.object == 1));
        for s in &samples {
            let p = s.point;
            let strictly_inside_big =
                p.x.abs() < 0.05 - 1e-6 && p.y.abs() < 0.05 - 1e-6 && p.z.abs() < 0.05 - 1e-6;
            assert!(!strictly_inside_big, "{p:?} of object {}", s.object);
        }
    }

    #[test]
    fn thinning_keeps_one_sample_per_cell() {
        let sphere = object(ObjectShape::sphere(0.05).unwrap(), Pose::identity());
        let samples = sample_surface(&[sphere], 20_000, &mut SplitMix64::new(3)).unwrap();
        let thinned = thin(&samples, 0.01).unwrap();
        assert!(thinned.len() < samples.len() / 4 && thinned.len() > 50);
        let cells: std::collections::HashSet<_> = thinned
            .iter()
            .map(|s| [s.point.x, s.point.y, s.point.z].map(|c| (c / 0.01).floor() as i64))
            .collect();
        assert_eq!(cells.len(), thinned.len());
        assert!(thin(&samples, 0.0).is_err());
        assert!(sample_surface(&[], 10, &mut SplitMix64::new(0)).is_err());
    }
}
