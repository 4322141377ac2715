//! PCD (PCL's point cloud data format, v0.7) reader and writers: `DATA ascii`, `binary` and
//! `binary_compressed` (LZF, field-major).
//!
//! x, y, z (and normal_x, normal_y, normal_z when all three are present) are decoded; every
//! other field (rgb, intensity, curvature, histograms with any COUNT) is skipped. Organized
//! clouds (HEIGHT > 1) are returned row-major with their NaN placeholders kept as NaN points.
//! VIEWPOINT is ignored: PCL itself stores it as metadata without applying it to the points.

use crate::cloud::RawCloud;
use crate::cloud::io::scalar::Endian;
use crate::cloud::io::text::body_lines;
use crate::cloud::io::{DecodeLimits, check_point_count, lzf};
use crate::error::{Error, Result};
#[cfg(test)]
use crate::math::{Point, Vector};

mod header;
mod write;

use header::{Data, Field, excerpt, field_slots, parse_header};

pub use write::{encode_ascii, encode_binary};

const FORMAT: &str = "pcd";

/// Decodes a PCD file's points (and normals when it has normal_x, normal_y, normal_z).
pub fn decode(bytes: &[u8], limits: &DecodeLimits) -> Result<RawCloud> {
    let header = parse_header(bytes)?;
    let slots = field_slots(&header.fields)?;
    let count = usize::try_from(header.points).unwrap_or(usize::MAX);
    check_point_count("pcd cloud", count, limits)?;
    let body = &bytes[header.body..];
    let fields = &header.fields;
    // Fields are at most 2^20 × 8 bytes each and the header is 64 KiB, so this cannot overflow.
    let record: usize = fields.iter().map(Field::bytes).sum();
    let values = match header.data {
        Data::Ascii => decode_ascii(body, fields, &slots, count)?,
        Data::Binary => {
            let needed = data_bytes(count, record)?;
            if needed > body.len() {
                return Err(Error::parse(
                    FORMAT,
                    format!(
                        "truncated data: {count} points × {record} bytes = {needed} bytes declared, {} bytes follow the header",
                        body.len()
                    ),
                ));
            }
            // Point-major records: field f of point i at i × record + offset(f).
            let layout: Vec<(usize, usize)> = offsets(fields).map(|o| (o, record)).collect();
            read_values(body, fields, &slots, count, &layout)?
        }
        Data::BinaryCompressed => {
            let expected = data_bytes(count, record)?;
            check_decoded_bytes(expected, record, count, limits)?;
            let (kept, layout) = decompress_decoded_fields(body, expected, fields, &slots, count)?;
            read_values(&kept, fields, &slots, count, &layout)?
        }
    };
    let with_normals = slots[3].is_some();
    Ok(RawCloud::from_rows(&values, with_normals))
}

fn data_bytes(count: usize, record: usize) -> Result<usize> {
    count.checked_mul(record).ok_or_else(|| {
        Error::parse(
            FORMAT,
            format!("{count} points × {record} bytes overflows the address space"),
        )
    })
}

/// The byte offset of each field inside one record.
fn offsets<'f>(fields: &'f [Field]) -> impl Iterator<Item = usize> + 'f {
    fields.iter().scan(0, |offset, f| {
        let here = *offset;
        *offset += f.bytes();
        Some(here)
    })
}

/// Reads the decoded slots of every point; `layout` gives each field's (start, stride).
fn read_values(
    data: &[u8],
    fields: &[Field],
    slots: &[Option<usize>; 6],
    count: usize,
    layout: &[(usize, usize)],
) -> Result<Vec<[f64; 6]>> {
    let mut values = vec![[0.0; 6]; count];
    for (slot, field) in slots.iter().enumerate() {
        let Some(f) = *field else { continue };
        let (start, stride) = layout[f];
        let ty = fields[f].ty;
        for (i, v) in values.iter_mut().enumerate() {
            let at = start + i * stride;
            v[slot] = data
                .get(at..)
                .and_then(|b| ty.read(b, Endian::Little))
                .ok_or_else(|| {
                    Error::parse(
                        FORMAT,
                        format!("truncated data: point {i} runs past {} bytes", data.len()),
                    )
                })?;
        }
    }
    Ok(values)
}

/// Widest record a PCD point may have. PCL's widest standard point types (SHOT352 with its
/// reference frame and xyz: 12 + 352 × 4 + 9 × 4 = 1 456 bytes) fit; a wider declaration is a
/// header that would make the reader walk megabytes per point.
pub const MAX_RECORD_BYTES: usize = 2048;

/// Decompressed bytes a `binary_compressed` body may declare per point of the point limit: the
/// LZF output is bounded by the same limit as the points, so its decoding time is too.
pub const MAX_DECODED_BYTES_PER_POINT: usize = 256;

/// Refuses a compressed body whose decoded size the limits do not allow, before decoding it.
fn check_decoded_bytes(
    decoded: usize,
    record: usize,
    count: usize,
    limits: &DecodeLimits,
) -> Result<()> {
    if record > MAX_RECORD_BYTES {
        return Err(Error::parse(
            FORMAT,
            format!(
                "a record of {record} bytes is wider than the {MAX_RECORD_BYTES} bytes allowed"
            ),
        ));
    }
    let budget = limits
        .max_points
        .saturating_mul(MAX_DECODED_BYTES_PER_POINT);
    if decoded > budget {
        return Err(Error::parse(
            FORMAT,
            format!(
                "{count} points × {record} bytes = {decoded} decompressed bytes exceed the {budget} allowed"
            ),
        ));
    }
    Ok(())
}

/// Each field's (start, stride) in a buffer of decoded values.
type FieldLayout = Vec<(usize, usize)>;

/// Decompresses a `binary_compressed` body and keeps only the decoded fields' blocks (the data is
/// field-major: field f of point i at count × offset(f) + i × bytes(f)). Returns those blocks
/// back to back and each field's (start, stride) in them; skipped fields are never stored, so
/// memory is bounded by the decoded fields (≤ 6 × 8 bytes a point), not by the record width.
fn decompress_decoded_fields(
    body: &[u8],
    expected: usize,
    fields: &[Field],
    slots: &[Option<usize>; 6],
    count: usize,
) -> Result<(Vec<u8>, FieldLayout)> {
    let stream = compressed_stream(body, expected)?;
    lzf::check_expandable(stream, expected)?;
    let field_starts: Vec<usize> = offsets(fields).map(|o| o * count).collect();
    let mut layout = vec![(0, 0); fields.len()];
    // (source start in the stream, length, destination start in `kept`) of each decoded block.
    let mut blocks = Vec::new();
    let mut kept_len = 0;
    for &f in slots.iter().flatten() {
        let len = count * fields[f].bytes();
        layout[f] = (kept_len, fields[f].bytes());
        blocks.push((field_starts[f], len, kept_len));
        kept_len += len;
    }
    let mut kept = vec![0u8; kept_len];
    lzf::decompress_with(stream, expected, |offset, chunk| {
        let end = offset + chunk.len();
        for &(src, len, dst) in &blocks {
            let (from, to) = (src.max(offset), (src + len).min(end));
            if from < to {
                kept[dst + (from - src)..dst + (to - src)]
                    .copy_from_slice(&chunk[from - offset..to - offset]);
            }
        }
    })?;
    Ok((kept, layout))
}

/// `binary_compressed` body: u32 compressed size, u32 uncompressed size (little-endian), then the
/// LZF stream of the field-major data. Returns the stream after checking both sizes.
fn compressed_stream(body: &[u8], expected: usize) -> Result<&[u8]> {
    let word = |at: usize| -> Result<usize> {
        let b = body.get(at..at + 4).ok_or_else(|| {
            Error::parse(
                FORMAT,
                format!(
                    "truncated data: binary_compressed needs an 8-byte size prefix, {} bytes follow",
                    body.len()
                ),
            )
        })?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    };
    let (compressed, uncompressed) = (word(0)?, word(4)?);
    if uncompressed != expected {
        return Err(Error::parse(
            FORMAT,
            format!(
                "binary_compressed declares {uncompressed} uncompressed bytes, the header implies {expected}"
            ),
        ));
    }
    let available = body.len() - 8;
    if compressed > available {
        return Err(Error::parse(
            FORMAT,
            format!(
                "truncated data: {compressed} compressed bytes declared, {available} bytes follow"
            ),
        ));
    }
    Ok(&body[8..8 + compressed])
}

fn decode_ascii(
    body: &[u8],
    fields: &[Field],
    slots: &[Option<usize>; 6],
    count: usize,
) -> Result<Vec<[f64; 6]>> {
    let body = std::str::from_utf8(body).map_err(|e| {
        Error::parse(
            FORMAT,
            format!("the ascii body is not text (at byte {})", e.valid_up_to()),
        )
    })?;
    let tokens_per_line: usize = fields.iter().map(|f| f.count).sum();
    // Token index of each decoded slot on a line.
    let mut token_of = [None; 6];
    for (slot, field) in slots.iter().enumerate() {
        if let Some(f) = *field {
            token_of[slot] = Some(fields[..f].iter().map(|f| f.count).sum::<usize>());
        }
    }
    // Each line holds at least x y z and separators, so the body bounds the real count; a larger
    // declared count fails below at the first missing line.
    let mut values = Vec::with_capacity(count.min(body.len() / 6 + 1));
    let mut lines = body_lines(body);
    for row in 0..count {
        let (line_no, line) = lines.next().ok_or_else(|| {
            Error::parse(
                FORMAT,
                format!("truncated data: {count} points declared, the body ends after {row}"),
            )
        })?;
        let tokens: Vec<&str> = line.split_ascii_whitespace().collect();
        if tokens.len() != tokens_per_line {
            return Err(Error::parse(
                FORMAT,
                format!(
                    "body line {line_no}: {} values given, the fields declare {tokens_per_line}",
                    tokens.len()
                ),
            ));
        }
        let mut parsed = tokens.iter();
        for field in fields {
            for token in parsed.by_ref().take(field.count) {
                if field.ty.parse(token).is_none() {
                    return Err(Error::parse(
                        FORMAT,
                        format!(
                            "body line {line_no}: `{}` is not a valid {:?} for field `{}`",
                            excerpt(token),
                            field.ty,
                            field.name
                        ),
                    ));
                }
            }
        }
        let mut v = [0.0; 6];
        for (slot, t) in token_of.iter().enumerate() {
            if let (Some(t), Some(f)) = (*t, slots[slot]) {
                // Validated just above.
                v[slot] = fields[f].ty.parse(tokens[t]).unwrap_or(f64::NAN);
            }
        }
        values.push(v);
    }
    Ok(values)
}

#[cfg(test)]
mod tests;
