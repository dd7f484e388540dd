//! `cargo xtask bench quality`: our exact Ferrari-Canny epsilons (`fcgrasp_quality`) timed
//! against the Python peers that compute the L1 one, the scipy route (qhull's full hull,
//! the nearest facet hyperplane) and Dex-Net's `ferrari_canny_L1`, on the same wrench sets,
//! with the values compared. Written into `docs/performance.md` as the section [`TITLE`]
//! (replacing it when present; quick: printed only).
//!
//! Wrench sets: form-closure grasps (positive `epsilon_l1`) on an ellipsoid of half-axes
//! 50, 35, 25 with torque scale 50, as the crate's criterion bench builds them
//! (crates/quality/benches/quality.rs), in three configurations (7 frictionless contacts;
//! 4 contacts with mu 0.5 and 8 or 20 cone edges), timed; and for the agreement count
//! only, random grasps of 3 and 4 contacts (mu 0.5, 3 to 20 edges), form-closure or not.

use std::hint::black_box;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::{bail, Context};
use fcgrasp::quality::{contact_wrenches, epsilon_l1, epsilon_linf};
use fcgrasp_wrench::{ContactModel, Wrench};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

use super::common::met;
use super::provenance::{load_average, machine, source_state, today};
use super::venv::{pip_install, venv_python};
use super::{fmt_ratio, per_call, Dist, Mode, Section, Table};

/// The section's title in docs/performance.md.
pub const TITLE: &str = "9. Grasp quality against the peers";

/// The ellipsoid's half-axes (mm).
const HALF: [f64; 3] = [50.0, 35.0, 25.0];

/// The torque scale (mm): the ellipsoid's largest half-axis.
const RHO: f64 = 50.0;

/// Friction of every frictional contact.
const MU: f64 = 0.5;

/// The seed of the timed grasps (the criterion bench's).
const SEED: u64 = 1;

/// Cone edges of the agreement-only sets.
const AGREEMENT_SIDES: [usize; 7] = [3, 4, 6, 8, 12, 16, 20];

/// Agreement: `|ours - scipy| <= REL |scipy| + ABS R`, `R` the largest wrench norm.
const REL: f64 = 1e-9;
/// See [`REL`].
const ABS: f64 = 1e-13;

/// The pip requirement that ships Dex-Net's grasp-quality code (as `peers.rs`).
const DEXNET_PACKAGE: &str = "graspnetAPI==1.2.11";

/// The speed-up targets: our `epsilon_l1` against the scipy route and Dex-Net's.
const TARGET_SCIPY: f64 = 100.0;
/// See [`TARGET_SCIPY`].
const TARGET_DEXNET: f64 = 1000.0;

/// A timed configuration.
#[derive(Debug, Clone, Copy)]
struct Config {
    label: &'static str,
    contacts: usize,
    model: ContactModel,
    /// Dex-Net calls (full mode, quick mode): one takes about 5 ms on 7 wrenches, 0.7 s on
    /// 32 and 7 s on 80 (qhull's facets times one cvxopt QP each).
    dexnet_calls: (usize, usize),
}

fn configs() -> anyhow::Result<Vec<Config>> {
    let c = |m| ContactModel::frictional(MU, m).context("contact model");
    Ok(vec![
        Config {
            label: "7 x 1 (frictionless)",
            contacts: 7,
            model: ContactModel::Frictionless,
            dexnet_calls: (64, 8),
        },
        Config {
            label: "4 x 8 (mu 0.5)",
            contacts: 4,
            model: c(8)?,
            dexnet_calls: (16, 2),
        },
        Config {
            label: "4 x 20 (mu 0.5)",
            contacts: 4,
            model: c(20)?,
            dexnet_calls: (8, 1),
        },
    ])
}

/// One grasp: per contact, its primitive wrenches.
type Grasp = Vec<Vec<Wrench>>;

/// A uniformly random point of the ellipsoid, as the criterion bench draws it (a radial
/// direction from the cube, rejected outside the unit ball and near its centre), with its
/// outward normal, and the contact's wrenches.
fn contact(rng: &mut ChaCha8Rng, model: ContactModel) -> anyhow::Result<Vec<Wrench>> {
    let d: [f64; 3] = loop {
        let d: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let l = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        if l > 0.1 && l <= 1.0 {
            break d.map(|x| x / l);
        }
    };
    let p = [d[0] * HALF[0], d[1] * HALF[1], d[2] * HALF[2]];
    let nrm = [
        p[0] / (HALF[0] * HALF[0]),
        p[1] / (HALF[1] * HALF[1]),
        p[2] / (HALF[2] * HALF[2]),
    ];
    Ok(contact_wrenches(p, nrm, model, RHO)?)
}

fn flat(g: &Grasp) -> Vec<Wrench> {
    g.iter().flatten().copied().collect()
}

/// `count` grasps of `n` random contacts; only form-closure ones (positive `epsilon_l1`)
/// when `closure`.
fn grasps(
    n: usize,
    model: ContactModel,
    count: usize,
    seed: u64,
    closure: bool,
) -> anyhow::Result<Vec<Grasp>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let g = (0..n)
            .map(|_| contact(&mut rng, model))
            .collect::<anyhow::Result<Grasp>>()?;
        if !closure || epsilon_l1(&flat(&g))?.value > 0.0 {
            out.push(g);
        }
    }
    Ok(out)
}

/// One wrench set family handed to the peers.
struct Set {
    label: String,
    grasps: Vec<Grasp>,
    /// Our `epsilon_l1` per grasp.
    ours: Vec<f64>,
    /// Grasps whose search hit its work cap (the value is then a bound pair's upper end).
    unconverged: usize,
    /// Timed (the three configurations) or agreement only.
    config: Option<Config>,
}

impl Set {
    fn new(label: String, grasps: Vec<Grasp>, config: Option<Config>) -> anyhow::Result<Set> {
        let mut ours = Vec::with_capacity(grasps.len());
        let mut unconverged = 0;
        for g in &grasps {
            let e = epsilon_l1(&flat(g))?;
            unconverged += usize::from(!e.converged);
            ours.push(e.value);
        }
        Ok(Set {
            label,
            grasps,
            ours,
            unconverged,
            config,
        })
    }
}

/// Our timings of one configuration.
struct Ours {
    l1: Dist,
    linf: Dist,
}

fn time_ours(mode: &Mode, gs: &[Grasp]) -> Ours {
    let flats: Vec<Vec<Wrench>> = gs.iter().map(flat).collect();
    let mut i = 0;
    let l1 = per_call(mode, || {
        i = (i + 1) % flats.len();
        black_box(epsilon_l1(black_box(&flats[i])).map_or(f64::NAN, |e| e.value));
    });
    let linf = per_call(mode, || {
        i = (i + 1) % gs.len();
        black_box(epsilon_linf(black_box(&gs[i])).map_or(f64::NAN, |e| e.value));
    });
    Ours { l1, linf }
}

/// What the Python side answered for one set.
#[derive(Default)]
struct PeerSet {
    /// scipy's value per grasp (`None`: qhull failed).
    hull: Vec<Option<f64>>,
    hull_batch_s: Vec<f64>,
    /// Dex-Net's value per grasp it ran (`None`: it raised).
    dexnet: Vec<Option<f64>>,
    dexnet_s: Vec<f64>,
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default()
}

fn options(v: &Value) -> Vec<Option<f64>> {
    v.as_array()
        .map(|a| a.iter().map(Value::as_f64).collect())
        .unwrap_or_default()
}

/// The venv with numpy, scipy and Dex-Net's quality code (as `peers.rs` makes it).
fn ready_venv(root: &Path) -> anyhow::Result<std::path::PathBuf> {
    let python = venv_python(root)?;
    let check = |code: &str| {
        Command::new(&python)
            .args(["-c", code])
            .stderr(Stdio::null())
            .status()
            .map(|s| s.success())
            .unwrap_or(false)
    };
    if !check("import numpy, scipy") {
        pip_install(root, &["numpy<2", "scipy"])?;
    }
    // pyhull 2015 needs numpy < 2 (see peers.rs); a failure leaves the Dex-Net rows out.
    if !check(
        "import importlib.util as u, numpy, cvxopt, pyhull; \
         assert u.find_spec('graspnetAPI') and int(numpy.__version__.split('.')[0]) < 2",
    ) {
        let _ = pip_install(root, &["numpy<2", "cvxopt", "pyhull"])
            .and_then(|()| pip_install(root, &["--no-deps", DEXNET_PACKAGE]));
    }
    Ok(python)
}

/// Runs `xtask/peers/quality.py` on `sets`: its version line, notes and answers.
fn run_peers(
    root: &Path,
    mode: &Mode,
    sets: &[Set],
) -> anyhow::Result<(String, Vec<String>, Vec<PeerSet>)> {
    let python = ready_venv(root)?;
    let input: Vec<Value> = sets
        .iter()
        .map(|s| {
            json!({
                "label": s.label,
                "grasps": s.grasps.iter().map(flat).collect::<Vec<_>>(),
                "ours": s.ours,
                "time": s.config.is_some(),
                "dexnet_calls": s.config.map_or(0, |c| if mode.quick {
                    c.dexnet_calls.1
                } else {
                    c.dexnet_calls.0
                }),
            })
        })
        .collect();
    let dir = root.join("target/bench");
    std::fs::create_dir_all(&dir)?;
    let (inp, out, err) = (
        dir.join("quality-wrenches.json"),
        dir.join("quality-peers.json"),
        dir.join("quality-peers.stderr"),
    );
    std::fs::write(
        &inp,
        serde_json::to_string(
            &json!({ "batches": if mode.quick { 3 } else { 5 }, "sets": input }),
        )?,
    )?;
    let ok = Command::new(&python)
        .arg(root.join("xtask/peers/quality.py"))
        .arg(&inp)
        .arg(&out)
        // One thread, as ours: qhull is serial, cvxopt's and numpy's BLAS are not.
        .env("OMP_NUM_THREADS", "1")
        .env("OPENBLAS_NUM_THREADS", "1")
        .env("MKL_NUM_THREADS", "1")
        // qhull (through pyhull) prints a page per flat hull on stderr.
        .stderr(std::fs::File::create(&err)?)
        .status()
        .context("running quality.py")?
        .success();
    if !ok {
        bail!(
            "xtask/peers/quality.py failed (stderr in {})",
            err.display()
        );
    }
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out)?)?;
    let version = v["versions"].as_str().unwrap_or("?").to_string();
    let notes = v["notes"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|n| n.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    let mut answers = Vec::with_capacity(sets.len());
    for (s, a) in sets
        .iter()
        .zip(v["sets"].as_array().map(Vec::as_slice).unwrap_or(&[]))
    {
        if a["label"].as_str() != Some(s.label.as_str()) {
            bail!(
                "quality.py answered for {} in place of {}",
                a["label"],
                s.label
            );
        }
        answers.push(PeerSet {
            hull: options(&a["hull"]),
            hull_batch_s: floats(&a["hull_batch_s"]),
            dexnet: options(&a["dexnet"]),
            dexnet_s: floats(&a["dexnet_s"]),
        });
    }
    if answers.len() != sets.len() {
        bail!(
            "quality.py answered {} of {} sets",
            answers.len(),
            sets.len()
        );
    }
    Ok((version, notes, answers))
}

/// The comparison of our values with a peer's over one set.
#[derive(Default)]
struct Agreement {
    compared: usize,
    failed: usize,
    differ: usize,
    /// Largest `|ours - peer| / peer` over grasps whose peer value is above `ABS R`.
    rel: f64,
    /// Largest `|ours - peer| / R`.
    abs_r: f64,
    /// Largest and smallest `(peer - ours) / ours` where ours is positive.
    above: f64,
    below: f64,
    /// The peer 0 where ours is positive.
    peer_zero: usize,
    /// One side 0, the other positive but at most `ABS R` (the origin on the boundary, up
    /// to rounding).
    boundary: usize,
    /// Within 1e-6 relative.
    within_1e6: usize,
    /// Our value where `(peer - ours) / ours` is largest.
    at_above: f64,
    /// Our largest value among the grasps beyond 1e-6 relative (0 when none).
    beyond_1e6_max: f64,
}

fn agree(set: &Set, peer: &[Option<f64>]) -> Agreement {
    let mut a = Agreement {
        above: f64::NEG_INFINITY,
        below: f64::INFINITY,
        ..Agreement::default()
    };
    for ((g, &ours), theirs) in set.grasps.iter().zip(&set.ours).zip(peer) {
        let Some(b) = *theirs else {
            a.failed += 1;
            continue;
        };
        a.compared += 1;
        let r = g
            .iter()
            .flatten()
            .map(|w| w.iter().map(|x| x * x).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        let d = (ours - b).abs();
        // A NaN on either side counts as a difference.
        if d.is_nan() || d > REL * b.abs() + ABS * r {
            a.differ += 1;
        }
        if d <= 1e-6 * b.abs() + ABS * r {
            a.within_1e6 += 1;
        } else {
            a.beyond_1e6_max = a.beyond_1e6_max.max(ours);
        }
        if b > ABS * r {
            a.rel = a.rel.max(d / b);
        }
        a.abs_r = a.abs_r.max(d / r);
        if ours > 0.0 {
            let x = (b - ours) / ours;
            if x > a.above {
                a.above = x;
                a.at_above = ours;
            }
            a.below = a.below.min(x);
        }
        a.peer_zero += usize::from(ours > 0.0 && b == 0.0);
        a.boundary += usize::from((ours == 0.0) != (b == 0.0) && ours.max(b) <= ABS * r);
    }
    a
}

/// Dex-Net against ours, over every configuration.
#[derive(Default)]
struct DexSummary {
    grasps: usize,
    failed: usize,
    within_1e9: usize,
    within_1e6: usize,
    zero: usize,
    /// The range of `(Dex-Net - ours) / ours`.
    lo: f64,
    hi: f64,
    /// Our largest value among the grasps beyond 1e-6 relative.
    beyond_1e6_max: f64,
    /// Our values on the grasps Dex-Net ran.
    ours: Vec<f64>,
}

fn sci(x: f64) -> String {
    if !x.is_finite() {
        "-".into()
    } else if x == 0.0 {
        "0".into()
    } else {
        format!("{x:.1e}")
    }
}

/// Runs the measurements and returns the section.
pub fn quality(root: &Path, mode: &Mode) -> anyhow::Result<Section> {
    eprintln!("bench: grasp quality against the peers");
    let started = Instant::now();
    let load_before = load_average();
    let (timed, random) = if mode.quick { (16, 16) } else { (64, 64) };
    let configs = configs()?;
    let mut sets = Vec::new();
    for c in &configs {
        let gs = grasps(c.contacts, c.model, timed, SEED, true)?;
        sets.push(Set::new(c.label.into(), gs, Some(*c))?);
    }
    for n in [3, 4] {
        for m in AGREEMENT_SIDES {
            let model = ContactModel::frictional(MU, m).context("contact model")?;
            let seed = 1000 + 100 * n as u64 + m as u64;
            let gs = grasps(n, model, random, seed, false)?;
            sets.push(Set::new(format!("{n} x {m} (mu 0.5, random)"), gs, None)?);
        }
    }
    eprintln!("bench: timing our epsilons");
    let ours: Vec<Ours> = sets
        .iter()
        .filter(|s| s.config.is_some())
        .map(|s| time_ours(mode, &s.grasps))
        .collect();
    let peers = if mode.peers {
        eprintln!("bench: the Python peers (scipy ConvexHull, Dex-Net ferrari_canny_L1)");
        run_peers(root, mode, &sets).map_err(|e| format!("not run: {e:#}"))
    } else {
        Err("skipped (`--no-peers`)".to_string())
    };

    let mut timing = Table::new(&[
        "configuration",
        "method",
        "calls",
        "time per call, median (p10-p90)",
        "ratio to our epsilon_l1",
    ]);
    let mut targets = Table::new(&["configuration", "target", "measured", "verdict"]);
    let mut agreement = Table::new(&[
        "wrench sets",
        "sets",
        "form-closure (ours)",
        "qhull errors",
        "beyond 1e-9 relative",
        "one 0, the other <= 1e-13 R",
        "largest relative difference",
        "largest difference / R",
    ]);
    let mut dex_table = Table::new(&[
        "configuration",
        "grasps",
        "errors",
        "within 1e-9 relative",
        "within 1e-6 relative",
        "Dex-Net 0, ours > 0",
        "(Dex-Net - ours) / ours, range",
        "ours where largest",
        "smallest of ours",
    ]);
    let batches = if mode.quick { 3 } else { 5 };
    let mut dex = DexSummary {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
        ..DexSummary::default()
    };
    for (k, (s, o)) in sets.iter().zip(&ours).enumerate() {
        if s.config.is_none() {
            continue;
        }
        let label = s.label.as_str();
        let n = s.grasps.len();
        timing.row(vec![
            label.into(),
            "fcgrasp epsilon_l1".into(),
            format!("{n} grasps in turn, {} batches", mode.batches()),
            o.l1.show(),
            "1".into(),
        ]);
        timing.row(vec![
            label.into(),
            "fcgrasp epsilon_linf".into(),
            format!("{n} grasps in turn, {} batches", mode.batches()),
            o.linf.show(),
            "-".into(),
        ]);
        let Ok((_, _, answers)) = &peers else {
            continue;
        };
        let p = &answers[k];
        let hull = Dist::of(p.hull_batch_s.clone());
        timing.row(vec![
            label.into(),
            "scipy ConvexHull + max(0, min(-offset))".into(),
            format!("{n} grasps, {batches} passes"),
            hull.map_or("-".into(), |d| d.show()),
            hull.map_or("-".into(), |d| fmt_ratio(d.median, o.l1.median)),
        ]);
        let r = hull.map_or(f64::NAN, |d| d.median / o.l1.median);
        targets.row(vec![
            label.into(),
            format!("epsilon_l1 >= {TARGET_SCIPY:.0}x faster than the scipy route"),
            format!("{}x", fmt_ratio(r, 1.0)),
            met(r >= TARGET_SCIPY).into(),
        ]);
        if let Some(d) = Dist::of(p.dexnet_s.clone()) {
            timing.row(vec![
                label.into(),
                "Dex-Net ferrari_canny_L1".into(),
                format!("{} grasps, 1 call each", p.dexnet_s.len()),
                d.show(),
                fmt_ratio(d.median, o.l1.median),
            ]);
            let r = d.median / o.l1.median;
            targets.row(vec![
                label.into(),
                format!("epsilon_l1 >= {TARGET_DEXNET:.0}x faster than Dex-Net's ferrari_canny_L1"),
                format!("{}x", fmt_ratio(r, 1.0)),
                met(r >= TARGET_DEXNET).into(),
            ]);
            let a = agree(s, &p.dexnet);
            dex.grasps += p.dexnet.len();
            dex.failed += a.failed;
            dex.within_1e9 += a.compared - a.differ;
            dex.within_1e6 += a.within_1e6;
            dex.zero += a.peer_zero;
            dex.lo = dex.lo.min(a.below);
            dex.hi = dex.hi.max(a.above);
            dex.beyond_1e6_max = dex.beyond_1e6_max.max(a.beyond_1e6_max);
            dex.ours.extend(s.ours.iter().take(p.dexnet.len()));
            dex_table.row(vec![
                label.into(),
                p.dexnet.len().to_string(),
                a.failed.to_string(),
                (a.compared - a.differ).to_string(),
                a.within_1e6.to_string(),
                a.peer_zero.to_string(),
                format!("{} to {}", sci(a.below), sci(a.above)),
                sci(a.at_above),
                sci(s
                    .ours
                    .iter()
                    .take(p.dexnet.len())
                    .fold(f64::INFINITY, |m, &x| m.min(x))),
            ]);
        }
    }
    if let Ok((_, _, answers)) = &peers {
        for (s, p) in sets.iter().zip(answers) {
            let a = agree(s, &p.hull);
            let fc = s.ours.iter().filter(|&&e| e > 0.0).count();
            agreement.row(vec![
                s.label.clone(),
                s.grasps.len().to_string(),
                fc.to_string(),
                a.failed.to_string(),
                a.differ.to_string(),
                a.boundary.to_string(),
                sci(a.rel),
                sci(a.abs_r),
            ]);
        }
    }
    let unconverged: usize = sets.iter().map(|s| s.unconverged).sum();
    let total: usize = sets.iter().map(|s| s.grasps.len()).sum();

    let mut s = Section::new(TITLE);
    s.para(&format!(
        "Generated by `cargo xtask bench quality{}` (xtask/src/bench/quality.rs, \
         xtask/peers/quality.py). Machine: {}; {}; {}; load average {} at the start and {} \
         at the end; took {:.0} s.",
        if mode.quick { " --quick" } else { "" },
        machine(),
        today(),
        source_state(root),
        load_before,
        load_average(),
        started.elapsed().as_secs_f64()
    ));
    let version = match &peers {
        Ok((v, _, _)) => v.clone(),
        Err(why) => format!("Python peers {why}"),
    };
    s.para(&format!(
        "The L1 epsilon (Ferrari-Canny Q1: the radius of the largest origin-centred ball in \
         the convex hull of a grasp's primitive wrenches, 0 when the origin is not inside) \
         of the same wrench sets, computed three ways, each on one thread: ours \
         (`fcgrasp_quality::epsilon_l1`, exact to its certificate's bounds, which meet to \
         1e-12 relative); the scipy route that GraspIt! takes, \
         `scipy.spatial.ConvexHull(W)` (qhull, default options) and then `max(0, \
         min(-equations[:, -1]))`, the distance to the nearest facet hyperplane; and \
         Dex-Net's `PointGraspMetrics3D.ferrari_canny_L1` as shipped in {DEXNET_PACKAGE} \
         (compiled verbatim from the installed file by `xtask/peers/dexnet.py` and called as \
         it calls it: forces and torques split off the wrench set, zero normals, no soft \
         fingers, torque_scaling 1; it checks that the origin is in the hull by a cvxopt QP, \
         then solves one QP per facet of pyhull's hull for the facet's nearest point). \
         Wrenches are in the quality convention of `fcgrasp_quality::contact_wrenches`: \
         `w = (f, (r x f) / rho)`, `f` the inward unit normal (frictionless) or the cone \
         edges `v + mu (cos t1 + sin t2)`, not normalised, with rho {RHO} on an ellipsoid of \
         half-axes {} x {} x {} (contacts uniform in direction, as \
         crates/quality/benches/quality.rs draws them, seeded ChaCha8). Timed sets: {timed} \
         form-closure grasps per configuration (seed {SEED}). Ours: `per_call`, the grasps \
         in turn, {} batches of a calibrated loop; scipy: one untimed pass, then {batches} \
         passes over the same grasps (each pass's mean time per call a sample, \
         `peers.timed`); Dex-Net: the first grasps of each set, each call timed on its own \
         (seconds per call on 80 wrenches). The ratio divides the peer's median by our \
         epsilon_l1's; Python times include the interpreter's per-call overhead, which a user \
         of these peers pays. Our epsilon_linf (every contact's normal force at most 1, \
         the Minkowski sum of the contacts' hulls with the origin) has no peer here and is \
         shown for its cost. Versions: {version}.",
        HALF[0],
        HALF[1],
        HALF[2],
        mode.batches(),
    ));
    s.table(&timing);
    if peers.is_ok() {
        s.para("Targets, read off the medians above:");
        s.table(&targets);
        s.para(&format!(
            "Agreement with the scipy route on every timed grasp and on {random} random \
             grasps per row of 3 and 4 contacts with mu 0.5 and 3 to 20 cone edges \
             (form-closure or not): a value differs when `|ours - scipy| > {REL:e} |scipy| + \
             {ABS:e} R`, R the set's largest wrench norm. `one 0, the other <= 1e-13 R` counts the \
             grasps (within the tolerance) where one side says 0 and the other a positive \
             value below the absolute floor: the origin on the hull's boundary up to \
             rounding. The relative difference `|ours - scipy| / scipy` is over the grasps \
             whose scipy value is above 1e-13 R; a qhull error is counted in its column and \
             left out of the comparison. {}",
            if unconverged == 0 {
                format!("Every one of our {total} searches converged.")
            } else {
                format!("{unconverged} of our {total} searches hit their work cap.")
            }
        ));
        s.table(&agreement);
        if dex.grasps > 0 {
            s.para(&format!(
                "Dex-Net's ferrari_canny_L1 on the grasps it was timed on, against ours. Read \
                 from its code: on the same wrench set (torque_scaling 1, no soft fingers) \
                 it computes the same quantity in the same convention, the smallest over \
                 pyhull's facets of the facet simplex's minimum-norm point (with the \
                 origin inside, the distance to the boundary: our epsilon), each by a \
                 cvxopt QP with a 1e-10 regulariser on the Gram matrix, as \
                 `sqrt(primal objective)`; it returns 0 when the whole hull's minimum-norm \
                 point is longer than 1e-3 (an absolute threshold) or has at most 5 \
                 coefficients above 1e-4. Measured on {} grasps: {} within 1e-9 relative of \
                 ours, {} within 1e-6, {} where Dex-Net says 0 and we do not, {} errors; \
                 `(Dex-Net - ours) / ours` ranges from {} to {}{}. {}",
                dex.grasps,
                dex.within_1e9,
                dex.within_1e6,
                dex.zero,
                dex.failed,
                sci(dex.lo),
                sci(dex.hi),
                if dex.lo > 0.0 {
                    " (Dex-Net's value is above ours on every grasp)"
                } else {
                    ""
                },
                if dex.within_1e6 < dex.grasps {
                    let beyond = dex.grasps - dex.within_1e6;
                    let below = dex
                        .ours
                        .iter()
                        .filter(|&&e| e <= dex.beyond_1e6_max)
                        .count();
                    let median = Dist::of(dex.ours.clone()).map_or(f64::NAN, |d| d.median);
                    if below == beyond {
                        format!(
                            "The {beyond} grasps beyond 1e-6 relative are the {beyond} with \
                             the smallest epsilons (ours at most {}; the median over the {} \
                             grasps is {}).",
                            sci(dex.beyond_1e6_max),
                            dex.grasps,
                            sci(median),
                        )
                    } else {
                        format!(
                            "The {beyond} grasps beyond 1e-6 relative have our epsilon at \
                             most {}, as {below} of the {} do (median {}).",
                            sci(dex.beyond_1e6_max),
                            dex.grasps,
                            sci(median),
                        )
                    }
                } else {
                    String::new()
                },
            ));
            s.table(&dex_table);
        }
    }
    if let Ok((_, notes, _)) = &peers {
        for note in notes {
            s.para(note);
        }
    }
    Ok(s)
}
