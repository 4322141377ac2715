//! The fixed-size numeric types that PLY, PCD and ROS PointCloud2 fields are made of, read from
//! binary (either byte order) or from an ascii token.

/// A numeric field type: PLY's eight, plus PCD's 64-bit integers (`TYPE I|U` with `SIZE 8`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Endian {
    Little,
    Big,
}

impl Scalar {
    pub(crate) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    /// The type of a `sensor_msgs/PointField` datatype code (INT8 = 1 … FLOAT64 = 8).
    pub(crate) fn from_ros_datatype(code: u8) -> Option<Scalar> {
        Some(match code {
            1 => Scalar::I8,
            2 => Scalar::U8,
            3 => Scalar::I16,
            4 => Scalar::U16,
            5 => Scalar::I32,
            6 => Scalar::U32,
            7 => Scalar::F32,
            8 => Scalar::F64,
            _ => return None,
        })
    }

    pub(crate) fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// Reads one value from the start of `bytes`; `None` when fewer than `size()` bytes remain.
    pub(crate) fn read(self, bytes: &[u8], endian: Endian) -> Option<f64> {
        let b = bytes.get(..self.size())?;
        macro_rules! num {
            ($t:ty) => {{
                let arr = b.try_into().ok()?;
                match endian {
                    Endian::Little => <$t>::from_le_bytes(arr),
                    Endian::Big => <$t>::from_be_bytes(arr),
                }
            }};
        }
        // 64-bit integers above 2^53 are rounded; they only ever feed ignored fields.
        Some(match self {
            Scalar::I8 => num!(i8) as f64,
            Scalar::U8 => num!(u8) as f64,
            Scalar::I16 => num!(i16) as f64,
            Scalar::U16 => num!(u16) as f64,
            Scalar::I32 => num!(i32) as f64,
            Scalar::U32 => num!(u32) as f64,
            Scalar::I64 => num!(i64) as f64,
            Scalar::U64 => num!(u64) as f64,
            Scalar::F32 => num!(f32) as f64,
            Scalar::F64 => num!(f64),
        })
    }

    /// Parses one ascii token as this type (integers range-checked, floats parsed at their own
    /// precision so that an ascii file decodes to the same values as its binary twin).
    pub(crate) fn parse(self, token: &str) -> Option<f64> {
        Some(match self {
            Scalar::I8 => token.parse::<i8>().ok()? as f64,
            Scalar::U8 => token.parse::<u8>().ok()? as f64,
            Scalar::I16 => token.parse::<i16>().ok()? as f64,
            Scalar::U16 => token.parse::<u16>().ok()? as f64,
            Scalar::I32 => token.parse::<i32>().ok()? as f64,
            Scalar::U32 => token.parse::<u32>().ok()? as f64,
            Scalar::I64 => token.parse::<i64>().ok()? as f64,
            Scalar::U64 => token.parse::<u64>().ok()? as f64,
            Scalar::F32 => token.parse::<f32>().ok()? as f64,
            Scalar::F64 => token.parse::<f64>().ok()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_both_byte_orders() {
        assert_eq!(Scalar::U16.read(&[0x01, 0x02], Endian::Little), Some(513.0));
        assert_eq!(Scalar::U16.read(&[0x01, 0x02], Endian::Big), Some(258.0));
        assert_eq!(Scalar::I8.read(&[0xff], Endian::Big), Some(-1.0));
        let be = 1.5f64.to_be_bytes();
        assert_eq!(Scalar::F64.read(&be, Endian::Big), Some(1.5));
        assert_eq!(Scalar::F32.read(&[0, 0, 0], Endian::Little), None);
    }

    #[test]
    fn parses_tokens_with_range_checks() {
        assert_eq!(Scalar::U8.parse("255"), Some(255.0));
        assert_eq!(Scalar::U8.parse("256"), None);
        assert_eq!(Scalar::I16.parse("-3"), Some(-3.0));
        assert_eq!(Scalar::U32.parse("1.5"), None);
        assert_eq!(Scalar::F32.parse("0.1"), Some(0.1f32 as f64));
        assert!(Scalar::F32.parse("nan").unwrap().is_nan());
        assert_eq!(Scalar::F64.parse("x"), None);
    }
}
