//! Where and when the request's cloud was taken (std_msgs/Header: `frame_id` and `stamp`),
//! carried through a plan untouched so that a caller can match the answer to its sensor data and
//! its transform tree.

use crate::error::{Error, Result};

/// Longest frame id accepted (bytes): ROS frame ids are short names, and the bound keeps the
/// echoed header of every response small.
pub const MAX_FRAME_ID_BYTES: usize = 256;

/// The request cloud's frame and time; empty when the caller gave none.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Header {
    pub frame_id: String,
    pub stamp: Option<Stamp>,
}

/// A time as builtin_interfaces/Time has it: seconds and nanoseconds since the epoch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stamp {
    pub sec: i64,
    /// In [0, 10⁹).
    pub nanosec: u32,
}

impl Stamp {
    /// `field` names the stamp for the error when `nanosec` is not below one second.
    pub fn new(field: &str, sec: i64, nanosec: u32) -> Result<Self> {
        if nanosec >= 1_000_000_000 {
            return Err(Error::invalid(
                field,
                format!("nanoseconds must be in [0, 999999999], got {nanosec}"),
            ));
        }
        Ok(Self { sec, nanosec })
    }
}

impl Header {
    pub fn validate(&self) -> Result<()> {
        if self.frame_id.len() > MAX_FRAME_ID_BYTES {
            return Err(Error::invalid(
                "header.frame_id",
                format!(
                    "at most {MAX_FRAME_ID_BYTES} bytes, got {}",
                    self.frame_id.len()
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_keep_nanoseconds_below_a_second_and_frames_are_bounded() {
        assert!(Stamp::new("header.stamp", 1_700_000_000, 999_999_999).is_ok());
        let e = Stamp::new("header.stamp", 0, 1_000_000_000).unwrap_err();
        assert_eq!(e.field(), Some("header.stamp"));
        let long = Header {
            frame_id: "x".repeat(MAX_FRAME_ID_BYTES + 1),
            stamp: None,
        };
        assert_eq!(
            long.validate().unwrap_err().field(),
            Some("header.frame_id")
        );
        assert!(Header::default().validate().is_ok());
    }
}
