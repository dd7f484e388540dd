//! Checking given grasps: [`Checker`].

use fcgrasp_closure::{ClosureOptions, ClosureTester, Verdict};
use fcgrasp_geometry::PointSet;
use fcgrasp_lp::AnySolver;
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};

use fcgrasp_geometry::Vec3;
use fcgrasp_quality::{contact_wrenches, quality, Quality};

use crate::error::Error;
use crate::measure::QualityReport;
use crate::report::CheckReport;
use fcgrasp_search::check_points;
use fcgrasp_search::SearchError;

/// Tests grasps on one object with one contact model, reusing the wrench table and the
/// closure tester's memory (so thousands of grasps cost no set-up each).
///
/// ```
/// use fcgrasp::Checker;
/// use fcgrasp::wrench::{ContactModel, TorqueScale};
/// let sphere = fcgrasp::geometry::generators::by_name("sphere", 0)?.set;
/// let mut checker = Checker::new(
///     &sphere,
///     ContactModel::Frictionless,
///     TorqueScale::Auto,
///     fcgrasp::lp::AnySolver::new(fcgrasp::lp::default_backend())?,
/// )?;
/// // Frictionless contacts on a sphere cannot resist a torque about any axis.
/// let report = checker.check(&[0, 100, 200, 300, 400, 500, 600])?;
/// assert!(!report.verdict.form_closure);
/// assert!(report.verdict.rank < 6);
/// // Not form-closure: every epsilon is 0.
/// assert_eq!(report.quality.unwrap().epsilon_l1, 0.0);
/// // Indices are checked.
/// assert!(checker.check(&[0, 0, 1]).unwrap_err().is_input_error());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct Checker {
    points: usize,
    table: WrenchTable,
    tester: ClosureTester<AnySolver>,
    /// The solver and options `tester` was made with, for the testers of
    /// [`check_many`](Checker::check_many)'s threads.
    solver: AnySolver,
    options: ClosureOptions,
    /// The points' positions and outward normals, for the quality's wrenches.
    contacts: Vec<(Vec3, Vec3)>,
    model: ContactModel,
    quality: bool,
}

impl Checker {
    /// A checker for `set` with this contact model, torque scale and LP backend.
    pub fn new(
        set: &PointSet,
        model: ContactModel,
        torque_scale: TorqueScale,
        solver: AnySolver,
    ) -> Result<Self, Error> {
        Self::with_options(set, model, torque_scale, solver, ClosureOptions::default())
    }

    /// [`new`](Self::new) with the closure test's options.
    pub fn with_options(
        set: &PointSet,
        model: ContactModel,
        torque_scale: TorqueScale,
        solver: AnySolver,
        options: ClosureOptions,
    ) -> Result<Self, Error> {
        model.validate()?;
        let table = WrenchTable::new(set, model, torque_scale)?;
        Ok(Checker {
            points: set.len(),
            table,
            tester: ClosureTester::with_options(solver, options),
            solver,
            options,
            contacts: (0..set.len())
                .map(|i| (set.position(i), set.normal(i)))
                .collect(),
            model,
            quality: true,
        })
    }

    /// Whether [`check`](Self::check) measures the grasp's quality (the default, true).
    pub fn with_quality(mut self, on: bool) -> Self {
        self.quality = on;
        self
    }

    /// The wrench table.
    pub fn table(&self) -> &WrenchTable {
        &self.table
    }

    /// Checks that `grasp` names at least one point, every index in range, none twice.
    pub fn validate(&self, grasp: &[usize]) -> Result<(), Error> {
        check_points(grasp, self.points).map_err(|e| match e {
            SearchError::InvalidGrasp { reason } => Error::invalid("grasp", reason),
            other => other.into(),
        })
    }

    /// The full verdict of `grasp` (validated first).
    pub fn verdict(&mut self, grasp: &[usize]) -> Result<Verdict, Error> {
        self.validate(grasp)?;
        Ok(self.tester.test_grasp(&self.table, grasp)?)
    }

    /// Every quality of `grasp` (validated first), with certificates, measured with the
    /// checker's contact model and torque scale.
    pub fn quality(&self, grasp: &[usize]) -> Result<Quality, Error> {
        self.validate(grasp)?;
        let rho = self.table.rho();
        let contacts = grasp
            .iter()
            .map(|&i| {
                let (p, n) = self.contacts[i];
                contact_wrenches(p, n, self.model, rho)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(quality(&contacts)?)
    }

    /// The report `fcgrasp check` prints for `grasp` (validated first), with its quality
    /// unless [`with_quality`](Self::with_quality) turned it off.
    pub fn check(&mut self, grasp: &[usize]) -> Result<CheckReport, Error> {
        let verdict = self.verdict(grasp)?;
        self.report(grasp, &verdict)
    }

    /// [`check`](Self::check) for many grasps of `width` points each, stored one after
    /// another in `grasps`, on rayon's threads (each with its own closure tester; the wrench
    /// table is shared). Answer `k` is what `check` gives for grasp `k`, in order; a
    /// trailing part shorter than `width` is a grasp of its own, and `width = 0` gives no
    /// answers.
    ///
    /// ```
    /// # use fcgrasp::{Checker, wrench::{ContactModel, TorqueScale}};
    /// let sphere = fcgrasp::geometry::generators::by_name("sphere", 0)?.set;
    /// let solver = fcgrasp::lp::AnySolver::new(fcgrasp::lp::default_backend())?;
    /// let model = ContactModel::frictional(0.5, 8)?;
    /// let mut checker = Checker::new(&sphere, model, TorqueScale::Auto, solver)?;
    /// let answers = checker.check_many(&[0, 300, 500, 0, 1, 2, 7, 7, 8], 3);
    /// assert_eq!(answers.len(), 3);
    /// assert_eq!(answers[0].as_ref().unwrap(), &checker.check(&[0, 300, 500])?);
    /// assert!(answers[2].as_ref().unwrap_err().is_input_error()); // point 7 twice
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn check_many(&self, grasps: &[usize], width: usize) -> Vec<Result<CheckReport, Error>> {
        use rayon::prelude::*;
        if width == 0 {
            return Vec::new();
        }
        grasps
            .par_chunks(width)
            .map_init(
                || ClosureTester::with_options(self.solver, self.options),
                |tester, grasp| {
                    self.validate(grasp)?;
                    let verdict = tester.test_grasp(&self.table, grasp)?;
                    self.report(grasp, &verdict)
                },
            )
            .collect()
    }

    /// The report of a validated grasp and its verdict.
    fn report(&self, grasp: &[usize], verdict: &Verdict) -> Result<CheckReport, Error> {
        let mut report = CheckReport::new(grasp, verdict);
        if self.quality {
            let q = self.quality(grasp)?;
            report.quality = Some(QualityReport::new(&q, self.model, self.table.rho()));
        }
        Ok(report)
    }
}
