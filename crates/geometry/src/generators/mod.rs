//! The thesis's objects as seeded generators (thesis chapter 5; definitions, parameters and
//! frames in `docs/objects.md`).
//!
//! | name       | function     | points | thesis                         |
//! |------------|--------------|--------|--------------------------------|
//! | `revolved` | [`revolved`] | 5130   | Examples 1-2, Figs 2.2 and 5.1 |
//! | `patch`    | [`patch`]    | 1066   | Example 2, Fig. 5.5            |
//! | `airfoil`  | [`airfoil`]  | 1546   | Examples 3-6, Figs 2.1 and 5.9 |
//! | `sphere`   | [`sphere`]   | 800    | Example 7                      |
//! | `bulb`     | [`bulb`]     | 1536   | Examples 8-9                   |
//!
//! Every generator returns a [`Generated`]: a [`PointSet`] in the *object frame* (origin at
//! the centroid of the solid, computed by quadrature from the exact surface; see
//! [`Generated::model_center_of_mass`]), with outward unit normals computed from the exact
//! parametrisation, plus the faces whose edges are exactly the neighbour graph, so that a PLY
//! written with [`crate::io::write_ply`] and read back recovers the same graph.
//!
//! # Grids and the neighbour degree
//! The points form a `columns x rows` grid in parameters `(u, v)`: `u` goes round the object
//! (it wraps), `v` runs from one end to the other. Grid point `(i, j)` (column `i`, row `j`)
//! has index `j * columns + i` ([`Layout::index`]). Its neighbours are `(i +- 1, j)` (wrapping)
//! and `(i, j +- 1)`. The end rows have no row beyond them; how they get a fourth neighbour is
//! the layout's [`Caps`]:
//! - [`Caps::Poles`] (`revolved`, `sphere`, `bulb`): the end rows are small rings round the
//!   poles of a closed surface, and the fourth neighbour of `(i, 0)` is the point across the
//!   pole, `(i + columns / 2, 0)`, the same step a latitude-longitude grid takes when it
//!   walks over the pole. The faces carrying these edges are the quads
//!   `(i, i + 1, i + 1 + columns / 2, i + columns / 2)` of each end row for even
//!   `i < columns / 2` (every other one suffices to hold each across-the-pole edge). They
//!   lie in the plane of the end ring but cross one another at the pole: they carry the
//!   graph, not a surface (a closed quad mesh of a sphere-like surface cannot give every
//!   vertex four neighbours). So the faces form an open, non-manifold mesh, a reader
//!   reports the object as not closed, and the centre of mass comes from the exact surface
//!   instead.
//! - [`Caps::Ridges`] (`airfoil`): flat end caps sampled along a ridge of points, see
//!   [`airfoil`]. The faces are a closed, consistently oriented manifold mesh.
//!
//! Every point of a [`Caps::Poles`] or [`Caps::Ridges`] object has exactly four neighbours.
//! `patch` is a rectangle of the `revolved` grid ([`Caps::Open`]), so its border points have
//! two or three.
//!
//! # Seeds
//! Where a generator has a [`Phase`] parameter, the seed draws the grid's phase in `u`
//! (`u_i = 2 pi (i + phase) / columns`, `phase` uniform in `[0, 1)` from
//! `ChaCha8Rng::seed_from_u64(seed)`): different seeds give different discretisations of
//! the same surface. The airfoil has no random element and ignores the seed.
//!
//! # Determinism
//! Positions and normals are rounded to [`SIGNIFICANT_DIGITS`] significant decimal digits
//! before the [`PointSet`] is built (which normalises the normals with IEEE operations
//! only), so that the output, and the committed fixtures, do not depend on the last bit of
//! the platform's `sin` and `cos`.
//!
//! # Example
//! ```
//! use fcgrasp_geometry::generators::{self, NAMES};
//! let g = generators::by_name("sphere", 0).unwrap();
//! assert_eq!(g.set.len(), 800);
//! assert_eq!(g.set.neighbors().degree_stats(), Some((4, 4, 4.0)));
//! assert!(NAMES.contains(&"revolved"));
//! ```

mod airfoil;
mod bulb;
mod quadrature;
pub mod random;
mod revolved;
mod sphere;
mod spline;

pub use airfoil::{airfoil, AirfoilParams};
pub use bulb::{bulb, BulbParams};
pub use revolved::{patch, revolved, PatchParams, RevolvedParams, PATCH_MIN_UPWARD_NORMAL};
pub use sphere::{sphere, SphereParams};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{GeometryError, GeometryErrorKind};
use crate::math::{self, Vec3};
use crate::neighbors::Neighbors;
use crate::point_set::PointSet;

/// The names [`by_name`] accepts, in the order of the thesis's examples.
pub const NAMES: &[&str] = &["revolved", "patch", "airfoil", "sphere", "bulb"];

/// The most points a generator makes; larger grids are
/// [`GeometryErrorKind::TooManyPoints`].
pub const MAX_POINTS: usize = 10_000_000;

/// Significant decimal digits kept in generated positions and normals (see the module docs).
pub const SIGNIFICANT_DIGITS: usize = 10;

/// A generated object.
#[derive(Debug, Clone, PartialEq)]
pub struct Generated {
    /// The points, in the object frame (origin at the solid's centroid), with outward unit
    /// normals and the neighbour graph (exactly the edges of `faces`).
    pub set: PointSet,
    /// Polygons over the points, oriented counter-clockwise seen from outside where they are
    /// surface faces: grid quads first (row by row), then the cap faces. Their edges are the
    /// neighbour graph, so reading a written PLY back recovers it.
    pub faces: Vec<Vec<u32>>,
    /// How the points are laid out on the `(u, v)` grid.
    pub layout: Layout,
    /// The solid's centroid in the generator's modelling frame (the frame `docs/objects.md`
    /// defines each object in): modelling-frame position = `set.position(i)` + this.
    pub model_center_of_mass: Vec3,
}

impl Generated {
    /// The object as a closed solid for collision checks: vertices (object frame) and
    /// triangles, oriented outward. The grid quads are split in two; a surface whose end
    /// rows ring the poles ([`Caps::Poles`]) gets each pole's small hole closed by a fan to
    /// the centroid of its end row (a flat cap at most a grid step across, appended as two
    /// extra vertices), instead of the pole quads, which only carry neighbour edges. Ridge
    /// caps are already closed. `None` for an open patch ([`Caps::Open`]).
    pub fn solid(&self) -> Option<(Vec<Vec3>, Vec<[u32; 3]>)> {
        let mut positions = self.set.positions().to_vec();
        let split = |f: &Vec<u32>| -> Vec<[u32; 3]> {
            (1..f.len().saturating_sub(1))
                .map(|k| [f[0], f[k], f[k + 1]])
                .collect()
        };
        let Layout {
            columns,
            rows,
            caps,
            ..
        } = self.layout;
        let triangles = match caps {
            Caps::Open => return None,
            Caps::Ridges { .. } => self.faces.iter().flat_map(split).collect(),
            Caps::Poles => {
                let mut t: Vec<[u32; 3]> = wrapped_grid_quads(columns, rows)
                    .iter()
                    .flat_map(split)
                    .collect();
                for (row, bottom) in [(0, true), (rows.checked_sub(1)?, false)] {
                    let at = |i: usize| (row * columns + i % columns) as u32;
                    let ring: Vec<Vec3> = (0..columns).map(|i| positions[at(i) as usize]).collect();
                    let centre = math::scale(
                        ring.iter().fold([0.0; 3], |a, &b| math::add(a, b)),
                        1.0 / columns as f64,
                    );
                    let pole = positions.len() as u32;
                    positions.push(centre);
                    for i in 0..columns {
                        t.push(if bottom {
                            [at(i + 1), at(i), pole]
                        } else {
                            [at(i), at(i + 1), pole]
                        });
                    }
                }
                t
            }
        };
        Some((positions, triangles))
    }
}

/// The `(u, v)` grid layout of a [`Generated`] object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Points per row (along `u`).
    pub columns: usize,
    /// Rows (along `v`).
    pub rows: usize,
    /// Whether column `columns - 1` neighbours column 0.
    pub wrap: bool,
    /// What closes the end rows.
    pub caps: Caps,
}

impl Layout {
    /// The index of grid point `(column, row)`: `row * columns + column`.
    pub fn index(&self, column: usize, row: usize) -> usize {
        row * self.columns + column
    }

    /// The number of grid points, `columns * rows` (cap points come after them).
    pub fn grid_points(&self) -> usize {
        self.columns * self.rows
    }
}

/// How the end rows of a grid are closed; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Caps {
    /// Not closed: the end rows are the border of an open patch.
    Open,
    /// The end rows ring the poles; each end-row point's fourth neighbour is the point across
    /// the pole.
    Poles,
    /// Each end is a flat cap sampled by a ridge of `points` extra points (indices after the
    /// grid: first the cap at row 0, then the cap at the last row).
    Ridges {
        /// Ridge points per cap.
        points: usize,
    },
}

/// The phase of a grid in `u`, as a fraction of one column step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Phase {
    /// Drawn uniformly from `[0, 1)` by `ChaCha8Rng::seed_from_u64(seed)` (the default).
    #[default]
    Seeded,
    /// This value, in `[0, 1)`.
    Fixed(f64),
}

impl Phase {
    /// The phase for `seed`.
    pub fn resolve(self, seed: u64) -> Result<f64, GeometryError> {
        match self {
            Phase::Seeded => Ok(ChaCha8Rng::seed_from_u64(seed).random::<f64>()),
            Phase::Fixed(p) if (0.0..1.0).contains(&p) => Ok(p),
            Phase::Fixed(p) => Err(GeometryErrorKind::InvalidParameter {
                name: "phase",
                message: format!("must be in [0, 1), got {p}"),
            }
            .into()),
        }
    }
}

/// The object called `name` (one of [`NAMES`]) with default parameters and the given seed.
///
/// An unknown name is [`GeometryErrorKind::InvalidParameter`] naming the valid ones.
pub fn by_name(name: &str, seed: u64) -> Result<Generated, GeometryError> {
    match name {
        "revolved" => revolved(&RevolvedParams::default(), seed),
        "patch" => patch(&PatchParams::default(), seed),
        "airfoil" => airfoil(&AirfoilParams::default(), seed),
        "sphere" => sphere(&SphereParams::default(), seed),
        "bulb" => bulb(&BulbParams::default(), seed),
        _ => Err(GeometryErrorKind::InvalidParameter {
            name: "name",
            message: format!(
                "unknown object {name:?}; expected one of {}",
                NAMES.join(", ")
            ),
        }
        .into()),
    }
}

/// `Err(InvalidParameter)` unless `value` is finite and `> 0`.
fn positive(name: &'static str, value: f64) -> Result<f64, GeometryError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(GeometryErrorKind::InvalidParameter {
            name,
            message: format!("must be finite and > 0, got {value}"),
        }
        .into())
    }
}

/// `Err(InvalidParameter)` unless `value` is finite.
fn finite(name: &'static str, value: f64) -> Result<f64, GeometryError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(GeometryErrorKind::InvalidParameter {
            name,
            message: format!("must be finite, got {value}"),
        }
        .into())
    }
}

/// Checks a wrapping `columns x rows` grid (columns even and at least 4 when the end rows
/// are closed across the poles or by ridges) plus `extra` points, and returns the total.
fn check_grid(columns: usize, rows: usize, extra: usize) -> Result<usize, GeometryError> {
    if columns < 4 || columns % 2 != 0 {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "columns",
            message: format!("must be even and at least 4, got {columns}"),
        }
        .into());
    }
    if rows < 2 {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "rows",
            message: format!("must be at least 2, got {rows}"),
        }
        .into());
    }
    let len = columns
        .checked_mul(rows)
        .and_then(|n| n.checked_add(extra))
        .filter(|&n| n <= MAX_POINTS);
    len.ok_or_else(|| {
        GeometryErrorKind::TooManyPoints {
            len: columns.saturating_mul(rows).saturating_add(extra),
            max: MAX_POINTS,
        }
        .into()
    })
}

/// The quads of a wrapping grid, row by row, counter-clockwise seen from outside when
/// `p_u x p_v` points outward: `(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)`.
fn wrapped_grid_quads(columns: usize, rows: usize) -> Vec<Vec<u32>> {
    let at = |i: usize, j: usize| (j * columns + i % columns) as u32;
    let mut faces = Vec::with_capacity(columns * rows.saturating_sub(1));
    for j in 0..rows.saturating_sub(1) {
        for i in 0..columns {
            faces.push(vec![at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    faces
}

/// The pole quads of end row `row`: `(i, i + 1, i + 1 + h, i + h)` for even `i < h =
/// columns / 2`. Quad `i` holds the edges across the pole at `i` and `i + 1` (edge `h` is
/// edge 0), so together they hold all `h` of them, plus ring edges of the row.
///
/// Taking every quad would give every edge exactly two faces, a mesh that looks closed but
/// cannot be oriented consistently (the quads round a pole form a Moebius band); every
/// other quad leaves half the ring edges with one face, so the mesh is plainly open.
fn pole_quads(columns: usize, row: usize) -> Vec<Vec<u32>> {
    let h = columns / 2;
    let at = |i: usize| (row * columns + i % columns) as u32;
    (0..h)
        .step_by(2)
        .map(|i| vec![at(i), at(i + 1), at(i + 1 + h), at(i + h)])
        .collect()
}

/// Rounds to [`SIGNIFICANT_DIGITS`] significant decimal digits (correctly rounded decimal
/// conversion, so the same on every platform). Non-finite values pass through.
fn round_significant(x: f64) -> f64 {
    format!("{:.*e}", SIGNIFICANT_DIGITS - 1, x)
        .parse()
        .unwrap_or(x)
}

/// Builds the [`Generated`]: positions are translated by `-center_of_mass` (modelling frame
/// to object frame), positions and normals rounded, the graph taken from the face edges.
fn finish(
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    faces: Vec<Vec<u32>>,
    layout: Layout,
    center_of_mass: Vec3,
) -> Result<Generated, GeometryError> {
    let round = |p: Vec3| p.map(round_significant);
    let positions: Vec<Vec3> = positions
        .into_iter()
        .map(|p| round(math::sub(p, center_of_mass)))
        .collect();
    let normals: Vec<Vec3> = normals.into_iter().map(round).collect();
    let graph = Neighbors::from_edges(positions.len(), face_edges(&faces))?;
    let set = PointSet::new(positions, normals, graph)?;
    Ok(Generated {
        set,
        faces,
        layout,
        model_center_of_mass: center_of_mass,
    })
}

/// The start of a wrapping `columns x rows` grid closed at the poles ([`Caps::Poles`]):
/// checks the grid ([`check_grid`]), then resolves `phase` for `seed`, and returns the
/// phase with empty position and normal buffers sized for the grid (see [`finish_poles`]).
fn start_poles(
    columns: usize,
    rows: usize,
    phase: Phase,
    seed: u64,
) -> Result<(f64, Vec<Vec3>, Vec<Vec3>), GeometryError> {
    let len = check_grid(columns, rows, 0)?;
    let phase = phase.resolve(seed)?;
    Ok((phase, Vec::with_capacity(len), Vec::with_capacity(len)))
}

/// [`finish`] for a wrapping `columns x rows` grid closed at the poles ([`Caps::Poles`]):
/// the faces are the grid quads, then the [`pole_quads`] of row 0 and of the last row.
fn finish_poles(
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    columns: usize,
    rows: usize,
    center_of_mass: Vec3,
) -> Result<Generated, GeometryError> {
    let mut faces = wrapped_grid_quads(columns, rows);
    faces.extend(pole_quads(columns, 0));
    faces.extend(pole_quads(columns, rows - 1));
    let layout = Layout {
        columns,
        rows,
        wrap: true,
        caps: Caps::Poles,
    };
    finish(positions, normals, faces, layout, center_of_mass)
}

/// `n` points spread evenly over the unit sphere: a Fibonacci lattice (golden-angle spiral).
///
/// Point `i` is at height `z = 1 - 2 (i + 1/2) / n` and azimuth `a = i pi (3 - sqrt 5)`:
/// `(rho cos a, rho sin a, z)` with `rho = sqrt(1 - z^2)`. Being on the unit sphere, each
/// point is also its own outward normal. Deterministic and seed-free; `n = 0` gives no
/// points.
///
/// ```
/// use fcgrasp_geometry::generators::fibonacci_sphere;
/// let points = fibonacci_sphere(100);
/// assert_eq!(points.len(), 100);
/// assert!(points.iter().all(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] - 1.0).abs() < 1e-12));
/// ```
pub fn fibonacci_sphere(n: usize) -> Vec<Vec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let rho = (1.0 - z * z).sqrt();
            let a = golden * i as f64;
            [rho * a.cos(), rho * a.sin(), z]
        })
        .collect()
}

/// The edges `(f[k], f[k + 1])` of every face, cyclically.
fn face_edges(faces: &[Vec<u32>]) -> impl Iterator<Item = (usize, usize)> + '_ {
    faces.iter().flat_map(|f| {
        let n = f.len();
        (0..n).map(move |k| (f[k] as usize, f[(k + 1) % n] as usize))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_is_idempotent_and_keeps_ten_digits() {
        let r = round_significant(123.456_789_012_345);
        assert_eq!(r, 123.456_789_0);
        assert_eq!(round_significant(r), r);
        assert_eq!(round_significant(-1.23456789012e-7), -1.234567890e-7);
        assert!(round_significant(f64::NAN).is_nan());
    }

    #[test]
    fn pole_quads_carry_the_across_the_pole_edges() {
        let faces = pole_quads(6, 0);
        assert_eq!(faces, vec![vec![0, 1, 4, 3], vec![2, 3, 0, 5]]);
        // With the ring edges the tube quads add, every point has its two ring neighbours
        // and the point across the pole.
        let ring = (0..6).map(|i| (i, (i + 1) % 6));
        let g = Neighbors::from_edges(6, face_edges(&faces).chain(ring)).unwrap();
        for i in 0..6 {
            let mut want = vec![(i + 1) % 6, (i + 5) % 6, (i + 3) % 6];
            want.sort_unstable();
            let got: Vec<usize> = g.of(i).iter().map(|&j| j as usize).collect();
            assert_eq!(got, want, "point {i}");
        }
    }

    #[test]
    fn fibonacci_sphere_is_an_even_spiral_on_the_unit_sphere() {
        assert!(fibonacci_sphere(0).is_empty());
        assert_eq!(fibonacci_sphere(1), vec![[1.0, 0.0, 0.0]]);
        let n = 500;
        let points = fibonacci_sphere(n);
        assert_eq!(points.len(), n);
        for (i, p) in points.iter().enumerate() {
            assert!((math::norm(*p) - 1.0).abs() < 1e-12, "point {i}: {p:?}");
            assert_eq!(p[2], 1.0 - 2.0 * (i as f64 + 0.5) / n as f64, "point {i}");
        }
        // Heights strictly decrease from the north pole to the south.
        assert!(points.windows(2).all(|w| w[1][2] < w[0][2]));
        // Evenly spread: every octant holds about an eighth of the points.
        let mut octants = [0usize; 8];
        for p in &points {
            let k =
                usize::from(p[0] > 0.0) + 2 * usize::from(p[1] > 0.0) + 4 * usize::from(p[2] > 0.0);
            octants[k] += 1;
        }
        assert!(
            octants.iter().all(|&c| (50..=75).contains(&c)),
            "{octants:?}"
        );
        // The centroid is near the centre.
        let c = points.iter().fold([0.0; 3], |a, p| math::add(a, *p));
        assert!(math::norm(c) / (n as f64) < 1e-2, "{c:?}");
    }

    #[test]
    fn phase_validation() {
        assert!(Phase::Fixed(1.0).resolve(0).is_err());
        assert!(Phase::Fixed(f64::NAN).resolve(0).is_err());
        assert_eq!(Phase::Fixed(0.25).resolve(9).unwrap(), 0.25);
        let p = Phase::Seeded.resolve(3).unwrap();
        assert!((0.0..1.0).contains(&p));
        assert_eq!(p, Phase::Seeded.resolve(3).unwrap());
    }

    #[test]
    fn grid_checks() {
        assert!(check_grid(3, 5, 0).is_err());
        assert!(check_grid(2, 5, 0).is_err());
        assert!(check_grid(4, 1, 0).is_err());
        assert_eq!(check_grid(4, 2, 3).unwrap(), 11);
        assert!(matches!(
            check_grid(usize::MAX - 1, 4, 0).unwrap_err().kind(),
            GeometryErrorKind::TooManyPoints { .. }
        ));
    }
}
