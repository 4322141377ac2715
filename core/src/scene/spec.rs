//! A shape as a request or a file states it, before it is built: the size of a mesh can be
//! checked (and summed over a request) before parry builds its BVH, and the build can run where
//! CPU-heavy work belongs (the server's blocking pool), not at the wire edge.

use crate::error::Result;
use crate::math::{Point, Real, Vector};
use crate::scene::shape::ObjectShape;

/// Dimensions in meters, in the object's own frame (cylinder and capsule axes along local y).
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeSpec {
    Box {
        half_extents: Vector,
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
    /// A closed triangle mesh with outward (counter-clockwise seen from outside) faces.
    Mesh {
        vertices: Vec<Point>,
        faces: Vec<[u32; 3]>,
    },
}

impl ShapeSpec {
    /// Vertices and faces this spec will allocate when built (0 for a primitive).
    pub fn mesh_size(&self) -> (usize, usize) {
        match self {
            ShapeSpec::Mesh { vertices, faces } => (vertices.len(), faces.len()),
            _ => (0, 0),
        }
    }

    /// The shape, with the constructors' checks (dimensions, mesh limits and indices).
    pub fn build(self) -> Result<ObjectShape> {
        match self {
            ShapeSpec::Box { half_extents } => ObjectShape::cuboid(half_extents),
            ShapeSpec::Cylinder {
                radius,
                half_height,
            } => ObjectShape::cylinder(radius, half_height),
            ShapeSpec::Sphere { radius } => ObjectShape::sphere(radius),
            ShapeSpec::Capsule {
                radius,
                half_height,
            } => ObjectShape::capsule(radius, half_height),
            ShapeSpec::Mesh { vertices, faces } => ObjectShape::mesh(vertices, faces),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_build_their_shapes_and_report_mesh_sizes() {
        let b = ShapeSpec::Box {
            half_extents: Vector::new(0.01, 0.02, 0.03),
        };
        assert_eq!(b.mesh_size(), (0, 0));
        assert_eq!(b.build().unwrap().kind(), "box");
        let tri = ShapeSpec::Mesh {
            vertices: vec![
                Point::origin(),
                Point::new(0.1, 0.0, 0.0),
                Point::new(0.0, 0.1, 0.0),
            ],
            faces: vec![[0, 1, 2]],
        };
        assert_eq!(tri.mesh_size(), (3, 1));
        assert_eq!(tri.build().unwrap().kind(), "mesh");
        assert!(ShapeSpec::Sphere { radius: -1.0 }.build().is_err());
    }
}
