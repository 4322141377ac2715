//! The sensor noise of the simulated depth camera (DESIGN.md §8): Gaussian depth noise,
//! random dropout, noise at depth discontinuities, and for strong light saturated patches.
//!
//! Choices (modelling parameters, not measurements):
//! - Depth noise grows with the square of the depth, σ(z) = σ_level·(z / 0.7 m)², the law measured
//!   for structured-light sensors (Khoshelham & Elberink, "Accuracy and resolution of Kinect depth
//!   data", Sensors 12(2), 2012: random error ∝ z²). The reference 0.7 m is the middle of the
//!   generator's camera distances (0.5–0.9 m), so the σ of DESIGN.md §8 holds at the typical range.
//!   The noise moves a point along its pixel's ray (only z changes before back-projection).
//! - No return where the ray meets the surface at a grazing angle (|cos| below a threshold), as
//!   active sensors lose the reflected pattern there.
//! - Edge pixels (a 4-neighbour with no return or more than 1 cm away in depth) drop out with a
//!   probability, or become mixed ("flying") pixels whose depth is a uniform blend of their own
//!   and the farthest-jumping neighbour's depth.
//! - High light: a few discs on surfaces facing the camera return nothing (saturated sensor).
//!   Low light: twice the σ and six times the random dropout of normal light.

use grasp_core::math::Real;
use grasp_core::rng::SplitMix64;
use grasp_core::scene::shape::TABLE_LABEL;

use crate::scene::render::DepthFrame;

/// The depth at which a level's σ applies exactly (m); see the module doc.
pub const REFERENCE_DEPTH: Real = 0.7;

/// Depth difference (m) between 4-neighbours that marks a discontinuity.
pub const EDGE_JUMP: Real = 0.01;

grasp_core::named_enum! {
    /// The paper's lighting levels mapped to sensor noise (DESIGN.md §8), plus exact renders.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum NoiseLevel: "noise level" {
        /// Exact depth, no dropout.
        None = "none",
        /// σ = 1.5 mm.
        #[default]
        Normal = "normal",
        /// σ = 3 mm, more dropout.
        LowLight = "low_light",
        /// σ = 2.5 mm, saturated patches.
        HighLight = "high_light",
    }
}

/// The numbers behind a [`NoiseLevel`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseParams {
    /// σ of the Gaussian depth noise at [`REFERENCE_DEPTH`] (m).
    pub sigma: Real,
    /// Probability that any pixel with a return loses it.
    pub dropout: Real,
    /// Probability that a pixel at a depth discontinuity loses its return.
    pub edge_dropout: Real,
    /// Probability that a surviving discontinuity pixel becomes a mixed pixel.
    pub edge_mixing: Real,
    /// No return where |cos(incidence)| is below this.
    pub grazing_cos: Real,
    /// Number of saturated discs, and the range of their radius (pixels).
    pub saturated_patches: usize,
    pub patch_radius: (Real, Real),
}

impl NoiseLevel {
    pub fn params(self) -> NoiseParams {
        let normal = NoiseParams {
            sigma: 0.0015,
            dropout: 0.005,
            edge_dropout: 0.3,
            edge_mixing: 0.3,
            // cos 84°: only nearly tangent rays lose their return.
            grazing_cos: 0.1,
            saturated_patches: 0,
            patch_radius: (0.0, 0.0),
        };
        match self {
            NoiseLevel::None => NoiseParams {
                sigma: 0.0,
                dropout: 0.0,
                edge_dropout: 0.0,
                edge_mixing: 0.0,
                grazing_cos: 0.0,
                ..normal
            },
            NoiseLevel::Normal => normal,
            NoiseLevel::LowLight => NoiseParams {
                sigma: 0.003,
                dropout: 0.03,
                edge_dropout: 0.5,
                // cos 80°: a weak signal is lost earlier at oblique incidence.
                grazing_cos: 0.17,
                ..normal
            },
            NoiseLevel::HighLight => NoiseParams {
                sigma: 0.0025,
                dropout: 0.01,
                saturated_patches: 4,
                patch_radius: (5.0, 15.0),
                ..normal
            },
        }
    }
}

/// σ (m) of the depth noise at depth `z` for a level's reference σ.
pub fn sigma_at(sigma: Real, z: Real) -> Real {
    sigma * (z / REFERENCE_DEPTH).powi(2)
}

/// Applies the noise in place. `cos_incidence` is per pixel, from the exact render.
pub(crate) fn apply(
    frame: &mut DepthFrame,
    cos_incidence: &[Real],
    params: &NoiseParams,
    rng: &mut SplitMix64,
) {
    let (w, h) = (frame.width as usize, frame.height as usize);
    let exact = frame.depth.clone();
    for v in 0..h {
        for u in 0..w {
            let i = v * w + u;
            let z = exact[i];
            if z <= 0.0 {
                continue;
            }
            if cos_incidence[i] < params.grazing_cos || rng.uniform() < params.dropout {
                frame.depth[i] = 0.0;
                continue;
            }
            let mut z_new = z;
            if let Some(neighbour) = largest_jump(&exact, w, h, u, v) {
                if rng.uniform() < params.edge_dropout {
                    frame.depth[i] = 0.0;
                    continue;
                }
                // Only a neighbour with a return can be mixed in: a background neighbour would
                // throw the pixel to infinity.
                if neighbour > 0.0 && rng.uniform() < params.edge_mixing {
                    z_new = z + rng.uniform() * (neighbour - z);
                }
            }
            let noisy = z_new + sigma_at(params.sigma, z_new) * rng.normal();
            frame.depth[i] = if noisy > 0.0 { noisy } else { 0.0 };
        }
    }
    saturate(frame, &exact, cos_incidence, params, rng);
}

/// The depth of the 4-neighbour with the largest jump above [`EDGE_JUMP`] (0.0 for a neighbour
/// with no return), `None` when the pixel is not at a discontinuity.
fn largest_jump(depth: &[Real], w: usize, h: usize, u: usize, v: usize) -> Option<Real> {
    let z = depth[v * w + u];
    let mut best: Option<(Real, Real)> = None;
    let neighbours = [
        (u > 0).then(|| v * w + u - 1),
        (u + 1 < w).then(|| v * w + u + 1),
        (v > 0).then(|| (v - 1) * w + u),
        (v + 1 < h).then(|| (v + 1) * w + u),
    ];
    for j in neighbours.into_iter().flatten() {
        let zj = depth[j];
        let jump = if zj <= 0.0 {
            Real::INFINITY
        } else {
            (zj - z).abs()
        };
        if jump > EDGE_JUMP && best.is_none_or(|b| jump > b.0) {
            best = Some((jump, zj));
        }
    }
    best.map(|b| b.1)
}

/// Blanks discs on object surfaces that face the camera (|cos| > 0.9), where a strong light
/// saturates the sensor.
fn saturate(
    frame: &mut DepthFrame,
    exact: &[Real],
    cos_incidence: &[Real],
    params: &NoiseParams,
    rng: &mut SplitMix64,
) {
    if params.saturated_patches == 0 {
        return;
    }
    let w = frame.width as usize;
    let candidates: Vec<usize> = (0..exact.len())
        .filter(|&i| {
            exact[i] > 0.0
                && cos_incidence[i] > 0.9
                && frame.labels[i].is_some_and(|l| l != TABLE_LABEL)
        })
        .collect();
    if candidates.is_empty() {
        return;
    }
    for _ in 0..params.saturated_patches {
        let center = candidates[rng.below(candidates.len())];
        let radius = rng.range(params.patch_radius.0, params.patch_radius.1);
        let label = frame.labels[center];
        let (cu, cv) = ((center % w) as Real, (center / w) as Real);
        let r = radius.ceil() as usize;
        let (u0, v0) = (
            (center % w).saturating_sub(r),
            (center / w).saturating_sub(r),
        );
        let u1 = (center % w + r).min(w - 1);
        let v1 = (center / w + r).min(frame.height as usize - 1);
        for v in v0..=v1 {
            for u in u0..=u1 {
                let i = v * w + u;
                let inside = (u as Real - cu).powi(2) + (v as Real - cv).powi(2) <= radius * radius;
                if inside && frame.labels[i] == label {
                    frame.depth[i] = 0.0;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::math::{Pose, Vector};
    use grasp_core::scene::shape::ObjectShape;
    use grasp_core::testing::{facing_table, object};

    use crate::scene::render::render;

    /// (σ of noisy − exact over pixels that kept a return and are not at an edge, dropout rate)
    fn statistics(level: NoiseLevel, table_depth: Real) -> (Real, Real) {
        let scene = facing_table(table_depth, 200, 150);
        let exact = render(&scene, NoiseLevel::None, 0).unwrap();
        let noisy = render(&scene, level, 42).unwrap();
        let (mut sum, mut sum2, mut n, mut dropped) = (0.0, 0.0, 0usize, 0usize);
        for (z0, z) in exact.depth.iter().zip(&noisy.depth) {
            assert!(*z0 > 0.0);
            if *z == 0.0 {
                dropped += 1;
                continue;
            }
            sum += z - z0;
            sum2 += (z - z0).powi(2);
            n += 1;
        }
        let mean = sum / n as Real;
        assert!(mean.abs() < 1e-4, "noise mean {mean}");
        let sigma = (sum2 / n as Real - mean * mean).sqrt();
        (sigma, dropped as Real / exact.depth.len() as Real)
    }

    #[test]
    fn gaussian_sigma_and_dropout_match_the_levels() {
        for level in [
            NoiseLevel::Normal,
            NoiseLevel::LowLight,
            NoiseLevel::HighLight,
        ] {
            let p = level.params();
            let (sigma, dropout) = statistics(level, REFERENCE_DEPTH);
            assert!((sigma / p.sigma - 1.0).abs() < 0.03, "{level:?}: σ {sigma}");
            // 30 000 pixels: the binomial spread of the dropout rate is below 0.1 %.
            assert!(
                (dropout - p.dropout).abs() < 0.3 * p.dropout,
                "{level:?}: {dropout}"
            );
        }
    }

    #[test]
    fn sigma_grows_with_the_square_of_depth() {
        let (near, _) = statistics(NoiseLevel::Normal, REFERENCE_DEPTH / 2.0);
        assert!((near / 0.0015 - 0.25).abs() < 0.01, "σ at 0.35 m: {near}");
    }

    #[test]
    fn exact_level_changes_nothing_and_noise_is_seeded() {
        let mut scene = facing_table(0.8, 120, 90);
        scene.objects.push(object(
            1,
            ObjectShape::sphere(0.04).unwrap(),
            Pose::translation(0.0, 0.0, 0.6),
        ));
        let exact = render(&scene, NoiseLevel::None, 0).unwrap();
        assert_eq!(exact, render(&scene, NoiseLevel::None, 99).unwrap());
        let a = render(&scene, NoiseLevel::Normal, 5).unwrap();
        assert_eq!(a, render(&scene, NoiseLevel::Normal, 5).unwrap());
        assert_ne!(
            a.depth,
            render(&scene, NoiseLevel::Normal, 6).unwrap().depth
        );
        assert_eq!(a.labels, exact.labels);
    }

    #[test]
    fn edges_drop_out_or_mix_and_high_light_saturates_objects() {
        let mut scene = facing_table(1.0, 160, 120);
        scene.objects.push(object(
            1,
            ObjectShape::cuboid(Vector::new(0.06, 0.04, 0.05)).unwrap(),
            Pose::translation(0.0, 0.0, 0.6),
        ));
        let exact = render(&scene, NoiseLevel::None, 0).unwrap();
        let noisy = render(&scene, NoiseLevel::HighLight, 3).unwrap();
        let w = exact.width as usize;
        let (mut edge, mut edge_dropped, mut mixed) = (0, 0, 0);
        for i in 0..exact.depth.len() {
            let (u, v) = (i % w, i / w);
            if largest_jump(&exact.depth, w, exact.height as usize, u, v).is_none() {
                continue;
            }
            edge += 1;
            let (z0, z) = (exact.depth[i], noisy.depth[i]);
            if z == 0.0 {
                edge_dropped += 1;
            } else if (z - z0).abs() > 0.02 {
                mixed += 1; // 8σ away from its surface: a blend with the other side
            }
        }
        let expected_drop = 0.3 * edge as Real;
        assert!(edge > 300, "edge pixels {edge}");
        assert!((edge_dropped as Real - expected_drop).abs() < 0.35 * expected_drop);
        assert!(mixed > edge / 20, "mixed {mixed} of {edge}");
        // Saturated discs: object pixels facing the camera lose whole patches, the table none
        // beyond the random rate.
        let object_lost = (0..exact.depth.len())
            .filter(|&i| exact.labels[i] == Some(1) && noisy.depth[i] == 0.0)
            .count();
        let object_pixels = exact.labels.iter().filter(|l| **l == Some(1)).count();
        assert!(
            object_lost as Real > 0.05 * object_pixels as Real,
            "{object_lost}"
        );
    }
}
