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

/// Writes `section` into docs/performance.md: in place of the section with its title (up to
/// the next `## ` heading), before the first section with a higher number, or at the end.
pub(super) fn splice(root: &std::path::Path, section: &super::Section) -> anyhow::Result<()> {
    let path = root.join("docs/performance.md");
    let doc =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let new = splice_text(&doc, &section.title, &section.markdown_text());
    std::fs::write(&path, new).with_context(|| format!("writing {}", path.display()))
}

/// The number of a `## N. Title` heading.
fn section_number(heading: &str) -> Option<u32> {
    heading
        .strip_prefix("## ")?
        .split('.')
        .next()?
        .trim()
        .parse()
        .ok()
}

/// `doc` with the section titled `title` replaced by (or, in number order, given) `text`.
pub(super) fn splice_text(doc: &str, title: &str, text: &str) -> String {
    let heading = format!("## {title}\n");
    let doc = match doc.find(&heading) {
        Some(a) => {
            let rest = &doc[a + heading.len()..];
            let b = rest
                .find("\n## ")
                .map_or(doc.len(), |i| a + heading.len() + i + 1);
            format!("{}{}", &doc[..a], &doc[b..])
        }
        None => doc.to_string(),
    };
    let ours = section_number(&heading).unwrap_or(u32::MAX);
    let mut at = None;
    let mut offset = 0;
    for line in doc.split_inclusive('\n') {
        if section_number(line).is_some_and(|n| n > ours) {
            at = Some(offset);
            break;
        }
        offset += line.len();
    }
    match at {
        Some(a) => format!("{}{}{}", &doc[..a], text, &doc[a..]),
        None => format!("{}\n\n{}", doc.trim_end(), text),
    }
}

/// The `p` quantile (nearest rank); NaN when empty.
pub(super) fn quantile(v: &[f64], p: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let i = ((v.len() - 1) as f64 * p).round() as usize;
    v[i]
}
