//! PCD, the Point Cloud Library's format (version 0.7): `DATA ascii`, `binary` and
//! `binary_compressed` (LZF).
//!
//! The header names the fields (`FIELDS`), their byte sizes (`SIZE`), types (`TYPE`: `F`
//! float, `I` signed, `U` unsigned) and counts (`COUNT`), the number of points (`POINTS`,
//! equal to `WIDTH * HEIGHT`), and the layout (`DATA`). fcgrasp reads `x y z`, and
//! `normal_x normal_y normal_z` when all three are present; other fields (`rgb`,
//! `curvature`, ...) are skipped. Points with a non-finite coordinate, which PCL writes for
//! invalid pixels of an organised cloud, are left out. `VIEWPOINT`'s translation is read
//! ([`super::MeshFile::viewpoint`]) but applied only on request (`--viewpoint file`): most
//! tools write the default `0 0 0 1 0 0 0` whatever the sensor was.
//!
//! Layouts: `ascii` has one line per point; `binary` packs each point's fields in order,
//! little-endian; `binary_compressed` is two little-endian `u32` (compressed and
//! uncompressed size), then LZF data that expands to each field's values for every point in
//! turn (column by column). Every count is checked against the bytes before anything is
//! allocated for it; the expanded size may not exceed [`MAX_INPUT_BYTES`].

use super::{Source, MAX_INPUT_BYTES};
use crate::error::GeometryError;
use crate::math::Vec3;
use crate::mesh::Mesh;

/// One field of the header.
#[derive(Debug, Clone)]
struct Field {
    name: String,
    size: usize,
    kind: u8,
    count: usize,
}

/// Reads a PCD file: the mesh (points, and normals when the fields are there) and the
/// `VIEWPOINT`'s translation, when the header has one.
pub(crate) fn read(src: &Source) -> Result<(Mesh, Option<Vec3>), GeometryError> {
    let bytes = src.bytes;
    let mut fields: Vec<Field> = Vec::new();
    let (mut sizes, mut kinds, mut counts) = (Vec::new(), Vec::new(), Vec::new());
    let mut points: Option<usize> = None;
    let (mut width, mut height) = (None, None);
    let mut pos = 0;
    let mut data = None;
    let mut line_no = 0;
    let mut viewpoint = None;
    while pos < bytes.len() {
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |e| pos + e);
        let line = std::str::from_utf8(&bytes[pos..end])
            .map_err(|_| src.error("header", "expected a text header line"))?
            .trim();
        pos = (end + 1).min(bytes.len());
        line_no += 1;
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or("").to_ascii_uppercase();
        let rest: Vec<&str> = words.collect();
        let whole = |what: &str, v: &str| -> Result<usize, GeometryError> {
            v.parse::<usize>().map_err(|_| {
                src.error(
                    format!("header line {line_no}"),
                    format!("{what}: expected a whole number, found '{v}'"),
                )
            })
        };
        match key.as_str() {
            "VERSION" => {}
            "VIEWPOINT" => {
                let v: Vec<f64> = rest.iter().filter_map(|t| t.parse::<f64>().ok()).collect();
                if v.len() != 7 || !v.iter().all(|x| x.is_finite()) {
                    return Err(src.error(
                        format!("header line {line_no}"),
                        "VIEWPOINT: expected seven finite numbers (tx ty tz qw qx qy qz)",
                    ));
                }
                viewpoint = Some([v[0], v[1], v[2]]);
            }
            "FIELDS" => {
                fields = rest
                    .iter()
                    .map(|n| Field {
                        name: n.to_string(),
                        size: 0,
                        kind: b'F',
                        count: 1,
                    })
                    .collect()
            }
            "SIZE" => {
                sizes = rest
                    .iter()
                    .map(|v| whole("SIZE", v))
                    .collect::<Result<_, _>>()?
            }
            "TYPE" => {
                kinds = rest
                    .iter()
                    .map(|v| v.bytes().next().unwrap_or(b'?'))
                    .collect()
            }
            "COUNT" => {
                counts = rest
                    .iter()
                    .map(|v| whole("COUNT", v))
                    .collect::<Result<_, _>>()?
            }
            "WIDTH" => width = Some(whole("WIDTH", rest.first().copied().unwrap_or(""))?),
            "HEIGHT" => height = Some(whole("HEIGHT", rest.first().copied().unwrap_or(""))?),
            "POINTS" => points = Some(whole("POINTS", rest.first().copied().unwrap_or(""))?),
            "DATA" => {
                data = Some(rest.first().copied().unwrap_or("").to_ascii_lowercase());
                break;
            }
            _ => {
                return Err(src.error(
                    format!("header line {line_no}"),
                    format!("unknown PCD header keyword '{key}'"),
                ))
            }
        }
    }
    let bad = |m: String| src.error("header", m);
    let data = data.ok_or_else(|| bad("no DATA line".into()))?;
    if fields.is_empty() {
        return Err(bad("no FIELDS".into()));
    }
    if sizes.len() != fields.len() || kinds.len() != fields.len() {
        return Err(bad(format!(
            "{} FIELDS but {} SIZE and {} TYPE entries",
            fields.len(),
            sizes.len(),
            kinds.len()
        )));
    }
    if !counts.is_empty() && counts.len() != fields.len() {
        return Err(bad(format!(
            "{} FIELDS but {} COUNT entries",
            fields.len(),
            counts.len()
        )));
    }
    for (i, f) in fields.iter_mut().enumerate() {
        f.size = sizes[i];
        f.kind = kinds[i];
        f.count = counts.get(i).copied().unwrap_or(1);
        let ok = match f.kind {
            b'F' => matches!(f.size, 4 | 8),
            b'I' | b'U' => matches!(f.size, 1 | 2 | 4 | 8),
            _ => false,
        };
        if !ok || f.count == 0 {
            return Err(bad(format!(
                "field {}: type {} of {} bytes, count {}, is not readable",
                f.name, f.kind as char, f.size, f.count
            )));
        }
    }
    let n = match (points, width, height) {
        (Some(p), _, _) => p,
        (None, Some(w), Some(h)) => w
            .checked_mul(h)
            .ok_or_else(|| bad("WIDTH x HEIGHT overflows".into()))?,
        _ => return Err(bad("no POINTS".into())),
    };
    let find = |name: &str| fields.iter().position(|f| f.name == name);
    let (Some(x), Some(y), Some(z)) = (find("x"), find("y"), find("z")) else {
        return Err(bad("the FIELDS need x, y and z".into()));
    };
    let normal = match (find("normal_x"), find("normal_y"), find("normal_z")) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let body = &bytes[pos..];
    // Per point, per field: its first value.
    let values: Vec<Vec<f64>> = match data.as_str() {
        "ascii" => ascii(src, body, &fields, n)?,
        "binary" => {
            let record: usize = fields.iter().map(|f| f.size * f.count).sum();
            let need = n
                .checked_mul(record)
                .filter(|&b| b <= body.len())
                .ok_or_else(|| {
                    bad(format!(
                        "{n} points of {record} bytes need more than the {} bytes that follow",
                        body.len()
                    ))
                })?;
            let body = &body[..need];
            (0..n)
                .map(|i| {
                    let mut at = i * record;
                    fields
                        .iter()
                        .map(|f| {
                            let v = decode(&body[at..at + f.size], f);
                            at += f.size * f.count;
                            v
                        })
                        .collect()
                })
                .collect()
        }
        "binary_compressed" => {
            let raw = compressed(src, body, &fields, n)?;
            let mut offsets = Vec::with_capacity(fields.len());
            let mut at = 0;
            for f in &fields {
                offsets.push(at);
                at += f.size * f.count * n;
            }
            (0..n)
                .map(|i| {
                    fields
                        .iter()
                        .zip(&offsets)
                        .map(|(f, &o)| {
                            let s = o + i * f.size * f.count;
                            decode(&raw[s..s + f.size], f)
                        })
                        .collect()
                })
                .collect()
        }
        other => {
            return Err(bad(format!(
                "DATA {other}: expected ascii, binary or binary_compressed"
            )))
        }
    };
    let mut positions: Vec<Vec3> = Vec::with_capacity(n);
    let mut normals: Vec<Vec3> = Vec::new();
    for v in &values {
        let p = [v[x], v[y], v[z]];
        if !p.iter().all(|c| c.is_finite()) {
            continue;
        }
        positions.push(p);
        if let Some([a, b, c]) = normal {
            normals.push([v[a], v[b], v[c]]);
        }
    }
    Ok((
        Mesh::new(positions, normal.map(|_| normals), Vec::new())?,
        viewpoint,
    ))
}

/// The first value of field `f` from its bytes (little-endian).
fn decode(b: &[u8], f: &Field) -> f64 {
    let mut w = [0u8; 8];
    w[..f.size].copy_from_slice(&b[..f.size]);
    match (f.kind, f.size) {
        (b'F', 4) => f32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
        (b'F', _) => f64::from_le_bytes(w),
        (b'I', 1) => w[0] as i8 as f64,
        (b'I', 2) => i16::from_le_bytes([w[0], w[1]]) as f64,
        (b'I', 4) => i32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
        (b'I', _) => i64::from_le_bytes(w) as f64,
        (_, 1) => w[0] as f64,
        (_, 2) => u16::from_le_bytes([w[0], w[1]]) as f64,
        (_, 4) => u32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
        _ => u64::from_le_bytes(w) as f64,
    }
}

/// `DATA ascii`: `n` lines of every field's values.
fn ascii(
    src: &Source,
    body: &[u8],
    fields: &[Field],
    n: usize,
) -> Result<Vec<Vec<f64>>, GeometryError> {
    let text = std::str::from_utf8(body).map_err(|_| src.error("data", "expected ascii data"))?;
    let per_line: usize = fields.iter().map(|f| f.count).sum();
    let mut out = Vec::new();
    for (k, line) in text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .enumerate()
    {
        if out.len() == n {
            break;
        }
        let nums: Vec<f64> = line
            .split_whitespace()
            .map(|t| {
                t.parse::<f64>().or_else(|_| {
                    if t.eq_ignore_ascii_case("nan") {
                        Ok(f64::NAN)
                    } else {
                        Err(())
                    }
                })
            })
            .collect::<Result<_, _>>()
            .map_err(|_| {
                src.error(
                    format!("data line {}", k + 1),
                    format!("expected {per_line} numbers, found '{line}'"),
                )
            })?;
        if nums.len() != per_line {
            return Err(src.error(
                format!("data line {}", k + 1),
                format!("expected {per_line} numbers, found {}", nums.len()),
            ));
        }
        let mut at = 0;
        out.push(
            fields
                .iter()
                .map(|f| {
                    let v = nums[at];
                    at += f.count;
                    v
                })
                .collect(),
        );
    }
    if out.len() != n {
        return Err(src.error("data", format!("POINTS {n}, but {} data lines", out.len())));
    }
    Ok(out)
}

/// `DATA binary_compressed`: the expanded columns, checked to be exactly `n` points' worth.
fn compressed(
    src: &Source,
    body: &[u8],
    fields: &[Field],
    n: usize,
) -> Result<Vec<u8>, GeometryError> {
    let bad = |m: String| src.error("data", m);
    if body.len() < 8 {
        return Err(bad("binary_compressed data needs two 32-bit sizes".into()));
    }
    let packed = u32::from_le_bytes([body[0], body[1], body[2], body[3]]) as usize;
    let size = u32::from_le_bytes([body[4], body[5], body[6], body[7]]) as usize;
    let record: usize = fields.iter().map(|f| f.size * f.count).sum();
    let want = n
        .checked_mul(record)
        .ok_or_else(|| bad("POINTS x record size overflows".into()))?;
    if size != want {
        return Err(bad(format!(
            "the data expands to {size} bytes, but {n} points of {record} bytes are {want}"
        )));
    }
    if size as u64 > MAX_INPUT_BYTES {
        return Err(bad(format!(
            "the data expands to {size} bytes, more than the {MAX_INPUT_BYTES} this reader accepts"
        )));
    }
    let input = body.get(8..8 + packed).ok_or_else(|| {
        bad(format!(
            "{packed} compressed bytes announced, {} follow",
            body.len() - 8
        ))
    })?;
    lzf_decompress(input, size).map_err(bad)
}

/// LZF (Marc Lehmann's) decompression to exactly `size` bytes: a control byte below 32
/// copies that many plus one literal bytes; otherwise its top three bits (7: plus the next
/// byte) plus 2 bytes are copied from `((ctrl & 31) << 8) + next + 1` bytes back.
pub(crate) fn lzf_decompress(input: &[u8], size: usize) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(size);
    let mut i = 0;
    let short = || "the compressed data ends early".to_string();
    while i < input.len() {
        let ctrl = input[i] as usize;
        i += 1;
        if ctrl < 32 {
            let len = ctrl + 1;
            let lit = input.get(i..i + len).ok_or_else(short)?;
            if out.len() + len > size {
                return Err("the compressed data expands beyond its announced size".into());
            }
            out.extend_from_slice(lit);
            i += len;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += *input.get(i).ok_or_else(short)? as usize;
                i += 1;
            }
            len += 2;
            let back = ((ctrl & 31) << 8) + *input.get(i).ok_or_else(short)? as usize + 1;
            i += 1;
            if back > out.len() {
                return Err("a back reference points before the start".into());
            }
            if out.len() + len > size {
                return Err("the compressed data expands beyond its announced size".into());
            }
            let start = out.len() - back;
            for k in 0..len {
                let b = out[start + k];
                out.push(b);
            }
        }
    }
    if out.len() != size {
        return Err(format!(
            "the compressed data expands to {} bytes, not {size}",
            out.len()
        ));
    }
    Ok(out)
}
