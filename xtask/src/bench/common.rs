//! Helpers the bench topics share: the fixture objects and their wrench tables, random
//! grasps, the tree's outcome names and time limit, and targets' verdicts.

use std::time::Duration;

use anyhow::Context;
use fcgrasp_geometry::generators::by_name;
use fcgrasp_geometry::PointSet;
use fcgrasp_tree::Outcome;
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The generator seed of the committed fixtures (`cargo xtask fixtures`).
pub(super) const FIXTURE_SEED: u64 = crate::fixtures::SEED;

/// Cone edges everywhere (the thesis's m = 20).
pub(super) const CONE_EDGES: usize = 20;

/// `met` or `not met`: whether a target was reached.
pub(super) fn met(ok: bool) -> &'static str {
    if ok {
        "met"
    } else {
        "not met"
    }
}

/// The built-in object `name` as generated with [`FIXTURE_SEED`].
pub(super) fn object(name: &str) -> anyhow::Result<PointSet> {
    Ok(by_name(name, FIXTURE_SEED)
        .with_context(|| format!("generating {name}"))?
        .set)
}

/// The wrench table of `set` under `model` (automatic torque scale).
pub(super) fn table(set: &PointSet, model: ContactModel) -> anyhow::Result<WrenchTable> {
    WrenchTable::new(set, model, TorqueScale::Auto).context("building the wrench table")
}

/// The frictional contact model with friction `mu` and [`CONE_EDGES`] cone edges.
pub(super) fn frictional(mu: f64) -> anyhow::Result<ContactModel> {
    ContactModel::frictional(mu, CONE_EDGES).context("contact model")
}

/// `fingers` distinct uniformly random points.
pub(super) fn random_grasp(n: usize, fingers: usize, rng: &mut ChaCha8Rng, out: &mut Vec<usize>) {
    out.clear();
    while out.len() < fingers {
        let i = rng.random_range(0..n);
        if !out.contains(&i) {
            out.push(i);
        }
    }
}

/// The tree's outcome as the tables write it.
pub(super) fn outcome_name(o: &Outcome) -> String {
    match o {
        Outcome::FormClosure { .. } => "form-closure".into(),
        Outcome::NoSolution(_) => "no solution (proved)".into(),
        Outcome::BudgetExhausted(b) => format!("budget ({b:?})"),
    }
}

/// The safety time limit of every tree run (not reached in the recorded runs unless the
/// table says "budget").
pub(super) const TREE_TIME_LIMIT: Duration = Duration::from_secs(60);
