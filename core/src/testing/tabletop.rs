//! Synthetic tabletop clouds with exact normals for the tests of the planner, the scene
//! constraints and the ranking: the table is z = 0 (normal +z) and the camera looks down on it.

use crate::cloud::PointCloud;
use crate::cloud::index::PointIndex;
use crate::geometry::Plane;
use crate::math::{Point, Vector};
use crate::math::{Pose, Real};
use crate::rng::SplitMix64;

pub const VIEWPOINT: Point = Point::new(0.0, -0.3, 0.7);

pub fn table() -> Plane {
    Plane::new(Vector::z(), 0.0).unwrap()
}

/// Points and outward normals sampled on object surfaces, jittered within a grid cell.
#[derive(Debug)]
pub struct Builder {
    pub points: Vec<Point>,
    pub normals: Vec<Vector>,
    spacing: Real,
    rng: SplitMix64,
}

impl Builder {
    pub fn new(spacing: Real, seed: u64) -> Self {
        Self {
            points: Vec::new(),
            normals: Vec::new(),
            spacing,
            rng: SplitMix64::new(seed),
        }
    }

    fn push(&mut self, p: Point, n: Vector) {
        // Only what is above the table is observed (SceneView's contract).
        if p.z > 1e-4 {
            self.points.push(p);
            self.normals.push(n.normalize());
        }
    }

    fn jitter(&mut self) -> Real {
        self.spacing * self.rng.range(-0.25, 0.25)
    }

    /// A box at `pose` with `half` extents; every face is sampled (the bottom drops out when
    /// it rests on the table).
    pub fn cuboid(&mut self, pose: Pose, half: Vector) -> &mut Self {
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let nu = (2.0 * half[u] / self.spacing).ceil().max(1.0) as usize;
            let nv = (2.0 * half[v] / self.spacing).ceil().max(1.0) as usize;
            for sign in [-1.0, 1.0] {
                for i in 0..=nu {
                    for j in 0..=nv {
                        let mut local = Vector::zeros();
                        local[axis] = sign * half[axis];
                        let ju = self.jitter();
                        let jv = self.jitter();
                        local[u] = (-half[u] + 2.0 * half[u] * i as Real / nu as Real + ju)
                            .clamp(-half[u], half[u]);
                        local[v] = (-half[v] + 2.0 * half[v] * j as Real / nv as Real + jv)
                            .clamp(-half[v], half[v]);
                        let mut n = Vector::zeros();
                        n[axis] = sign;
                        let p = pose * Point::from(local);
                        self.push(p, pose.rotation * n);
                    }
                }
            }
        }
        self
    }

    /// An upright cylinder standing on the table at (x, y).
    pub fn cylinder(&mut self, x: Real, y: Real, radius: Real, height: Real) -> &mut Self {
        let around = (std::f64::consts::TAU * radius / self.spacing).ceil() as usize;
        let up = (height / self.spacing).ceil() as usize;
        for i in 0..around {
            let a = std::f64::consts::TAU * i as Real / around as Real;
            let n = Vector::new(a.cos(), a.sin(), 0.0);
            for k in 0..=up {
                let z = (height * k as Real / up as Real + self.jitter()).clamp(0.0, height);
                self.push(Point::new(x, y, z) + n * radius, n);
            }
        }
        let rings = (radius / self.spacing).ceil() as usize;
        for r in 0..rings {
            let rr = radius * r as Real / rings as Real;
            let count = ((std::f64::consts::TAU * rr / self.spacing).ceil() as usize).max(1);
            for i in 0..count {
                let a = std::f64::consts::TAU * i as Real / count as Real;
                self.push(
                    Point::new(x + rr * a.cos(), y + rr * a.sin(), height),
                    Vector::z(),
                );
            }
        }
        self
    }

    /// A sphere (Fibonacci lattice), the part above the table.
    pub fn sphere(&mut self, center: Point, radius: Real) -> &mut Self {
        let area = 4.0 * std::f64::consts::PI * radius * radius;
        let n = (area / (self.spacing * self.spacing)).ceil() as usize;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        for i in 0..n {
            let z = 1.0 - 2.0 * (i as Real + 0.5) / n as Real;
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as Real;
            let dir = Vector::new(r * a.cos(), r * a.sin(), z);
            self.push(center + dir * radius, dir);
        }
        self
    }

    pub fn build(&self) -> (PointCloud, PointIndex) {
        let cloud = PointCloud::new(self.points.clone())
            .unwrap()
            .with_normals(self.normals.clone())
            .unwrap();
        let index = PointIndex::new(cloud.points()).unwrap();
        (cloud, index)
    }
}
