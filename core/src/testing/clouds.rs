//! Test objects: surfaces of boxes and cylinders sampled by area with their exact normals, a
//! camera view of them (only the half facing the camera, with noise), and pose errors.

use crate::cloud::PointCloud;
use crate::math::{Point, Pose, Real, Rotation, Vector, na};
use crate::rng::SplitMix64;

#[derive(Debug, Clone, Copy)]
enum Primitive {
    Box {
        center: Point,
        half: Vector,
    },
    /// Axis along z.
    Cylinder {
        x: Real,
        y: Real,
        z0: Real,
        z1: Real,
        r: Real,
    },
}

impl Primitive {
    fn area(&self) -> Real {
        match *self {
            Primitive::Box { half: h, .. } => 8.0 * (h.x * h.y + h.y * h.z + h.x * h.z),
            Primitive::Cylinder { z0, z1, r, .. } => {
                std::f64::consts::TAU * r * (z1 - z0) + std::f64::consts::TAU * r * r
            }
        }
    }

    fn sample(&self, rng: &mut SplitMix64) -> (Point, Vector) {
        match *self {
            Primitive::Box { center, half: h } => {
                let faces = [h.y * h.z, h.x * h.z, h.x * h.y];
                let pick = rng.range(0.0, faces.iter().sum());
                let axis = if pick < faces[0] {
                    0
                } else if pick < faces[0] + faces[1] {
                    1
                } else {
                    2
                };
                let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
                let mut local = Vector::new(
                    rng.range(-h.x, h.x),
                    rng.range(-h.y, h.y),
                    rng.range(-h.z, h.z),
                );
                local[axis] = sign * h[axis];
                let mut n = Vector::zeros();
                n[axis] = sign;
                (center + local, n)
            }
            Primitive::Cylinder { x, y, z0, z1, r } => {
                let side = r * (z1 - z0);
                let phi = rng.range(0.0, std::f64::consts::TAU);
                if rng.range(0.0, side + r * r) < side {
                    let n = Vector::new(phi.cos(), phi.sin(), 0.0);
                    (Point::new(x + r * n.x, y + r * n.y, rng.range(z0, z1)), n)
                } else {
                    let rho = r * rng.uniform().sqrt();
                    let top = rng.uniform() < 0.5;
                    let (z, nz) = if top { (z1, 1.0) } else { (z0, -1.0) };
                    (
                        Point::new(x + rho * phi.cos(), y + rho * phi.sin(), z),
                        Vector::new(0.0, 0.0, nz),
                    )
                }
            }
        }
    }

    /// Strictly inside (surface points of one primitive inside another are not on the union's
    /// surface).
    fn contains(&self, p: &Point) -> bool {
        let tiny = 1e-9;
        match *self {
            Primitive::Box { center, half } => {
                let d = p - center;
                (0..3).all(|k| d[k].abs() < half[k] - tiny)
            }
            Primitive::Cylinder { x, y, z0, z1, r } => {
                (p.x - x).hypot(p.y - y) < r - tiny && p.z > z0 + tiny && p.z < z1 - tiny
            }
        }
    }
}

fn sample_union(parts: &[Primitive], n: usize, seed: u64) -> PointCloud {
    let mut rng = SplitMix64::new(seed);
    let areas: Vec<Real> = parts.iter().map(Primitive::area).collect();
    let total: Real = areas.iter().sum();
    let (mut points, mut normals) = (Vec::with_capacity(n), Vec::with_capacity(n));
    while points.len() < n {
        let mut pick = rng.range(0.0, total);
        let mut k = 0;
        while pick >= areas[k] && k + 1 < parts.len() {
            pick -= areas[k];
            k += 1;
        }
        let (p, normal) = parts[k].sample(&mut rng);
        if parts
            .iter()
            .enumerate()
            .any(|(j, o)| j != k && o.contains(&p))
        {
            continue;
        }
        points.push(p);
        normals.push(normal);
    }
    PointCloud::new(points)
        .unwrap()
        .with_normals(normals)
        .unwrap()
}

/// A box centered at the origin.
pub fn box_cloud(dims: [Real; 3], n: usize, seed: u64) -> PointCloud {
    let half = Vector::new(dims[0], dims[1], dims[2]) / 2.0;
    sample_union(
        &[Primitive::Box {
            center: Point::origin(),
            half,
        }],
        n,
        seed,
    )
}

/// A door lever: a 13 cm bar (22 × 16 mm) reaching out to +x from a neck cylinder (r = 11 mm,
/// along +z, towards the door) ending in a rosette (r = 25 mm, 10 mm thick). No rotation maps
/// it onto itself.
pub fn lever_cloud(n: usize, seed: u64) -> PointCloud {
    let parts = [
        Primitive::Box {
            center: Point::new(0.045, 0.0, 0.0),
            half: Vector::new(0.065, 0.011, 0.008),
        },
        Primitive::Cylinder {
            x: 0.0,
            y: 0.0,
            z0: 0.0,
            z1: 0.045,
            r: 0.011,
        },
        Primitive::Cylinder {
            x: 0.0,
            y: 0.0,
            z0: 0.045,
            z1: 0.055,
            r: 0.025,
        },
    ];
    sample_union(&parts, n, seed)
}

/// A uniformly random rotation, placed 0.45–0.6 m in front of a camera at the origin (+z).
pub fn random_pose(rng: &mut SplitMix64) -> Pose {
    let q = na::Quaternion::new(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    Pose::from_parts(
        na::Translation3::new(
            rng.range(-0.1, 0.1),
            rng.range(-0.1, 0.1),
            rng.range(0.45, 0.6),
        ),
        Rotation::from_quaternion(q),
    )
}

/// The surface posed by `pose` as seen by a camera at the origin: only points whose normal faces
/// the camera, each moved by N(0, σ²) per axis, normals tilted by N(0, 0.05²) per axis (a few
/// degrees, as kNN-PCA normals of such a view).
pub fn view(surface: &PointCloud, pose: &Pose, sigma: Real, rng: &mut SplitMix64) -> PointCloud {
    let (mut points, mut normals) = (Vec::new(), Vec::new());
    for (p, n) in surface.points().iter().zip(surface.normals().unwrap()) {
        let (p, n) = (pose * p, pose * n);
        if n.dot(&p.coords) >= 0.0 {
            continue;
        }
        let noise = Vector::new(rng.normal(), rng.normal(), rng.normal());
        points.push(p + noise * sigma);
        let tilt = Vector::new(rng.normal(), rng.normal(), rng.normal()) * 0.05;
        normals.push((n + tilt).normalize());
    }
    PointCloud::new(points)
        .unwrap()
        .with_normals(normals)
        .unwrap()
}

/// Points of a plane patch (normal −z, facing the camera) at depth `z`, for clutter.
pub fn wall(z: Real, half: Real, n: usize, rng: &mut SplitMix64) -> (Vec<Point>, Vec<Vector>) {
    let points = (0..n)
        .map(|_| {
            Point::new(
                rng.range(-half, half),
                rng.range(-half, half),
                z + 0.001 * rng.normal(),
            )
        })
        .collect();
    (points, vec![-Vector::z(); n])
}

/// (rotation angle, translation distance) between two poses.
pub fn pose_error(a: &Pose, b: &Pose) -> (Real, Real) {
    (
        a.rotation.angle_to(&b.rotation),
        (a.translation.vector - b.translation.vector).norm(),
    )
}

/// [`pose_error`] modulo the symmetries of a box with three distinct edges centered at the
/// origin (half turns about its axes).
pub fn box_pose_error(estimate: &Pose, truth: &Pose) -> (Real, Real) {
    let pi = std::f64::consts::PI;
    [
        Vector::zeros(),
        Vector::x() * pi,
        Vector::y() * pi,
        Vector::z() * pi,
    ]
    .iter()
    .map(|s| pose_error(estimate, &(truth * Pose::rotation(*s))))
    .fold((Real::INFINITY, Real::INFINITY), |best, e| {
        if e.0 < best.0 { e } else { best }
    })
}
