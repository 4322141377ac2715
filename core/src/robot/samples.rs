//! The pick trajectory as `/plan` returns it on request: the 1 kHz [`JointTrajectory`] the energy
//! is computed on, thinned to a caller-chosen rate. Returned samples are samples of the 1 kHz
//! trajectory itself (no re-interpolation), so the first is exactly the start joint state and the
//! last exactly the grasp's joint solution; every segment boundary (start, pre-grasp, grasp, end
//! of the close) is always among them, so a controller can split the motion where it changes.

use crate::error::{Error, Result};
use crate::math::Real;
use crate::robot::trajectory::{JointTrajectory, SegmentKind};
use crate::robot::ur5::Joints;

/// Default rate of a returned trajectory (Hz): 100 Hz keeps a 4 s pick at ~400 samples, enough
/// for a controller that interpolates between waypoints.
pub const DEFAULT_RETURNED_RATE_HZ: Real = 100.0;
/// Lowest accepted rate (Hz).
pub const MIN_RETURNED_RATE_HZ: Real = 1.0;
/// Highest accepted rate (Hz): the 1 kHz of the trajectory the energy is computed on.
pub const MAX_RETURNED_RATE_HZ: Real = 1000.0;

/// One segment of a [`SampledTrajectory`]: it runs from sample `first` to sample `last`
/// (indices into the returned arrays, both included; `last` is the next segment's `first`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampledSegment {
    pub kind: SegmentKind,
    pub first: usize,
    pub last: usize,
    pub start_s: Real,
    pub end_s: Real,
}

/// Joint positions (rad) and velocities (rad/s) at the times `times_s` (s from the start).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SampledTrajectory {
    /// The requested rate; the spacing is 1 / rate except next to segment boundaries.
    pub sample_rate_hz: Real,
    pub times_s: Vec<Real>,
    pub positions: Vec<Joints>,
    pub velocities: Vec<Joints>,
    pub segments: Vec<SampledSegment>,
}

impl SampledTrajectory {
    pub fn len(&self) -> usize {
        self.times_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.times_s.is_empty()
    }
}

/// Upper bound on the samples [`JointTrajectory::resample`] returns for a trajectory of
/// `duration_s` at `rate_hz` with `segments` segments: the regular grid, the boundaries and the
/// last sample.
pub fn max_resampled_len(duration_s: Real, rate_hz: Real, segments: usize) -> usize {
    (duration_s * rate_hz).floor() as usize + 2 + segments
}

impl JointTrajectory {
    /// The samples at t = j / `rate_hz` (rounded to the nearest sample of this trajectory), plus
    /// every segment start and the last sample. `rate_hz` must lie in
    /// [[`MIN_RETURNED_RATE_HZ`], min([`MAX_RETURNED_RATE_HZ`], 1 / dt)].
    pub fn resample(&self, rate_hz: Real) -> Result<SampledTrajectory> {
        let source_rate = 1.0 / self.dt;
        let max = MAX_RETURNED_RATE_HZ.min(source_rate);
        if !(rate_hz.is_finite() && (MIN_RETURNED_RATE_HZ..=max + 1e-9).contains(&rate_hz)) {
            return Err(Error::invalid(
                "robot.trajectory_rate_hz",
                format!("{rate_hz} Hz is outside [{MIN_RETURNED_RATE_HZ}, {max}]"),
            ));
        }
        let n = self.len();
        if n == 0 {
            return Ok(SampledTrajectory {
                sample_rate_hz: rate_hz,
                ..SampledTrajectory::default()
            });
        }
        let step = source_rate / rate_hz;
        let mut picks: Vec<usize> = (0..)
            .map(|j| (j as Real * step).round() as usize)
            .take_while(|&k| k < n)
            .collect();
        picks.extend(self.segments.iter().map(|s| s.start.min(n - 1)));
        picks.push(n - 1);
        picks.sort_unstable();
        picks.dedup();
        let index_of = |k: usize| picks.partition_point(|&p| p < k);
        let segments = self
            .segments
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let start = s.start.min(n - 1);
                let end = self
                    .segments
                    .get(i + 1)
                    .map_or(n - 1, |next| next.start.min(n - 1));
                SampledSegment {
                    kind: s.kind,
                    first: index_of(start),
                    last: index_of(end),
                    start_s: start as Real * self.dt,
                    end_s: end as Real * self.dt,
                }
            })
            .collect();
        Ok(SampledTrajectory {
            sample_rate_hz: rate_hz,
            times_s: picks.iter().map(|&k| k as Real * self.dt).collect(),
            positions: picks.iter().map(|&k| self.positions[k]).collect(),
            velocities: picks.iter().map(|&k| self.velocities[k]).collect(),
            segments,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Pose, Rotation, Vector, na};
    use crate::robot::trajectory::{PickTrajectoryConfig, plan_pick};
    use crate::robot::ur5::RobotModel;

    fn table_pick() -> JointTrajectory {
        let m = RobotModel::ur5();
        let grasp = Pose::from_parts(
            na::Translation3::new(-0.45, -0.15, 0.10),
            Rotation::from_axis_angle(&Vector::x_axis(), std::f64::consts::PI),
        );
        plan_pick(&m, &grasp, &m.standby, &PickTrajectoryConfig::default())
            .unwrap()
            .unwrap()
            .trajectory
    }

    #[test]
    fn resampling_keeps_the_ends_and_every_boundary() {
        let traj = table_pick();
        for rate in [1.0, 7.0, 100.0, 333.0, 1000.0] {
            let s = traj.resample(rate).unwrap();
            assert_eq!(s.positions[0], traj.positions[0]);
            assert_eq!(s.positions.last(), traj.positions.last());
            assert_eq!(s.times_s.last().copied(), Some(traj.duration_s()));
            assert!(s.times_s.windows(2).all(|w| w[1] > w[0]));
            assert!(s.len() <= max_resampled_len(traj.duration_s(), rate, 3));
            assert_eq!(s.segments.len(), 3);
            for (seg, src) in s.segments.iter().zip(&traj.segments) {
                assert_eq!(s.positions[seg.first], traj.positions[src.start]);
                assert_eq!(s.times_s[seg.first], seg.start_s);
                assert_eq!(s.times_s[seg.last], seg.end_s);
            }
            assert_eq!(s.segments[0].first, 0);
            assert_eq!(s.segments[2].last, s.len() - 1);
            assert_eq!(s.segments[0].last, s.segments[1].first);
        }
        let full = traj.resample(1000.0).unwrap();
        assert_eq!(full.len(), traj.len());
        assert_eq!(full.velocities, traj.velocities);
    }

    #[test]
    fn out_of_range_rates_are_refused_with_the_value() {
        let traj = table_pick();
        for bad in [0.5, 1000.5, Real::NAN, -3.0] {
            let msg = traj.resample(bad).unwrap_err().to_string();
            assert!(msg.contains("trajectory_rate_hz"), "{msg}");
        }
    }
}
