//! Network outputs → candidate grasps (models/NETWORK_CONTRACT.md, "Decoding"): rotation from the
//! quaternion, TCP origin from the predicted grasp base point (DESIGN.md §2: base_point = origin −
//! 0.035·z with the default gripper, i.e. the palm face), width as predicted. The candidates then
//! go through the same eq. 2.12 scene filter and NMS as the geometric planner's.

use crate::grasp::Grasp;
use crate::gripper::GripperGeometry;
use crate::math::{Point, Pose, Real, Rotation, Vector, na};
use crate::network::input::NetworkInput;
use crate::network::model::NetworkOutput;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecodeConfig {
    /// Points scoring below this are no candidates. Below the 0.5 decision threshold of the
    /// BCE-trained probability (eq. 2.3) on purpose: the ranking orders the survivors by score
    /// anyway, and the scene filter (eq. 2.12) and the hand placement reject most learned
    /// grasps, so a plan needs the uncertain ones to fill its `max_grasps` (Contact-GraspNet's
    /// first threshold is 0.23 for the same reason).
    pub min_score: Real,
    /// At most this many candidates, best scores first: one per input point at N = 1024. Few
    /// views have more than a few hundred points above `min_score`: capping at 384 changed the
    /// TEST benchmark's P@10 from 57.1 to 56.9 % and its mean plan time only from 80.1 to
    /// 77.2 ms (`scripts/bench-quality.sh … --planners network --points 1024`, shipped model),
    /// so no point is dropped.
    pub max_candidates: usize,
}

impl Default for DecodeConfig {
    fn default() -> Self {
        Self {
            min_score: 0.2,
            max_candidates: 1024,
        }
    }
}

/// A decoded grasp and the input point it was predicted at: a contact of that grasp (the
/// network's score head says so), on which `planner::geometric::place_hand` re-seats the hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    pub grasp: Grasp,
    pub contact: Point,
}

/// Turns (rad) of a learned hand about its own closing axis that the pipeline also tries: the
/// closing axis is the part of the prediction that matters for an antipodal grasp (it follows
/// the contact normal to ~6° median on the validation set), while the approach about it is the
/// part a single view constrains least (palm space the camera saw free, table, neighbors), so a
/// contact whose predicted approach fails the scene constraints keeps the neighboring ones.
pub const APPROACH_SPINS: [Real; 5] = [
    0.0,
    std::f64::consts::FRAC_PI_4,
    -std::f64::consts::FRAC_PI_4,
    std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2,
];

impl Candidate {
    /// The learned hand turned by `spin` about its closing axis, its score scaled by
    /// (1 + cos spin)/2 so that the predicted approach ranks first among equals.
    pub fn spun(&self, spin: Real) -> Grasp {
        let turn = Rotation::from_axis_angle(&Vector::x_axis(), spin);
        Grasp {
            pose: Pose::from_parts(self.grasp.pose.translation, self.grasp.pose.rotation * turn),
            score: self.grasp.score * 0.5 * (1.0 + spin.cos()),
            ..self.grasp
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
) -> Vec<Candidate> {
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
        if let Some(grasp) = grasp_at(input, output, gripper, i) {
            out.push(Candidate {
                grasp,
                contact: input.points[i],
            });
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
        assert_eq!(grasps[0].contact, inp.points[3]);
        let grasp = grasps[0].grasp;
        // The base point is the point plus the offset, and the grasp's base point (DESIGN.md §2).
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
        let scores: Vec<f32> = grasps.iter().map(|c| c.grasp.score as f32).collect();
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

    #[test]
    fn a_spun_hand_keeps_its_closing_axis_and_ranks_below_the_prediction() {
        let inp = input(32, 32);
        let out = output(32, |i| if i == 3 { 0.9 } else { 0.1 });
        let c = decode(
            &inp,
            &out,
            &GripperGeometry::default(),
            &DecodeConfig::default(),
        )[0];
        assert_eq!(c.spun(0.0), c.grasp);
        for spin in APPROACH_SPINS.into_iter().skip(1) {
            let g = c.spun(spin);
            assert!((g.closing() - c.grasp.closing()).norm() < 1e-12);
            let turned = g
                .approach()
                .dot(&c.grasp.approach())
                .clamp(-1.0, 1.0)
                .acos();
            assert!((turned - spin.abs()).abs() < 1e-9, "{turned} {spin}");
            assert!(g.score < c.grasp.score && g.score > 0.0);
            assert_eq!(g.position(), c.grasp.position());
        }
    }
}
