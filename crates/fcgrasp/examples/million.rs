#![allow(clippy::unwrap_used, clippy::expect_used)]
//! A 1,000,000-point cloud loads and plans with bounded memory (issue 8).
//!
//! Writes a seeded cloud on the ellipsoid `(x/a)^2 + (y/b)^2 + (z/c)^2 = 1` (a, b, c =
//! 1.0, 0.7, 0.5; a Fibonacci lattice with seeded jitter, exact outward normals) as a text
//! file `x y z nx ny nz` in a temporary directory, loads it as the CLI loads
//! `fcgrasp plan FILE --neighbors knn:4`, and plans three frictional fingers (mu = 0.5,
//! 8-sided cones) with a 60 s time limit.
//!
//! ```text
//! cargo build --release -p fcgrasp --example million
//! /usr/bin/time -v target/release/examples/million [POINTS] [SEED]
//! ```
//! docs/reliability.md records the peak resident memory and the times.

use std::io::{BufWriter, Write};
use std::time::{Duration, Instant};

use fcgrasp::geometry::{LoadOptions, NeighborChoice};
use fcgrasp::wrench::ContactModel;
use fcgrasp::{ObjectSource, Planner};
use proptest::prelude::Rng;
use proptest::test_runner::{RngAlgorithm, TestRng};

/// The ellipsoid's semi-axes.
const AXES: [f64; 3] = [1.0, 0.7, 0.5];
/// Jitter of the lattice angles, as a fraction of the lattice spacing.
const JITTER: f64 = 0.25;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map_or(Ok(1_000_000), |s| s.parse())?;
    let seed: u64 = args.next().map_or(Ok(0), |s| s.parse())?;

    let dir = std::env::temp_dir().join(format!("fcgrasp-million-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let path = dir.join("ellipsoid.txt");

    let t = Instant::now();
    let mut seed_bytes = [0u8; 32];
    seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let mut rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes);
    let mut unit = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let [a, b, c] = AXES;
    let mut out = BufWriter::new(std::fs::File::create(&path)?);
    for i in 0..n {
        let z = (1.0 - 2.0 * (i as f64 + 0.5 + JITTER * unit()) / n as f64).clamp(-1.0, 1.0);
        let r = (1.0 - z * z).sqrt();
        let phi = golden * (i as f64 + JITTER * unit());
        let p = [a * r * phi.cos(), b * r * phi.sin(), c * z];
        let nrm = [p[0] / (a * a), p[1] / (b * b), p[2] / (c * c)];
        writeln!(
            out,
            "{} {} {} {} {} {}",
            p[0], p[1], p[2], nrm[0], nrm[1], nrm[2]
        )?;
    }
    out.flush()?;
    drop(out);
    let bytes = std::fs::metadata(&path)?.len();
    println!(
        "wrote {n} points ({:.1} MB) in {:.2} s",
        bytes as f64 / 1e6,
        t.elapsed().as_secs_f64()
    );

    let t = Instant::now();
    let source: ObjectSource = path.to_string_lossy().parse()?;
    let options = LoadOptions {
        neighbors: NeighborChoice::Knn(4),
        ..LoadOptions::default()
    };
    let set = source.load(&options, seed)?.set;
    println!(
        "loaded {} points (knn:4) in {:.2} s",
        set.len(),
        t.elapsed().as_secs_f64()
    );

    let t = Instant::now();
    let plan = Planner::new(set)
        .contact_model(ContactModel::frictional(0.5, 8)?)
        .fingers(Some(3))
        .seed(seed)
        .record_trace(false)
        .time_limit(Some(Duration::from_secs(60)))
        .plan()?;
    println!(
        "planned in {:.2} s: {:?}, grasp {:?}, {} nodes, {} closure tests",
        t.elapsed().as_secs_f64(),
        plan.status,
        plan.grasp,
        plan.nodes_expanded,
        plan.fc_tests
    );
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}
