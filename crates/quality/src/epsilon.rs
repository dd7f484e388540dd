//! The Ferrari-Canny epsilons: the L1 one over the convex hull of every primitive wrench,
//! the L-infinity one over the Minkowski sum of the contacts' hulls with the origin, each
//! computed by [`crate::hull::expand`] and checked by [`verify_l1`] / [`verify_linf`].

use fcgrasp_math::vec6::{dot, norm};
use fcgrasp_wrench::Wrench;

use crate::hull::{
    expand, simplex, Outcome, Support, MAX_ITERATIONS, STOP_ABSOLUTE, STOP_RELATIVE,
};
use crate::verify::{check_polytope, Vertex};
use crate::QualityError;

/// One epsilon, with the certificate of its value.
///
/// `value` is exact to the search's stopping rule: `lower <= epsilon <= upper`, with
/// `upper - lower <= max(1e-12 upper, 1e-14 R)` (`R` the wrench set's radius) when
/// `converged`. `value` is `upper` when the origin is inside (`lower > 0`), else 0.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Epsilon<V> {
    /// The epsilon.
    pub value: f64,
    /// A proven lower bound: the ball of this radius about the origin lies in the set
    /// (0 when the origin is not inside).
    pub lower: f64,
    /// A proven upper bound: the set's support value in `direction`.
    pub upper: f64,
    /// False when a cap on the work stopped the search before the bounds met.
    pub converged: bool,
    /// The certificate.
    pub certificate: EpsilonCertificate<V>,
}

/// The proof of an [`Epsilon`]'s bounds, checkable without the algorithm.
///
/// - Upper bound: `direction` is a unit vector with `max_{x in K} direction.x = upper`.
/// - Lower bound (when `lower > 0`): the polytope with these `vertices` (points of `K`) and
///   these `facets` (6 vertex indices each) has every facet's hyperplane supporting the
///   vertices at distance at least `lower` from the origin, and every ridge (5 of a facet's
///   vertices) shared by exactly two facets. The facets then cover the polytope's boundary
///   (a closed 5-cycle in the boundary 5-sphere is all of it), so the polytope, which lies
///   in `K`, holds the ball of radius `lower`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EpsilonCertificate<V> {
    /// The unit direction attaining `upper`.
    pub direction: Wrench,
    /// The inner polytope's vertices (empty when `lower` is 0).
    pub vertices: Vec<V>,
    /// Its facets, as indices into `vertices`.
    pub facets: Vec<[u32; 6]>,
}

/// The L1 set: the convex hull of the wrenches. A point is named by its index.
struct Hull<'a> {
    wrenches: &'a [Wrench],
    radius: f64,
}

impl Support for Hull<'_> {
    type Key = u32;
    fn support(&self, u: &Wrench) -> (Wrench, u32) {
        let mut best = (0u32, f64::NEG_INFINITY);
        for (i, w) in self.wrenches.iter().enumerate() {
            let d = dot(u, w);
            if d > best.1 {
                best = (i as u32, d);
            }
        }
        (self.wrenches[best.0 as usize], best.0)
    }
    fn radius(&self) -> f64 {
        self.radius
    }
}

impl<'a> Hull<'a> {
    /// The hull of `wrenches`, checked: not empty, finite, indexable by `u32`, not all zero.
    fn of(wrenches: &'a [Wrench]) -> Result<Self, QualityError> {
        checked(wrenches)?;
        if wrenches.len() > u32::MAX as usize {
            return Err(QualityError::TooMany);
        }
        let set = Hull {
            wrenches,
            radius: max_norm(wrenches),
        };
        if !(set.radius > 0.0) {
            return Err(QualityError::Zero);
        }
        Ok(set)
    }
}

/// The L-infinity set: the Minkowski sum over contacts of `conv({0} U W_c)`. A point is
/// named by one choice per contact: 0 for the origin, `j + 1` for the contact's wrench `j`.
struct Sum<'a> {
    contacts: &'a [Vec<Wrench>],
    radius: f64,
}

impl Support for Sum<'_> {
    type Key = Vec<u16>;
    fn support(&self, u: &Wrench) -> (Wrench, Vec<u16>) {
        let mut x = [0.0; 6];
        let mut key = Vec::with_capacity(self.contacts.len());
        for ws in self.contacts {
            let mut best = (0u16, 0.0f64);
            for (j, w) in ws.iter().enumerate() {
                let d = dot(u, w);
                if d > best.1 {
                    best = ((j + 1) as u16, d);
                }
            }
            if best.0 > 0 {
                let w = &ws[best.0 as usize - 1];
                for i in 0..6 {
                    x[i] += w[i];
                }
            }
            key.push(best.0);
        }
        (x, key)
    }
    fn radius(&self) -> f64 {
        self.radius
    }
}

/// `max ||w||` over `ws` (0 when empty).
fn max_norm(ws: &[Wrench]) -> f64 {
    ws.iter().map(norm).fold(0.0, f64::max)
}

fn checked(ws: &[Wrench]) -> Result<(), QualityError> {
    if ws.is_empty() {
        return Err(QualityError::Empty);
    }
    if ws.iter().flatten().any(|x| !x.is_finite()) {
        return Err(QualityError::NotFinite);
    }
    Ok(())
}

/// A facet hyperplane of an epsilon's inner polytope: `normal.x = offset` with unit outward
/// `normal`. Its offset bounds the support value in that direction of every set holding
/// the polytope, which is what a search uses to reject grasps early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// The unit outward normal.
    pub normal: Wrench,
    /// The offset: the signed distance from the origin.
    pub offset: f64,
}

/// The planes of `outcome` (empty when flat or degenerate).
fn planes_of<V>(outcome: &Outcome<V>) -> Vec<Plane> {
    match outcome {
        Outcome::Flat { direction, value } => vec![Plane {
            normal: *direction,
            offset: *value,
        }],
        Outcome::GaveUp => Vec::new(),
        Outcome::Polytope { planes, .. } | Outcome::Below { planes, .. } => planes
            .iter()
            .map(|&(normal, offset)| Plane { normal, offset })
            .collect(),
    }
}

/// What [`epsilon_l1_reaching`] and [`epsilon_linf_reaching`] find.
#[derive(Debug, Clone, PartialEq)]
pub enum Reaching<V> {
    /// The epsilon, with the facet hyperplanes of its inner polytope (it may still be below
    /// the floor: the search stops early only when it can prove that).
    Value(Epsilon<V>, Vec<Plane>),
    /// The epsilon is below the floor: the set's support value in the unit `direction` is
    /// `upper`, below it. `planes` are the inner polytope's facets when the search stopped.
    Below {
        /// The support value in `direction`, an upper bound on the epsilon.
        upper: f64,
        /// The unit direction.
        direction: Wrench,
        /// The facets of the inner polytope so far.
        planes: Vec<Plane>,
    },
}

fn reaching<V>(outcome: Outcome<V>) -> Reaching<V> {
    let planes = planes_of(&outcome);
    match outcome {
        Outcome::Below {
            upper, direction, ..
        } => Reaching::Below {
            upper,
            direction,
            planes,
        },
        other => Reaching::Value(finish(other), planes),
    }
}

fn finish<V>(outcome: Outcome<V>) -> Epsilon<V> {
    match outcome {
        // Never passed here ([`resolved`] turns it into an error); claim nothing.
        Outcome::GaveUp => Epsilon {
            value: f64::NAN,
            lower: 0.0,
            upper: f64::INFINITY,
            converged: false,
            certificate: EpsilonCertificate {
                direction: [0.0; 6],
                vertices: Vec::new(),
                facets: Vec::new(),
            },
        },
        Outcome::Below {
            upper, direction, ..
        } => Epsilon {
            value: 0.0,
            lower: 0.0,
            upper: upper.max(0.0),
            converged: false,
            certificate: EpsilonCertificate {
                direction,
                vertices: Vec::new(),
                facets: Vec::new(),
            },
        },
        Outcome::Flat { direction, value } => Epsilon {
            value: 0.0,
            lower: 0.0,
            upper: value.max(0.0),
            converged: true,
            certificate: EpsilonCertificate {
                direction,
                vertices: Vec::new(),
                facets: Vec::new(),
            },
        },
        Outcome::Polytope {
            lower,
            upper,
            direction,
            keys,
            facets,
            converged,
            ..
        } => {
            if lower > 0.0 {
                Epsilon {
                    value: upper,
                    lower,
                    upper,
                    converged,
                    certificate: EpsilonCertificate {
                        direction,
                        vertices: keys,
                        facets,
                    },
                }
            } else {
                Epsilon {
                    value: 0.0,
                    lower: 0.0,
                    upper: upper.max(0.0),
                    converged,
                    certificate: EpsilonCertificate {
                        direction,
                        vertices: Vec::new(),
                        facets: Vec::new(),
                    },
                }
            }
        }
    }
}

/// The L1 epsilon (Ferrari-Canny Q1) of the primitive wrenches `wrenches` of a grasp: the
/// radius of the largest ball about the origin inside their convex hull, 0 when the origin
/// is not inside it. The certificate names wrenches by their index in `wrenches`.
pub fn epsilon_l1(wrenches: &[Wrench]) -> Result<Epsilon<u32>, QualityError> {
    Ok(epsilon_l1_with_planes(wrenches)?.0)
}

/// [`epsilon_l1`] with the facet hyperplanes of its inner polytope.
pub fn epsilon_l1_with_planes(
    wrenches: &[Wrench],
) -> Result<(Epsilon<u32>, Vec<Plane>), QualityError> {
    match epsilon_l1_reaching(wrenches, f64::NEG_INFINITY)? {
        Reaching::Value(e, planes) => Ok((e, planes)),
        // Unreachable with no floor; a zero epsilon with its direction is still true.
        below @ Reaching::Below { .. } => Ok(below_as_value(below)),
    }
}

fn below_as_value<V>(below: Reaching<V>) -> (Epsilon<V>, Vec<Plane>) {
    match below {
        Reaching::Value(e, planes) => (e, planes),
        Reaching::Below {
            upper,
            direction,
            planes,
        } => (
            finish(Outcome::Below {
                upper,
                direction,
                planes: Vec::new(),
            }),
            planes,
        ),
    }
}

/// [`epsilon_l1_with_planes`] for a caller that needs the epsilon only when it reaches
/// `floor`: the search stops at the first direction whose support value proves it does
/// not ([`Reaching::Below`]). A search that ranks many grasps against the best so far
/// skips most of each losing grasp's work this way.
pub fn epsilon_l1_reaching(wrenches: &[Wrench], floor: f64) -> Result<Reaching<u32>, QualityError> {
    let set = Hull::of(wrenches)?;
    let outcome = match simplex(wrenches) {
        Some(outcome) => outcome,
        None => resolved(|careful| expand(&set, floor, careful, MAX_ITERATIONS))?,
    };
    Ok(reaching(outcome))
}

/// A proof that an L1 epsilon is below a floor: the wrench set's support value in the unit
/// `direction` is `upper`, below the floor. Check it by `max_i direction.w_i < floor` over
/// the wrenches ([`verify_below`]), without the algorithm.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Below {
    /// The support value in `direction`: an upper bound on the epsilon.
    pub upper: f64,
    /// The unit direction.
    pub direction: Wrench,
}

/// Tries to prove that the L1 epsilon of `wrenches` is below `floor` with at most
/// `max_points` support points of the expanding search: `Some` is the proof, `None` says
/// only that none was found within the budget (the epsilon may still be below `floor`).
///
/// This is the cheap test of a search that prunes whole sets of grasps (a grasp's hull lies
/// inside the hull of any superset of its wrenches, so its epsilon is at most theirs): most
/// sets whose epsilon is below the floor show it within a few dozen support points, and a
/// set whose epsilon reaches it costs the budget, not a full hull.
pub fn epsilon_l1_below(
    wrenches: &[Wrench],
    floor: f64,
    max_points: usize,
) -> Result<Option<Below>, QualityError> {
    let set = Hull::of(wrenches)?;
    let below = match expand(&set, floor, false, max_points) {
        Outcome::Below {
            upper, direction, ..
        }
        | Outcome::Polytope {
            upper, direction, ..
        } => (upper < floor).then_some(Below { upper, direction }),
        Outcome::Flat { direction, value } => (value < floor).then_some(Below {
            upper: value,
            direction,
        }),
        Outcome::GaveUp => None,
    };
    // Claim only what the wrenches confirm (the search's value is recomputed here).
    Ok(below.filter(|b| verify_below(wrenches, b, floor)))
}

/// Checks a [`Below`] proof against `wrenches` and `floor`: its direction is a unit vector
/// (to 1e-9) and every wrench has `direction.w` at most `upper`, itself below `floor`.
pub fn verify_below(wrenches: &[Wrench], below: &Below, floor: f64) -> bool {
    let unit = (norm(&below.direction) - 1.0).abs() <= 1e-9;
    let h = wrenches
        .iter()
        .map(|w| dot(&below.direction, w))
        .fold(f64::NEG_INFINITY, f64::max);
    unit && h <= below.upper && below.upper < floor
}

/// The search's outcome, retried once in careful mode when the fast mode gives up;
/// [`QualityError::Unresolved`] when both do (no value is better than a false one).
fn resolved<K>(run: impl Fn(bool) -> Outcome<K>) -> Result<Outcome<K>, QualityError> {
    match run(false) {
        Outcome::GaveUp => match run(true) {
            Outcome::GaveUp => Err(QualityError::Unresolved),
            outcome => Ok(outcome),
        },
        outcome => Ok(outcome),
    }
}

/// The L-infinity epsilon of a grasp whose contact `c` has the primitive wrenches
/// `contacts[c]`: the radius of the largest ball about the origin inside the Minkowski
/// sum over contacts of `conv({0} U contacts[c])` (the wrenches the grasp can resist when
/// each contact's force is at most 1 in its own cone), 0 when the origin is not inside.
/// The certificate names a point of the sum by one choice per contact (0 the origin,
/// `j + 1` the contact's wrench `j`).
pub fn epsilon_linf(contacts: &[Vec<Wrench>]) -> Result<Epsilon<Vec<u16>>, QualityError> {
    Ok(epsilon_linf_with_planes(contacts)?.0)
}

/// [`epsilon_linf`] with the facet hyperplanes of its inner polytope.
pub fn epsilon_linf_with_planes(
    contacts: &[Vec<Wrench>],
) -> Result<(Epsilon<Vec<u16>>, Vec<Plane>), QualityError> {
    Ok(below_as_value(epsilon_linf_reaching(
        contacts,
        f64::NEG_INFINITY,
    )?))
}

/// [`epsilon_linf_with_planes`] stopping early below `floor`, as [`epsilon_l1_reaching`].
pub fn epsilon_linf_reaching(
    contacts: &[Vec<Wrench>],
    floor: f64,
) -> Result<Reaching<Vec<u16>>, QualityError> {
    if contacts.is_empty() {
        return Err(QualityError::Empty);
    }
    for ws in contacts {
        checked(ws)?;
        if ws.len() >= u16::MAX as usize {
            return Err(QualityError::TooMany);
        }
    }
    let radius: f64 = contacts.iter().map(|ws| max_norm(ws)).sum();
    if !(radius > 0.0) {
        return Err(QualityError::Zero);
    }
    let set = Sum { contacts, radius };
    Ok(reaching(resolved(|careful| {
        expand(&set, floor, careful, MAX_ITERATIONS)
    })?))
}

/// Relative slack of [`verify_l1`] and [`verify_linf`], times the set's radius: a value is
/// accepted when its certificate holds to this.
pub const VERIFY_TOLERANCE: f64 = 1e-11;

/// Checks an L1 epsilon's certificate against `wrenches`, without the search: the
/// direction's support value is `upper`, the polytope's facets support its vertices, lie
/// at least `lower` from the origin and close up (every ridge in exactly two facets), and
/// `value` lies between the bounds. Bounds are checked to [`VERIFY_TOLERANCE`] times the
/// set's radius.
pub fn verify_l1(wrenches: &[Wrench], eps: &Epsilon<u32>) -> Result<(), QualityError> {
    checked(wrenches)?;
    let radius = max_norm(wrenches);
    let u = &eps.certificate.direction;
    let h = wrenches
        .iter()
        .map(|w| dot(u, w))
        .fold(f64::NEG_INFINITY, f64::max);
    let points: Result<Vec<Vertex>, QualityError> = eps
        .certificate
        .vertices
        .iter()
        .map(|&i| {
            wrenches
                .get(i as usize)
                .copied()
                .ok_or(QualityError::Certificate("a vertex index is out of range"))
        })
        .collect();
    check_epsilon(eps, h, radius, &points?)
}

/// Checks an L-infinity epsilon's certificate against `contacts` (see [`verify_l1`]).
pub fn verify_linf(contacts: &[Vec<Wrench>], eps: &Epsilon<Vec<u16>>) -> Result<(), QualityError> {
    for ws in contacts {
        checked(ws)?;
    }
    let radius: f64 = contacts.iter().map(|ws| max_norm(ws)).sum();
    let u = &eps.certificate.direction;
    let h: f64 = contacts
        .iter()
        .map(|ws| ws.iter().map(|w| dot(u, w)).fold(0.0, f64::max))
        .sum();
    let mut points = Vec::with_capacity(eps.certificate.vertices.len());
    for key in &eps.certificate.vertices {
        if key.len() != contacts.len() {
            return Err(QualityError::Certificate(
                "a vertex has the wrong number of choices",
            ));
        }
        let mut x = [0.0; 6];
        for (ws, &j) in contacts.iter().zip(key) {
            if j > 0 {
                let w = ws
                    .get(j as usize - 1)
                    .ok_or(QualityError::Certificate("a vertex choice is out of range"))?;
                for i in 0..6 {
                    x[i] += w[i];
                }
            }
        }
        points.push(x);
    }
    check_epsilon(eps, h, radius, &points)
}

fn check_epsilon<V>(
    eps: &Epsilon<V>,
    support: f64,
    radius: f64,
    points: &[Vertex],
) -> Result<(), QualityError> {
    let tol = VERIFY_TOLERANCE * radius;
    let u = &eps.certificate.direction;
    if !((norm(u) - 1.0).abs() <= 1e-9) {
        return Err(QualityError::Certificate(
            "the direction is not a unit vector",
        ));
    }
    if !((support.max(0.0) - eps.upper).abs() <= tol) {
        return Err(QualityError::Certificate(
            "the direction's support value is not the upper bound",
        ));
    }
    if !(eps.lower <= eps.value + tol && eps.value <= eps.upper + tol) {
        return Err(QualityError::Certificate(
            "the value is not between its bounds",
        ));
    }
    if eps.converged {
        let gap = (STOP_RELATIVE * eps.upper.abs()).max(STOP_ABSOLUTE * radius);
        if eps.value > 0.0 && !(eps.upper - eps.lower <= gap + tol) {
            return Err(QualityError::Certificate("the bounds do not meet"));
        }
        if eps.value == 0.0 && !(eps.upper <= gap + tol) {
            return Err(QualityError::Certificate(
                "a zero epsilon's direction has a positive support value",
            ));
        }
    }
    if eps.lower > 0.0 {
        check_polytope(points, &eps.certificate.facets, eps.lower, tol)?;
    }
    Ok(())
}
