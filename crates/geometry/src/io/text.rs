//! The plain text point-cloud reader: one point per line, six whitespace-separated numbers
//! `x y z nx ny nz`. `#` starts a comment (to the end of the line); blank lines are
//! skipped. Any other line is an error naming it.

use super::{number, Source};
use crate::error::GeometryError;
use crate::mesh::Mesh;

/// Reads a six-column text file.
pub(crate) fn read(src: &Source) -> Result<Mesh, GeometryError> {
    let text = src.text("six-column text")?;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for (k, l) in text.lines().enumerate() {
        let content = l.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let tokens: Vec<&str> = content.split_whitespace().collect();
        let nums: Option<Vec<f64>> = tokens.iter().map(|t| number(t)).collect();
        match nums.as_deref() {
            Some(&[x, y, z, nx, ny, nz]) => {
                positions.push([x, y, z]);
                normals.push([nx, ny, nz]);
            }
            _ => {
                return Err(src.error(
                    format!("line {}", k + 1),
                    format!(
                        "expected six numbers 'x y z nx ny nz', found '{content}' ({} fields)",
                        tokens.len()
                    ),
                ))
            }
        }
    }
    Mesh::new(positions, Some(normals), Vec::new())
}
