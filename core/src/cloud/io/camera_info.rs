//! The fields of ROS `sensor_msgs/CameraInfo` that back-projecting a depth image needs.

use crate::cloud::io::depth::Intrinsics;
use crate::cloud::io::distortion::Distortion;
use crate::error::{Error, Result};
use crate::math::Real;

#[derive(Debug, Clone, PartialEq)]
pub struct CameraInfo {
    /// The calibrated resolution, which must be the image's (0: not stated).
    pub width: u32,
    pub height: u32,
    /// `plumb_bob`, `rational_polynomial`, or empty for a rectified image.
    pub distortion_model: String,
    pub d: Vec<Real>,
    /// The 3×3 camera matrix, row-major: [fx 0 cx; 0 fy cy; 0 0 1].
    pub k: [Real; 9],
}

impl CameraInfo {
    /// The pinhole and lens of this calibration for an image of `width` × `height` pixels.
    pub fn lens(&self, width: u32, height: u32) -> Result<(Intrinsics, Distortion)> {
        let stated = (self.width, self.height);
        if stated != (0, 0) && stated != (width, height) {
            return Err(Error::invalid(
                "camera_info",
                format!(
                    "is calibrated for {}×{} but the image is {width}×{height} (rescale K, or send the image at its calibrated size)",
                    self.width, self.height
                ),
            ));
        }
        let k = self.k;
        // ROS defines K without skew; a matrix of another shape is a mistake (often K sent
        // column-major or P sent as K), not a camera model to guess at.
        let zeros = [k[1], k[3], k[6], k[7]];
        if zeros.iter().any(|&v| v != 0.0) || k[8] != 1.0 {
            return Err(Error::invalid(
                "camera_info.k",
                format!("{k:?} is not [fx 0 cx; 0 fy cy; 0 0 1] row-major"),
            ));
        }
        let intrinsics = Intrinsics {
            fx: k[0],
            fy: k[4],
            cx: k[2],
            cy: k[5],
        };
        let distortion = Distortion::from_ros(&self.distortion_model, &self.d)?;
        Ok((intrinsics, distortion))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> CameraInfo {
        CameraInfo {
            width: 640,
            height: 480,
            distortion_model: "plumb_bob".into(),
            d: vec![0.0; 5],
            k: [615.0, 0.0, 320.0, 0.0, 615.0, 240.0, 0.0, 0.0, 1.0],
        }
    }

    #[test]
    fn k_gives_the_pinhole_and_d_the_lens() {
        let (k, d) = info().lens(640, 480).unwrap();
        assert_eq!(k, Intrinsics::SIMULATED_SENSOR);
        assert_eq!(d, Distortion::None);
        let unstated = CameraInfo {
            width: 0,
            height: 0,
            ..info()
        };
        assert!(unstated.lens(320, 240).is_ok());
    }

    #[test]
    fn a_skewed_or_transposed_k_and_another_resolution_are_refused() {
        let e = info().lens(320, 240).unwrap_err();
        assert!(e.to_string().contains("640×480"), "{e}");
        let mut transposed = info();
        transposed.k = [615.0, 0.0, 0.0, 0.0, 615.0, 0.0, 320.0, 240.0, 1.0];
        let e = transposed.lens(640, 480).unwrap_err();
        assert!(e.to_string().contains("camera_info.k"), "{e}");
    }
}
