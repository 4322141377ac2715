//! What a single view says about free space: a point that lies behind an observed surface (seen
//! from the viewpoint) is hidden, and may be inside the object that the surface belongs to.
//!
//! A single-view cloud shows only the camera-facing half of each object. The scene constraints of
//! eq. 2.12 measure clearance to observed points, so a palm pushed into the unobserved back half
//! of an object would pass them. The visibility map closes that gap: the grasp's palm must lie in
//! space the camera saw as free (in front of every observed surface along its ray). The fingers
//! are exempt: the far finger of a grasp across an object always sits behind it.

use crate::math::{Point, Real, Vector};

/// A coarse range image of observed points around the viewpoint (gnomonic projection about the
/// cloud's mean viewing direction), keeping the nearest range per cell.
#[derive(Debug, Clone)]
pub struct VisibilityMap {
    viewpoint: Point,
    axes: [Vector; 3],
    origin: [Real; 2],
    cell: Real,
    size: [usize; 2],
    nearest: Vec<Real>,
}

/// Angular cell size (rad): 5 mrad is 3.5 mm at 0.7 m, about one 3 mm voxel, so that a surface
/// sampled at the voxel spacing leaves few empty cells.
pub const DEFAULT_CELL: Real = 0.005;

/// Most cells per side: bounds the memory of a pathological (very wide) cloud.
const MAX_CELLS_PER_SIDE: usize = 2048;

impl VisibilityMap {
    /// Builds the map from observed points; `None` when no point lies in front of the viewpoint.
    pub fn new(points: &[Point], viewpoint: &Point, cell: Real) -> Option<Self> {
        let mean = points
            .iter()
            .fold(Vector::zeros(), |acc, p| acc + (p - viewpoint).normalize());
        let forward = mean.try_normalize(1e-9)?;
        let helper = if forward.x.abs() < 0.9 {
            Vector::x()
        } else {
            Vector::y()
        };
        let right = forward.cross(&helper).normalize();
        let down = forward.cross(&right);
        let axes = [right, down, forward];
        let project = |p: &Point| -> Option<([Real; 2], Real)> {
            let v = p - viewpoint;
            let t = v.dot(&axes[2]);
            // Beyond ~70° off the axis the gnomonic projection stretches too much to be useful.
            (t > 0.35 * v.norm()).then(|| ([v.dot(&axes[0]) / t, v.dot(&axes[1]) / t], v.norm()))
        };
        let projected: Vec<([Real; 2], Real)> = points.iter().filter_map(project).collect();
        if projected.is_empty() {
            return None;
        }
        let mut lo = [Real::INFINITY; 2];
        let mut hi = [Real::NEG_INFINITY; 2];
        for (uv, _) in &projected {
            for k in 0..2 {
                lo[k] = lo[k].min(uv[k]);
                hi[k] = hi[k].max(uv[k]);
            }
        }
        let cell = cell.max(((hi[0] - lo[0]).max(hi[1] - lo[1])) / MAX_CELLS_PER_SIDE as Real);
        let size = [0, 1].map(|k| ((hi[k] - lo[k]) / cell).floor() as usize + 1);
        let mut nearest = vec![Real::INFINITY; size[0] * size[1]];
        for (uv, range) in &projected {
            let i = cell_index(uv, &lo, cell, &size).expect("projected points lie in the grid");
            nearest[i] = nearest[i].min(*range);
        }
        Some(Self {
            viewpoint: *viewpoint,
            axes,
            origin: lo,
            cell,
            size,
            nearest,
        })
    }

    /// Whether `q` lies more than `tolerance` and at most `tolerance + depth` behind an observed
    /// surface along its ray from the viewpoint (the cell it projects into, and a direct
    /// neighbor, hold such a point): within `depth` of a surface, space the camera did not see is
    /// likely the inside of the object it saw; much deeper it is as likely the free space behind
    /// a thin object or an occluder. `depth = ∞` treats every unobserved point as occupied.
    pub fn is_hidden(&self, q: &Point, tolerance: Real, depth: Real) -> bool {
        self.occluder(q, tolerance, depth).is_some()
    }

    /// The observed surface that hides `q` (as [`VisibilityMap::is_hidden`] decides): the point
    /// on `q`'s ray at the nearest range of its cell, within a cell's width of the surface point
    /// that casts the shadow. `None` when `q` is not hidden.
    pub fn occluder(&self, q: &Point, tolerance: Real, depth: Real) -> Option<Point> {
        let v = q - self.viewpoint;
        let t = v.dot(&self.axes[2]);
        if t <= 0.0 {
            return None;
        }
        let uv = [v.dot(&self.axes[0]) / t, v.dot(&self.axes[1]) / t];
        let range = v.norm();
        let cu = ((uv[0] - self.origin[0]) / self.cell).floor() as i64;
        let cv = ((uv[1] - self.origin[1]) / self.cell).floor() as i64;
        let nearest = |du: i64, dv: i64| {
            let (u, w) = (cu + du, cv + dv);
            if u < 0 || w < 0 || u as usize >= self.size[0] || w as usize >= self.size[1] {
                return None;
            }
            Some(self.nearest[w as usize * self.size[0] + u as usize])
        };
        let nearer = |du: i64, dv: i64| {
            nearest(du, dv).is_some_and(|n| {
                let gap = range - n;
                gap > tolerance && gap <= tolerance + depth
            })
        };
        // A surface hides q only if it covers q's ray: require the cell and at least one of its
        // 4-neighbors to be nearer (one stray point does not carve a shadow).
        let hidden = nearer(0, 0)
            && [(1, 0), (-1, 0), (0, 1), (0, -1)]
                .iter()
                .any(|&(a, b)| nearer(a, b));
        hidden
            .then(|| nearest(0, 0))
            .flatten()
            .map(|n| self.viewpoint + v * (n / range))
    }
}

fn cell_index(uv: &[Real; 2], lo: &[Real; 2], cell: Real, size: &[usize; 2]) -> Option<usize> {
    let u = ((uv[0] - lo[0]) / cell).floor();
    let w = ((uv[1] - lo[1]) / cell).floor();
    if u < 0.0 || w < 0.0 || u as usize >= size[0] || w as usize >= size[1] {
        return None;
    }
    Some(w as usize * size[0] + u as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square wall 1 m in front of the camera, sampled every 2 mm.
    fn wall() -> Vec<Point> {
        let mut out = Vec::new();
        for i in -50..=50 {
            for j in -50..=50 {
                out.push(Point::new(i as Real * 0.002, j as Real * 0.002, 1.0));
            }
        }
        out
    }

    #[test]
    fn points_behind_a_surface_are_hidden_and_in_front_are_not() {
        let map = VisibilityMap::new(&wall(), &Point::origin(), DEFAULT_CELL).unwrap();
        assert!(map.is_hidden(&Point::new(0.0, 0.0, 1.05), 0.005, Real::INFINITY));
        assert!(!map.is_hidden(&Point::new(0.0, 0.0, 0.95), 0.005, Real::INFINITY));
        // Within the tolerance of the surface: not hidden.
        assert!(!map.is_hidden(&Point::new(0.0, 0.0, 1.003), 0.005, Real::INFINITY));
        // Behind the camera, or outside the observed field: not hidden (nothing is known).
        assert!(!map.is_hidden(&Point::new(0.0, 0.0, -1.0), 0.005, Real::INFINITY));
        assert!(!map.is_hidden(&Point::new(0.5, 0.0, 1.5), 0.005, Real::INFINITY));
    }

    #[test]
    fn the_occluder_of_a_hidden_point_is_on_the_surface_that_hides_it() {
        let map = VisibilityMap::new(&wall(), &Point::origin(), DEFAULT_CELL).unwrap();
        let q = Point::new(0.02, -0.01, 1.2);
        let surface = map.occluder(&q, 0.005, Real::INFINITY).unwrap();
        // On q's ray, at the wall (z = 1), within a cell of where the ray meets it.
        assert!((surface.z - 1.0).abs() < 0.005, "{surface:?}");
        assert!(surface.coords.normalize().dot(&q.coords.normalize()) > 1.0 - 1e-12);
        assert_eq!(
            map.occluder(&Point::new(0.0, 0.0, 0.9), 0.005, Real::INFINITY),
            None
        );
    }

    #[test]
    fn a_single_stray_point_casts_no_shadow() {
        let map = VisibilityMap::new(&[Point::new(0.0, 0.0, 0.5)], &Point::origin(), DEFAULT_CELL)
            .unwrap();
        assert!(!map.is_hidden(&Point::new(0.0, 0.0, 0.8), 0.005, Real::INFINITY));
    }
}
