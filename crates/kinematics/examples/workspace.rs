//! Writes a finger's sampled reachable workspace (thesis Fig. 5.27) for plotting.
//!
//! ```text
//! cargo run --release -p fcgrasp-kinematics --example workspace -- HAND FINGER OUT.(csv|ply) [COUNT] [TIP,TIP,...]
//! cargo run --release -p fcgrasp-kinematics --example workspace -- yaskawa 0 /tmp/f0.ply 20000
//! ```
//!
//! `HAND` is `yaskawa`, a hand file or a URDF (then the fingertip links are the last
//! argument). Points are in the object frame, the hand's units.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fs::File;
use std::io::BufWriter;

use fcgrasp_kinematics::workspace::{write_csv, write_ply};
use fcgrasp_kinematics::{Hand, LoadOptions, Sampling, WorkspaceSummary};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [hand, finger, out, rest @ ..] = args.as_slice() else {
        eprintln!("usage: workspace HAND FINGER OUT.(csv|ply) [COUNT] [TIP,TIP,...]");
        std::process::exit(2);
    };
    let count = rest
        .first()
        .map_or(20_000, |c| c.parse().expect("COUNT is a number"));
    let options = LoadOptions {
        fingertips: rest
            .get(1)
            .map(|t| t.split(',').map(String::from).collect())
            .unwrap_or_default(),
        ..LoadOptions::default()
    };
    let hand = Hand::load(hand, &options).unwrap_or_else(|e| panic!("{e}"));
    let finger: usize = finger.parse().expect("FINGER is an index");
    let points = hand
        .workspace(finger, Sampling::Random { count, seed: 0 })
        .unwrap_or_else(|e| panic!("{e}"));
    let w = BufWriter::new(File::create(out).unwrap());
    if out.ends_with(".csv") {
        write_csv(w, &points).unwrap();
    } else {
        write_ply(w, &points).unwrap();
    }
    let s = WorkspaceSummary::of(&points).unwrap();
    println!(
        "{} points ({}): x [{:.2}, {:.2}] y [{:.2}, {:.2}] z [{:.2}, {:.2}] -> {out}",
        s.count,
        hand.units(),
        s.min[0],
        s.max[0],
        s.min[1],
        s.max[1],
        s.min[2],
        s.max[2]
    );
}
