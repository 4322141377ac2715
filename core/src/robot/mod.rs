//! The robot: UR5 kinematics (standard DH), closed-form inverse kinematics, the pick trajectory,
//! recursive Newton–Euler inverse dynamics and the energy per grasp of the paper's eq. 3.2.

pub mod dh;
pub mod dynamics;
pub mod energy;
pub mod fk;
pub mod ik;
pub mod samples;
pub mod trajectory;
pub mod ur5;

pub use dh::DhLink;
pub use dynamics::{InverseDynamics, inverse_dynamics};
pub use energy::{EnergyReport, energy_report, pick_energy};
pub use fk::{flange_pose, link_frames, tcp_pose};
pub use ik::{IkSolution, angle_difference, inverse_flange, inverse_tcp, nearest_solution};
pub use samples::{
    DEFAULT_RETURNED_RATE_HZ, MAX_RETURNED_RATE_HZ, MIN_RETURNED_RATE_HZ, SampledSegment,
    SampledTrajectory, max_resampled_len,
};
pub use trajectory::{
    JointTrajectory, PickPlan, PickTrajectoryConfig, Segment, SegmentKind, plan_pick,
    quintic_segment,
};
pub use ur5::{Joints, LinkInertia, RobotModel, UR5_STANDBY};
