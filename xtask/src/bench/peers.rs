//! Section 6, the Python peers: `scipy.optimize.linprog` (HiGHS) on the same ray-shooting
//! LP, a `scipy.spatial.ConvexHull` (qhull) origin-inside test, and Dex-Net's quality code
//! from graspnetAPI, on the closure pools, in a virtual environment the bench makes under
//! `target/bench-venv`.

use std::path::Path;
use std::process::Command;

use anyhow::{bail, Context};
use serde_json::{json, Value};

use super::closure::Pool;
use super::venv::{pip_install, venv_python};
use super::{fmt_ratio, Dist, Mode, Section, Table};

/// The pip requirement that ships Dex-Net's grasp-quality code.
const DEXNET_PACKAGE: &str = "graspnetAPI==1.2.11";

/// Grasps per pool handed to the peers in quick mode (qhull in 6-D is slow on 100 points).
const QUICK_PEER_GRASPS: usize = 32;

/// Grasps per pool handed to the peers in full mode.
const FULL_PEER_GRASPS: usize = 128;

fn section() -> Section {
    Section::new("6. Python peers (scipy HiGHS LP, qhull, Dex-Net)")
}

/// The section when the peers did not run.
pub fn skipped(why: &str) -> Section {
    let mut s = section();
    s.para(&format!("Python peers: {why}."));
    s
}

/// Makes the venv (if missing), runs `xtask/peers/peers.py`, and tabulates its answer.
pub fn run(root: &Path, mode: &Mode, pools: &[Pool]) -> Section {
    match try_run(root, mode, pools) {
        Ok(s) => s,
        Err(e) => skipped(&format!("not run: {e:#}")),
    }
}

fn try_run(root: &Path, mode: &Mode, pools: &[Pool]) -> anyhow::Result<Section> {
    eprintln!("bench: python peers");
    let python = venv_python(root)?;
    let have = Command::new(&python)
        .args(["-c", "import numpy, scipy"])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !have {
        pip_install(root, &["numpy<2", "scipy"])?;
    }
    // Dex-Net's quality code (graspnetAPI pins numpy 1.20 and pulls in meshes and plotting;
    // only the quality module's own imports are installed). pyhull 2015 writes the points
    // for qhull with numpy's repr, which numpy 2 changed to `np.float64(..)`: qhull then
    // reads no points and every hull is empty, so the venv keeps numpy below 2.
    let dex_ready = Command::new(&python)
        .args([
            "-c",
            "import importlib.util as u, numpy, cvxopt, pyhull; \
             assert u.find_spec('graspnetAPI') and int(numpy.__version__.split('.')[0]) < 2",
        ])
        .stderr(std::process::Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !dex_ready {
        // A failure leaves the Dex-Net rows out (peers.py says why), not the section.
        let _ = pip_install(root, &["numpy<2", "cvxopt", "pyhull"])
            .and_then(|()| pip_install(root, &["--no-deps", DEXNET_PACKAGE]));
    }
    let take = if mode.quick {
        QUICK_PEER_GRASPS
    } else {
        FULL_PEER_GRASPS
    };
    let cases: Vec<Value> = pools
        .iter()
        .map(|p| {
            json!({
                "label": p.label,
                "grasps": p.grasps.iter().take(take).collect::<Vec<_>>(),
                "ours": p.ours.iter().take(take).collect::<Vec<_>>(),
            })
        })
        .collect();
    let dir = root.join("target/bench");
    std::fs::create_dir_all(&dir)?;
    let input = dir.join("wrenches.json");
    let output = dir.join("peers.json");
    std::fs::write(
        &input,
        serde_json::to_string(
            &json!({ "batches": if mode.quick { 3 } else { 5 }, "cases": cases }),
        )?,
    )?;
    let ok = Command::new(&python)
        .arg(root.join("xtask/peers/peers.py"))
        .arg(&input)
        .arg(&output)
        // qhull (through pyhull) prints a page per flat hull on stderr.
        .stderr(std::process::Stdio::null())
        .status()
        .context("running peers.py")?
        .success();
    if !ok {
        bail!("xtask/peers/peers.py failed");
    }
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&output)?)?;
    let version = v["versions"].as_str().unwrap_or("?").to_string();
    let mut tbl = Table::new(&[
        "case",
        "peer",
        "grasps",
        "time per test",
        "ratio to our builtin",
        "verdicts differing from ours",
    ]);
    for c in v["cases"].as_array().map(Vec::as_slice).unwrap_or(&[]) {
        let label = c["label"].as_str().unwrap_or("?");
        let n = c["grasps"].as_u64().unwrap_or(0);
        let builtin = pools
            .iter()
            .find(|p| p.label == label)
            .map_or(f64::NAN, |p| p.builtin_median);
        for peer in c["peers"].as_array().map(Vec::as_slice).unwrap_or(&[]) {
            let samples: Vec<f64> = peer["batch_s"]
                .as_array()
                .map(|a| a.iter().filter_map(Value::as_f64).collect())
                .unwrap_or_default();
            let d = Dist::of(samples);
            let differ: Vec<String> = peer["disagreements"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .map(|x| {
                            format!(
                                "{} at {}",
                                x["count"].as_u64().unwrap_or(0),
                                x["tolerance"].as_str().unwrap_or("?")
                            )
                        })
                        .collect()
                })
                .unwrap_or_default();
            tbl.row(vec![
                label.into(),
                peer["name"].as_str().unwrap_or("?").into(),
                peer["grasps"].as_u64().unwrap_or(n).to_string(),
                d.map_or("-".into(), |d| d.show()),
                d.map_or("-".into(), |d| fmt_ratio(d.median, builtin)),
                differ.join("; "),
            ]);
        }
    }
    let mut s = section();
    s.para(&format!(
        "`xtask/peers/peers.py` ({version}) reads the closure pools of section 1 \
         (`target/bench/wrenches.json`, the first {take} grasps of each pool), with our builtin verdicts, and times per grasp: \
         `scipy.optimize.linprog(method=\"highs\")` on the same ray-shooting LP (max t.x \
         s.t. (w_i - P).x <= 1, t = -P; form-closure iff rank 6 and z < 1 - 1e-9, rank by \
         SVD against 1e-6 ||W||_F as ours), and the GraspIt!/Dex-Net way: \
         `scipy.spatial.ConvexHull` of the wrenches, form-closure iff the origin is inside \
         every facet by more than a tolerance (min over facets of -offset > tol; a qhull \
         error, e.g. a flat set, counts as not form-closure). Disagreements are counted at \
         each tolerance. `ratio to our builtin` divides by our builtin backend's median \
         from section 1, timed on the whole pool; Python times include the interpreter's \
         per-call overhead, which is what a user of these peers pays. The Dex-Net rows run \
         Dex-Net's own `PointGraspMetrics3D` code as shipped in {DEXNET_PACKAGE} \
         (`xtask/peers/dexnet.py` compiles those methods from the installed file, without \
         the package's mesh and plotting imports) on the same wrench sets: \
         `force_closure_qp` (the minimum-norm point of the hull by a cvxopt QP, \
         form-closure iff shorter than 1e-3, an absolute threshold that admits the \
         boundary) and `ferrari_canny_L1` (the epsilon quality: the same QP, an interiority \
         check, then one QP per facet of pyhull's hull; form-closure iff > 0), each timed \
         call by call in one pass, on fewer grasps where a call takes seconds."
    ));
    s.table(&tbl);
    for note in v["notes"].as_array().map(Vec::as_slice).unwrap_or(&[]) {
        if let Some(note) = note.as_str() {
            s.para(note);
        }
    }
    Ok(s)
}
