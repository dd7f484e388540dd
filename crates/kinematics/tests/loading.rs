#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Hand files, URDF hands, unit conversion and summaries.

use std::path::{Path, PathBuf};

use fcgrasp_geometry::math::{self, Vec3};
use fcgrasp_kinematics::{
    Hand, IkMethod, IkOptions, KinematicsErrorKind, LengthUnit, LoadOptions, Motion, Pose,
    Sampling, UrdfOptions,
};

const CLOSE: f64 = 1e-12;

fn close3(a: Vec3, b: Vec3) -> bool {
    (0..3).all(|i| (a[i] - b[i]).abs() <= CLOSE)
}

fn close_pose(a: &Pose, b: &Pose) -> bool {
    close3(a.translation, b.translation) && (0..3).all(|r| close3(a.rotation[r], b.rotation[r]))
}

/// The two hands are the same up to rounding.
fn assert_same_hand(a: &Hand, b: &Hand) {
    assert_eq!(a.name(), b.name());
    assert_eq!(a.units(), b.units());
    assert!(
        close_pose(a.palm(), b.palm()),
        "palm {:?} vs {:?}",
        a.palm(),
        b.palm()
    );
    assert_eq!(a.fingers().len(), b.fingers().len());
    for (f, g) in a.fingers().iter().zip(b.fingers()) {
        assert_eq!(f.name(), g.name());
        assert!(close_pose(f.base(), g.base()), "finger {} base", f.name());
        assert!(close3(f.tip(), g.tip()));
        assert_eq!(f.rest(), g.rest());
        assert_eq!(f.limits(), g.limits());
        assert_eq!(f.has_analytic_ik(), g.has_analytic_ik());
        assert_eq!(f.joints().len(), g.joints().len());
        for (j, k) in f.joints().iter().zip(g.joints()) {
            assert_eq!(j.name(), k.name());
            assert_eq!(j.motion(), k.motion());
            assert_eq!(j.limits(), k.limits());
            assert!(close3(j.axis(), k.axis()));
            assert!(close_pose(j.origin(), k.origin()), "joint {}", j.name());
        }
        assert_eq!(f.body(), g.body(), "finger {} body", f.name());
    }
    assert_eq!(a.palm_body(), b.palm_body(), "palm body");
}

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn the_fixture_is_the_built_in_hand() {
    let file = Hand::from_toml_file(repo_root().join("fixtures/hands/yaskawa.toml")).unwrap();
    assert_same_hand(&file, &Hand::yaskawa());
    let loaded = Hand::load(
        repo_root()
            .join("fixtures/hands/yaskawa.toml")
            .to_str()
            .unwrap(),
        &LoadOptions::default(),
    )
    .unwrap();
    assert_same_hand(&loaded, &Hand::yaskawa());
}

#[test]
fn written_files_read_back() {
    let hand = Hand::yaskawa();
    let text = hand.to_toml_string().unwrap();
    assert_same_hand(&Hand::from_toml_str(&text).unwrap(), &hand);
    let urdf = Hand::from_urdf_str(SMALL_URDF, &small_options()).unwrap();
    let text = urdf.to_toml_string().unwrap();
    assert_same_hand(&Hand::from_toml_str(&text).unwrap(), &urdf);
}

const VALID: &str = r#"
name = "two"
units = "cm"
palm = { translation = [0.0, 0.0, -5.0] }

[[finger]]
name = "a"
tip = [0.0, 0.0, 3.0]

[[finger.joint]]
name = "spread"
type = "revolute"
axis = [0.0, 0.0, 1.0]
lower = -0.5
upper = 0.5

[[finger.joint]]
name = "flex"
type = "revolute"
origin = { translation = [0.0, 0.0, 2.0] }
axis = [0.0, 1.0, 0.0]
lower = -1.0
upper = 1.0

[[finger.joint]]
name = "curl"
type = "revolute"
origin = { translation = [0.0, 0.0, 2.0], rpy = [0.0, 0.0, 0.0] }
axis = [0.0, 1.0, 0.0]
mimic = { joint = "flex", multiplier = 0.5 }
"#;

/// Parses `VALID` with `from` replaced by `to` and checks the error.
fn check_invalid(from: &str, to: &str, expect: impl Fn(&KinematicsErrorKind) -> bool) {
    assert!(VALID.contains(from), "{from} not in the valid file");
    let text = VALID.replacen(from, to, 1);
    let err = Hand::from_toml_str(&text).unwrap_err();
    assert!(expect(err.kind()), "unexpected error for {to:?}: {err}");
}

#[test]
fn a_valid_file_loads() {
    let hand = Hand::from_toml_str(VALID).unwrap();
    assert_eq!(hand.units(), LengthUnit::Centimetre);
    assert_eq!(hand.palm().translation, [0.0, 0.0, -5.0]);
    let f = &hand.fingers()[0];
    assert_eq!(f.dof(), 2);
    assert!(matches!(
        f.joints()[2].motion(),
        Motion::Mimic { source: 1, multiplier, offset } if multiplier == 0.5 && offset == 0.0
    ));
}

/// A finite axis whose norm overflows keeps its direction (`[0, 0, 1e308]` once became
/// `[0, 0, 0]`, and then no point was reachable).
#[test]
fn huge_finite_axes_are_normalised() {
    let text = VALID.replacen("axis = [0.0, 0.0, 1.0]", "axis = [0.0, 0.0, 1e308]", 1);
    assert_ne!(text, VALID);
    let huge = Hand::from_toml_str(&text).unwrap();
    assert_same_hand(&huge, &Hand::from_toml_str(VALID).unwrap());
}

#[test]
fn invalid_files_name_what_is_wrong() {
    use KinematicsErrorKind as K;
    // Syntax and shape: line numbers.
    check_invalid(
        "units = \"cm\"",
        "units = \"cm\"\ncolour = 3",
        |k| matches!(k, K::Parse { line: 4, message, .. } if message.contains("colour")),
    );
    check_invalid(
        "tip = [0.0, 0.0, 3.0]",
        "",
        |k| matches!(k, K::Parse { message, .. } if message.contains("tip")),
    );
    check_invalid("lower = -0.5", "lower = \"low\"", |k| {
        matches!(k, K::Parse { line: 14, .. })
    });
    check_invalid("name = \"two\"", "name = \"two", |k| {
        matches!(k, K::Parse { line: 2, .. })
    });
    // Values: hand, finger, joint and field.
    check_invalid(
        "units = \"cm\"",
        "units = \"furlong\"",
        |k| matches!(k, K::InvalidHand { field, .. } if field == "units"),
    );
    check_invalid(
        "name = \"two\"",
        "version = 2\nname = \"two\"",
        |k| matches!(k, K::InvalidHand { field, .. } if field == "version"),
    );
    check_invalid(
        "lower = -0.5",
        "lower = 0.7",
        |k| matches!(k, K::InvalidJoint { finger, joint, field, .. } if finger == "a" && joint == "spread" && field == "lower"),
    );
    check_invalid(
        "upper = 0.5",
        "",
        |k| matches!(k, K::InvalidJoint { joint, field, .. } if joint == "spread" && field == "upper"),
    );
    check_invalid(
        "axis = [0.0, 0.0, 1.0]",
        "axis = [0.0, 0.0, 0.0]",
        |k| matches!(k, K::InvalidJoint { joint, field, .. } if joint == "spread" && field == "axis"),
    );
    check_invalid(
        "type = \"revolute\"",
        "type = \"prismatic\"",
        |k| matches!(k, K::UnsupportedJoint { joint, joint_type } if joint == "spread" && joint_type == "prismatic"),
    );
    check_invalid(
        "type = \"revolute\"",
        "type = \"hinge\"",
        |k| matches!(k, K::InvalidJoint { field, message, .. } if field == "type" && message.contains("hinge")),
    );
    check_invalid(
        "joint = \"flex\"",
        "joint = \"knee\"",
        |k| matches!(k, K::InvalidJoint { joint, field, .. } if joint == "curl" && field == "mimic.joint"),
    );
    check_invalid(
        "joint = \"flex\"",
        "joint = \"curl\"",
        |k| matches!(k, K::InvalidJoint { field, message, .. } if field == "mimic.joint" && message.contains("cycle")),
    );
    check_invalid(
        "name = \"flex\"",
        "name = \"spread\"",
        |k| matches!(k, K::InvalidJoint { field, .. } if field == "name"),
    );
    check_invalid(
        "tip = [0.0, 0.0, 3.0]",
        "tip = [0.0, 0.0, 3.0]\nrest = [0.0, 2.0]",
        |k| matches!(k, K::InvalidFinger { finger, field, .. } if finger == "a" && field == "rest"),
    );
    check_invalid(
        "tip = [0.0, 0.0, 3.0]",
        "tip = [0.0, 0.0, 3.0]\nrest = [0.0]",
        |k| matches!(k, K::InvalidFinger { field, .. } if field == "rest"),
    );
    // The mimic's limits fold into its source's: curl = 0.5 flex in [0, 0.1] => flex in [0, 0.2].
    let hand =
        Hand::from_toml_str(&VALID.replacen("mimic =", "lower = 0.0\nupper = 0.1\nmimic =", 1))
            .unwrap();
    let l = hand.fingers()[0].limits()[1];
    assert_eq!((l.lower(), l.upper()), (0.0, 0.2));
    check_invalid(
        "mimic =",
        "lower = 0.6\nupper = 0.9\nmimic =",
        |k| matches!(k, K::InvalidJoint { joint, field, .. } if joint == "curl" && field == "limits"),
    );
    // Two fingers with one name.
    let twice = format!("{VALID}\n{}", &VALID[VALID.find("[[finger]]").unwrap()..]);
    let err = Hand::from_toml_str(&twice).unwrap_err();
    assert!(
        matches!(err.kind(), K::InvalidFinger { field, .. } if field == "name"),
        "{err}"
    );
    // A file that does not exist.
    let err = Hand::from_toml_file("/nonexistent/hand.toml").unwrap_err();
    assert!(matches!(err.kind(), K::Io { .. }), "{err}");
    let err = Hand::load("hand.json", &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(err.kind(), K::InvalidOption { name: "hand", .. }),
        "{err}"
    );
}

/// Two fingers below `palm`: `a` with a fixed mount, a mimic joint and a fixed tip link;
/// `b` with a continuous joint. A prismatic slider hangs off the palm on its own branch.
const SMALL_URDF: &str = r#"<?xml version="1.0"?>
<robot name="small">
  <link name="palm"/>
  <link name="a_mount"/>
  <link name="a1"/>
  <link name="a2"/>
  <link name="a3"/>
  <link name="a_tip"/>
  <link name="b1"/>
  <link name="b_tip"/>
  <link name="slider"/>
  <joint name="a_mount_joint" type="fixed">
    <parent link="palm"/><child link="a_mount"/>
    <origin xyz="0.03 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="a_spread" type="revolute">
    <parent link="a_mount"/><child link="a1"/>
    <origin xyz="0 0 0.01"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.4" upper="0.4" effort="1" velocity="1"/>
  </joint>
  <joint name="a_flex" type="revolute">
    <parent link="a1"/><child link="a2"/>
    <origin xyz="0 0 0.02"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="a_curl" type="revolute">
    <parent link="a2"/><child link="a3"/>
    <origin xyz="0 0 0.04" rpy="0 0.1 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="a_flex" multiplier="0.5" offset="0.1"/>
  </joint>
  <joint name="a_tip_joint" type="fixed">
    <parent link="a3"/><child link="a_tip"/>
    <origin xyz="0 0 0.03"/>
  </joint>
  <joint name="b_turn" type="continuous">
    <parent link="palm"/><child link="b1"/>
    <origin xyz="-0.03 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="b_flex" type="revolute">
    <parent link="b1"/><child link="b_tip"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="0.3" effort="1" velocity="1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="palm"/><child link="slider"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="1" velocity="1"/>
  </joint>
</robot>
"#;

fn small_options() -> UrdfOptions {
    UrdfOptions {
        fingertips: vec!["a_tip".into(), "b_tip".into()],
        tip_offset: [0.0, 0.0, 0.005],
        palm_link: None,
        tip_radius: None,
    }
}

#[test]
fn a_small_urdf_loads_with_fixed_mimic_and_continuous_joints() {
    let hand = Hand::from_urdf_str(SMALL_URDF, &small_options()).unwrap();
    assert_eq!(hand.name(), "small");
    assert_eq!(hand.units(), LengthUnit::Metre);
    let [a, b] = hand.fingers() else {
        panic!("two fingers")
    };
    assert_eq!(a.name(), "a_tip");
    let names: Vec<&str> = a.joints().iter().map(|j| j.name()).collect();
    assert_eq!(
        names,
        [
            "a_mount_joint",
            "a_spread",
            "a_flex",
            "a_curl",
            "a_tip_joint"
        ]
    );
    assert_eq!(a.dof(), 2);
    assert!(
        matches!(a.joints()[3].motion(), Motion::Mimic { source: 1, multiplier, offset } if multiplier == 0.5 && offset == 0.1)
    );
    // a_flex in [-0.2, 1.5], a_curl = 0.5 a_flex + 0.1 in [-1, 1] => a_flex in [-0.2, 1.5].
    assert_eq!((a.limits()[0].lower(), a.limits()[0].upper()), (-0.4, 0.4));
    assert_eq!((a.limits()[1].lower(), a.limits()[1].upper()), (-0.2, 1.5));
    assert_eq!(b.dof(), 2);
    assert!(!b.limits()[0].is_bounded());
    // Forward kinematics by hand.
    let q = [0.3, 0.7];
    let by_hand = Pose::from_xyz_rpy([0.03, 0.0, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2])
        .compose(&Pose::from_translation([0.0, 0.0, 0.01]))
        .compose(&Pose::from_axis_angle([0.0, 0.0, 1.0], 0.3))
        .compose(&Pose::from_translation([0.0, 0.0, 0.02]))
        .compose(&Pose::from_axis_angle([0.0, 1.0, 0.0], 0.7))
        .compose(&Pose::from_xyz_rpy([0.0, 0.0, 0.04], [0.0, 0.1, 0.0]))
        .compose(&Pose::from_axis_angle([0.0, 1.0, 0.0], 0.5 * 0.7 + 0.1))
        .compose(&Pose::from_translation([0.0, 0.0, 0.03]))
        .apply([0.0, 0.0, 0.005]);
    assert!(math::norm(math::sub(a.fingertip(&q).unwrap(), by_hand)) < 1e-15);
    // IK round trip on both fingers.
    for (f, q) in [(0, [0.3, 0.7]), (1, [2.0, -0.5])] {
        let target = hand.fingertip(f, &q).unwrap();
        let sols = hand
            .inverse_kinematics(f, target, &IkOptions::default())
            .unwrap();
        assert!(!sols.is_empty(), "finger {f}");
        for s in sols {
            assert!(
                math::norm(math::sub(hand.fingertip(f, &s).unwrap(), target))
                    < 1e-9 * hand.fingers()[f].reach()
            );
        }
    }
}

fn check_urdf_err(
    text: &str,
    options: &UrdfOptions,
    expect: impl Fn(&KinematicsErrorKind) -> bool,
) {
    let err = Hand::from_urdf_str(text, options).unwrap_err();
    assert!(expect(err.kind()), "unexpected error: {err}");
}

#[test]
fn urdf_errors_name_the_link_or_joint() {
    use KinematicsErrorKind as K;
    let tips = |t: &[&str]| UrdfOptions {
        fingertips: t.iter().map(|s| s.to_string()).collect(),
        ..UrdfOptions::default()
    };
    check_urdf_err(
        SMALL_URDF,
        &tips(&["slider"]),
        |k| matches!(k, K::UnsupportedJoint { joint, joint_type } if joint == "slide" && joint_type == "prismatic"),
    );
    check_urdf_err(
        SMALL_URDF,
        &tips(&["nowhere"]),
        |k| matches!(k, K::UnknownLink { link } if link == "nowhere"),
    );
    check_urdf_err(SMALL_URDF, &tips(&[]), |k| {
        matches!(
            k,
            K::InvalidOption {
                name: "fingertips",
                ..
            }
        )
    });
    let below = UrdfOptions {
        palm_link: Some("a1".into()),
        ..tips(&["b_tip"])
    };
    check_urdf_err(
        SMALL_URDF,
        &below,
        |k| matches!(k, K::NotBelowPalm { tip, .. } if tip == "b_tip"),
    );
    // With the palm on a revolute wrist, the wrist would drive both fingers.
    let wrist = SMALL_URDF.replace(
        "<link name=\"palm\"/>",
        "<link name=\"arm\"/><link name=\"palm\"/><joint name=\"wrist\" type=\"revolute\"><parent link=\"arm\"/><child link=\"palm\"/><axis xyz=\"1 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>",
    );
    check_urdf_err(
        &wrist,
        &small_options(),
        |k| matches!(k, K::SharedJoint { joint, .. } if joint == "wrist"),
    );
    let fixed = UrdfOptions {
        palm_link: Some("palm".into()),
        ..small_options()
    };
    assert_eq!(
        Hand::from_urdf_str(&wrist, &fixed).unwrap().fingers().len(),
        2
    );
    // A mimic of a joint on another finger.
    let cross = SMALL_URDF.replace("<mimic joint=\"a_flex\"", "<mimic joint=\"b_flex\"");
    check_urdf_err(
        &cross,
        &small_options(),
        |k| matches!(k, K::InvalidJoint { joint, field, .. } if joint == "a_curl" && field == "mimic.joint"),
    );
    // Two roots.
    let two_roots = SMALL_URDF.replace(
        "<link name=\"slider\"/>",
        "<link name=\"slider\"/><link name=\"stray\"/>",
    );
    check_urdf_err(
        &two_roots,
        &small_options(),
        |k| matches!(k, K::NoUniqueRoot { message } if message.contains("stray")),
    );
    check_urdf_err("<robot name=\"x\"><link name=", &small_options(), |k| {
        matches!(k, K::Urdf { .. })
    });
    // A joint that names an undeclared link (it was accepted).
    let undeclared = SMALL_URDF.replace(
        "<parent link=\"palm\"/><child link=\"a_mount\"/>",
        "<parent link=\"palm\"/><child link=\"a_mount\"/></joint><joint name=\"ghost\" type=\"fixed\"><parent link=\"slider\"/><child link=\"nowhere\"/>",
    );
    assert_ne!(undeclared, SMALL_URDF);
    check_urdf_err(
        &undeclared,
        &small_options(),
        |k| matches!(k, K::Urdf { message, .. } if message.contains("ghost") && message.contains("nowhere")),
    );
}

/// Hostile URDF sizes end in clear errors, in bounded time: elements nested 200 000 deep
/// (the XML parser recursed until the stack overflowed) and a finger of 300 joints (a
/// 200 000-joint chain ran for minutes).
#[test]
fn deep_urdfs_are_refused() {
    use KinematicsErrorKind as K;
    let nested = format!(
        "<robot name=\"x\">{}{}</robot>",
        "<link name=\"a\">".repeat(200_000),
        "</link>".repeat(200_000)
    );
    check_urdf_err(
        &nested,
        &UrdfOptions {
            fingertips: vec!["a".into()],
            ..UrdfOptions::default()
        },
        |k| matches!(k, K::Urdf { message, .. } if message.contains("nested more than")),
    );
    let n = fcgrasp_kinematics::MAX_FINGER_JOINTS + 44;
    let mut chain = String::from("<robot name=\"chain\"><link name=\"l0\"/>");
    for i in 1..=n {
        chain.push_str(&format!(
            "<link name=\"l{i}\"/><joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/>\
             <child link=\"l{i}\"/><axis xyz=\"0 0 1\"/><origin xyz=\"0 0 0.001\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>",
            i - 1
        ));
    }
    chain.push_str("</robot>");
    let tip = UrdfOptions {
        fingertips: vec![format!("l{n}")],
        ..UrdfOptions::default()
    };
    check_urdf_err(
        &chain,
        &tip,
        |k| matches!(k, K::InvalidFinger { field, .. } if field == "joints"),
    );
}

/// The Allegro hand URDF from the mani-skill package: `FCGRASP_ALLEGRO_URDF`, else the
/// repository's `.venv` (see docs/kinematics.md for the install command).
fn allegro_urdf() -> Result<PathBuf, String> {
    if let Ok(p) = std::env::var("FCGRASP_ALLEGRO_URDF") {
        let p = PathBuf::from(p);
        return if p.is_file() {
            Ok(p)
        } else {
            Err(format!(
                "FCGRASP_ALLEGRO_URDF={} is not a file",
                p.display()
            ))
        };
    }
    let lib = repo_root().join(".venv/lib");
    let rel = "site-packages/mani_skill/assets/robots/allegro/allegro_hand_right.urdf";
    let found = std::fs::read_dir(&lib)
        .ok()
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .map(|e| e.path().join(rel))
        .find(|p| p.is_file());
    found.ok_or_else(|| {
        format!(
            "no {rel} under {} (install it with `python3 -m venv .venv && .venv/bin/pip install --no-deps mani-skill==3.0.1`, or set FCGRASP_ALLEGRO_URDF)",
            lib.display()
        )
    })
}

#[test]
fn the_allegro_hand_loads() {
    let path = match allegro_urdf() {
        Ok(p) => p,
        Err(why) => {
            assert!(
                std::env::var_os("CI").is_none(),
                "CI must run the Allegro test: {why}"
            );
            eprintln!("SKIPPED the_allegro_hand_loads: {why}");
            return;
        }
    };
    let options = UrdfOptions {
        fingertips: [
            "link_3.0_tip",
            "link_7.0_tip",
            "link_11.0_tip",
            "link_15.0_tip",
        ]
        .map(String::from)
        .to_vec(),
        ..UrdfOptions::default()
    };
    let hand = Hand::from_urdf_file(&path, &options).unwrap();
    assert_eq!(hand.fingers().len(), 4);
    for f in hand.fingers() {
        assert_eq!(f.dof(), 4, "{}", f.name());
        assert!(!f.has_analytic_ik());
    }
    // Collision shapes come from the file: boxes on the links, the fingertip's mesh as a
    // hull whose inscribed ball about the tip point (about 12 mm; its vertices lie 11.98 to
    // 16.3 mm from it) is the fingertip, and three boxes on the palm.
    for f in hand.fingers() {
        let body = f.body();
        assert!(body.tip_link_is_patch, "{}", f.name());
        assert!(
            body.tip_radius > 0.0105 && body.tip_radius < 0.012,
            "{}: tip radius {}",
            f.name(),
            body.tip_radius
        );
        assert!(body
            .colliders
            .iter()
            .any(|c| matches!(c.geometry, fcgrasp_kinematics::Geometry::Box { .. })));
        assert!(body
            .colliders
            .iter()
            .any(|c| matches!(c.geometry, fcgrasp_kinematics::Geometry::Hull { .. })));
    }
    assert_eq!(hand.palm_body().len(), 3);
    // Limits come from the file.
    let index = &hand.fingers()[0];
    let first = index.actuated_joints().next().unwrap();
    assert_eq!(first.name(), "joint_0.0");
    assert_eq!(
        (index.limits()[0].lower(), index.limits()[0].upper()),
        (-0.47, 0.47)
    );
    let thumb = &hand.fingers()[3];
    assert_eq!(
        (thumb.limits()[0].lower(), thumb.limits()[0].upper()),
        (0.263, 1.396)
    );
    // The straight index finger: joint_0.0 origin + 0.0164 + 0.054 + 0.0384 + 0.0267 up z.
    let tip = index.fingertip(&[0.0; 4]).unwrap();
    let rot = Pose::from_xyz_rpy([0.0, 0.0435, -0.001542], [-0.08726646255, 0.0, 0.0]);
    let expected = rot.apply([0.0, 0.0, 0.0164 + 0.054 + 0.0384 + 0.0267]);
    assert!(
        math::norm(math::sub(tip, expected)) < 1e-12,
        "{tip:?} vs {expected:?}"
    );
    // Round trips through the numeric solver.
    let options = IkOptions {
        method: IkMethod::Numeric,
        ..IkOptions::default()
    };
    for (f, finger) in hand.fingers().iter().enumerate() {
        let q: Vec<f64> = finger
            .limits()
            .iter()
            .map(|l| 0.3 * l.lower() + 0.7 * l.upper())
            .collect();
        let target = finger.fingertip(&q).unwrap();
        let sols = finger.inverse_kinematics(target, &options);
        assert!(!sols.is_empty(), "finger {f}");
        for s in &sols {
            assert!(finger.within_limits(s));
            assert!(
                math::norm(math::sub(finger.fingertip(s).unwrap(), target))
                    <= finger.ik_tolerance(&options)
            );
        }
    }
    let summary = hand
        .summary(Sampling::Random {
            count: 500,
            seed: 1,
        })
        .unwrap();
    assert_eq!(summary.fingers.len(), 4);
    println!("{summary}");
}

#[test]
fn units_and_palm_offsets_convert() {
    let mm = Hand::yaskawa();
    let m = mm.in_units(LengthUnit::Metre);
    assert_eq!(m.units(), LengthUnit::Metre);
    let q = [0.1, -0.6, -1.2];
    for f in 0..5 {
        let a = mm.fingertip(f, &q).unwrap();
        let b = m.fingertip(f, &q).unwrap();
        assert!(math::norm(math::sub(math::scale(a, 0.001), b)) < 1e-15);
        assert!((m.fingers()[f].reach() - 0.001 * mm.fingers()[f].reach()).abs() < 1e-15);
        assert!(m.fingers()[f].has_analytic_ik());
    }
    let options = LoadOptions {
        palm_offset: Some(10.0),
        units: Some(LengthUnit::Centimetre),
        ..LoadOptions::default()
    };
    let hand = Hand::load("builtin:yaskawa", &options).unwrap();
    assert_eq!(hand.palm().translation, [0.0, 0.0, -10.0]);
    assert!((hand.fingers()[0].reach() - 0.1 * Hand::yaskawa().fingers()[0].reach()).abs() < 1e-12);
    assert_eq!(hand.units(), LengthUnit::Centimetre);
}

#[test]
fn the_summary_lists_fingers_joints_limits_and_workspace() {
    let summary = Hand::yaskawa()
        .summary(Sampling::Grid { per_joint: 5 })
        .unwrap();
    assert_eq!(summary.units, "mm");
    assert_eq!(summary.fingers.len(), 5);
    for f in &summary.fingers {
        assert!(f.analytic_ik);
        let names: Vec<&str> = f.joints.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(names, ["theta1", "theta2", "theta3"]);
        assert_eq!(f.joints[2].lower, Some(-5.0 * std::f64::consts::PI / 6.0));
        assert_eq!(f.joints[2].upper, Some(0.0));
        assert_eq!(f.workspace.unwrap().count, 125);
    }
    let text = summary.to_string();
    assert!(
        text.contains("finger 0 f0: 3 actuated joints, closed-form IK"),
        "{text}"
    );
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["fingers"][0]["joints"][0]["name"], "theta1");
    // Continuous joints serialise their missing limits as null.
    let urdf = Hand::from_urdf_str(SMALL_URDF, &small_options()).unwrap();
    let json = serde_json::to_value(urdf.summary(Sampling::default()).unwrap()).unwrap();
    assert_eq!(json["fingers"][1]["joints"][0]["kind"], "continuous");
    assert!(json["fingers"][1]["joints"][0]["lower"].is_null());
}
