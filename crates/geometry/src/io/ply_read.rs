//! The PLY reader (ascii, binary little endian, binary big endian), on `ply-rs-bw`.
//!
//! Read: element `vertex` with scalar properties `x y z` (any numeric type) and, when all
//! three are declared, `nx ny nz`; element `face` with a list property `vertex_indices` or
//! `vertex_index` of any integer type. Other properties and elements are skipped.
//!
//! Before any element is read, the sizes the header claims are checked against the bytes
//! after `end_header`: at least `count x (sum of scalar sizes + list count sizes)` bytes
//! for binary, `count x 2 x properties` for ascii (a one-character token and a separator
//! per property). A header announcing 10^12 vertices in a small file fails there, without
//! allocating anything for them.

use std::io::Cursor;

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    ElementDef, Encoding, Header, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType,
};

use super::Source;
use crate::error::GeometryError;
use crate::math::Vec3;
use crate::mesh::Mesh;

/// One vertex: x y z, then nx ny nz.
#[derive(Debug, Default)]
struct Vertex {
    values: [f64; 6],
}

impl Vertex {
    fn set(&mut self, name: &str, value: f64) -> PropertyAccessResult {
        let slot = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            "nx" => 3,
            "ny" => 4,
            "nz" => 5,
            _ => return PropertyAccessResult::Ignored,
        };
        self.values[slot] = value;
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Vertex::default()
    }
    fn set_char(&mut self, name: &str, v: i8) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_uchar(&mut self, name: &str, v: u8) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_short(&mut self, name: &str, v: i16) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_ushort(&mut self, name: &str, v: u16) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_int(&mut self, name: &str, v: i32) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_uint(&mut self, name: &str, v: u32) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_float(&mut self, name: &str, v: f32) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_double(&mut self, name: &str, v: f64) -> PropertyAccessResult {
        self.set(name, v)
    }
}

/// One face: its vertex indices as read (negative values kept to be reported).
#[derive(Debug, Default)]
struct Face {
    indices: Vec<i64>,
}

impl Face {
    fn set<T: Copy + Into<i64>>(&mut self, name: &str, v: Vec<T>) -> PropertyAccessResult {
        if is_face_list(name) {
            self.indices = v.into_iter().map(Into::into).collect();
            PropertyAccessResult::Set
        } else {
            PropertyAccessResult::Ignored
        }
    }
}

fn is_face_list(name: &str) -> bool {
    name == "vertex_indices" || name == "vertex_index"
}

impl PropertyAccess for Face {
    fn new() -> Self {
        Face::default()
    }
    fn set_list_char(&mut self, name: &str, v: Vec<i8>) -> PropertyAccessResult {
        self.set(name, v)
    }
    fn set_list_uchar(&mut self, name: &str, v: Vec<u8>) -> PropertyAccessResult {
        self.set(name, v)
    }
    fn set_list_short(&mut self, name: &str, v: Vec<i16>) -> PropertyAccessResult {
        self.set(name, v)
    }
    fn set_list_ushort(&mut self, name: &str, v: Vec<u16>) -> PropertyAccessResult {
        self.set(name, v)
    }
    fn set_list_int(&mut self, name: &str, v: Vec<i32>) -> PropertyAccessResult {
        self.set(name, v)
    }
    fn set_list_uint(&mut self, name: &str, v: Vec<u32>) -> PropertyAccessResult {
        self.set(name, v)
    }
}

/// An element this reader skips.
#[derive(Debug)]
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

fn scalar_size(t: &ScalarType) -> u128 {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// The fewest payload bytes one element of `def` can take.
fn min_element_bytes(def: &ElementDef, encoding: Encoding) -> u128 {
    def.properties
        .values()
        .map(|p| match (&p.data_type, encoding) {
            (_, Encoding::Ascii) => 2,
            (PropertyType::Scalar(t), _) => scalar_size(t),
            (PropertyType::List(count, _), _) => scalar_size(count),
        })
        .sum()
}

/// Reads a PLY file.
pub(crate) fn read(src: &Source) -> Result<Mesh, GeometryError> {
    let mut reader = Reader::new(Cursor::new(src.bytes));
    let header: Header = Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| {
            let location = match e.line() {
                Some(l) => format!("header, line {l}"),
                None => "header".to_string(),
            };
            src.error(location, format!("expected a PLY header: {e}"))
        })?;
    let payload_start = reader.get_ref().position();
    let available = (src.bytes.len() as u128).saturating_sub(payload_start.into());
    check_header(src, &header, available)?;

    let encoding = header.encoding;
    let location = |reader: &Reader<Cursor<&[u8]>>, line: Option<usize>| match (encoding, line) {
        (Encoding::Ascii, Some(l)) => format!("line {l}"),
        _ => format!("byte {}", reader.get_ref().position()),
    };
    let mut vertices: Vec<Vertex> = Vec::new();
    let mut faces: Vec<Face> = Vec::new();
    for (name, def) in &header.elements {
        let what = format!("{} '{}' elements", def.count, name);
        match name.as_str() {
            "vertex" => {
                vertices = Parser::<Vertex>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(|e| {
                        src.error(location(&reader, e.line()), format!("expected {what}: {e}"))
                    })?;
            }
            "face" => {
                faces = Parser::<Face>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(|e| {
                        src.error(location(&reader, e.line()), format!("expected {what}: {e}"))
                    })?;
            }
            _ => {
                Parser::<Skip>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(|e| {
                        src.error(location(&reader, e.line()), format!("expected {what}: {e}"))
                    })?;
            }
        }
    }
    let has_normals = header.elements.get("vertex").is_some_and(|v| {
        ["nx", "ny", "nz"]
            .iter()
            .all(|p| v.properties.contains_key(*p))
    });
    let positions: Vec<Vec3> = vertices
        .iter()
        .map(|v| [v.values[0], v.values[1], v.values[2]])
        .collect();
    let normals = has_normals.then(|| {
        vertices
            .iter()
            .map(|v| [v.values[3], v.values[4], v.values[5]])
            .collect()
    });
    let mut out_faces = Vec::with_capacity(faces.len());
    for (f, face) in faces.into_iter().enumerate() {
        let mut ix = Vec::with_capacity(face.indices.len());
        for &i in &face.indices {
            let i = u32::try_from(i).map_err(|_| {
                GeometryError::from(crate::error::GeometryErrorKind::BadFace {
                    face: f,
                    message: format!("vertex index {i} is negative"),
                })
            })?;
            ix.push(i);
        }
        out_faces.push(ix);
    }
    Mesh::new(positions, normals, out_faces)
}

/// Header checks: a `vertex` element with scalar x, y, z; scalar normals; a face list of
/// integers; no property-less elements; claimed sizes that fit in `available` bytes.
fn check_header(src: &Source, header: &Header, available: u128) -> Result<(), GeometryError> {
    let Some(vertex) = header.elements.get("vertex") else {
        return Err(src.error("header", "expected an element 'vertex', found none"));
    };
    for p in ["x", "y", "z", "nx", "ny", "nz"] {
        match vertex.properties.get(p).map(|d| &d.data_type) {
            None if p.len() == 1 => {
                return Err(src.error(
                    "header",
                    format!("expected a property '{p}' of element 'vertex', found none"),
                ))
            }
            Some(PropertyType::List(..)) => {
                return Err(src.error(
                    "header",
                    format!("expected vertex property '{p}' to be a scalar, found a list"),
                ))
            }
            _ => {}
        }
    }
    if let Some(face) = header.elements.get("face") {
        for (name, p) in &face.properties {
            if !is_face_list(name) {
                continue;
            }
            match &p.data_type {
                PropertyType::List(_, ScalarType::Float | ScalarType::Double)
                | PropertyType::Scalar(_) => {
                    return Err(src.error(
                        "header",
                        format!("expected face property '{name}' to be a list of integers"),
                    ))
                }
                PropertyType::List(..) => {}
            }
        }
    }
    let mut needed: u128 = 0;
    for (name, def) in &header.elements {
        if def.count > 0 && def.properties.is_empty() {
            return Err(src.error(
                "header",
                format!(
                    "element '{name}' has {} entries but no properties",
                    def.count
                ),
            ));
        }
        needed = needed.saturating_add(
            (def.count as u128).saturating_mul(min_element_bytes(def, header.encoding)),
        );
    }
    // An ascii file may end without a final newline.
    let slack = u128::from(header.encoding == Encoding::Ascii);
    if needed > available + slack {
        let claimed: Vec<String> = header
            .elements
            .iter()
            .map(|(n, d)| format!("{} {n}", d.count))
            .collect();
        return Err(src.error(
            "header",
            format!(
                "the header announces {} elements, which need at least {needed} bytes, but \
                 only {available} bytes follow the header (truncated file or bad counts)",
                claimed.join(" and ")
            ),
        ));
    }
    Ok(())
}
