//! Lens distortion of `sensor_msgs/CameraInfo`: the Brown–Conrady model ROS calls `plumb_bob`
//! (k1, k2, p1, p2, k3) and its `rational_polynomial` extension (k1, k2, p1, p2, k3, k4, k5, k6),
//! both as OpenCV defines them (`cv::projectPoints`) on normalized image coordinates.
//!
//! A depth pixel is back-projected along the ray of its undistorted coordinates. Undistortion has
//! no closed form; it is solved by Newton's method, because the fixed-point iteration of OpenCV's
//! `cv::undistortPoints` contracts slowly towards the corners of wide lenses (20 steps still miss
//! by 2e-6, a thousandth of a pixel, where Newton needs 3 or 4).

use crate::error::{Error, Result};
use crate::math::Real;

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Distortion {
    /// An ideal pinhole (or an image already rectified).
    #[default]
    None,
    /// k1, k2, p1, p2, k3.
    PlumbBob([Real; 5]),
    /// k1, k2, p1, p2, k3, k4, k5, k6.
    RationalPolynomial([Real; 8]),
}

/// Newton steps before a pixel is given up on (it converges in a handful inside the lens's field).
const MAX_ITERATIONS: usize = 20;

/// Step of the central differences of the Jacobian (their error is of order h², 1e-14).
const JACOBIAN_STEP: Real = 1e-7;

/// Largest accepted residual of the undistorted point re-distorted, in normalized coordinates
/// (1e-6 is a thousandth of a pixel at f = 600 px).
const TOLERANCE: Real = 1e-6;

impl Distortion {
    /// The model of a CameraInfo's `distortion_model` and `D`. An empty model with an empty D, or
    /// a D of zeros, is no distortion.
    pub fn from_ros(model: &str, d: &[Real]) -> Result<Self> {
        if !d.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid(
                "camera_info.d",
                format!("{d:?}: every coefficient must be finite"),
            ));
        }
        let expected = match model {
            "" if d.is_empty() => return Ok(Distortion::None),
            "plumb_bob" => 5,
            "rational_polynomial" => 8,
            "" => {
                return Err(Error::invalid(
                    "camera_info.distortion_model",
                    "is empty but d has coefficients; name plumb_bob or rational_polynomial",
                ));
            }
            other => {
                return Err(Error::Unsupported {
                    what: format!("distortion_model {other:?}"),
                    reason: "supported: plumb_bob, rational_polynomial (or a rectified image)"
                        .into(),
                });
            }
        };
        if d.len() != expected {
            return Err(Error::invalid(
                "camera_info.d",
                format!("{model} has {expected} coefficients, got {}", d.len()),
            ));
        }
        if d.iter().all(|&v| v == 0.0) {
            return Ok(Distortion::None);
        }
        let mut c = [0.0; 8];
        c[..d.len()].copy_from_slice(d);
        Ok(if expected == 5 {
            Distortion::PlumbBob([c[0], c[1], c[2], c[3], c[4]])
        } else {
            Distortion::RationalPolynomial(c)
        })
    }

    /// The eight coefficients k1, k2, p1, p2, k3, k4, k5, k6 (zeros where the model has none).
    fn coefficients(&self) -> [Real; 8] {
        match *self {
            Distortion::None => [0.0; 8],
            Distortion::PlumbBob([k1, k2, p1, p2, k3]) => [k1, k2, p1, p2, k3, 0.0, 0.0, 0.0],
            Distortion::RationalPolynomial(c) => c,
        }
    }

    /// Distorted normalized coordinates of the ideal ones (x, y) = (X/Z, Y/Z).
    pub fn distort(&self, x: Real, y: Real) -> (Real, Real) {
        let [_, _, p1, p2, ..] = self.coefficients();
        let r2 = x * x + y * y;
        let radial = self.radial(r2);
        (
            x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y,
        )
    }

    /// The ideal normalized coordinates that distort to (xd, yd); `None` where the iteration does
    /// not converge (far outside the lens's calibrated field).
    pub fn undistort(&self, xd: Real, yd: Real) -> Option<(Real, Real)> {
        if *self == Distortion::None {
            return Some((xd, yd));
        }
        let residual = |x: Real, y: Real| {
            let (ex, ey) = self.distort(x, y);
            (ex - xd, ey - yd)
        };
        let (mut x, mut y) = (xd, yd);
        for _ in 0..MAX_ITERATIONS {
            let (rx, ry) = residual(x, y);
            if rx.hypot(ry) < TOLERANCE * 1e-6 {
                break;
            }
            let h = JACOBIAN_STEP;
            let (ax, ay) = self.distort(x + h, y);
            let (bx, by) = self.distort(x - h, y);
            let (cx, cy) = self.distort(x, y + h);
            let (dx, dy) = self.distort(x, y - h);
            let (j11, j21) = ((ax - bx) / (2.0 * h), (ay - by) / (2.0 * h));
            let (j12, j22) = ((cx - dx) / (2.0 * h), (cy - dy) / (2.0 * h));
            let det = j11 * j22 - j12 * j21;
            // A singular (or NaN) Jacobian is where the model folds over: no unique ray.
            if det.is_nan() || det.abs() <= 1e-12 {
                return None;
            }
            x -= (j22 * rx - j12 * ry) / det;
            y -= (j11 * ry - j21 * rx) / det;
        }
        let (rx, ry) = residual(x, y);
        (rx.hypot(ry) < TOLERANCE && x.is_finite() && y.is_finite()).then_some((x, y))
    }

    fn radial(&self, r2: Real) -> Real {
        let [k1, k2, _, _, k3, k4, k5, k6] = self.coefficients();
        let (r4, r6) = (r2 * r2, r2 * r2 * r2);
        (1.0 + k1 * r2 + k2 * r4 + k3 * r6) / (1.0 + k4 * r2 + k5 * r4 + k6 * r6)
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    /// A mild lens (coefficients of the size RGB-D colour cameras report) and a wide-angle lens
    /// with a rational model.
    const MILD: Distortion = Distortion::PlumbBob([0.1, -0.25, 0.001, -0.0005, 0.1]);
    const WIDE: Distortion =
        Distortion::RationalPolynomial([0.5, -0.05, 0.0008, 0.0003, 0.0, 0.85, 0.05, 0.0]);

    #[test]
    fn ros_models_and_their_coefficient_counts() {
        assert_eq!(Distortion::from_ros("", &[]).unwrap(), Distortion::None);
        assert_eq!(
            Distortion::from_ros("plumb_bob", &[0.0; 5]).unwrap(),
            Distortion::None
        );
        assert_eq!(
            Distortion::from_ros("plumb_bob", &[0.1, -0.25, 0.001, -0.0005, 0.1]).unwrap(),
            MILD
        );
        assert!(matches!(
            Distortion::from_ros("rational_polynomial", &[0.1; 8]).unwrap(),
            Distortion::RationalPolynomial(_)
        ));
        let e = Distortion::from_ros("plumb_bob", &[0.1; 4]).unwrap_err();
        assert!(e.to_string().contains("5 coefficients"), "{e}");
        let e = Distortion::from_ros("equidistant", &[0.1; 4]).unwrap_err();
        assert!(matches!(e, Error::Unsupported { .. }), "{e}");
        assert!(Distortion::from_ros("", &[0.1]).is_err());
        assert!(Distortion::from_ros("plumb_bob", &[f64::NAN; 5]).is_err());
    }

    proptest! {
        /// Undistortion inverts distortion over a 90° × 70° field (normalized |x| ≤ 1, |y| ≤ 0.7).
        #[test]
        fn undistort_inverts_distort(x in -1.0f64..1.0, y in -0.7f64..0.7) {
            for model in [MILD, WIDE] {
                let (xd, yd) = model.distort(x, y);
                let (ux, uy) = model.undistort(xd, yd).unwrap();
                prop_assert!((ux - x).abs() < 1e-6 && (uy - y).abs() < 1e-6,
                    "{model:?}: ({x}, {y}) -> ({xd}, {yd}) -> ({ux}, {uy})");
            }
        }
    }

    #[test]
    fn no_distortion_is_the_identity() {
        assert_eq!(Distortion::None.undistort(0.3, -0.2), Some((0.3, -0.2)));
        assert_eq!(Distortion::None.distort(0.3, -0.2), (0.3, -0.2));
    }
}
