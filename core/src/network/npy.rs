//! A minimal writer (and, for tests and tools, reader) of NumPy `.npy` files, format 1.0: the
//! training shards' tensors (models/NETWORK_CONTRACT.md). Little-endian, C order.
//!
//! Format (numpy.lib.format, "NPY format version 1.0"): the magic `\x93NUMPY`, the version bytes
//! 1 0, a little-endian u16 header length, an ASCII Python dict literal with `descr`,
//! `fortran_order` and `shape`, padded with spaces and ending in `\n` so that the data starts at
//! a multiple of 64 bytes (numpy pads to 64 so that the data is aligned for any dtype), then the
//! raw data.

use std::io::Write;

use crate::error::{Error, Result};

const MAGIC: &[u8; 6] = b"\x93NUMPY";
/// Data offset alignment numpy itself uses.
const ALIGN: usize = 64;

/// An element type the writer can store.
pub trait NpyElement: Copy {
    /// NumPy's type string (`<f4`, `<i4`, `|u1`).
    const DESCR: &'static str;
    const SIZE: usize;
    fn write_le(self, out: &mut Vec<u8>);
    fn read_le(bytes: &[u8]) -> Self;
}

impl NpyElement for f32 {
    const DESCR: &'static str = "<f4";
    const SIZE: usize = 4;
    fn write_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn read_le(b: &[u8]) -> Self {
        f32::from_le_bytes([b[0], b[1], b[2], b[3]])
    }
}

impl NpyElement for i32 {
    const DESCR: &'static str = "<i4";
    const SIZE: usize = 4;
    fn write_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn read_le(b: &[u8]) -> Self {
        i32::from_le_bytes([b[0], b[1], b[2], b[3]])
    }
}

impl NpyElement for u8 {
    const DESCR: &'static str = "|u1";
    const SIZE: usize = 1;
    fn write_le(self, out: &mut Vec<u8>) {
        out.push(self);
    }
    fn read_le(b: &[u8]) -> Self {
        b[0]
    }
}

fn header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims = match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {dims}, }}");
    let unpadded = MAGIC.len() + 2 + 2 + dict.len() + 1;
    dict.push_str(&" ".repeat((ALIGN - unpadded % ALIGN) % ALIGN));
    dict.push('\n');
    let mut out = Vec::with_capacity(MAGIC.len() + 4 + dict.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// Encodes `data` of the given `shape` (C order) as a `.npy` file.
pub fn encode<T: NpyElement>(shape: &[usize], data: &[T]) -> Result<Vec<u8>> {
    let count: usize = shape.iter().product();
    if count != data.len() {
        return Err(Error::invalid(
            "npy",
            format!("shape {shape:?} holds {count} elements, got {}", data.len()),
        ));
    }
    let mut out = header(T::DESCR, shape);
    out.reserve(data.len() * T::SIZE);
    for v in data {
        v.write_le(&mut out);
    }
    Ok(out)
}

/// Writes `data` of `shape` to `path`.
pub fn write<T: NpyElement>(path: &std::path::Path, shape: &[usize], data: &[T]) -> Result<()> {
    let bytes = encode(shape, data)?;
    let io = |e: std::io::Error| Error::Internal(format!("writing {}: {e}", path.display()));
    let mut file = std::fs::File::create(path).map_err(io)?;
    file.write_all(&bytes).map_err(io)
}

/// Decodes a `.npy` file of element type `T` written in format 1.0, C order: (shape, data).
pub fn decode<T: NpyElement>(bytes: &[u8]) -> Result<(Vec<usize>, Vec<T>)> {
    let bad = |reason: &str| Error::parse("npy", reason.to_owned());
    if bytes.len() < 10 || &bytes[..6] != MAGIC || bytes[6] != 1 {
        return Err(bad("not a version 1 .npy file"));
    }
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let dict = bytes
        .get(10..10 + len)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or_else(|| bad("truncated header"))?;
    if !dict.contains(&format!("'descr': '{}'", T::DESCR))
        || !dict.contains("'fortran_order': False")
    {
        return Err(Error::parse(
            "npy",
            format!("expected a C-order {} array, header {dict}", T::DESCR),
        ));
    }
    let dims = dict
        .split("'shape': (")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| bad("no shape"))?;
    let shape = dims
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().map_err(|_| bad("bad shape")))
        .collect::<Result<Vec<_>>>()?;
    let body = &bytes[10 + len..];
    let count = shape
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or_else(|| bad("shape overflows"))?;
    if count.checked_mul(T::SIZE) != Some(body.len()) {
        return Err(bad("data length does not match the shape"));
    }
    Ok((shape, body.chunks_exact(T::SIZE).map(T::read_le).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_every_type() {
        let f: Vec<f32> = (0..24).map(|i| i as f32 * 0.5 - 3.0).collect();
        let bytes = encode(&[2, 4, 3], &f).unwrap();
        assert_eq!(
            (10 + u16::from_le_bytes([bytes[8], bytes[9]]) as usize) % 64,
            0
        );
        assert_eq!(decode::<f32>(&bytes).unwrap(), (vec![2, 4, 3], f));
        let i: Vec<i32> = vec![-1, 0, 7, i32::MAX];
        let bytes = encode(&[4], &i).unwrap();
        assert_eq!(decode::<i32>(&bytes).unwrap(), (vec![4], i));
        let u: Vec<u8> = vec![0, 1, 255, 3, 4, 5];
        assert_eq!(
            decode::<u8>(&encode(&[3, 2], &u).unwrap()).unwrap(),
            (vec![3, 2], u)
        );
    }

    #[test]
    fn header_is_what_numpy_writes() {
        // numpy 2.x `np.save` of np.zeros((2, 3), np.float32), first 128 bytes (its header).
        let numpy = format!(
            "\u{93}NUMPY\u{1}\u{0}v\u{0}{{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }}{}\n",
            " ".repeat(58)
        );
        let numpy: Vec<u8> = numpy.chars().map(|c| c as u8).collect();
        let bytes = encode(&[2, 3], &[0f32; 6]).unwrap();
        assert_eq!(bytes.len(), 128 + 24);
        assert_eq!(&bytes[..128], &numpy[..]);
        let one = encode(&[5], &[0u8; 5]).unwrap();
        assert!(
            std::str::from_utf8(&one[10..128])
                .unwrap()
                .contains("'shape': (5,)")
        );
    }

    #[test]
    fn wrong_sizes_and_types_are_errors() {
        assert!(encode(&[2, 2], &[0f32; 3]).is_err());
        let bytes = encode(&[2], &[1f32, 2.0]).unwrap();
        assert!(decode::<i32>(&bytes).is_err());
        assert!(decode::<f32>(&bytes[..bytes.len() - 1]).is_err());
        assert!(decode::<f32>(b"not numpy").is_err());
    }
}
