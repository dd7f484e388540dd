//! Flags shared by several subcommands, as clap `Args` structs to flatten in.

use std::time::Duration;

use anyhow::Context;
use clap::Args;
use fcgrasp::geometry::{
    CenterOfMass, LoadOptions, Loaded, NeighborChoice, NormalPolicy, Resample, Viewpoint,
};
use fcgrasp::kinematics::{Hand, LengthUnit, LoadOptions as HandLoadOptions};
use fcgrasp::lp::{AnySolver, Backend};
use fcgrasp::wrench::{ContactModel, TorqueScale};
use fcgrasp::ObjectSource;

use crate::exit::bad;

/// The friction-cone sides used when `--friction` is given without `--cone-sides`.
pub const DEFAULT_CONE_SIDES: usize = 8;

/// An OBJECT and the flags that say how to load it.
#[derive(Debug, Args)]
pub struct ObjectArgs {
    /// The object: a file (PLY, OBJ, STL, OFF, or text with columns x y z nx ny nz, or
    /// x y z with --normals estimate) or
    /// builtin:NAME (revolved, patch, airfoil, sphere, bulb).
    #[arg(value_name = "OBJECT")]
    pub object: String,

    /// The centre of mass, origin of the object frame: origin (the input's origin),
    /// mesh (the centroid of the solid a closed mesh bounds), points (the mean of the
    /// points), or X,Y,Z.
    #[arg(
        long,
        value_name = "origin|mesh|points|X,Y,Z",
        default_value = "origin",
        allow_hyphen_values = true
    )]
    pub com: CenterOfMass,

    /// The neighbour graph: faces (the mesh's face edges) or knn:K (the K nearest
    /// points). Default: faces when the file has faces, else knn:4.
    #[arg(long, value_name = "faces|knn:K")]
    pub neighbors: Option<NeighborChoice>,

    /// The normals of an open mesh or point cloud (a closed mesh's are checked against its
    /// winding): check (refuse normals that look inconsistent or inward), trust (take them
    /// as given), flip (negate them all), reorient (make them consistent over the neighbour
    /// graph and outward), or estimate[:K] (from the points: local PCA over the K nearest,
    /// default 16, oriented consistently and outward; for clouds without normals).
    #[arg(
        long,
        value_name = "check|trust|flip|reorient|estimate[:K]",
        default_value = "check"
    )]
    pub normals: NormalPolicy,

    /// The sensor's position X,Y,Z (input coordinates), or file (a PCD's VIEWPOINT): every
    /// normal is turned to face it, the orientation of a single camera view (instead of the
    /// --normals checks; with --normals estimate, of the estimate's orientation). No
    /// default: a viewpoint inside the object would turn every normal inward.
    #[arg(long, value_name = "X,Y,Z|file", allow_hyphen_values = true)]
    pub viewpoint: Option<Viewpoint>,

    /// Another view of the same object, registered in OBJECT's coordinates, merged into one
    /// cloud: FILE@X,Y,Z (the sensor's position for that file) or FILE@file (a PCD's
    /// VIEWPOINT). Repeatable; needs --viewpoint for OBJECT, the first view. Each normal
    /// faces its own view's sensor; --normals estimate looks at every view's points.
    #[arg(long, value_name = "FILE@X,Y,Z|FILE@file", allow_hyphen_values = true)]
    pub view: Vec<ViewArg>,

    /// Draw N points uniformly by area on the mesh's faces instead of using its vertices
    /// (seeded by --seed; neighbours by knn).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub resample: Option<usize>,

    /// The seed of every random choice: the built-in objects' grid phase, resampling,
    /// and the searches' initial grasps.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0,
        allow_negative_numbers = true
    )]
    pub seed: u64,

    /// The seed of --resample alone (default: --seed). A dataset that plans one sampled
    /// object with many search seeds fixes it, so that every entry grasps the same points
    /// (and a batch builds the object once).
    #[arg(
        long,
        value_name = "S",
        requires = "resample",
        allow_negative_numbers = true
    )]
    pub resample_seed: Option<u64>,
}

/// OBJECT and its loading flags alone: what the Python package's `fcgrasp.load(path,
/// **options)` parses, so that it loads as every subcommand does.
#[derive(Debug, clap::Parser)]
#[command(name = "load", no_binary_name = true, disable_help_flag = true)]
pub struct ObjectWords {
    #[command(flatten)]
    pub object: ObjectArgs,
}

impl ObjectArgs {
    /// The loading options.
    pub fn load_options(&self) -> LoadOptions {
        LoadOptions {
            center_of_mass: self.com,
            neighbors: self.neighbors.unwrap_or_default(),
            resample: self.resample.map(|points| Resample {
                points,
                seed: self.resample_seed.unwrap_or(self.seed),
            }),
            normals: self.normals,
            viewpoint: self.viewpoint,
        }
    }

    /// Parses OBJECT and loads it (merged with the `--view`s, if any).
    pub fn load(&self) -> anyhow::Result<(ObjectSource, Loaded)> {
        let source: ObjectSource = self.object.parse()?;
        if !self.view.is_empty() {
            let ObjectSource::File(first) = &source else {
                return Err(bad(
                    "--view merges files; OBJECT must be a file, not builtin:NAME",
                ));
            };
            let Some(viewpoint) = self.viewpoint else {
                return Err(bad(
                    "--view needs --viewpoint X,Y,Z|file for OBJECT, the first view",
                ));
            };
            let mut views = vec![(first.as_path(), viewpoint)];
            views.extend(self.view.iter().map(|v| (v.path.as_path(), v.viewpoint)));
            let loaded =
                fcgrasp::geometry::load_views(&views, &self.load_options()).with_context(|| {
                    format!("cannot load {source} and {} more view(s)", self.view.len())
                })?;
            return Ok((source, loaded));
        }
        let loaded = source
            .load(&self.load_options(), self.seed)
            .with_context(|| format!("cannot load {source}"))?;
        Ok((source, loaded))
    }
}

/// One `--view FILE@VIEWPOINT`.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewArg {
    /// The view's file.
    pub path: std::path::PathBuf,
    /// Its sensor's position.
    pub viewpoint: Viewpoint,
}

impl std::str::FromStr for ViewArg {
    type Err = String;

    /// `FILE@X,Y,Z` or `FILE@file`, split at the last `@` (so a path may hold one).
    fn from_str(s: &str) -> Result<Self, String> {
        let (path, viewpoint) = s.rsplit_once('@').ok_or_else(|| {
            format!("'{s}': expected FILE@X,Y,Z or FILE@file (the view's sensor position)")
        })?;
        if path.is_empty() {
            return Err(format!("'{s}': the file name is empty"));
        }
        let viewpoint = viewpoint.parse::<Viewpoint>().map_err(|e| e.to_string())?;
        Ok(ViewArg {
            path: path.into(),
            viewpoint,
        })
    }
}

/// The contact model and the numerics of the closure test.
#[derive(Debug, Args)]
pub struct ModelArgs {
    /// Coulomb friction coefficient mu (finite, > 0). Without it, contacts are
    /// frictionless.
    #[arg(long, value_name = "MU", allow_negative_numbers = true)]
    pub friction: Option<f64>,

    /// Sides of the polyhedral cone that linearises the friction cone (3 to 1024;
    /// default 8). Needs --friction.
    #[arg(
        long,
        value_name = "M",
        requires = "friction",
        allow_negative_numbers = true
    )]
    pub cone_sides: Option<usize>,

    /// The torque scale rho in the wrenches (f, (r x f) / rho): auto (the object's radius)
    /// or a positive length; 1 reproduces the thesis's wrenches.
    #[arg(long, value_name = "auto|VALUE", default_value = "auto", value_parser = parse_torque_scale, allow_negative_numbers = true)]
    pub torque_scale: TorqueScale,

    /// The LP backend of the closure test.
    #[arg(
        long,
        value_name = "builtin|minilp|microlp|clarabel|highs",
        default_value = "builtin"
    )]
    pub lp: Backend,
}

impl ModelArgs {
    /// A planner for `set` with this contact model, torque scale and LP backend (the part
    /// of the set-up every planning subcommand shares).
    pub fn planner(&self, set: fcgrasp::geometry::PointSet) -> anyhow::Result<fcgrasp::Planner> {
        Ok(fcgrasp::Planner::new(set)
            .contact_model(self.contact_model()?)
            .torque_scale(self.torque_scale)
            .solver(self.solver()?))
    }

    /// The validated contact model.
    pub fn contact_model(&self) -> anyhow::Result<ContactModel> {
        Ok(match self.friction {
            None => ContactModel::Frictionless,
            Some(mu) => ContactModel::frictional(mu, self.cone_sides.unwrap_or(DEFAULT_CONE_SIDES))
                .map_err(fcgrasp::Error::from)?,
        })
    }

    /// The LP solver.
    pub fn solver(&self) -> anyhow::Result<AnySolver> {
        Ok(AnySolver::new(self.lp).map_err(fcgrasp::Error::from)?)
    }
}

/// `auto` or a positive finite number.
pub fn parse_torque_scale(s: &str) -> Result<TorqueScale, String> {
    if s == "auto" {
        return Ok(TorqueScale::Auto);
    }
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(TorqueScale::Fixed(v)),
        _ => Err(format!("expected auto or a positive number, got {s:?}")),
    }
}

/// The largest `--time-limit` accepted, in seconds (about 31,700 years; larger values
/// would overflow a `Duration`'s arithmetic on some platforms).
pub const MAX_TIME_LIMIT_SECONDS: f64 = 1e12;

/// Seconds (finite, >= 0); 0 means no limit.
pub fn parse_time_limit(s: &str) -> Result<Duration, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("expected a number of seconds (0 for no limit), got {s:?}"))?;
    if v.is_nan() || v < 0.0 {
        return Err(format!(
            "expected a number of seconds >= 0 (0 for no limit), got {s:?}"
        ));
    }
    if v >= MAX_TIME_LIMIT_SECONDS {
        return Err(format!(
            "{s:?} seconds is beyond the largest time limit, {MAX_TIME_LIMIT_SECONDS:e} s \
             (about 31 700 years); 0 means no limit"
        ));
    }
    if v == 0.0 {
        return Ok(Duration::ZERO);
    }
    // A positive limit below a nanosecond is still a limit, not "none".
    Ok(Duration::from_secs_f64(v).max(Duration::from_nanos(1)))
}

/// How a hand is loaded (the HAND itself is a flag or a positional argument).
#[derive(Debug, Args)]
pub struct HandOptions {
    /// URDF hands: the fingertip links, one finger each, in finger order.
    #[arg(long, value_name = "LINK,LINK,...", value_delimiter = ',')]
    pub fingertips: Vec<String>,

    /// Put the palm at the thesis's pose: the object frame's orientation, moved by Z
    /// along -z: in the object's unit when --units is given (the hand is converted first),
    /// else in the hand's own.
    #[arg(long, value_name = "Z", allow_negative_numbers = true)]
    pub palm_offset: Option<f64>,

    /// The object's length unit (m, cm, mm, in); the hand is converted to it. Default:
    /// the object is in the hand's own unit.
    #[arg(long, value_name = "UNIT")]
    pub units: Option<String>,

    /// URDF hands: the fingertip radius, in the URDF's metres (default: the largest ball
    /// about the fingertip point inside the fingertip link's collision shapes).
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    pub tip_radius: Option<f64>,

    /// The least distance between a finger's links (outside its fingertip's contact
    /// patch) and the object, in the object's unit (default 1 mm in that unit).
    #[arg(long, value_name = "C", allow_negative_numbers = true)]
    pub clearance: Option<f64>,

    /// Put the palm at this pose in the object frame: position X,Y,Z (object's unit) and
    /// unit quaternion QW,QX,QY,QZ (normalised).
    #[arg(long, value_name = "X,Y,Z,QW,QX,QY,QZ", allow_hyphen_values = true, conflicts_with_all = ["palm_offset", "palm_poses"])]
    pub palm_pose: Option<String>,

    /// Plan at K palm poses, in parallel, and keep the plan with the largest epsilon_l1:
    /// the hand's own pose and K-1 seeded approach poses around the object (directions on
    /// a sphere, at a stand-off from the hand's reach, rolled about the approach axis).
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..=4096), conflicts_with = "palm_offset")]
    pub palm_poses: Option<u64>,

    /// Check reachability only, as the thesis does: links may pass through the object, the
    /// palm and one another, and the fingertip point (not its surface) is on the contact.
    #[arg(long, conflicts_with = "clearance")]
    pub no_collisions: bool,
}

impl HandOptions {
    /// Loads `spec` (yaskawa, FILE.toml or FILE.urdf).
    pub fn load(&self, spec: &str) -> anyhow::Result<Hand> {
        let units = match &self.units {
            None => None,
            Some(u) => Some(LengthUnit::from_symbol(u).ok_or_else(|| {
                bad(format!(
                    "--units: unknown unit {u:?}; expected m, cm, mm or in"
                ))
            })?),
        };
        if let Some(z) = self.palm_offset {
            if !z.is_finite() {
                return Err(bad(format!("--palm-offset: {z} is not a finite length")));
            }
        }
        if let Some(r) = self.tip_radius {
            if !(r.is_finite() && r >= 0.0) {
                return Err(bad(format!(
                    "--tip-radius: {r} is not a non-negative length"
                )));
            }
        }
        let options = HandLoadOptions {
            fingertips: self.fingertips.clone(),
            palm_offset: self.palm_offset,
            units,
            tip_radius: self.tip_radius,
            ..HandLoadOptions::default()
        };
        Hand::load(spec, &options)
            .map_err(fcgrasp::Error::from)
            .with_context(|| format!("cannot load the hand {spec}"))
    }
}

/// An optional hand for the planner.
#[derive(Debug, Args)]
pub struct HandArgs {
    /// Plan for a hand: yaskawa (built in), a hand file (.toml) or a URDF (.urdf, with
    /// --fingertips). Each finger then only takes points it can reach, and the answer
    /// carries its joint angles.
    #[arg(long, value_name = "yaskawa|FILE.toml|FILE.urdf")]
    pub hand: Option<String>,

    #[command(flatten)]
    pub options: HandOptions,
}

impl HandArgs {
    /// The hand, if any. Hand options without --hand are a usage error.
    pub fn load(&self) -> anyhow::Result<Option<Hand>> {
        match &self.hand {
            Some(spec) => self.options.load(spec).map(Some),
            None => {
                let o = &self.options;
                if !o.fingertips.is_empty()
                    || o.palm_offset.is_some()
                    || o.units.is_some()
                    || o.tip_radius.is_some()
                    || o.clearance.is_some()
                    || o.no_collisions
                    || o.palm_pose.is_some()
                    || o.palm_poses.is_some()
                {
                    return Err(bad(
                        "--fingertips, --palm-offset, --palm-pose, --palm-poses, --units, --tip-radius, --clearance and --no-collisions need --hand",
                    ));
                }
                Ok(None)
            }
        }
    }

    /// Where the palm goes.
    pub fn palm_placement(&self) -> anyhow::Result<fcgrasp::PalmPlacement> {
        use fcgrasp::kinematics::{transform, Pose};
        let o = &self.options;
        if let Some(k) = o.palm_poses {
            return Ok(fcgrasp::PalmPlacement::Sample(k as usize));
        }
        let Some(text) = &o.palm_pose else {
            return Ok(fcgrasp::PalmPlacement::Hand);
        };
        let seven = || {
            bad(format!(
                "--palm-pose {text:?}: expected seven numbers X,Y,Z,QW,QX,QY,QZ"
            ))
        };
        let v = text
            .split(',')
            .map(|w| w.trim().parse::<f64>())
            .collect::<Result<Vec<f64>, _>>()
            .map_err(|_| seven())?;
        let [x, y, z, qw, qx, qy, qz] = v[..] else {
            return Err(seven());
        };
        if ![x, y, z].iter().all(|c| c.is_finite()) {
            return Err(bad(format!(
                "--palm-pose: the position ({x}, {y}, {z}) is not finite"
            )));
        }
        let rotation = transform::from_quaternion([qw, qx, qy, qz]).ok_or_else(|| {
            bad(format!(
                "--palm-pose: the quaternion ({qw}, {qx}, {qy}, {qz}) is not a finite non-zero one"
            ))
        })?;
        Ok(fcgrasp::PalmPlacement::Pose(Pose {
            rotation,
            translation: [x, y, z],
        }))
    }

    /// The hand filter's options these flags ask for.
    pub fn filter_options(&self) -> anyhow::Result<fcgrasp::kinematics::FilterOptions> {
        use fcgrasp::kinematics::{CollisionOptions, FilterOptions};
        let o = &self.options;
        if let Some(c) = o.clearance {
            if !(c.is_finite() && c >= 0.0) {
                return Err(bad(format!(
                    "--clearance: {c} is not a non-negative length"
                )));
            }
        }
        Ok(FilterOptions {
            collision: (!o.no_collisions).then_some(CollisionOptions {
                clearance: o.clearance,
                ..CollisionOptions::default()
            }),
            ..FilterOptions::default()
        })
    }
}

/// Threads and progress.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Threads for the parallel parts (default: one per core). The answer does not depend
    /// on it.
    #[arg(long, value_name = "T", value_parser = clap::value_parser!(u64).range(1..=1024), allow_negative_numbers = true)]
    pub threads: Option<u64>,

    /// No progress indicator on stderr (it is never shown when stderr is not a terminal).
    #[arg(long, short)]
    pub quiet: bool,
}

impl RunArgs {
    /// The thread count.
    pub fn threads(&self) -> Option<usize> {
        self.threads.map(|t| t as usize)
    }
}
