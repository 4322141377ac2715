//! Which point of a pad's touched surface is its contact (shared by the shape and the cloud
//! variants of the closing simulation).
//!
//! GraspNet-1Billion's evaluation (Fang et al., CVPR 2020, after Dex-Net 2.0's
//! `ParallelJawPtGrasp3D.close_fingers`) takes each finger's first contact while it closes and
//! the object's surface normal at that contact; force closure is then tested on the line between
//! the two contacts. The first point a pad reaches is the contact; where it reaches many at
//! once (a face parallel to the pad touches everywhere) it is the one nearest the gripper's line
//! of action, the closing axis through the TCP (y = z = 0 in the TCP frame), which is where
//! Dex-Net's line search along the grasp axis finds it. "At once" is within the contact band,
//! one closing step, in both variants: the simulation cannot order touches within a step, and
//! an observed cloud's points scatter by about that much. With exact shapes the normal is the
//! first touch's (the surface the pad settles on); a cloud's is the mean estimated normal
//! around the contact.
//!
//! No averaging over the patch and no "the pad's own normal at an edge" rule: a pad that meets a
//! box edge gets one face's normal, as a judge with the true mesh sees it, so an edge grasp at
//! 45° fails force closure at μ = 0.8 instead of passing as perfectly antipodal.

use crate::math::Real;

/// Of `touched` samples, each with its position (y, z) on the pad in the TCP frame, the one
/// nearest the line of action; `None` when there are none.
pub fn nearest_line_of_action<T>(touched: impl IntoIterator<Item = (T, [Real; 2])>) -> Option<T> {
    touched
        .into_iter()
        .map(|(sample, [y, z])| (sample, y * y + z * z))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(sample, _)| sample)
}

/// Radius (m) on the pad around a contact in an observed cloud whose touched points' normals
/// give its normal: about a 3 mm voxel of the dense cloud, so a few estimated normals are
/// averaged (one is too noisy to decide force closure alone).
pub const NORMAL_RADIUS: Real = 0.003;

/// Whether two pad positions (y, z in the TCP frame) lie within [`NORMAL_RADIUS`] of each other.
pub fn within_normal_radius([y0, z0]: [Real; 2], [y1, z1]: [Real; 2]) -> bool {
    (y1 - y0).powi(2) + (z1 - z0).powi(2) <= NORMAL_RADIUS.powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sample_nearest_the_closing_axis_wins() {
        let touched = [
            ("rim", [0.011, -0.03]),
            ("axis", [0.001, 0.002]),
            ("mid", [0.0, 0.01]),
        ];
        assert_eq!(nearest_line_of_action(touched), Some("axis"));
        assert_eq!(nearest_line_of_action(Vec::<((), [Real; 2])>::new()), None);
    }
}
