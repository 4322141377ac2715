//! LZF decompression (Marc Lehmann's liblzf format), the codec of PCD's `binary_compressed`.
//!
//! The stream is a sequence of chunks, each led by a control byte `c`:
//! - `c < 32`: a literal run of `c + 1` bytes follows;
//! - otherwise a back reference: length `(c >> 5) + 2` (when `c >> 5 == 7` a further byte is
//!   added to the length), offset `((c & 31) << 8 | next byte) + 1` bytes back into the output.

use crate::error::{Error, Result};

const FORMAT: &str = "pcd binary_compressed";

/// Most output bytes one input byte can produce: a 3-byte back reference yields at most
/// 7 + 255 + 2 = 264 bytes, so 88 bytes per input byte; used to refuse impossible headers.
pub const MAX_RATIO: usize = 88;

/// Back references reach at most `(31 << 8 | 255) + 1` bytes behind the output's end, so this
/// many trailing output bytes are all a streaming decoder must keep.
const WINDOW: usize = 8192;

/// Output bytes handed to the sink at a time, beyond the window kept for back references.
const FLUSH: usize = 64 * 1024;

/// Refuses a stream too short to expand to `expected_len` bytes (see [`MAX_RATIO`]), so callers
/// can size buffers by `expected_len` once this passes.
pub fn check_expandable(input: &[u8], expected_len: usize) -> Result<()> {
    if expected_len > input.len().saturating_mul(MAX_RATIO) {
        return Err(Error::parse(
            FORMAT,
            format!(
                "{} compressed bytes cannot expand to the {expected_len} bytes declared",
                input.len()
            ),
        ));
    }
    Ok(())
}

/// Decompresses `input`, which must expand to exactly `expected_len` bytes, handing the output to
/// `sink` in order as `(offset, bytes)` chunks instead of keeping it: memory stays at
/// [`WINDOW`] + [`FLUSH`] bytes however large the declared output, so a reader that needs a few
/// fields of a wide record never holds the whole record array.
pub fn decompress_with(
    input: &[u8],
    expected_len: usize,
    mut sink: impl FnMut(usize, &[u8]),
) -> Result<()> {
    check_expandable(input, expected_len)?;
    let mut buf: Vec<u8> = Vec::with_capacity((WINDOW + FLUSH).min(expected_len));
    // Global offset of `buf[0]` in the decompressed stream.
    let mut flushed = 0usize;
    let mut ip = 0;
    let overrun = |at: usize| {
        Error::parse(
            FORMAT,
            format!("chunk at byte {at} expands past the {expected_len} bytes declared"),
        )
    };
    let truncated = |at: usize| Error::parse(FORMAT, format!("truncated stream at byte {at}"));
    while ip < input.len() {
        let at = ip;
        let ctrl = input[ip] as usize;
        ip += 1;
        if ctrl < 32 {
            let len = ctrl + 1;
            let literal = input.get(ip..ip + len).ok_or_else(|| truncated(at))?;
            if flushed + buf.len() + len > expected_len {
                return Err(overrun(at));
            }
            buf.extend_from_slice(literal);
            ip += len;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += *input.get(ip).ok_or_else(|| truncated(at))? as usize;
                ip += 1;
            }
            let low = *input.get(ip).ok_or_else(|| truncated(at))? as usize;
            ip += 1;
            let distance = ((ctrl & 0x1f) << 8 | low) + 1;
            let len = len + 2;
            if distance > flushed + buf.len() {
                return Err(Error::parse(
                    FORMAT,
                    format!(
                        "chunk at byte {at} refers {distance} bytes back, only {} decoded",
                        flushed + buf.len()
                    ),
                ));
            }
            if flushed + buf.len() + len > expected_len {
                return Err(overrun(at));
            }
            let start = buf.len() - distance;
            if distance >= len {
                buf.extend_from_within(start..start + len);
            } else {
                // The source overlaps the bytes being written (run-length style): byte by byte.
                for k in 0..len {
                    let b = buf[start + k];
                    buf.push(b);
                }
            }
        }
        if buf.len() >= WINDOW + FLUSH {
            let keep_from = buf.len() - WINDOW;
            sink(flushed, &buf[..keep_from]);
            buf.drain(..keep_from);
            flushed += keep_from;
        }
    }
    let total = flushed + buf.len();
    if total != expected_len {
        return Err(Error::parse(
            FORMAT,
            format!("stream expands to {total} bytes, {expected_len} declared"),
        ));
    }
    if !buf.is_empty() {
        sink(flushed, &buf);
    }
    Ok(())
}

/// [`decompress_with`] collected into one buffer, for streams whose whole output is wanted.
#[cfg(any(test, feature = "testing"))]
pub fn decompress(input: &[u8], expected_len: usize) -> Result<Vec<u8>> {
    let mut out = Vec::with_capacity(expected_len);
    decompress_with(input, expected_len, |offset, chunk| {
        debug_assert_eq!(offset, out.len());
        out.extend_from_slice(chunk);
    })?;
    Ok(out)
}

/// A greedy LZF compressor for the tests and the fuzz targets (never used on requests): as
/// liblzf, each position looks up the last position with the same next three bytes and takes
/// that match when it lies within the window.
#[cfg(any(test, feature = "testing"))]
pub fn compress(input: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut last_seen = std::collections::HashMap::new();
    let mut literal_start = 0;
    let flush = |from: usize, to: usize, out: &mut Vec<u8>| {
        for run in input[from..to].chunks(32) {
            out.push((run.len() - 1) as u8);
            out.extend_from_slice(run);
        }
    };
    let mut i = 0;
    while i < input.len() {
        let key = input.get(i..i + 3);
        let earlier = key.and_then(|k| last_seen.insert(k, i));
        let len = earlier
            .filter(|&j| i - j <= WINDOW)
            .map(|j| {
                (0..264.min(input.len() - i))
                    .take_while(|&k| input[j + k] == input[i + k])
                    .count()
            })
            .unwrap_or(0);
        if len >= 3 {
            let distance = i - earlier.unwrap_or(i);
            flush(literal_start, i, &mut out);
            let (len_code, off) = (len - 2, distance - 1);
            if len_code < 7 {
                out.push((len_code << 5 | off >> 8) as u8);
            } else {
                out.push((7 << 5 | off >> 8) as u8);
                out.push((len_code - 7) as u8);
            }
            out.push((off & 0xff) as u8);
            i += len;
            literal_start = i;
        } else {
            i += 1;
        }
    }
    flush(literal_start, input.len(), &mut out);
    out
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    #[test]
    fn decodes_a_hand_built_stream() {
        // "abc" as a literal, then a back reference of length 6 at distance 3: "abcabcabc".
        let stream = [2, b'a', b'b', b'c', (4 << 5), 2];
        assert_eq!(decompress(&stream, 9).unwrap(), b"abcabcabc");
        // Long form: length 7 + 10 + 2 = 19 copies of one byte at distance 1.
        let stream = [0, b'z', 7 << 5, 10, 0];
        assert_eq!(decompress(&stream, 20).unwrap(), vec![b'z'; 20]);
    }

    #[test]
    fn refuses_bad_streams() {
        let cases: [(&[u8], usize, &str); 5] = [
            (&[2, b'a'], 3, "truncated"),
            (&[0, b'a', 1 << 5, 5], 4, "refers 6 bytes back"),
            (&[2, b'a', b'b', b'c'], 2, "expands past"),
            (&[0, b'a'], 2, "expands to 1 bytes, 2 declared"),
            (&[0, b'a'], 1000, "cannot expand"),
        ];
        for (stream, len, needle) in cases {
            let err = decompress(stream, len).unwrap_err().to_string();
            assert!(err.contains(needle), "{stream:?}: {err}");
        }
    }

    #[test]
    fn long_streams_are_handed_over_in_order_with_back_references_across_flushes() {
        // A periodic payload longer than several flushes: every back reference near a flush
        // boundary reads bytes that were already handed to the sink.
        let data: Vec<u8> = (0..(3 * (WINDOW + FLUSH) + 777))
            .map(|i| (i % 251) as u8 ^ (i / 4096) as u8)
            .collect();
        let packed = compress(&data);
        let mut seen = Vec::new();
        let mut chunks = 0;
        decompress_with(&packed, data.len(), |offset, chunk| {
            assert_eq!(offset, seen.len());
            seen.extend_from_slice(chunk);
            chunks += 1;
        })
        .unwrap();
        assert!(chunks > 3, "{chunks} chunks");
        assert_eq!(seen, data);
    }

    proptest! {
        #[test]
        fn round_trips_through_the_test_compressor(
            data in proptest::collection::vec(prop_oneof![Just(0u8), Just(7u8), any::<u8>()], 0..2000)
        ) {
            let packed = compress(&data);
            prop_assert_eq!(decompress(&packed, data.len()).unwrap(), data);
        }

        #[test]
        fn arbitrary_streams_never_panic(
            data in proptest::collection::vec(any::<u8>(), 0..300),
            len in 0usize..5000,
        ) {
            if let Ok(out) = decompress(&data, len) {
                prop_assert_eq!(out.len(), len);
            }
        }
    }
}
