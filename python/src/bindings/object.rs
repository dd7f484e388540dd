//! `fcgrasp.Object`: a loaded object, its checkers, and planning on it.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, LazyLock, Mutex, OnceLock};
use std::time::Duration;

use clap::Parser;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyList, PyString, PyType};

use fcgrasp::geometry::{from_mesh, Mesh, PointSet};
use fcgrasp::kinematics::Solid;
use fcgrasp::{builtin_solid, mesh_solid, CheckReport, Checker, ObjectSource};
use fcgrasp_cli::args::{ModelArgs, ObjectWords};
use fcgrasp_cli::cmd::batch::MeshCache;
use fcgrasp_cli::cmd::plan::Settings;

use super::{kwarg_words, to_py, usage_error};

/// The files read by `load` in this process (shared with the Ray runner's tasks): each
/// distinct file, by path, length and modification time, is parsed once.
pub(crate) static FILES: LazyLock<MeshCache> = LazyLock::new(MeshCache::default);

/// How often a plan running on its own thread looks for Ctrl-C (`check_signals`).
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// What a [`Checker`] depends on: the settings of `check`, as given.
#[derive(Debug, Clone, PartialEq)]
struct CheckKey {
    friction: Option<u64>,
    cone_sides: Option<usize>,
    torque_scale: Option<Scale>,
    lp: String,
    quality: bool,
}

impl CheckKey {
    fn new(
        friction: Option<f64>,
        cone_sides: Option<usize>,
        torque_scale: Option<Scale>,
        lp: &str,
        quality: bool,
    ) -> Self {
        CheckKey {
            friction: friction.map(f64::to_bits),
            cone_sides,
            torque_scale,
            lp: lp.to_owned(),
            quality,
        }
    }
}

/// A torque scale given as `"auto"` or a length.
#[derive(Debug, Clone, PartialEq, FromPyObject)]
pub(crate) enum Scale {
    Length(f64),
    Name(String),
}

impl Scale {
    fn text(&self) -> String {
        match self {
            Scale::Length(v) => format!("{v:?}"),
            Scale::Name(s) => s.clone(),
        }
    }
}

/// The most checkers an object keeps (one per set of `check` settings); the least
/// recently used goes first.
const MAX_CHECKERS: usize = 8;

/// Clap's parser for the contact model's flags alone.
#[derive(Debug, Parser)]
#[command(name = "check", no_binary_name = true, disable_help_flag = true)]
struct ModelWords {
    #[command(flatten)]
    model: ModelArgs,
}

/// An object to grasp: surface points with outward unit normals, relative to the centre
/// of mass (the object frame), with the neighbour graph the searches move along.
///
/// Build one from arrays (`Object(points, normals, faces=None, ...)`), a file
/// (`fcgrasp.load`), a built-in object (`fcgrasp.builtin`) or a trimesh
/// (`Object.from_trimesh`). The object keeps a checker per contact model, so repeated
/// `check` calls cost no set-up.
#[pyclass(module = "fcgrasp._fcgrasp", frozen)]
#[derive(Debug)]
pub struct Object {
    set: PointSet,
    /// Where it came from, for `repr`.
    source: String,
    closed: bool,
    /// Most recently used last.
    checkers: Mutex<Vec<(CheckKey, Checker)>>,
    /// What a hand's collision checks use as the object.
    solid_from: SolidFrom,
    /// The solid, built on the first plan with a hand.
    solid: OnceLock<Result<Option<Arc<Solid>>, String>>,
}

/// Where an object's solid comes from.
#[derive(Debug)]
enum SolidFrom {
    /// A mesh given as arrays (input coordinates), and whether it is closed.
    Mesh(Mesh, bool),
    /// A built-in object or a mesh file, as the command loads it.
    Source(ObjectSource, u64),
    /// A point cloud (or merged views): the filter's balls about the points.
    Points,
}

impl Object {
    fn new(set: PointSet, source: String, closed: bool, solid_from: SolidFrom) -> Self {
        Object {
            set,
            source,
            closed,
            checkers: Mutex::new(Vec::new()),
            solid_from,
            solid: OnceLock::new(),
        }
    }

    /// The object's solid for a hand's collision checks (`fcgrasp plan`'s), built once.
    fn solid(&self) -> PyResult<Option<Arc<Solid>>> {
        let com = self.set.center_of_mass();
        let built = self.solid.get_or_init(|| {
            let solid = match &self.solid_from {
                SolidFrom::Points => Ok(None),
                SolidFrom::Mesh(mesh, closed) => mesh_solid(mesh, *closed, com),
                SolidFrom::Source(ObjectSource::Builtin(name), seed) => {
                    builtin_solid(name, *seed, com)
                }
                SolidFrom::Source(ObjectSource::File(path), _) => {
                    match fcgrasp::geometry::io::read_mesh(path) {
                        Ok(file) => mesh_solid(&file.mesh, file.mesh.is_closed(), com),
                        Err(e) => Err(fcgrasp::Error::from(e)),
                    }
                }
            };
            solid
                .map(|s| s.map(Arc::new))
                .map_err(|e| format!("cannot use the object for collision checks: {e}"))
        });
        built.clone().map_err(PyValueError::new_err)
    }

    /// A checker for `key`: the cached one (taken out of the cache: the caller puts it
    /// back), else a new one from the settings parsed as `check`'s flags.
    fn take_checker(&self, key: CheckKey) -> PyResult<(CheckKey, Checker)> {
        {
            let mut cached = self.lock();
            if let Some(i) = cached.iter().rposition(|(k, _)| *k == key) {
                return Ok(cached.remove(i));
            }
        }
        let mut words = Vec::new();
        if let Some(bits) = key.friction {
            words.push(format!("--friction={:?}", f64::from_bits(bits)));
        }
        if let Some(m) = key.cone_sides {
            words.push(format!("--cone-sides={m}"));
        }
        if let Some(t) = &key.torque_scale {
            words.push(format!("--torque-scale={}", t.text()));
        }
        words.push(format!("--lp={}", key.lp));
        let m = ModelWords::try_parse_from(words)
            .map_err(|e| usage_error(&e))?
            .model;
        let build = || -> anyhow::Result<Checker> {
            Ok(
                Checker::new(&self.set, m.contact_model()?, m.torque_scale, m.solver()?)?
                    .with_quality(key.quality),
            )
        };
        let checker = build().map_err(|e| to_py(&e))?;
        Ok((key, checker))
    }

    /// Runs `f` on the checker for `key`, in place under the lock (made and cached first
    /// when missing). Every use of the lock holds the GIL, and `check_many` takes its
    /// checker out before it releases the GIL, so this cannot deadlock.
    fn with_checker<R>(&self, key: CheckKey, f: impl FnOnce(&mut Checker) -> R) -> PyResult<R> {
        let mut cached = self.lock();
        if !cached.last().is_some_and(|(k, _)| *k == key) {
            drop(cached);
            let (key, checker) = self.take_checker(key)?;
            self.put_checker(key, checker);
            cached = self.lock();
        }
        match cached.last_mut() {
            Some((_, checker)) => Ok(f(checker)),
            None => Err(PyRuntimeError::new_err("internal failure: no checker")),
        }
    }

    fn put_checker(&self, key: CheckKey, checker: Checker) {
        let mut cached = self.lock();
        if cached.len() >= MAX_CHECKERS {
            cached.remove(0);
        }
        cached.push((key, checker));
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<(CheckKey, Checker)>> {
        self.checkers.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Point indices from Python integers: negative ones are refused.
fn indices(grasp: &[i64]) -> PyResult<Vec<usize>> {
    grasp
        .iter()
        .map(|&i| {
            usize::try_from(i)
                .map_err(|_| PyValueError::new_err(format!("grasp: {i} is not a point index")))
        })
        .collect()
}

/// An `(N, 3)` array of floats (any array-like numpy takes), as rows.
fn rows3(py: Python<'_>, value: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; 3]>> {
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (value, "float64"))
        .map_err(|e| PyValueError::new_err(format!("{name}: not an array of numbers ({e})")))?;
    let arr: PyReadonlyArray2<'_, f64> = arr.extract().map_err(|_| {
        let shape = arr
            .getattr("shape")
            .map(|s| s.to_string())
            .unwrap_or_default();
        PyValueError::new_err(format!(
            "{name}: expected an (N, 3) array, got shape {shape}"
        ))
    })?;
    if arr.shape()[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "{name}: expected an (N, 3) array, got shape ({}, {})",
            arr.shape()[0],
            arr.shape()[1]
        )));
    }
    let view = arr.as_array();
    Ok(view
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect())
}

/// Faces as rows of vertex indices (an `(F, k)` integer array or a list of lists).
fn faces_of(py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<u32>>> {
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (value, "int64")).map_err(|e| {
        PyValueError::new_err(format!("faces: not an array of vertex indices ({e})"))
    })?;
    let arr: PyReadonlyArray2<'_, i64> = arr
        .extract()
        .map_err(|_| PyValueError::new_err("faces: expected an (F, k) array of vertex indices"))?;
    arr.as_array()
        .rows()
        .into_iter()
        .map(|r| {
            r.iter()
                .map(|&i| {
                    u32::try_from(i).map_err(|_| {
                        PyValueError::new_err(format!("faces: {i} is not a vertex index"))
                    })
                })
                .collect()
        })
        .collect()
}

/// Builds an object from a mesh in memory, with the loading flags `kw` and then the
/// caller's `options` (parsed after a placeholder OBJECT).
fn from_arrays(
    mesh: Mesh,
    kw: &Bound<'_, PyDict>,
    options: Option<&Bound<'_, PyDict>>,
    source: String,
) -> PyResult<Object> {
    if let Some(o) = options {
        kw.update(o.as_mapping())?;
    }
    let mut words = kwarg_words(Some(kw))?;
    words.insert(0, "arrays".into());
    let a = ObjectWords::try_parse_from(words)
        .map_err(|e| usage_error(&e))?
        .object;
    let keep = (!mesh.faces.is_empty()).then(|| Mesh {
        positions: mesh.positions.clone(),
        normals: None,
        faces: mesh.faces.clone(),
    });
    let loaded = from_mesh(mesh, &a.load_options())
        .map_err(|e| to_py(&anyhow::Error::from(fcgrasp::Error::from(e))))?;
    let solid_from = keep.map_or(SolidFrom::Points, |m| SolidFrom::Mesh(m, loaded.closed));
    Ok(Object::new(loaded.set, source, loaded.closed, solid_from))
}

/// Loads a file or a built-in object by the command's rules.
fn load_words(words: Vec<String>) -> PyResult<Object> {
    let a = ObjectWords::try_parse_from(words)
        .map_err(|e| usage_error(&e))?
        .object;
    let loaded = FILES.point_set(&a).map_err(|e| to_py(&e))?;
    let solid_from = match a.object.parse::<ObjectSource>() {
        Ok(source) if a.view.is_empty() => SolidFrom::Source(source, a.seed),
        _ => SolidFrom::Points,
    };
    Ok(Object::new(
        loaded.set,
        a.object.clone(),
        loaded.closed,
        solid_from,
    ))
}

/// The cancellation flag of the calling thread: one flag per Python thread, leaked once (a plan's
/// cancellation flag must be `'static`), reset at the start of each plan.
fn cancel_flag() -> &'static AtomicBool {
    thread_local! {
        static FLAG: &'static AtomicBool = Box::leak(Box::new(AtomicBool::new(false)));
    }
    FLAG.with(|f| *f)
}

#[pymethods]
impl Object {
    /// `Object(points, normals=None, faces=None, neighbors=None, com="origin", **options)`.
    ///
    /// `points` and `normals` are `(N, 3)` arrays in the input's coordinates; `normals`
    /// may instead be a normals policy of the command line (`"estimate"`, `"estimate:16"`,
    /// `"trust"`, ...), and without it a mesh's normals come from its faces' winding.
    /// `faces` is an `(F, k)` array of vertex indices. `neighbors` is `"faces"` or
    /// `"knn:K"` (default: faces when there are faces, else knn:4); `com` is `"origin"`,
    /// `"mesh"`, `"points"` or a point `(x, y, z)`. Other options are the command's
    /// loading flags (`resample=3000`, `seed=0`, `viewpoint=(0, 0, 1)`).
    #[new]
    #[pyo3(signature = (points, normals=None, faces=None, neighbors=None, com=None, **options))]
    fn py_new(
        py: Python<'_>,
        points: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        faces: Option<&Bound<'_, PyAny>>,
        neighbors: Option<&Bound<'_, PyAny>>,
        com: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let positions = rows3(py, points, "points")?;
        let kw = PyDict::new(py);
        let normals = match normals {
            Some(n) if n.is_instance_of::<PyString>() => {
                kw.set_item("normals", n)?;
                None
            }
            Some(n) if !n.is_none() => Some(rows3(py, n, "normals")?),
            _ => None,
        };
        if let Some(n) = &normals {
            if n.len() != positions.len() {
                return Err(PyValueError::new_err(format!(
                    "normals: {} rows for {} points",
                    n.len(),
                    positions.len()
                )));
            }
        }
        let faces = match faces {
            Some(f) if !f.is_none() => faces_of(py, f)?,
            _ => Vec::new(),
        };
        if let Some(v) = neighbors {
            kw.set_item("neighbors", v)?;
        }
        if let Some(v) = com {
            kw.set_item("com", v)?;
        }
        let label = format!("arrays ({} points)", positions.len());
        let mesh = Mesh {
            positions,
            normals,
            faces,
        };
        from_arrays(mesh, &kw, options, label)
    }

    /// `Object.from_trimesh(mesh, points=None, **options)`: a `trimesh.Trimesh`'s vertices
    /// and faces, the normals from the faces' winding (a closed mesh's are checked against
    /// its volume); faces with a repeated vertex (slivers left by trimesh's vertex merging)
    /// are dropped, as the STL reader drops them. With `points=N`, N points drawn
    /// uniformly by area on the faces instead (seeded by `seed`, default 0). Other options
    /// are the command's loading flags.
    #[classmethod]
    #[pyo3(signature = (mesh, points=None, **options))]
    fn from_trimesh(
        _cls: &Bound<'_, PyType>,
        py: Python<'_>,
        mesh: &Bound<'_, PyAny>,
        points: Option<usize>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let positions = rows3(py, &mesh.getattr("vertices")?, "mesh.vertices")?;
        let mut faces = faces_of(py, &mesh.getattr("faces")?)?;
        // trimesh merges close vertices, which can leave a face with a repeated vertex (a
        // sliver): such faces are dropped, as the STL reader drops them.
        faces.retain(|f| {
            let mut v = f.clone();
            v.sort_unstable();
            v.windows(2).all(|w| w[0] != w[1])
        });
        let kw = PyDict::new(py);
        if let Some(n) = points {
            kw.set_item("resample", n)?;
        }
        let label = format!("trimesh ({} vertices)", positions.len());
        let mesh = Mesh {
            positions,
            normals: None,
            faces,
        };
        from_arrays(mesh, &kw, options, label)
    }

    /// The number of points.
    fn __len__(&self) -> usize {
        self.set.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "fcgrasp.Object({}: {} points{})",
            self.source,
            self.set.len(),
            if self.closed { ", closed mesh" } else { "" }
        )
    }

    /// The points, `(N, 3)`, relative to the centre of mass (the object frame).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array3(py, self.set.positions())
    }

    /// The outward unit normals, `(N, 3)`.
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array3(py, self.set.normals())
    }

    /// The centre of mass in the input's coordinates (the object frame's origin).
    #[getter]
    fn center_of_mass(&self) -> [f64; 3] {
        self.set.center_of_mass()
    }

    /// `check(grasp, friction=None, cone_sides=None, torque_scale="auto", lp="builtin",
    /// quality=True)`: the closure test of one grasp (point indices, one per finger), as
    /// `fcgrasp check --json` reports it: `form_closure`, `po`, `pq`, `rank`, `facet`,
    /// `separating_hyperplane`, `certificate` and `quality`. Frictionless without
    /// `friction`; `cone_sides` defaults to 8.
    #[pyo3(signature = (grasp, friction=None, cone_sides=None, torque_scale=None, lp="builtin", quality=true))]
    #[allow(clippy::too_many_arguments)]
    fn check<'py>(
        &self,
        py: Python<'py>,
        grasp: Vec<i64>,
        friction: Option<f64>,
        cone_sides: Option<usize>,
        torque_scale: Option<Scale>,
        lp: &str,
        quality: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let grasp = indices(&grasp)?;
        let key = CheckKey::new(friction, cone_sides, torque_scale, lp, quality);
        let report = self.with_checker(key, |c| c.check(&grasp))?;
        let report = report.map_err(|e| to_py(&anyhow::Error::from(e)))?;
        Ok(check_dict(py, &report)?.into_any())
    }

    /// `check_many(grasps, ...)`: `check` for each row of a `(K, n)` integer array, on all
    /// cores with the GIL released. Returns a dict of arrays of length K: `form_closure`
    /// (bool), `po`, `pq` (NaN where `check` says None), `rank`, and with `quality` the
    /// `epsilon_l1`, `epsilon_linf`, `min_singular_value` and `isotropy`. A bad row raises
    /// `ValueError` naming it.
    #[pyo3(signature = (grasps, friction=None, cone_sides=None, torque_scale=None, lp="builtin", quality=true))]
    #[allow(clippy::too_many_arguments)]
    fn check_many<'py>(
        &self,
        py: Python<'py>,
        grasps: &Bound<'py, PyAny>,
        friction: Option<f64>,
        cone_sides: Option<usize>,
        torque_scale: Option<Scale>,
        lp: &str,
        quality: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let np = py.import("numpy")?;
        let arr = np.call_method1("asarray", (grasps, "int64")).map_err(|e| {
            PyValueError::new_err(format!("grasps: not an array of point indices ({e})"))
        })?;
        let arr: PyReadonlyArray2<'_, i64> = arr.extract().map_err(|_| {
            PyValueError::new_err("grasps: expected a (K, n) array of point indices")
        })?;
        let width = arr.shape()[1];
        if width == 0 {
            return Err(PyValueError::new_err(
                "grasps: each grasp needs at least one point",
            ));
        }
        let flat: Vec<i64> = arr.as_array().iter().copied().collect();
        let flat = indices(&flat)?;
        let (key, checker) = self.take_checker(CheckKey::new(
            friction,
            cone_sides,
            torque_scale,
            lp,
            quality,
        ))?;
        let answers = py.detach(|| checker.check_many(&flat, width));
        self.put_checker(key, checker);
        let mut reports: Vec<CheckReport> = Vec::with_capacity(answers.len());
        for (k, a) in answers.into_iter().enumerate() {
            match a {
                Ok(r) => reports.push(r),
                Err(e) => {
                    let e = anyhow::Error::from(e).context(format!("grasp {k}"));
                    return Err(to_py(&e));
                }
            }
        }
        let out = PyDict::new(py);
        let col = |f: &dyn Fn(&CheckReport) -> f64| -> Vec<f64> { reports.iter().map(f).collect() };
        let fc: Vec<bool> = reports.iter().map(|r| r.verdict.form_closure).collect();
        out.set_item("form_closure", PyArray1::from_vec(py, fc))?;
        out.set_item("po", PyArray1::from_vec(py, col(&|r| r.verdict.po)))?;
        out.set_item(
            "pq",
            PyArray1::from_vec(py, col(&|r| r.verdict.pq.unwrap_or(f64::NAN))),
        )?;
        let rank: Vec<i64> = reports.iter().map(|r| r.verdict.rank as i64).collect();
        out.set_item("rank", PyArray1::from_vec(py, rank))?;
        if quality {
            let q = |f: fn(&fcgrasp::QualityReport) -> f64| -> Vec<f64> {
                reports
                    .iter()
                    .map(|r| r.quality.as_ref().map_or(f64::NAN, f))
                    .collect()
            };
            out.set_item("epsilon_l1", PyArray1::from_vec(py, q(|q| q.epsilon_l1)))?;
            out.set_item(
                "epsilon_linf",
                PyArray1::from_vec(py, q(|q| q.epsilon_linf)),
            )?;
            out.set_item(
                "min_singular_value",
                PyArray1::from_vec(py, q(|q| q.min_singular_value)),
            )?;
            out.set_item("isotropy", PyArray1::from_vec(py, q(|q| q.isotropy)))?;
        }
        Ok(out)
    }

    /// `_time_check(grasp, reps, ...)`: seconds per `check` of `grasp` timed inside Rust
    /// (the same checker, no Python in the loop), and the same for building the report's
    /// dict alone: the bench's baseline for the per-call overhead (python/bench/bench.py).
    #[pyo3(signature = (grasp, reps, friction=None, cone_sides=None, torque_scale=None, lp="builtin", quality=true))]
    #[allow(clippy::too_many_arguments)]
    fn _time_check(
        &self,
        py: Python<'_>,
        grasp: Vec<i64>,
        reps: usize,
        friction: Option<f64>,
        cone_sides: Option<usize>,
        torque_scale: Option<Scale>,
        lp: &str,
        quality: bool,
    ) -> PyResult<(f64, f64)> {
        let grasp = indices(&grasp)?;
        let reps = reps.max(1);
        let key = CheckKey::new(friction, cone_sides, torque_scale, lp, quality);
        let (rust, last) = self.with_checker(key, |checker| {
            let start = std::time::Instant::now();
            let mut last = None;
            for _ in 0..reps {
                last = Some(checker.check(std::hint::black_box(&grasp)));
            }
            (start.elapsed().as_secs_f64() / reps as f64, last)
        })?;
        let report = match last {
            Some(r) => r.map_err(|e| to_py(&anyhow::Error::from(e)))?,
            None => return Err(PyValueError::new_err("reps must be at least 1")),
        };
        let start = std::time::Instant::now();
        for _ in 0..reps {
            std::hint::black_box(check_dict(py, &report)?);
        }
        let dict = start.elapsed().as_secs_f64() / reps as f64;
        Ok((rust, dict))
    }

    /// `_time_check_many(grasps, ...)`: seconds for `Checker::check_many` on the rows of
    /// `grasps`, timed inside Rust: the bench's baseline for `check_many`'s throughput.
    #[pyo3(signature = (grasps, friction=None, cone_sides=None, torque_scale=None, lp="builtin", quality=true))]
    #[allow(clippy::too_many_arguments)]
    fn _time_check_many(
        &self,
        py: Python<'_>,
        grasps: PyReadonlyArray2<'_, i64>,
        friction: Option<f64>,
        cone_sides: Option<usize>,
        torque_scale: Option<Scale>,
        lp: &str,
        quality: bool,
    ) -> PyResult<f64> {
        let width = grasps.shape()[1];
        let flat: Vec<i64> = grasps.as_array().iter().copied().collect();
        let flat = indices(&flat)?;
        let (key, checker) = self.take_checker(CheckKey::new(
            friction,
            cone_sides,
            torque_scale,
            lp,
            quality,
        ))?;
        let seconds = py.detach(|| {
            let start = std::time::Instant::now();
            std::hint::black_box(checker.check_many(&flat, width));
            start.elapsed().as_secs_f64()
        });
        self.put_checker(key, checker);
        Ok(seconds)
    }

    /// `plan(fingers=None, friction=None, cone_sides=None, method=None, seed=0,
    /// time_limit=60.0, hand=None, **settings)`: a plan, as `fcgrasp plan --json` prints it
    /// (a dict with its keys). The settings are `plan`'s flags in snake_case with its
    /// defaults (`method` portfolio, `objective` epsilon-l1; `heuristic="po-pq"`,
    /// `no_trace=True`, `palm_offset=-60`, ...). The GIL is released while it runs, and
    /// Ctrl-C stops it within a tenth of a second (`KeyboardInterrupt`).
    #[pyo3(signature = (fingers=None, friction=None, cone_sides=None, method=None, seed=0, time_limit=60.0, hand=None, **settings))]
    #[allow(clippy::too_many_arguments)]
    fn plan<'py>(
        &self,
        py: Python<'py>,
        fingers: Option<&Bound<'py, PyAny>>,
        friction: Option<&Bound<'py, PyAny>>,
        cone_sides: Option<&Bound<'py, PyAny>>,
        method: Option<&Bound<'py, PyAny>>,
        seed: u64,
        time_limit: f64,
        hand: Option<&Bound<'py, PyAny>>,
        settings: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let kw = PyDict::new(py);
        for (name, value) in [
            ("fingers", fingers),
            ("friction", friction),
            ("cone_sides", cone_sides),
            ("method", method),
            ("hand", hand),
        ] {
            if let Some(v) = value {
                kw.set_item(name, v)?;
            }
        }
        kw.set_item("seed", seed)?;
        kw.set_item("time_limit", time_limit)?;
        if let Some(s) = settings {
            for (k, _) in s.iter() {
                let k: String = k.extract()?;
                if matches!(k.as_str(), "json" | "quiet" | "plot" | "html") {
                    return Err(PyValueError::new_err(format!(
                        "{k:?} is an output option of the command, not a plan setting"
                    )));
                }
            }
            kw.update(s.as_mapping())?;
        }
        let words = kwarg_words(Some(&kw))?;
        let s = Settings::try_parse_from(words).map_err(|e| usage_error(&e))?;
        let flag = cancel_flag();
        flag.store(false, Ordering::SeqCst);
        let solid = if s.hand.hand.is_some() && !s.hand.options.no_collisions {
            self.solid()?
        } else {
            None
        };
        let planner = s
            .planner(self.set.clone())
            .map_err(|e| to_py(&e))?
            .collision_solid(solid)
            .cancel(Some(flag));
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| planner.plan()));
            let _ = tx.send(r);
        });
        let outcome = py.detach(move || loop {
            match rx.recv_timeout(SIGNAL_POLL) {
                Ok(r) => return Ok(r),
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(PyRuntimeError::new_err(
                        "the plan's thread ended without an answer",
                    ))
                }
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        // Ctrl-C (or another signal handler's exception): stop the search
                        // at its next check and raise once it has stopped.
                        flag.store(true, Ordering::SeqCst);
                        let _ = rx.recv();
                        return Err(e);
                    }
                }
            }
        })?;
        let plan = match outcome {
            Ok(Ok(plan)) => plan,
            Ok(Err(e)) => return Err(to_py(&anyhow::Error::from(e))),
            Err(_) => {
                return Err(PyRuntimeError::new_err(
                    "internal failure (a bug in fcgrasp): the plan panicked",
                ))
            }
        };
        json_dict(py, &plan)
    }
}

/// A report as the Python value of its JSON (the command's output, parsed): lists for
/// arrays, `None` where the JSON has `null`.
fn json_dict<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let json = serde_json::to_value(value).map_err(|e| {
        PyRuntimeError::new_err(format!("internal failure (a bug in fcgrasp): {e}"))
    })?;
    Ok(pythonize::pythonize(py, &json)?)
}

/// A finite float as itself, anything else as `None` (JSON's `null`, as the command prints
/// it).
fn finite(py: Python<'_>, x: f64) -> Bound<'_, PyAny> {
    if x.is_finite() {
        PyFloat::new(py, x).into_any()
    } else {
        py.None().into_bound(py)
    }
}

fn floats<'py>(py: Python<'py>, xs: &[f64]) -> PyResult<Bound<'py, PyList>> {
    PyList::new(py, xs.iter().map(|&x| finite(py, x)))
}

/// [`json_dict`] for a check report, built directly (a check's answer is a few
/// microseconds, and so must its dict be). The same keys in the same order as the
/// command's JSON; `python/tests/test_api.py` compares the two.
fn check_dict<'py>(py: Python<'py>, r: &CheckReport) -> PyResult<Bound<'py, PyDict>> {
    use fcgrasp::closure::Certificate;
    let d = PyDict::new(py);
    let v = &r.verdict;
    d.set_item(intern!(py, "grasp"), PyList::new(py, &r.grasp)?)?;
    d.set_item(intern!(py, "form_closure"), v.form_closure)?;
    d.set_item(intern!(py, "po"), finite(py, v.po))?;
    d.set_item(
        intern!(py, "pq"),
        v.pq.map_or_else(|| py.None().into_bound(py), |x| finite(py, x)),
    )?;
    d.set_item(intern!(py, "rank"), v.rank)?;
    match &v.facet {
        Some(f) => d.set_item(intern!(py, "facet"), floats(py, f)?)?,
        None => d.set_item(intern!(py, "facet"), py.None())?,
    }
    d.set_item(
        intern!(py, "separating_hyperplane"),
        floats(py, &v.separating_hyperplane)?,
    )?;
    let c = PyDict::new(py);
    match &v.certificate {
        Certificate::FormClosure { alpha, residual } => {
            c.set_item(intern!(py, "kind"), intern!(py, "form_closure"))?;
            c.set_item(intern!(py, "alpha"), floats(py, alpha)?)?;
            c.set_item(intern!(py, "residual"), finite(py, *residual))?;
        }
        Certificate::NotFormClosure { direction, max_dot } => {
            c.set_item(intern!(py, "kind"), intern!(py, "not_form_closure"))?;
            c.set_item(intern!(py, "direction"), floats(py, direction)?)?;
            c.set_item(intern!(py, "max_dot"), finite(py, *max_dot))?;
        }
    }
    d.set_item(intern!(py, "certificate"), c)?;
    if let Some(q) = &r.quality {
        let qd = PyDict::new(py);
        qd.set_item(intern!(py, "epsilon_l1"), finite(py, q.epsilon_l1))?;
        qd.set_item(intern!(py, "epsilon_linf"), finite(py, q.epsilon_linf))?;
        qd.set_item(
            intern!(py, "min_singular_value"),
            finite(py, q.min_singular_value),
        )?;
        qd.set_item(intern!(py, "isotropy"), finite(py, q.isotropy))?;
        qd.set_item(intern!(py, "torque_scale"), finite(py, q.torque_scale))?;
        if let Some(mu) = q.friction {
            qd.set_item(intern!(py, "friction"), finite(py, mu))?;
        }
        if let Some(m) = q.cone_sides {
            qd.set_item(intern!(py, "cone_sides"), m)?;
        }
        d.set_item(intern!(py, "quality"), qd)?;
    }
    Ok(d)
}

/// Rows of three as an `(N, 3)` numpy array.
fn array3<'py>(py: Python<'py>, rows: &[[f64; 3]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    Ok(PyArray1::from_vec(py, flat)
        .reshape([rows.len(), 3])?
        .into_any())
}

/// `load(path, **options)`: a mesh or point-cloud file (PLY, OBJ, STL, OFF, PCD, XYZ),
/// loaded as the command loads OBJECT, with its loading flags as options (`resample=3000`,
/// `seed=0`, `com="mesh"`, `normals="estimate"`, `neighbors="knn:8"`, ...). Files are read
/// once per process: loading the same unchanged file again only rebuilds the point set.
#[pyfunction]
#[pyo3(signature = (path, **options))]
pub(crate) fn load(
    path: &Bound<'_, PyAny>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Object> {
    let path: std::path::PathBuf = path.extract()?;
    let path = path
        .to_str()
        .ok_or_else(|| PyValueError::new_err("the path is not valid UTF-8"))?
        .to_owned();
    if let Some(name) = path.strip_prefix(fcgrasp::BUILTIN_PREFIX) {
        return Err(PyValueError::new_err(format!(
            "{path:?} names a built-in object: use fcgrasp.builtin({name:?})"
        )));
    }
    let mut words = vec![path];
    words.extend(kwarg_words(options)?);
    load_words(words)
}

/// `builtin(name, seed=0, **options)`: one of the thesis's objects (`revolved`, `patch`,
/// `airfoil`, `sphere`, `bulb`), as `builtin:NAME` loads; the seed sets its grid's phase.
#[pyfunction]
#[pyo3(signature = (name, seed=0, **options))]
pub(crate) fn builtin(
    name: &str,
    seed: u64,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Object> {
    let mut words = vec![
        format!("{}{name}", fcgrasp::BUILTIN_PREFIX),
        format!("--seed={seed}"),
    ];
    words.extend(kwarg_words(options)?);
    load_words(words)
}
