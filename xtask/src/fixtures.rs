//! `cargo xtask fixtures`: the built-in objects as `fixtures/objects/NAME.ply`.
//!
//! Each file is `fcgrasp_geometry::generators::by_name(NAME, SEED)` written by
//! `fcgrasp_geometry::write_ply_to`: ASCII PLY with positions in the object frame (origin
//! at the solid's centroid), outward unit normals and the faces whose edges are the
//! neighbour graph. The output is byte-for-byte deterministic, and a test fails when a
//! committed file differs from what the generators make now.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use fcgrasp_geometry::generators::{self, NAMES};

/// The seed every fixture is generated with.
pub const SEED: u64 = 0;

/// The command that regenerates the fixtures (named in every out-of-date message).
pub const COMMAND: &str = "cargo xtask fixtures";

/// `fixtures/objects` in the workspace.
pub fn dir() -> PathBuf {
    let xtask = Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = xtask.parent().unwrap_or(xtask);
    root.join("fixtures").join("objects")
}

/// The bytes of `fixtures/objects/{name}.ply`.
pub fn render(name: &str) -> anyhow::Result<Vec<u8>> {
    let g = generators::by_name(name, SEED)?;
    let mut bytes = Vec::new();
    fcgrasp_geometry::write_ply_to(&mut bytes, &g.set, &g.faces)
        .with_context(|| format!("writing {name}"))?;
    Ok(bytes)
}

/// The fixtures whose committed file is missing or differs from [`render`], as
/// `(path, reason)`.
pub fn stale() -> anyhow::Result<Vec<(PathBuf, &'static str)>> {
    let mut out = Vec::new();
    for name in NAMES {
        let path = dir().join(format!("{name}.ply"));
        let want = render(name)?;
        match std::fs::read(&path) {
            Ok(have) if have == want => {}
            Ok(_) => out.push((path, "differs from the generator")),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => out.push((path, "is missing")),
            Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
        }
    }
    Ok(out)
}

/// `cargo xtask fixtures [--check]`.
pub fn run(args: &[String]) -> anyhow::Result<()> {
    let check = match args {
        [] => false,
        [flag] if flag == "--check" => true,
        _ => bail!("usage: {COMMAND} [--check]"),
    };
    if check {
        let stale = stale()?;
        for (path, reason) in &stale {
            eprintln!("{} {reason}", path.display());
        }
        if !stale.is_empty() {
            bail!("{} fixture(s) out of date; run `{COMMAND}`", stale.len());
        }
        println!("all {} fixtures are up to date", NAMES.len());
        return Ok(());
    }
    let dir = dir();
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    for name in NAMES {
        let path = dir.join(format!("{name}.ply"));
        let bytes = render(name)?;
        if std::fs::read(&path).is_ok_and(|have| have == bytes) {
            println!("unchanged {}", path.display());
            continue;
        }
        std::fs::write(&path, &bytes).with_context(|| format!("writing {}", path.display()))?;
        println!("wrote     {} ({} bytes)", path.display(), bytes.len());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use fcgrasp_geometry::generators::PATCH_MIN_UPWARD_NORMAL;
    use fcgrasp_wrench::{ContactModel, TorqueScale, Wrench, WrenchTable};

    #[test]
    fn committed_fixtures_are_up_to_date() {
        let stale = stale().unwrap();
        let list: Vec<String> = stale
            .iter()
            .map(|(path, reason)| format!("{} {reason}", path.display()))
            .collect();
        assert!(
            stale.is_empty(),
            "{}\nregenerate the fixtures with `{COMMAND}`",
            list.join("\n")
        );
    }

    /// Reading a fixture back gives the generator's points, normals and neighbour graph.
    #[test]
    fn fixtures_read_back_as_generated() {
        use fcgrasp_geometry::{load, LoadOptions};
        for name in NAMES {
            let g = generators::by_name(name, SEED).unwrap();
            let path = dir().join(format!("{name}.ply"));
            let loaded = load(&path, &LoadOptions::default()).unwrap();
            assert_eq!(loaded.set.positions(), g.set.positions(), "{name}");
            assert_eq!(loaded.set.neighbors(), g.set.neighbors(), "{name}");
            for (a, b) in loaded.set.normals().iter().zip(g.set.normals()) {
                let d = a
                    .iter()
                    .zip(b)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max);
                assert!(d < 1e-15, "{name}: normal {a:?} read back as {b:?}");
            }
            // Pole-capped grids carry their across-the-pole edges on open, non-manifold
            // faces; the airfoil's ridge caps close it.
            assert_eq!(loaded.closed, *name == "airfoil", "{name}: closed");
        }
    }

    /// The largest `e . w` over the frictionless primitive wrenches of `name`.
    fn max_along(name: &str, seed: u64, e: Wrench) -> f64 {
        let g = generators::by_name(name, seed).unwrap();
        let table =
            WrenchTable::new(&g.set, ContactModel::Frictionless, TorqueScale::Auto).unwrap();
        table
            .all()
            .iter()
            .map(|w| w.iter().zip(e).map(|(a, b)| a * b).sum::<f64>())
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Thesis Example 2: no grasp on `patch` is form-closure. Every primitive wrench lies
    /// strictly on the negative side of the hyperplane through the origin with normal
    /// `e = (0, 0, 1, 0, 0, 0)` (every contact force pushes down), so the origin is never
    /// inside the convex hull of a grasp's wrenches. The whole object has no such
    /// separation along `e`.
    #[test]
    fn patch_admits_no_form_closure_grasp() {
        let e = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        for seed in [SEED, 1, 2, 3] {
            let worst = max_along("patch", seed, e);
            assert!(
                worst <= -PATCH_MIN_UPWARD_NORMAL,
                "seed {seed}: a patch wrench has e . w = {worst}"
            );
        }
        assert!(max_along("revolved", SEED, e) > 0.5);
    }
}
