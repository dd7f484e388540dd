//! Reading and writing surface files.
//!
//! Readers, each returning a validated [`Mesh`] in the file's own vertex order:
//!
//! | format | extension | contents read | vertex merging |
//! |---|---|---|---|
//! | PLY ascii, binary little and big endian (`ply-rs-bw`) | `.ply` | `vertex` x y z, optional nx ny nz; `face` `vertex_indices` (or `vertex_index`) of any arity; other elements skipped | none |
//! | Wavefront OBJ | `.obj` | `v`, `vn`, `f` (any arity, negative indices) | none |
//! | STL ascii and binary (`stl_io`) | `.stl` | facets | **exactly equal positions merged** |
//! | OFF (`OFF`, `NOFF`, `COFF`, `CNOFF`) | `.off` | vertices (+ normals for N), faces | none |
//! | plain text | `.txt`, `.xyz`, `.xyzn`, `.pts`, `.asc` | six columns `x y z nx ny nz`, or three `x y z`, `#` comments | none |
//! | PCD ascii, binary, binary_compressed | `.pcd` | x y z, optional normal_x normal_y normal_z; points with a non-finite coordinate left out | none |
//!
//! Point indices everywhere are 0-based positions in [`MeshFile::mesh`]'s vertex list,
//! which is the file's vertex list except for STL (see [`MeshFile::merged_vertices`]).
//!
//! The format comes from the extension (case-insensitive); an unknown or missing extension
//! falls back to sniffing the content ([`sniff`]).
//!
//! Errors: [`GeometryErrorKind::Io`] for the operating system, [`GeometryErrorKind::Parse`]
//! naming the file, the place (`line N`, `byte N` or `header`) and what was expected,
//! [`GeometryErrorKind::UnknownFormat`], and the validation errors of [`Mesh::validate`]
//! (non-finite coordinates, zero normals, bad faces), which name the vertex or face index.
//! No input makes a reader panic; a claimed element count is checked against the file's
//! length before anything is allocated for it.
//!
//! Writer: ASCII PLY ([`write_ply_to`], [`write_ply`]).

mod obj;
mod off;
mod pcd;
mod ply_read;
mod ply_write;
mod stl;
mod text;

use std::path::Path;

use crate::error::{GeometryError, GeometryErrorKind};
use crate::math::Vec3;
use crate::mesh::Mesh;

pub use ply_write::{write_ply, write_ply_to};

/// A file format this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// Stanford PLY, ascii or binary.
    Ply,
    /// Wavefront OBJ.
    Obj,
    /// STL, ascii or binary.
    Stl,
    /// Geomview OFF.
    Off,
    /// Six whitespace-separated columns `x y z nx ny nz` per line (or three, `x y z`), `#`
    /// comments.
    Text,
    /// The Point Cloud Library's PCD, ascii, binary or binary_compressed.
    Pcd,
}

impl Format {
    /// Every format, in sniffing order.
    pub const ALL: [Format; 6] = [
        Format::Ply,
        Format::Pcd,
        Format::Off,
        Format::Stl,
        Format::Obj,
        Format::Text,
    ];

    /// The format named by the file's extension (case-insensitive), if any.
    pub fn from_extension(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "ply" => Format::Ply,
            "obj" => Format::Obj,
            "stl" => Format::Stl,
            "off" => Format::Off,
            "txt" | "xyz" | "xyzn" | "pts" | "asc" => Format::Text,
            "pcd" => Format::Pcd,
            _ => return None,
        })
    }

    /// A short lowercase name (`ply`, `obj`, `stl`, `off`, `text`, `pcd`).
    pub fn name(self) -> &'static str {
        match self {
            Format::Ply => "ply",
            Format::Obj => "obj",
            Format::Stl => "stl",
            Format::Off => "off",
            Format::Text => "text",
            Format::Pcd => "pcd",
        }
    }
}

/// A mesh read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshFile {
    /// The mesh, validated. Its vertex list is the one point indices refer to.
    pub mesh: Mesh,
    /// The format it was read as.
    pub format: Format,
    /// How many vertices of the file were merged into others (`file vertices - mesh
    /// vertices`). Non-zero only for STL, which repeats each vertex in every facet around
    /// it; its bit-identical positions (with `-0.0` taken as `0.0`) are merged, in order of
    /// first appearance.
    pub merged_vertices: usize,
    /// How many faces of the file were dropped: STL facets that merging left with two
    /// equal corners (zero area). Zero for the other formats, which reject such faces.
    pub dropped_faces: usize,
    /// The sensor's position the file states (a PCD's `VIEWPOINT` translation), if any.
    pub viewpoint: Option<Vec3>,
}

/// The largest mesh or point file [`read_mesh`] reads: 1 GiB, about 9 million points of
/// six-column text (the generators' and resampling's cap is 10 million points). An endless
/// stream (`/dev/zero`) or a larger file is refused once this many bytes were read, so the
/// memory a read takes is bounded.
pub const MAX_INPUT_BYTES: u64 = 1 << 30;

/// The whole file at `path`, or an `InvalidData` error naming the limit once more than
/// `limit` bytes were read: never more than `limit + 1` bytes are held, whatever the file
/// is (a pipe, a device, a growing log).
pub fn read_file_bounded(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("the file is larger than the {limit} bytes this reader accepts"),
        ));
    }
    Ok(bytes)
}

/// Reads the mesh in the file at `path`, choosing the format by extension or content.
/// Files larger than [`MAX_INPUT_BYTES`] are refused.
pub fn read_mesh(path: &Path) -> Result<MeshFile, GeometryError> {
    let bytes =
        read_file_bounded(path, MAX_INPUT_BYTES).map_err(|source| GeometryErrorKind::Io {
            path: path.to_path_buf(),
            source,
        })?;
    read_mesh_bytes(&bytes, Format::from_extension(path), path)
}

/// Reads a mesh from bytes in memory. `format: None` sniffs the content; `name` is only
/// used in error messages.
pub fn read_mesh_bytes(
    bytes: &[u8],
    format: Option<Format>,
    name: &Path,
) -> Result<MeshFile, GeometryError> {
    // A UTF-8 byte-order mark (which some Windows editors write) starts no format: drop it,
    // except before what may be a binary STL (whose 80-byte header is arbitrary).
    let bytes = match bytes.strip_prefix(b"\xEF\xBB\xBF".as_slice()) {
        Some(rest) if format != Some(Format::Stl) || rest.starts_with(b"solid") => rest,
        _ => bytes,
    };
    let format = match format {
        Some(f) => f,
        None => sniff(bytes).ok_or_else(|| GeometryErrorKind::UnknownFormat {
            path: name.to_path_buf(),
            hint: if bytes.is_empty() {
                "the file is empty".into()
            } else {
                "no known extension, and the content is not PLY, PCD, OFF, STL, OBJ or \
                 three- or six-column text"
                    .into()
            },
        })?,
    };
    let src = Source { bytes, name };
    let mut viewpoint = None;
    let (mesh, merged_vertices, dropped_faces) = match format {
        Format::Ply => (ply_read::read(&src)?, 0, 0),
        Format::Obj => (obj::read(&src)?, 0, 0),
        Format::Stl => stl::read(&src)?,
        Format::Off => (off::read(&src)?, 0, 0),
        Format::Text => (text::read(&src)?, 0, 0),
        Format::Pcd => {
            let (mesh, v) = pcd::read(&src)?;
            viewpoint = v;
            (mesh, 0, 0)
        }
    };
    Ok(MeshFile {
        mesh,
        format,
        merged_vertices,
        dropped_faces,
        viewpoint,
    })
}

/// Guesses the format from the content, trying in order: PLY (`ply` magic line), PCD (`#
/// .PCD` or `VERSION` first), OFF
/// (first token `[C][N]OFF`), STL (`solid ` or a binary size of `84 + 50 n` bytes), OBJ
/// (first statement `v`, `vn`, `vt`, `f`, `o`, `g`, `mtllib`, `usemtl` or `s`), text
/// (first data line of six or three numbers). `None` when nothing fits.
pub fn sniff(bytes: &[u8]) -> Option<Format> {
    if bytes.starts_with(b"ply\n") || bytes.starts_with(b"ply\r\n") {
        return Some(Format::Ply);
    }
    if bytes.starts_with(b"# .PCD") || bytes.starts_with(b"VERSION") {
        return Some(Format::Pcd);
    }
    if stl::is_binary_size(bytes) || bytes.starts_with(b"solid ") {
        // An OFF or OBJ file does not start with `solid `; a text one cannot.
        return Some(Format::Stl);
    }
    let text = std::str::from_utf8(bytes.get(..bytes.len().min(4096))?)
        .or_else(|e| std::str::from_utf8(&bytes[..e.valid_up_to()]))
        .ok()?;
    let first = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .find(|l| !l.is_empty())?;
    let token = first.split_whitespace().next()?;
    if off::is_magic(token) {
        return Some(Format::Off);
    }
    if matches!(
        token,
        "v" | "vn" | "vt" | "f" | "o" | "g" | "mtllib" | "usemtl" | "s"
    ) {
        return Some(Format::Obj);
    }
    let numbers = first
        .split_whitespace()
        .filter(|t| t.parse::<f64>().is_ok());
    let fields = first.split_whitespace().count();
    if numbers.count() == fields && (fields == 6 || fields == 3) {
        return Some(Format::Text);
    }
    None
}

/// The bytes of one file and its name for error messages.
pub(crate) struct Source<'a> {
    pub(crate) bytes: &'a [u8],
    pub(crate) name: &'a Path,
}

impl Source<'_> {
    /// A [`GeometryErrorKind::Parse`] error at `location`.
    pub(crate) fn error(
        &self,
        location: impl Into<String>,
        message: impl Into<String>,
    ) -> GeometryError {
        GeometryErrorKind::Parse {
            path: self.name.to_path_buf(),
            location: location.into(),
            message: message.into(),
        }
        .into()
    }

    /// The content as UTF-8 text, or an error naming the first bad byte.
    pub(crate) fn text(&self, what: &str) -> Result<&str, GeometryError> {
        std::str::from_utf8(self.bytes).map_err(|e| {
            let line = 1 + self.bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            self.error(
                format!("line {line}, byte {}", e.valid_up_to()),
                format!("expected {what} as UTF-8 text, found a byte that is not"),
            )
        })
    }
}

/// Parses a finite-or-not `f64` token; `None` if it is not a number. (Non-finite values
/// parse and are rejected later by validation, which names the vertex.)
pub(crate) fn number(token: &str) -> Option<f64> {
    token.parse::<f64>().ok()
}
