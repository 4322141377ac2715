//! Network outputs → candidate grasps (models/NETWORK_CONTRACT.md, "Decoding"): rotation from
//! the quaternion, TCP origin from the predicted grasp base point (SPEC: base_point = origin −
//! 0.035·z with the default gripper, i.e. the palm face), width as predicted. The candidates then
//! go through the same eq. 2.12 scene filter and NMS as the geometric planner's.

use crate::grasp::Grasp;
use crate::gripper::GripperGeometry;
use crate::math::{Point, Pose, Real, Rotation, Vector, na};
use crate::network::input::NetworkInput;
use crate::network::model::NetworkOutput;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecodeConfig {
    /// Points scoring below this are no candidates: 0.5 is the decision threshold of a
    /// BCE-trained probability (eq. 2.3).
    pub min_score: Real,
    /// At most this many candidates, best scores first: the scene filter costs ~0.1 ms per
    /// candidate and the top-M already hold many more than `max_grasps` after NMS (Contact-
    /// GraspNet keeps a few hundred per scene too).
    pub max_candidates: usize,
}

impl Default for DecodeConfig {
    fn default() -> Self {
        Self {
            min_score: 0.5,
            max_candidates: 256,
        }
    }
}

/// One candidate per distinct input point scoring at least `min_score` (repeats of a padded
/// cloud are skipped), the `max_candidates` best by score (ties in point order).
pub fn decode(
    input: &NetworkInput,
    output: &NetworkOutput,
    gripper: &GripperGeometry,
    config: &DecodeConfig,
) -> Vec<Grasp> {
    let distinct = distinct_points(input);
    let mut order: Vec<usize> = (0..distinct)
        .filter(|&i| (output.score[i] as Real) >= config.min_score)
        .collect();
    order.sort_by(|&a, &b| output.score[b].total_cmp(&output.score[a]));
    let mut out = Vec::with_capacity(config.max_candidates.min(order.len()));
    for i in order {
        if out.len() == config.max_candidates {
            break;
        }
        if let Some(g) = grasp_at(input, output, gripper, i) {
            out.push(g);
        }
    }
    out
}

/// Points before the first repeat of the cyclic padding.
fn distinct_points(input: &NetworkInput) -> usize {
    let first = input.source.first();
    input
        .source
        .iter()
        .skip(1)
        .position(|s| Some(s) == first)
        .map_or(input.source.len(), |p| p + 1)
}

fn grasp_at(
    input: &NetworkInput,
    output: &NetworkOutput,
    gripper: &GripperGeometry,
    i: usize,
) -> Option<Grasp> {
    let q = &output.quat[4 * i..4 * i + 4];
    let offset = &output.base_offset[3 * i..3 * i + 3];
    let values = q
        .iter()
        .chain(offset)
        .chain([&output.width[i], &output.score[i]]);
    if !values.clone().all(|v| v.is_finite()) {
        return None;
    }
    let quat = na::Quaternion::new(q[0] as Real, q[1] as Real, q[2] as Real, q[3] as Real);
    if quat.norm() < 1e-6 {
        return None;
    }
    let rotation = Rotation::from_quaternion(quat);
    let base: Point =
        input.points[i] + Vector::new(offset[0] as Real, offset[1] as Real, offset[2] as Real);
    // base = origin + palm_face_z·z  ⇒  origin = base − palm_face_z·z.
    let origin = base - rotation * Vector::z() * gripper.palm_face_z();
    let width = (output.width[i] as Real).clamp(1e-3, gripper.max_width);
    Some(Grasp {
        pose: Pose::from_parts(origin.coords.into(), rotation),
        width,
        score: (output.score[i] as Real).clamp(0.0, 1.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::indexing::{self, IndexingConfig};

    fn input(n: usize, distinct: usize) -> NetworkInput {
        let points: Vec<Point> = (0..n)
            .map(|i| Point::new((i % distinct) as Real * 0.01, 0.0, 0.5))
            .collect();
        NetworkInput {
            indices: indexing::compute(&points, &IndexingConfig::default()).unwrap(),
            normals: vec![Vector::z(); n],
            source: (0..n).map(|i| i % distinct).collect(),
            centroid: Point::origin(),
            xyz: vec![0.0; 3 * n],
            normals_f32: vec![0.0; 3 * n],
            points,
        }
    }

    fn output(n: usize, score: impl Fn(usize) -> f32) -> NetworkOutput {
        // A 90° turn about x, as (w, x, y, z).
        let h = std::f32::consts::FRAC_1_SQRT_2;
        NetworkOutput {
            score: (0..n).map(score).collect(),
            base_offset: (0..n).flat_map(|_| [0.0, 0.0, -0.02]).collect(),
            quat: (0..n).flat_map(|_| [h, h, 0.0, 0.0]).collect(),
            width: vec![0.05; n],
        }
    }

    #[test]
    fn decoding_follows_the_contract_frames() {
        let inp = input(32, 32);
        let out = output(32, |i| if i == 3 { 0.9 } else { 0.1 });
        let g = GripperGeometry::default();
        let grasps = decode(&inp, &out, &g, &DecodeConfig::default());
        assert_eq!(grasps.len(), 1);
        let grasp = grasps[0];
        // The base point is the point plus the offset, and the SPEC base point of the grasp.
        let base = inp.points[3] + Vector::new(0.0, 0.0, -0.02);
        assert!((grasp.base_point(&g) - base).norm() < 1e-6);
        // Rx(90°) takes z to −y: the origin is 0.035 m from the base along −y.
        let z = grasp.pose.rotation * Vector::z();
        assert!((z - Vector::new(0.0, -1.0, 0.0)).norm() < 1e-6);
        assert!(((grasp.pose.translation.vector - base.coords).norm() - 0.035).abs() < 1e-6);
        assert!((grasp.width - 0.05).abs() < 1e-6 && (grasp.score - 0.9).abs() < 1e-6);
    }

    #[test]
    fn top_m_by_score_skips_padding_and_non_finite_outputs() {
        let inp = input(64, 40);
        let mut out = output(64, |i| 0.5 + i as f32 / 200.0);
        out.quat[4 * 39] = f32::NAN;
        let config = DecodeConfig {
            min_score: 0.6,
            max_candidates: 5,
        };
        let grasps = decode(&inp, &out, &GripperGeometry::default(), &config);
        // Points 40..64 repeat 0..24; 39 is NaN; the best distinct ones are 38, 37, ...
        let scores: Vec<f32> = grasps.iter().map(|g| g.score as f32).collect();
        let want: Vec<f32> = [38, 37, 36, 35, 34]
            .iter()
            .map(|i| 0.5 + *i as f32 / 200.0)
            .collect();
        for (a, b) in scores.iter().zip(&want) {
            assert!((a - b).abs() < 1e-6, "{scores:?}");
        }
        assert_eq!(scores.len(), 5);
        let none = decode(
            &inp,
            &output(64, |_| 0.2),
            &GripperGeometry::default(),
            &config,
        );
        assert!(none.is_empty());
    }
}
