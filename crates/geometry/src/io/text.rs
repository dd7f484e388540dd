//! The plain text point-cloud reader: one point per line, six whitespace-separated numbers
//! `x y z nx ny nz`, or three `x y z` (a cloud without normals, which loading estimates on
//! request: `--normals estimate`). Every line has the same count as the first. `#` starts a
//! comment (to the end of the line); blank lines are skipped. Any other line is an error
//! naming it.

use super::{number, Source};
use crate::error::GeometryError;
use crate::mesh::Mesh;

/// Reads a six- or three-column text file.
pub(crate) fn read(src: &Source) -> Result<Mesh, GeometryError> {
    let text = src.text("six-column text")?;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut columns = None;
    for (k, l) in text.lines().enumerate() {
        let content = l.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let tokens: Vec<&str> = content.split_whitespace().collect();
        let nums: Option<Vec<f64>> = tokens.iter().map(|t| number(t)).collect();
        let expected = *columns.get_or_insert(tokens.len());
        match nums.as_deref() {
            Some(&[x, y, z, nx, ny, nz]) if expected == 6 => {
                positions.push([x, y, z]);
                normals.push([nx, ny, nz]);
            }
            Some(&[x, y, z]) if expected == 3 => positions.push([x, y, z]),
            _ => {
                let want = if expected == 3 {
                    "three numbers 'x y z' (as on the first line)"
                } else {
                    "six numbers 'x y z nx ny nz'"
                };
                return Err(src.error(
                    format!("line {}", k + 1),
                    format!(
                        "expected {want}, found '{content}' ({} fields)",
                        tokens.len()
                    ),
                ));
            }
        }
    }
    let normals = (columns != Some(3)).then_some(normals);
    Mesh::new(positions, normals, Vec::new())
}
