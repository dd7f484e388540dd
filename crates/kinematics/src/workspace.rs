//! The reachable workspace of a finger (thesis Fig. 5.27): fingertip points sampled over the
//! joint limits, a summary, and CSV / PLY writers for plotting.

use std::io::{self, Write};

use fcgrasp_geometry::math::{self, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::chain::Finger;
use crate::error::{KinematicsErrorKind, Result};
use crate::hand::Hand;
use crate::joint::Limits;

/// The most samples one call may ask for.
pub const MAX_SAMPLES: usize = 10_000_000;

/// How to sample the joint space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// `per_joint` evenly spaced angles per actuated joint, ends included (`per_joint^dof`
    /// points). Unlimited joints take `[-pi, pi)`.
    Grid {
        /// Angles per joint (at least 1; 1 takes the interval's midpoint).
        per_joint: usize,
    },
    /// `count` configurations uniform within the limits, from `ChaCha8Rng::seed_from_u64(seed)`.
    Random {
        /// The number of points.
        count: usize,
        /// The seed.
        seed: u64,
    },
}

impl Default for Sampling {
    /// `Random { count: 20_000, seed: 0 }`.
    fn default() -> Self {
        Sampling::Random {
            count: 20_000,
            seed: 0,
        }
    }
}

fn span(l: &Limits) -> (f64, f64) {
    let pi = std::f64::consts::PI;
    if l.is_bounded() {
        (l.lower(), l.upper())
    } else {
        (l.lower().max(-pi), l.upper().min(pi))
    }
}

impl Finger {
    /// Fingertip points (palm frame) over the joint limits.
    pub fn workspace(&self, sampling: Sampling) -> Result<Vec<Vec3>> {
        let dof = self.dof();
        match sampling {
            Sampling::Grid { per_joint } => {
                let total = u32::try_from(dof)
                    .ok()
                    .and_then(|d| per_joint.checked_pow(d))
                    .filter(|&t| t <= MAX_SAMPLES && per_joint > 0)
                    .ok_or_else(|| KinematicsErrorKind::InvalidParameter {
                        name: "per_joint",
                        message: format!(
                            "{per_joint}^{dof} grid points: need at least 1 per joint and at most {MAX_SAMPLES} in all"
                        ),
                    })?;
                let axes: Vec<Vec<f64>> = self
                    .limits()
                    .iter()
                    .map(|l| {
                        let (lo, hi) = span(l);
                        if per_joint == 1 {
                            vec![0.5 * (lo + hi)]
                        } else {
                            let full_turn = !l.is_bounded();
                            let steps = if full_turn { per_joint } else { per_joint - 1 };
                            (0..per_joint)
                                .map(|i| lo + (hi - lo) * i as f64 / steps as f64)
                                .collect()
                        }
                    })
                    .collect();
                let mut out = Vec::with_capacity(total);
                let mut q = vec![0.0; dof];
                for mut index in 0..total {
                    for (slot, values) in q.iter_mut().zip(&axes) {
                        *slot = values.get(index % per_joint).copied().unwrap_or(0.0);
                        index /= per_joint;
                    }
                    out.push(self.fingertip_unchecked(&q));
                }
                Ok(out)
            }
            Sampling::Random { count, seed } => {
                if count > MAX_SAMPLES {
                    return Err(KinematicsErrorKind::InvalidParameter {
                        name: "count",
                        message: format!("{count} samples is more than {MAX_SAMPLES}"),
                    }
                    .into());
                }
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let mut q = vec![0.0; dof];
                Ok((0..count)
                    .map(|_| {
                        for (slot, l) in q.iter_mut().zip(self.limits()) {
                            let (lo, hi) = span(l);
                            *slot = if hi > lo {
                                rng.random_range(lo..=hi)
                            } else {
                                lo
                            };
                        }
                        self.fingertip_unchecked(&q)
                    })
                    .collect())
            }
        }
    }
}

impl Hand {
    /// Finger `f`'s workspace in the object frame.
    pub fn workspace(&self, f: usize, sampling: Sampling) -> Result<Vec<Vec3>> {
        let palm = *self.palm();
        Ok(self
            .finger(f)?
            .workspace(sampling)?
            .into_iter()
            .map(|p| palm.apply(p))
            .collect())
    }
}

/// The extent of a sampled workspace.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WorkspaceSummary {
    /// The number of points.
    pub count: usize,
    /// The smallest coordinates.
    pub min: Vec3,
    /// The largest coordinates.
    pub max: Vec3,
    /// The mean point.
    pub centroid: Vec3,
}

impl WorkspaceSummary {
    /// The summary of `points`, or `None` when there are none.
    pub fn of(points: &[Vec3]) -> Option<WorkspaceSummary> {
        let first = *points.first()?;
        let mut min = first;
        let mut max = first;
        let mut sum = [0.0; 3];
        for p in points {
            for k in 0..3 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
            }
            sum = math::add(sum, *p);
        }
        Some(WorkspaceSummary {
            count: points.len(),
            min,
            max,
            centroid: math::scale(sum, 1.0 / points.len() as f64),
        })
    }
}

/// Writes `x,y,z` lines with a header line `x,y,z`.
pub fn write_csv<W: Write>(mut w: W, points: &[Vec3]) -> io::Result<()> {
    writeln!(w, "x,y,z")?;
    for p in points {
        writeln!(w, "{},{},{}", p[0], p[1], p[2])?;
    }
    w.flush()
}

/// Writes an ASCII PLY point cloud (`element vertex`, properties `x y z` as doubles).
pub fn write_ply<W: Write>(mut w: W, points: &[Vec3]) -> io::Result<()> {
    writeln!(w, "ply")?;
    writeln!(w, "format ascii 1.0")?;
    writeln!(w, "comment fcgrasp finger workspace")?;
    writeln!(w, "element vertex {}", points.len())?;
    writeln!(w, "property double x")?;
    writeln!(w, "property double y")?;
    writeln!(w, "property double z")?;
    writeln!(w, "end_header")?;
    for p in points {
        writeln!(w, "{} {} {}", p[0], p[1], p[2])?;
    }
    w.flush()
}
