//! STL mesh files (binary and ASCII), read as untrusted input: the triangle count is checked
//! against the limits and the file size before anything is allocated, every number must be
//! finite, and truncated or malformed files are errors, never panics.
//!
//! Binary STL: an 80-byte header, a little-endian u32 triangle count n, then n records of
//! 50 bytes (normal, three vertices as 3 × f32 each, a u16 attribute). A file of exactly
//! 84 + 50·n bytes is binary even when its header starts with `solid` (many exporters write
//! that). ASCII STL: `solid name`, then `facet normal nx ny nz / outer loop / vertex x y z` ×3
//! `/ endloop / endfacet` per triangle, and `endsolid`. The stored normals are ignored: the
//! vertex order (counter-clockwise seen from outside) defines the outward side.
//!
//! STL carries no unit; the caller says which ([`LengthUnit`]). The mesh is re-centred on the
//! centroid of its enclosed volume (its center of mass at uniform density), axes unchanged, so
//! that object poses and stable resting poses refer to the center of mass.

use std::collections::HashMap;

use crate::error::{Error, Result};
use crate::math::{Point, Real, Vector};
use crate::scene::mesh::{MAX_MESH_FACES, Mesh, volume_and_centroid};

/// Size limits of one STL file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StlLimits {
    pub max_bytes: usize,
    pub max_triangles: usize,
}

impl Default for StlLimits {
    /// The mesh limits of [`MAX_MESH_FACES`]; 64 MiB covers their ASCII form's typical size.
    fn default() -> Self {
        Self {
            max_bytes: 64 << 20,
            max_triangles: MAX_MESH_FACES,
        }
    }
}

/// The length unit of an STL file's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LengthUnit {
    Meters,
    Millimeters,
}

impl LengthUnit {
    fn to_meters(self) -> Real {
        match self {
            LengthUnit::Meters => 1.0,
            LengthUnit::Millimeters => 1e-3,
        }
    }
}

/// Triangles of an STL file with shared vertices: exactly equal coordinates are one vertex.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StlTriangles {
    pub vertices: Vec<Point>,
    pub faces: Vec<[u32; 3]>,
}

const HEADER: usize = 80;
const RECORD: usize = 50;

/// Parses an STL file (binary or ASCII) into shared-vertex triangles, in the file's unit.
pub fn parse(bytes: &[u8], limits: &StlLimits) -> Result<StlTriangles> {
    if bytes.len() > limits.max_bytes {
        return Err(Error::TooLarge {
            what: "stl file",
            size: bytes.len(),
            limit: limits.max_bytes,
        });
    }
    if bytes.len() >= HEADER + 4 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        let expected = n
            .checked_mul(RECORD)
            .and_then(|b| b.checked_add(HEADER + 4));
        if expected == Some(bytes.len()) {
            return parse_binary(&bytes[HEADER + 4..], n, limits);
        }
        if !looks_ascii(bytes) {
            return Err(Error::parse(
                "stl",
                format!(
                    "binary header announces {n} triangles ({} bytes) but the file has {} bytes",
                    expected.map_or_else(|| "overflowing".into(), |e| e.to_string()),
                    bytes.len()
                ),
            ));
        }
    } else if !looks_ascii(bytes) {
        return Err(Error::parse(
            "stl",
            format!("{} bytes: neither a binary header nor `solid`", bytes.len()),
        ));
    }
    let text = std::str::from_utf8(bytes)
        .map_err(|e| Error::parse("stl", format!("ascii stl is not utf-8: {e}")))?;
    parse_ascii(text, limits)
}

/// A closed mesh in meters from an STL file, re-centred on its volume centroid. Returns the mesh
/// and where that centroid was in the file's frame (m), i.e. the translation from the object
/// frame back to the file's frame.
pub fn read_mesh(bytes: &[u8], unit: LengthUnit, limits: &StlLimits) -> Result<(Mesh, Vector)> {
    let StlTriangles {
        mut vertices,
        faces,
    } = parse(bytes, limits)?;
    let scale = unit.to_meters();
    for v in &mut vertices {
        v.coords *= scale;
    }
    // `volume_and_centroid` is `None` unless the volume is positive and finite.
    let (_, centroid) = volume_and_centroid(&vertices, &faces).ok_or_else(|| {
        Error::invalid(
            "stl mesh",
            "encloses no volume (open, or faces oriented inwards)",
        )
    })?;
    for v in &mut vertices {
        v.coords -= centroid.coords;
    }
    Ok((Mesh::new(vertices, faces)?, centroid.coords))
}

fn looks_ascii(bytes: &[u8]) -> bool {
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    bytes[start..].starts_with(b"solid")
}

fn check_count(n: usize, limits: &StlLimits) -> Result<()> {
    if n > limits.max_triangles {
        return Err(Error::TooMany {
            what: "stl triangles",
            count: n,
            limit: limits.max_triangles,
        });
    }
    Ok(())
}

/// Shares exactly equal vertices (by their f32 bit patterns) between triangles.
#[derive(Default)]
struct Builder {
    out: StlTriangles,
    index: HashMap<[u32; 3], u32>,
}

impl Builder {
    fn with_capacity(triangles: usize) -> Self {
        Self {
            out: StlTriangles {
                vertices: Vec::with_capacity(triangles / 2 + 3),
                faces: Vec::with_capacity(triangles),
            },
            index: HashMap::with_capacity(triangles / 2 + 3),
        }
    }

    fn push(&mut self, triangle: [[f32; 3]; 3], which: usize) -> Result<()> {
        let mut face = [0u32; 3];
        for (slot, v) in face.iter_mut().zip(triangle) {
            if !v.iter().all(|c| c.is_finite()) {
                return Err(Error::parse(
                    "stl",
                    format!("triangle {which} has a non-finite vertex {v:?}"),
                ));
            }
            // +0.0 and −0.0 are one point.
            let key = v.map(|c| (c + 0.0).to_bits());
            let next = self.out.vertices.len() as u32;
            *slot = *self.index.entry(key).or_insert_with(|| {
                self.out
                    .vertices
                    .push(Point::new(v[0] as Real, v[1] as Real, v[2] as Real));
                next
            });
        }
        self.out.faces.push(face);
        Ok(())
    }
}

fn parse_binary(records: &[u8], n: usize, limits: &StlLimits) -> Result<StlTriangles> {
    check_count(n, limits)?;
    let mut builder = Builder::with_capacity(n);
    for (i, record) in records.chunks_exact(RECORD).enumerate() {
        let f = |k: usize| {
            let o = 12 + 4 * k;
            f32::from_le_bytes([record[o], record[o + 1], record[o + 2], record[o + 3]])
        };
        let triangle = [0, 1, 2].map(|v| [f(3 * v), f(3 * v + 1), f(3 * v + 2)]);
        builder.push(triangle, i)?;
    }
    Ok(builder.out)
}

fn parse_ascii(text: &str, limits: &StlLimits) -> Result<StlTriangles> {
    let mut tokens = text.split_ascii_whitespace();
    let expect =
        |word: &str, tokens: &mut std::str::SplitAsciiWhitespace, at: usize| match tokens.next() {
            Some(t) if t == word => Ok(()),
            other => Err(Error::parse(
                "stl",
                format!("facet {at}: expected `{word}`, found {other:?}"),
            )),
        };
    let number = |tokens: &mut std::str::SplitAsciiWhitespace, at: usize| -> Result<f32> {
        let t = tokens.next().unwrap_or("");
        t.parse::<f32>()
            .map_err(|_| Error::parse("stl", format!("facet {at}: `{t}` is not a number")))
    };
    expect("solid", &mut tokens, 0)?;
    // The solid's name runs up to the first `facet` (or `endsolid` for an empty solid).
    let mut builder = Builder::default();
    let mut facet = 0usize;
    let mut first = loop {
        match tokens.next() {
            Some(t @ ("facet" | "endsolid")) => break t,
            Some(_) => {}
            None => return Err(Error::parse("stl", "ascii stl ends before `endsolid`")),
        }
    };
    while first == "facet" {
        check_count(facet + 1, limits)?;
        expect("normal", &mut tokens, facet)?;
        for _ in 0..3 {
            number(&mut tokens, facet)?;
        }
        expect("outer", &mut tokens, facet)?;
        expect("loop", &mut tokens, facet)?;
        let mut triangle = [[0f32; 3]; 3];
        for v in &mut triangle {
            expect("vertex", &mut tokens, facet)?;
            for c in v.iter_mut() {
                *c = number(&mut tokens, facet)?;
            }
        }
        expect("endloop", &mut tokens, facet)?;
        expect("endfacet", &mut tokens, facet)?;
        builder.push(triangle, facet)?;
        facet += 1;
        first = tokens.next().ok_or_else(|| {
            Error::parse(
                "stl",
                format!("ascii stl ends after facet {facet} without `endsolid`"),
            )
        })?;
    }
    if first != "endsolid" {
        return Err(Error::parse(
            "stl",
            format!("after facet {facet}: expected `facet` or `endsolid`, found `{first}`"),
        ));
    }
    Ok(builder.out)
}

/// Binary STL bytes of `faces` over `vertices` (header text, zero normals and attributes), for
/// tests and for writing generated meshes.
pub fn to_binary(vertices: &[Point], faces: &[[u32; 3]]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + 4 + RECORD * faces.len());
    let mut header = [b' '; HEADER];
    header[..12].copy_from_slice(b"graspd mesh ");
    out.extend_from_slice(&header);
    out.extend_from_slice(&(faces.len() as u32).to_le_bytes());
    for f in faces {
        out.extend_from_slice(&[0u8; 12]);
        for &i in f {
            for c in vertices[i as usize].coords.iter() {
                out.extend_from_slice(&(*c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

/// ASCII STL text of `faces` over `vertices` (zero normals).
pub fn to_ascii(vertices: &[Point], faces: &[[u32; 3]]) -> String {
    let mut out = String::from("solid graspd\n");
    for f in faces {
        out.push_str("  facet normal 0 0 0\n    outer loop\n");
        for &i in f {
            let v = vertices[i as usize];
            out.push_str(&format!(
                "      vertex {} {} {}\n",
                v.x as f32, v.y as f32, v.z as f32
            ));
        }
        out.push_str("    endloop\n  endfacet\n");
    }
    out.push_str("endsolid graspd\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::shape::{ObjectShape, box_mesh};
    use proptest::prelude::*;

    /// A box mesh offset from the origin, as an STL exporter would write it (x, y, z in mm).
    fn offset_box() -> (Vec<Point>, Vec<[u32; 3]>) {
        let ObjectShape::Mesh(m) = box_mesh(Vector::new(10.0e-3, 20.0e-3, 30.0e-3)) else {
            unreachable!("box_mesh builds a mesh")
        };
        let vertices = m
            .vertices()
            .iter()
            .map(|v| Point::from(v.coords * 1e3 + Vector::new(100.0, -50.0, 30.0)))
            .collect();
        (vertices, m.indices().to_vec())
    }

    #[test]
    fn binary_and_ascii_read_the_same_recentred_mesh() {
        let (v, f) = offset_box();
        let limits = StlLimits::default();
        for bytes in [to_binary(&v, &f), to_ascii(&v, &f).into_bytes()] {
            let (mesh, offset) = read_mesh(&bytes, LengthUnit::Millimeters, &limits).unwrap();
            assert_eq!(mesh.num_triangles(), 12);
            assert_eq!(mesh.vertices().len(), 8, "shared vertices");
            assert!(
                (offset - Vector::new(0.1, -0.05, 0.03)).norm() < 1e-9,
                "{offset:?}"
            );
            let aabb = mesh.local_aabb();
            assert!((aabb.maxs - Point::new(0.01, 0.02, 0.03)).norm() < 1e-9);
            assert!((aabb.mins + aabb.maxs.coords).coords.norm() < 1e-9);
            let (volume, c) = mesh.volume_and_centroid().unwrap();
            assert!((volume - 8.0 * 0.01 * 0.02 * 0.03).abs() < 1e-12);
            assert!(c.coords.norm() < 1e-12);
        }
    }

    #[test]
    fn malformed_files_are_errors() {
        let (v, f) = offset_box();
        let limits = StlLimits::default();
        let bin = to_binary(&v, &f);
        // Truncated, padded, count overflowing, too many, inverted, non-finite.
        assert!(parse(&bin[..bin.len() - 1], &limits).is_err());
        let mut padded = bin.clone();
        padded.push(0);
        assert!(parse(&padded, &limits).is_err());
        let mut huge = bin.clone();
        huge[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(parse(&huge, &limits).is_err());
        let small = StlLimits {
            max_triangles: 11,
            ..limits
        };
        let e = parse(&bin, &small).unwrap_err();
        assert!(e.to_string().contains("12"), "{e}");
        let e = parse(to_ascii(&v, &f).as_bytes(), &small).unwrap_err();
        assert!(e.to_string().contains("12"), "{e}");
        let inverted: Vec<[u32; 3]> = f.iter().map(|&[a, b, c]| [a, c, b]).collect();
        assert!(read_mesh(&to_binary(&v, &inverted), LengthUnit::Millimeters, &limits).is_err());
        let mut nan = bin.clone();
        nan[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(parse(&nan, &limits).is_err());
        let ascii = to_ascii(&v, &f);
        assert!(parse(ascii.replace("endsolid graspd\n", "").as_bytes(), &limits).is_err());
        assert!(parse(ascii.replacen("vertex", "vortex", 1).as_bytes(), &limits).is_err());
        assert!(parse(ascii.replacen("0 0 0", "0 x 0", 1).as_bytes(), &limits).is_err());
        assert!(parse(b"", &limits).is_err());
        let over = StlLimits {
            max_bytes: 100,
            ..limits
        };
        assert!(parse(&bin, &over).is_err());
        // A binary file whose header starts with "solid" is still binary.
        let mut solid = bin.clone();
        solid[..5].copy_from_slice(b"solid");
        assert_eq!(parse(&solid, &limits).unwrap().faces.len(), 12);
    }

    proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            let _ = read_mesh(&bytes, LengthUnit::Meters, &StlLimits::default());
        }

        #[test]
        fn truncated_files_never_panic(cut in 0usize..1000, ascii in any::<bool>()) {
            let (v, f) = offset_box();
            let bytes = if ascii { to_ascii(&v, &f).into_bytes() } else { to_binary(&v, &f) };
            let cut = cut.min(bytes.len());
            let result = read_mesh(&bytes[..cut], LengthUnit::Millimeters, &StlLimits::default());
            // ASCII text after the `endsolid` keyword is the solid's name, not needed.
            let complete = if ascii {
                cut >= String::from_utf8_lossy(&bytes).rfind("endsolid").unwrap() + 8
            } else {
                cut == bytes.len()
            };
            prop_assert_eq!(result.is_ok(), complete, "cut at {}", cut);
        }

        #[test]
        fn corrupted_headers_never_panic(count in any::<u32>(), prefix in "[ a-z]{0,8}") {
            let (v, f) = offset_box();
            let mut bytes = to_binary(&v, &f);
            bytes[80..84].copy_from_slice(&count.to_le_bytes());
            bytes[..prefix.len()].copy_from_slice(prefix.as_bytes());
            let _ = parse(&bytes, &StlLimits::default());
        }
    }
}
