//! A printable, serialisable description of a hand: fingers, joints, limits and workspace
//! (for `fcgrasp inspect-hand`).

use std::fmt;

use fcgrasp_geometry::math::Vec3;
use serde::Serialize;

use crate::error::Result;
use crate::hand::Hand;
use crate::joint::{Limits, Motion};
use crate::workspace::{Sampling, WorkspaceSummary};

/// One joint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointSummary {
    /// Its name.
    pub name: String,
    /// `revolute`, `continuous` (unlimited revolute), `mimic` or `fixed`.
    pub kind: &'static str,
    /// The unit axis in the joint frame (`None` for fixed joints).
    pub axis: Option<Vec3>,
    /// Its own lower limit in radians (`None` when unlimited or fixed).
    pub lower: Option<f64>,
    /// Its own upper limit in radians (`None` when unlimited or fixed).
    pub upper: Option<f64>,
    /// For an actuated joint, its index in the finger's configuration vector.
    pub actuated_index: Option<usize>,
    /// For a mimic joint: the actuated joint it follows, `q = multiplier * q_joint + offset`.
    pub mimic: Option<MimicSummary>,
    /// The joint frame's origin in the previous link's frame.
    pub origin: Vec3,
}

/// What a mimic joint follows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MimicSummary {
    /// The actuated joint.
    pub joint: String,
    /// The multiplier.
    pub multiplier: f64,
    /// The offset (radians).
    pub offset: f64,
}

/// One finger.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FingerSummary {
    /// Its name.
    pub name: String,
    /// The number of actuated joints.
    pub dof: usize,
    /// Whether the closed-form IK applies.
    pub analytic_ik: bool,
    /// The base frame's origin in the palm frame.
    pub base: Vec3,
    /// The base frame's roll, pitch, yaw in the palm frame.
    pub base_rpy: Vec3,
    /// The fingertip point in the last joint's frame.
    pub tip: Vec3,
    /// The rest configuration.
    pub rest: Vec<f64>,
    /// The effective limits `[lower, upper]` of each actuated joint (`None` = unlimited).
    pub limits: Vec<[Option<f64>; 2]>,
    /// The bound on the fingertip's distance from the first moving joint.
    pub reach: f64,
    /// Every joint, base to tip.
    pub joints: Vec<JointSummary>,
    /// The sampled workspace in the object frame.
    pub workspace: Option<WorkspaceSummary>,
}

/// A hand.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HandSummary {
    /// Its name.
    pub name: String,
    /// The length unit.
    pub units: &'static str,
    /// The palm frame's origin in the object frame.
    pub palm: Vec3,
    /// The palm frame's roll, pitch, yaw in the object frame.
    pub palm_rpy: Vec3,
    /// The fingers, in grasp order.
    pub fingers: Vec<FingerSummary>,
    /// How the workspaces were sampled, e.g. `random 20000 seed 0`.
    pub sampling: String,
}

fn bound(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn pair(l: &Limits) -> [Option<f64>; 2] {
    [bound(l.lower()), bound(l.upper())]
}

impl Hand {
    /// The summary, with each finger's workspace sampled by `sampling`.
    pub fn summary(&self, sampling: Sampling) -> Result<HandSummary> {
        let mut fingers = Vec::with_capacity(self.fingers().len());
        for (i, f) in self.fingers().iter().enumerate() {
            let names: Vec<&str> = f.actuated_joints().map(|j| j.name()).collect();
            let joints = f
                .joints()
                .iter()
                .map(|j| {
                    let l = j.limits();
                    let (kind, actuated_index, mimic) = match j.motion() {
                        Motion::Fixed => ("fixed", None, None),
                        Motion::Actuated { index } => (
                            if l == Limits::UNLIMITED {
                                "continuous"
                            } else {
                                "revolute"
                            },
                            Some(index),
                            None,
                        ),
                        Motion::Mimic {
                            source,
                            multiplier,
                            offset,
                        } => (
                            "mimic",
                            None,
                            Some(MimicSummary {
                                joint: names.get(source).copied().unwrap_or_default().to_owned(),
                                multiplier,
                                offset,
                            }),
                        ),
                    };
                    let fixed = j.motion() == Motion::Fixed;
                    JointSummary {
                        name: j.name().to_owned(),
                        kind,
                        axis: (!fixed).then_some(j.axis()),
                        lower: if fixed { None } else { bound(l.lower()) },
                        upper: if fixed { None } else { bound(l.upper()) },
                        actuated_index,
                        mimic,
                        origin: j.origin().translation,
                    }
                })
                .collect();
            let points = self.workspace(i, sampling)?;
            fingers.push(FingerSummary {
                name: f.name().to_owned(),
                dof: f.dof(),
                analytic_ik: f.has_analytic_ik(),
                base: f.base().translation,
                base_rpy: f.base().rpy(),
                tip: f.tip(),
                rest: f.rest().to_vec(),
                limits: f.limits().iter().map(pair).collect(),
                reach: f.reach(),
                joints,
                workspace: WorkspaceSummary::of(&points),
            });
        }
        Ok(HandSummary {
            name: self.name().to_owned(),
            units: self.units().symbol(),
            palm: self.palm().translation,
            palm_rpy: self.palm_rpy(),
            fingers,
            sampling: match sampling {
                Sampling::Grid { per_joint } => format!("grid {per_joint} per joint"),
                Sampling::Random { count, seed } => format!("random {count} seed {seed}"),
            },
        })
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "unlimited".to_owned(), |v| format!("{v:.4}"))
}

fn v3(v: Vec3) -> String {
    // `+ 0.0` turns -0.0 into 0.0; values that round to zero print without a sign.
    let tidy = |x: f64| if x.abs() < 5e-4 { 0.0 } else { x + 0.0 };
    format!("({:.3}, {:.3}, {:.3})", tidy(v[0]), tidy(v[1]), tidy(v[2]))
}

impl fmt::Display for HandSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "hand {} (units {})", self.name, self.units)?;
        writeln!(
            f,
            "palm at {} rpy {} in the object frame",
            v3(self.palm),
            v3(self.palm_rpy)
        )?;
        for (i, g) in self.fingers.iter().enumerate() {
            writeln!(
                f,
                "finger {i} {}: {} actuated joints, {} IK, base {} rpy {}, reach {:.3}",
                g.name,
                g.dof,
                if g.analytic_ik {
                    "closed-form"
                } else {
                    "numeric"
                },
                v3(g.base),
                v3(g.base_rpy),
                g.reach
            )?;
            for j in &g.joints {
                write!(f, "  {:<12} {:<10} origin {}", j.name, j.kind, v3(j.origin))?;
                if let Some(a) = j.axis {
                    write!(
                        f,
                        " axis {} limits [{}, {}]",
                        v3(a),
                        opt(j.lower),
                        opt(j.upper)
                    )?;
                }
                if let Some(m) = &j.mimic {
                    write!(f, " = {} * {} + {}", m.multiplier, m.joint, m.offset)?;
                }
                writeln!(f)?;
            }
            writeln!(f, "  tip {} in the last joint's frame", v3(g.tip))?;
            if let Some(w) = &g.workspace {
                writeln!(
                    f,
                    "  workspace ({}, {} points): x [{:.3}, {:.3}] y [{:.3}, {:.3}] z [{:.3}, {:.3}]",
                    self.sampling, w.count, w.min[0], w.max[0], w.min[1], w.max[1], w.min[2], w.max[2]
                )?;
            }
        }
        Ok(())
    }
}
