//! Arms of several segments (issue 21): a chain of up to [`MAX_SEGMENTS`]
//! skinned segments stacked end to end, each with its own body, caps,
//! skin, features and state, and the whole chain's equilibrium solved
//! together (Newton on the stacked states, exact Jacobian).
//!
//! # Frames
//! Segment `i + 1`'s mount frame 0 is segment `i`'s frame 3, the top plane
//! of its top cap (spec section 2, seed 000 eq. 5): its bottom cap stands
//! on that plane. The chain's base frame is the first segment's frame 0;
//! its gravity (m/s^2) is the first segment's [`Segment::gravity`], and
//! each segment's gravity in its own frame follows from the segments below
//! it, `g_(i+1) = R_i^T g_i`, with `R_i` the rotation of segment `i`'s top
//! cap (the centerline frame at `s = l_cyl`). The gravity a link's segment
//! carries itself is ignored.
//!
//! # Loads
//! Segment `i` carries its own weight (its gravity model, [`crate::gravity`],
//! under its own `g_i`) and everything above it: its top cap's mass (at the
//! cap's centroid, half the cap's length above the cylinder's end), the
//! segments above with their caps, and the tip payload (a mass and a force
//! at the top plane of the last cap, the force in the base frame). With
//! `M_i` the mass above, `S_i` its first moment and `tau_i` the tip point,
//! all in segment `i`'s frame 1:
//!
//! - **lumped** gravity (seed 000 eqs. 15-16 generalised): the resultants
//!   about frame 1's origin, `M = S_i x g_i + tau_i x F_i`, `F = M_i g_i +
//!   F_i`, through the state map (eq. 17, [`Segment::state_map`]), as the
//!   segment's own lumped weight enters;
//! - **distributed** gravity (issue 20): the generalised force of the
//!   loads' virtual work, `Q = (dS_i/dq_i)^T g_i + (dtau_i/dq_i)^T F_i` (the
//!   loads above move rigidly with the top cap), mapped as the distributed
//!   weight is (`crate::gravity::as_resultant`).
//!
//! The recursion from the tip down: `S_n = m_cap c_n + m_pay t_n`,
//! `tau_n = t_n`; below, `S_i = m_cap c_i + M'_(i+1) (t_i + R_i o_(i+1)) +
//! R_i S'_(i+1)` and `tau_i = t_i + R_i (o_(i+1) + tau_(i+1))`, where `t_i`
//! and `c_i` are the top plane's origin and the top cap's centroid,
//! `o_(i+1) = l_cap e3` the next segment's frame 1 in its frame 0, and
//! `M'`, `S'` the next segment's own mass and first moment (at its
//! weight's centre: the midpoint when lumped, the centroid of its
//! quadrature when distributed) added to what it carries.
//!
//! The Jacobian is exact: the segments' own `dg/dq` ([`crate::resultant::evaluate`]), the
//! loads' derivatives through the local kinematics (hyper-dual numbers,
//! [`HyperDual`]) and the recursion, and, for the segments above the
//! first, the change of their gravity with the states below.
//!
//! A chain of one segment without loads is that segment:
//! [`Chain::solve`] calls [`mechanics::solve`] (bit for bit today's
//! segment); [`Chain::solve_stacked`] runs the stacked Newton for any
//! chain. Allocation-free and `no_std`.

#![allow(clippy::needless_range_loop)]

use crate::dual::Dual;
use crate::features::GravityModel;
use crate::frame::Node;
use crate::hyperdual::HyperDual;
use crate::kinematics::top_cap_pose;
use crate::mechanics::{
    self, EquilibriumReport, EquilibriumSettings, EquilibriumStatus, MechanicsError, Start,
};
use crate::real::Real;
use crate::resultant::{evaluate_under, PathState};
use crate::segment::{cross, Segment, MAX_PATHS};
use crate::sensor::SensorMemory;
use crate::state::State;
use nalgebra::{Isometry3, SMatrix, SVector, Vector4};

/// Most segments in a chain.
pub const MAX_SEGMENTS: usize = 4;

/// Unknowns of the stacked state (4 per segment).
pub const CHAIN_DIM: usize = 4 * MAX_SEGMENTS;

type Stack = SVector<f64, CHAIN_DIM>;
// (`solve_leading` expands the largest block as 16)
const _: () = assert!(CHAIN_DIM == 16);
type StackMatrix = SMatrix<f64, CHAIN_DIM, CHAIN_DIM>;

/// A segment of a chain and the mass of its top cap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// The segment (its own gravity is replaced by the chain's, see the
    /// module docs).
    pub segment: Segment,
    /// Mass of its top cap (kg), at the cap's centroid.
    pub top_cap_mass: f64,
}

impl Link {
    /// A link with a massless top cap.
    pub fn new(segment: Segment) -> Self {
        Self {
            segment,
            top_cap_mass: 0.0,
        }
    }
}

/// A load at the chain's tip, the top plane of the last top cap.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Payload {
    /// A mass (kg) at the tip point.
    pub mass: f64,
    /// A force (N) at the tip point, in the chain's base frame.
    pub force: [f64; 3],
}

/// A chain that cannot be built, or a solve that did not converge.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ChainError {
    /// Not 1 to [`MAX_SEGMENTS`] segments.
    #[error("a chain has 1 to {max} segments, got {got}", max = MAX_SEGMENTS)]
    SegmentCount {
        /// Segments given.
        got: usize,
    },
    /// A top cap's mass is negative or not finite.
    #[error("segments[{segment}].top_cap_mass: must be finite and >= 0 kg, got {value}")]
    CapMass {
        /// The segment (0-based).
        segment: usize,
        /// The value given (kg).
        value: f64,
    },
    /// The payload's mass is negative or not finite.
    #[error("payload.mass: must be finite and >= 0 kg, got {value}")]
    PayloadMass {
        /// The value given (kg).
        value: f64,
    },
    /// A component of the payload's force is not finite.
    #[error("payload.force[{axis}]: must be finite, got {value}")]
    PayloadForce {
        /// The component (0, 1, 2).
        axis: usize,
        /// The value given (N).
        value: f64,
    },
    /// The inputs per segment (pressures, memories, start states) are not
    /// one per segment.
    #[error("{what}: expected one per segment ({expected}), got {got}")]
    PerSegment {
        /// What was given.
        what: &'static str,
        /// Segments of the chain.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A segment's inputs are unusable (its pressures, its start).
    #[error("segments[{segment}]: {error}")]
    Segment {
        /// The segment (0-based).
        segment: usize,
        /// What is wrong.
        error: crate::error::InputError,
    },
    /// The iteration did not converge (the report says how it ended; the
    /// final iterate is not kept, so that the error stays small enough to
    /// return by value without allocating).
    #[error("chain mechanics did not converge: {:?} after {} iterations, residual {:.3e}", report.status, report.iterations, report.residual)]
    NotConverged {
        /// The solve's report.
        report: EquilibriumReport,
    },
}

/// A chain's equilibrium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainEquilibrium {
    /// Per segment, its state; entries past `n` are straight.
    pub states: [State; MAX_SEGMENTS],
    /// Per segment, its paths' lengths and tensions.
    pub paths: [[PathState; MAX_PATHS]; MAX_SEGMENTS],
    /// Number of segments.
    pub n: usize,
    /// The solve's report (the residual over the stacked state).
    pub report: EquilibriumReport,
    /// Per segment, the pressures (Pa) it holds under (entries past its
    /// actuators 0).
    pub pressures: [[f64; MAX_PATHS]; MAX_SEGMENTS],
    /// The sensitivity of the stacked state to the pressures, `dQ/dP`
    /// (state units per Pa; column `MAX_PATHS i + a` for segment `i`'s
    /// actuator `a`), by the implicit function theorem on `Q - G(Q, P) =
    /// 0` from the solve's last Jacobian, as [`mechanics::Equilibrium`]'s;
    /// `None` when it could not be factorised.
    pub sensitivity: Option<SMatrix<f64, CHAIN_DIM, PRESSURES>>,
}

/// Pressures of the stacked sensitivity (per segment [`MAX_PATHS`]).
pub const PRESSURES: usize = MAX_PATHS * MAX_SEGMENTS;

impl ChainEquilibrium {
    /// The segments' states.
    pub fn states(&self) -> &[State] {
        &self.states[..self.n]
    }

    /// Segment `i`'s measured-equivalent sensor lengths (m, its sensors in
    /// path order) into `out`; returns how many it has (0 for a segment
    /// past the chain's). As [`mechanics::Equilibrium::sensor_lengths`].
    pub fn sensor_lengths(&self, chain: &Chain, i: usize, out: &mut [f64]) -> usize {
        match (chain.links().get(i), self.paths.get(i)) {
            (Some(link), Some(paths)) => mechanics::sensor_lengths_of(&link.segment, paths, out),
            _ => 0,
        }
    }

    /// A first-order prediction of the chain's equilibrium under other
    /// pressures (per segment), `Q + dQ/dP (P' - P)`: a start for
    /// [`Chain::solve`] off by about the square of the change (as
    /// [`mechanics::Equilibrium::extrapolate`]). `None` without a
    /// sensitivity or when the pressures are not one list per segment of
    /// the lengths solved for.
    pub fn extrapolate(&self, pressures: &[&[f64]]) -> Option<[State; MAX_SEGMENTS]> {
        let d = self.sensitivity?;
        if pressures.len() != self.n {
            return None;
        }
        let mut x = stack(&self.states);
        for (i, p) in pressures.iter().enumerate() {
            if p.len() > MAX_PATHS {
                return None;
            }
            for (a, v) in p.iter().enumerate() {
                let dp = v - self.pressures[i][a];
                if dp != 0.0 {
                    x += d.column(MAX_PATHS * i + a) * dp;
                }
            }
        }
        let q = unstack(&x);
        q.iter()
            .all(|q| q.is_finite() && q.lambda > 0.0)
            .then_some(q)
    }
}

/// Per segment, the pressures of `pressures` in fixed arrays.
fn held(pressures: &[&[f64]]) -> [[f64; MAX_PATHS]; MAX_SEGMENTS] {
    let mut out = [[0.0; MAX_PATHS]; MAX_SEGMENTS];
    for (o, p) in out.iter_mut().zip(pressures.iter()) {
        for (a, v) in o.iter_mut().zip(p.iter()) {
            *a = *v;
        }
    }
    out
}

/// The chain's stacked `G(Q)` (the right-hand side of `Q = G(Q)`, state
/// units) and, when asked, its Jacobian `dG/dQ`, with each segment's path
/// states.
#[derive(Clone, Copy, Debug)]
pub struct ChainEvaluation {
    /// `G` over the stacked state; blocks past the chain's segments hold
    /// the straight state.
    pub g: Stack,
    /// `dG/dQ`, when asked.
    pub jacobian: Option<StackMatrix>,
    /// Per segment, its paths' lengths and tensions.
    pub paths: [[PathState; MAX_PATHS]; MAX_SEGMENTS],
    /// Per segment, its paths' `dl_k/dq` (m per state unit, seed 000 eq.
    /// 13a; the path lengths' gradient in the segment's own state), when
    /// the Jacobian was asked; zero otherwise and past the chain.
    pub dl_dq: [[[f64; 4]; MAX_PATHS]; MAX_SEGMENTS],
    /// Whether every interface split converged.
    pub splits_converged: bool,
}

impl ChainEvaluation {
    /// Before any evaluation.
    pub fn empty() -> Self {
        ChainEvaluation {
            g: Stack::zeros(),
            jacobian: None,
            paths: [[PathState::default(); MAX_PATHS]; MAX_SEGMENTS],
            dl_dq: [[[0.0; 4]; MAX_PATHS]; MAX_SEGMENTS],
            splits_converged: true,
        }
    }
}

/// The tip's position and axis with their derivatives over the stacked
/// state ([`Chain::tip_pose_jacobian`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipJacobian {
    /// The tip (m, base frame).
    pub position: [f64; 3],
    /// The tip's axis (unit, base frame): the last top plane's normal.
    pub axis: [f64; 3],
    /// `d position / dQ` (m per state unit).
    pub d_position: SMatrix<f64, 3, CHAIN_DIM>,
    /// `d axis / dQ` (per state unit).
    pub d_axis: SMatrix<f64, 3, CHAIN_DIM>,
}

/// A chain of segments with its tip payload.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chain {
    links: [Link; MAX_SEGMENTS],
    n: usize,
    payload: Payload,
}

/// A segment's kinematics that the loads need, functions of its state:
/// its top cap's rotation `R` (rows `r[a][b] = R_ab`), the top plane's
/// origin `t`, the top cap's centroid `c` and its own weight's centre `b`
/// (m, frame 1).
struct Local<T> {
    r: [[T; 3]; 3],
    t: [T; 3],
    c: [T; 3],
    b: [T; 3],
}

/// A segment's top cap, functions of its state: the rotation `R` (rows
/// `r[a][b] = R_ab`) and the cylinder's end `p` (m, frame 1).
fn top_cap<T: Real>(seg: &Segment, q: &[T; 4]) -> ([[T; 3]; 3], [T; 3]) {
    let l = seg.body().length;
    let end = Node::new(q, l, l);
    let (sn, cs) = end.twist.sin_cos();
    let rz = |v: [T; 3]| [cs * v[0] - sn * v[1], sn * v[0] + cs * v[1], v[2]];
    // R = Rz(alpha) R_pcc, column by column
    let cols = [
        rz(end.rotate_planar([1.0, 0.0])),
        rz(end.rotate_planar([0.0, 1.0])),
        rz(end.tangent),
    ];
    let mut r = [[T::cst(0.0); 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            r[a][b] = cols[b][a];
        }
    }
    (r, end.position())
}

fn local<T: Real>(seg: &Segment, q: &[T; 4]) -> Local<T> {
    let body = seg.body();
    let (l, cap) = (body.length, body.cap_length);
    let (r, p) = top_cap(seg, q);
    // (the cap's axis is R's third column)
    let t = core::array::from_fn(|a| p[a] + r[a][2] * cap);
    let c = core::array::from_fn(|a| p[a] + r[a][2] * (0.5 * cap));
    let b = match seg.features().gravity_model {
        GravityModel::Lumped => Node::new(q, 0.5 * l, l).position(),
        GravityModel::Distributed => {
            let mut m = [T::cst(0.0); 3];
            for [s, w] in seg.weight_rule() {
                let x = Node::new(q, *s, l).position();
                for a in 0..3 {
                    m[a] = m[a] + x[a] * (w / l);
                }
            }
            m
        }
    };
    Local { r, t, c, b }
}

/// A dual 3-vector's values and gradients (its Hessians, where asked, in
/// [`LocalHessians`]).
struct Parts {
    v: [f64; 3],
    d: [[f64; 3]; 4],
}

impl Parts {
    const ZERO: Parts = Parts {
        v: [0.0; 3],
        d: [[0.0; 3]; 4],
    };

    /// The values and gradients of `x`, and its Hessians into `h`.
    fn fill(&mut self, x: &[HyperDual<4>; 3], h: &mut [[[f64; 3]; 4]; 4]) {
        for a in 0..3 {
            self.v[a] = x[a].v;
            for j in 0..4 {
                self.d[j][a] = x[a].d[j];
                for k in 0..4 {
                    h[j][k][a] = x[a].h[j][k];
                }
            }
        }
    }
}

/// `M v` for a 3x3 matrix of rows.
fn mul(m: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    core::array::from_fn(|a| m[a][0] * v[0] + m[a][1] * v[1] + m[a][2] * v[2])
}

/// `M^T v`.
fn mul_t(m: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    core::array::from_fn(|a| m[0][a] * v[0] + m[1][a] * v[1] + m[2][a] * v[2])
}

fn add3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale3(s: f64, a: [f64; 3]) -> [f64; 3] {
    [s * a[0], s * a[1], s * a[2]]
}

fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A segment's local kinematics as values with their first derivatives.
struct LocalParts {
    /// `R` and `dR/dq_j`, as rows.
    r: [[f64; 3]; 3],
    dr: [[[f64; 3]; 3]; 4],
    t: Parts,
    c: Parts,
    b: Parts,
}

/// Their second derivatives, `d2/dq_j dq_k` (distributed gravity's
/// Jacobian only: 2.3 KB a segment that a lumped chain's evaluation does
/// not zero).
struct LocalHessians {
    r: [[[[f64; 3]; 3]; 4]; 4],
    t: [[[f64; 3]; 4]; 4],
    c: [[[f64; 3]; 4]; 4],
    b: [[[f64; 3]; 4]; 4],
}

impl LocalHessians {
    const ZERO: LocalHessians = LocalHessians {
        r: [[[[0.0; 3]; 3]; 4]; 4],
        t: [[[0.0; 3]; 4]; 4],
        c: [[[0.0; 3]; 4]; 4],
        b: [[[0.0; 3]; 4]; 4],
    };
}

impl LocalParts {
    const ZERO: LocalParts = LocalParts {
        r: [[0.0; 3]; 3],
        dr: [[[0.0; 3]; 3]; 4],
        t: Parts::ZERO,
        c: Parts::ZERO,
        b: Parts::ZERO,
    };

    /// Fills `self` for `seg` at `q`: the values alone, or with their
    /// gradients (duals) when `first_order`, or with their Hessians too
    /// (hyper-duals) into `hessians` when given; the orders not filled are
    /// left as they were and not read.
    fn fill(
        &mut self,
        seg: &Segment,
        q: &State,
        first_order: bool,
        hessians: Option<&mut LocalHessians>,
    ) {
        if !first_order {
            let l = local(seg, &q.to_array());
            self.r = l.r;
            self.t.v = l.t;
            self.c.v = l.c;
            self.b.v = l.b;
            return;
        }
        let Some(hess) = hessians else {
            let l = local(seg, &Dual::<4>::vars(q.to_array()));
            for (part, x) in [
                (&mut self.t, &l.t),
                (&mut self.c, &l.c),
                (&mut self.b, &l.b),
            ] {
                for a in 0..3 {
                    part.v[a] = x[a].v;
                    for j in 0..4 {
                        part.d[j][a] = x[a].d[j];
                    }
                }
            }
            for a in 0..3 {
                for b in 0..3 {
                    self.r[a][b] = l.r[a][b].v;
                    for j in 0..4 {
                        self.dr[j][a][b] = l.r[a][b].d[j];
                    }
                }
            }
            return;
        };
        let l = local(seg, &HyperDual::<4>::vars(q.to_array()));
        self.t.fill(&l.t, &mut hess.t);
        self.c.fill(&l.c, &mut hess.c);
        self.b.fill(&l.b, &mut hess.b);
        for a in 0..3 {
            for b in 0..3 {
                let x = l.r[a][b];
                self.r[a][b] = x.v;
                for j in 0..4 {
                    self.dr[j][a][b] = x.d[j];
                    for k in 0..4 {
                        hess.r[j][k][a][b] = x.h[j][k];
                    }
                }
            }
        }
    }
}

impl Chain {
    /// A chain of `links` (base first) carrying `payload`; the chain's
    /// gravity is the first segment's.
    pub fn new(links: &[Link], payload: Payload) -> Result<Self, ChainError> {
        let n = links.len();
        let Some(first) = links.first() else {
            return Err(ChainError::SegmentCount { got: 0 });
        };
        if n > MAX_SEGMENTS {
            return Err(ChainError::SegmentCount { got: n });
        }
        for (i, l) in links.iter().enumerate() {
            if !(l.top_cap_mass >= 0.0 && l.top_cap_mass.is_finite()) {
                return Err(ChainError::CapMass {
                    segment: i,
                    value: l.top_cap_mass,
                });
            }
        }
        if !(payload.mass >= 0.0 && payload.mass.is_finite()) {
            return Err(ChainError::PayloadMass {
                value: payload.mass,
            });
        }
        for (axis, v) in payload.force.iter().enumerate() {
            if !v.is_finite() {
                return Err(ChainError::PayloadForce { axis, value: *v });
            }
        }
        let mut all = [*first; MAX_SEGMENTS];
        all[..n].copy_from_slice(links);
        Ok(Self {
            links: all,
            n,
            payload,
        })
    }

    /// A chain of one segment, without loads: the segment itself.
    pub fn single(segment: Segment) -> Self {
        Self {
            links: [Link::new(segment); MAX_SEGMENTS],
            n: 1,
            payload: Payload::default(),
        }
    }

    /// Number of segments.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Never empty (kept for the `len` convention).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The links, base first.
    pub fn links(&self) -> &[Link] {
        &self.links[..self.n]
    }

    /// Each segment's initial sensor memory ([`Segment::initial_memory`]),
    /// base first; entries past the chain's segments are unused (pass
    /// `&memory[..chain.len()]`).
    pub fn initial_memory(&self) -> [SensorMemory; MAX_SEGMENTS] {
        let mut m = [SensorMemory::ZERO; MAX_SEGMENTS];
        for (m, link) in m.iter_mut().zip(self.links()) {
            *m = link.segment.initial_memory();
        }
        m
    }

    /// The tip payload.
    pub fn payload(&self) -> Payload {
        self.payload
    }

    /// The chain's gravity in its base frame (m/s^2): the first segment's.
    pub fn gravity(&self) -> [f64; 3] {
        self.links[0].segment.gravity()
    }

    /// Whether the chain is one segment without loads (then it is the
    /// segment itself).
    fn is_plain_segment(&self) -> bool {
        self.n == 1
            && self.links[0].top_cap_mass == 0.0
            && self.payload.mass == 0.0
            && self.payload.force == [0.0; 3]
    }

    /// The pose of each segment's frame 0 (its mount) and of the tip (the
    /// last top cap's top plane) in the chain's base frame: the
    /// composition of the segments' top-cap transforms
    /// ([`top_cap_pose`], seed 000 eq. 5). Returns the tip.
    pub fn tip_pose(&self, states: &[State]) -> Isometry3<f64> {
        let mut pose = Isometry3::identity();
        for (link, q) in self.links().iter().zip(states.iter()) {
            pose *= top_cap_pose(&link.segment, q);
        }
        pose
    }

    /// The tip's position (m, in the chain's base frame: the origin of the
    /// last top cap's top plane, [`Chain::tip_pose`]'s translation) and its
    /// derivative with respect to the stacked state, `d tip / dQ` (m per
    /// state unit; column `4 i + c` for segment `i`'s component `c`,
    /// columns past the chain's segments zero); [`Chain::tip_pose_jacobian`]'s
    /// position part.
    pub fn tip_position_jacobian(
        &self,
        states: &[State],
    ) -> ([f64; 3], SMatrix<f64, 3, CHAIN_DIM>) {
        let t = self.tip_pose_jacobian(states);
        (t.position, t.d_position)
    }

    /// The tip's position and axis (the last top plane's normal, the tip
    /// pose's third column; unit, base frame) with their derivatives with
    /// respect to the stacked state (columns as
    /// [`Chain::tip_position_jacobian`]'s). Exact: with each segment's
    /// top-cap rotation `R_i` and top-plane origin `p_i` (seed 000 eq. 5,
    /// in its frame 0; dual numbers through the local kinematics), the tip
    /// is `s_0` of `s_i = p_i + R_i s_(i+1)`, `s_n = 0`, and the axis `v_0`
    /// of `v_i = R_i v_(i+1)`, `v_n = e3`, so that `d tip / dq_i = R_0 ..
    /// R_(i-1) (dp_i/dq_i + dR_i/dq_i s_(i+1))` and `d axis / dq_i = R_0 ..
    /// R_(i-1) dR_i/dq_i v_(i+1)`.
    pub fn tip_pose_jacobian(&self, states: &[State]) -> TipJacobian {
        let n = self.n.min(states.len());
        let mut r = [[[0.0; 3]; 3]; MAX_SEGMENTS];
        let mut dr = [[[[0.0; 3]; 3]; 4]; MAX_SEGMENTS];
        let mut p = [[0.0; 3]; MAX_SEGMENTS];
        let mut dp = [[[0.0; 3]; 4]; MAX_SEGMENTS];
        for i in 0..n {
            let seg = &self.links[i].segment;
            let cap = seg.body().cap_length;
            let (rot, end) = top_cap(seg, &Dual::<4>::vars(states[i].to_array()));
            for a in 0..3 {
                // the top plane, `l_cap` along the cap's axis; frame 0 -> 1:
                // the bottom cap, `l_cap e3` (eq. 5)
                let t = end[a] + rot[a][2] * cap;
                p[i][a] = t.v + if a == 2 { cap } else { 0.0 };
                for j in 0..4 {
                    dp[i][j][a] = t.d[j];
                }
                for b in 0..3 {
                    r[i][a][b] = rot[a][b].v;
                    for j in 0..4 {
                        dr[i][j][a][b] = rot[a][b].d[j];
                    }
                }
            }
        }
        let mut suffix = [[0.0; 3]; MAX_SEGMENTS + 1];
        let mut axis = [[0.0; 3]; MAX_SEGMENTS + 1];
        axis[n] = [0.0, 0.0, 1.0];
        for i in (0..n).rev() {
            suffix[i] = add3(p[i], mul(&r[i], &suffix[i + 1]));
            axis[i] = mul(&r[i], &axis[i + 1]);
        }
        let mut d_position = SMatrix::<f64, 3, CHAIN_DIM>::zeros();
        let mut d_axis = SMatrix::<f64, 3, CHAIN_DIM>::zeros();
        let mut before = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        for i in 0..n {
            for j in 0..4 {
                let d = mul(&before, &add3(dp[i][j], mul(&dr[i][j], &suffix[i + 1])));
                let e = mul(&before, &mul(&dr[i][j], &axis[i + 1]));
                for a in 0..3 {
                    d_position[(a, 4 * i + j)] = d[a];
                    d_axis[(a, 4 * i + j)] = e[a];
                }
            }
            before = core::array::from_fn(|a| {
                core::array::from_fn(|b| (0..3).map(|k| before[a][k] * r[i][k][b]).sum())
            });
        }
        TipJacobian {
            position: suffix[0],
            axis: axis[0],
            d_position,
            d_axis,
        }
    }

    /// The mount pose (frame 0) of segment `i` in the chain's base frame.
    pub fn mount_pose(&self, states: &[State], i: usize) -> Isometry3<f64> {
        let mut pose = Isometry3::identity();
        for (link, q) in self.links().iter().zip(states.iter()).take(i) {
            pose *= top_cap_pose(&link.segment, q);
        }
        pose
    }

    /// Checks the per-segment inputs.
    fn check_inputs(
        &self,
        pressures: &[&[f64]],
        memory: &[SensorMemory],
        start: Option<&[State]>,
    ) -> Result<(), ChainError> {
        let per = |what, got: usize| {
            if got == self.n {
                Ok(())
            } else {
                Err(ChainError::PerSegment {
                    what,
                    expected: self.n,
                    got,
                })
            }
        };
        per("pressures", pressures.len())?;
        per("memory", memory.len())?;
        if let Some(s) = start {
            per("start", s.len())?;
        }
        for (i, (link, p)) in self.links().iter().zip(pressures.iter()).enumerate() {
            mechanics::check_pressures(&link.segment, p)
                .map_err(|error| ChainError::Segment { segment: i, error })?;
            if let Some(q) = start.and_then(|s| s.get(i)) {
                if !q.is_finite() || q.lambda <= 0.0 {
                    return Err(ChainError::Segment {
                        segment: i,
                        error: crate::error::InputError::BadState,
                    });
                }
            }
        }
        Ok(())
    }

    /// `G(Q)` of the stacked states `states` (one per segment) under
    /// `pressures` (Pa, per segment one per actuator) and the sensors'
    /// `memory`, with its Jacobian when `jacobian` (module docs); `near`:
    /// per segment, path states to start the interface splits from.
    /// Inputs are not checked here ([`Chain::solve`] does).
    pub fn evaluate(
        &self,
        states: &[State],
        pressures: &[&[f64]],
        memory: &[SensorMemory],
        jacobian: bool,
        near: Option<&[[PathState; MAX_PATHS]; MAX_SEGMENTS]>,
    ) -> ChainEvaluation {
        let mut out = ChainEvaluation::empty();
        self.evaluate_into(states, pressures, memory, jacobian, near, &mut out);
        out
    }

    /// [`Chain::evaluate`] into `out` (no copy of the evaluation; the
    /// solver's working form).
    pub fn evaluate_into(
        &self,
        states: &[State],
        pressures: &[&[f64]],
        memory: &[SensorMemory],
        jacobian: bool,
        near: Option<&[[PathState; MAX_PATHS]; MAX_SEGMENTS]>,
        out: &mut ChainEvaluation,
    ) {
        let n = self
            .n
            .min(states.len())
            .min(pressures.len())
            .min(memory.len());
        out.g = Stack::zeros();
        out.jacobian = jacobian.then(StackMatrix::zeros);
        out.splits_converged = true;
        for i in 0..MAX_SEGMENTS {
            // (blocks past the chain hold the straight state)
            out.g[4 * i + 2] = State::STRAIGHT.lambda;
        }
        for d in out.dl_dq.iter_mut().skip(n) {
            *d = [[0.0; 4]; MAX_PATHS];
        }
        let distributed = self
            .links()
            .iter()
            .any(|l| l.segment.features().gravity_model == GravityModel::Distributed);
        // first derivatives of the loads' positions: for the Jacobian, and
        // for the virtual work itself; second: the virtual work's Jacobian
        let first_order = jacobian || distributed;
        let second_order = jacobian && distributed;
        // forward: each segment's gravity and the payload's force in its
        // frame 1, and their derivatives over the stacked state
        let mut loc = [LocalParts::ZERO; MAX_SEGMENTS];
        let mut hessians_store;
        let hessians: &mut [LocalHessians] = if second_order {
            hessians_store = [LocalHessians::ZERO; MAX_SEGMENTS];
            &mut hessians_store
        } else {
            &mut []
        };
        let mut gam = [[0.0; 3]; MAX_SEGMENTS];
        let mut frc = [[0.0; 3]; MAX_SEGMENTS];
        let mut dgam = [[[0.0; 3]; CHAIN_DIM]; MAX_SEGMENTS];
        let mut dfrc = [[[0.0; 3]; CHAIN_DIM]; MAX_SEGMENTS];
        gam[0] = self.gravity();
        frc[0] = self.payload.force;
        for i in 0..n {
            loc[i].fill(
                &self.links[i].segment,
                &states[i],
                first_order,
                hessians.get_mut(i),
            );
            let lp = &loc[i];
            if i + 1 < n {
                gam[i + 1] = mul_t(&lp.r, &gam[i]);
                frc[i + 1] = mul_t(&lp.r, &frc[i]);
                if jacobian {
                    for col in 0..4 * i {
                        dgam[i + 1][col] = mul_t(&lp.r, &dgam[i][col]);
                        dfrc[i + 1][col] = mul_t(&lp.r, &dfrc[i][col]);
                    }
                    for j in 0..4 {
                        dgam[i + 1][4 * i + j] = mul_t(&lp.dr[j], &gam[i]);
                        dfrc[i + 1][4 * i + j] = mul_t(&lp.dr[j], &frc[i]);
                    }
                }
            }
        }
        // backward: what each segment carries, from the tip down
        let mut mass_above = [0.0; MAX_SEGMENTS];
        let mut s = [[0.0; 3]; MAX_SEGMENTS];
        let mut tau = [[0.0; 3]; MAX_SEGMENTS];
        // d/dQ of S_i and tau_i (columns of segments >= i)
        let mut ds = [[[0.0; 3]; CHAIN_DIM]; MAX_SEGMENTS];
        let mut dtau = [[[0.0; 3]; CHAIN_DIM]; MAX_SEGMENTS];
        // d/dQ of dS_i/dq_ij and dtau_i/dq_ij (distributed only: 12 KB
        // that a lumped chain's evaluation does not zero)
        let mut second_store;
        let mut d2 = if second_order {
            second_store = SecondOrder::ZERO;
            Some(&mut second_store)
        } else {
            None
        };
        for i in (0..n).rev() {
            let lp = &loc[i];
            let cap = self.links[i].top_cap_mass;
            let own = 4 * i;
            if i + 1 == n {
                let mp = self.payload.mass;
                mass_above[i] = cap + mp;
                s[i] = add3(scale3(cap, lp.c.v), scale3(mp, lp.t.v));
                tau[i] = lp.t.v;
                for j in 0..4 {
                    if !first_order {
                        break;
                    }
                    ds[i][own + j] = add3(scale3(cap, lp.c.d[j]), scale3(mp, lp.t.d[j]));
                    dtau[i][own + j] = lp.t.d[j];
                    let (Some(d2), Some(lh)) = (d2.as_deref_mut(), hessians.get(i)) else {
                        continue;
                    };
                    for k in 0..4 {
                        d2.s[i][j][own + k] = add3(scale3(cap, lh.c[j][k]), scale3(mp, lh.t[j][k]));
                        d2.tau[i][j][own + k] = lh.t[j][k];
                    }
                }
                continue;
            }
            // the next segment's own weight added to what it carries, in
            // its frame 1
            let next = &self.links[i + 1].segment;
            let nl = &loc[i + 1];
            let m_next = next.body().mass;
            let mp_next = m_next + mass_above[i + 1];
            let sp_next = add3(scale3(m_next, nl.b.v), s[i + 1]);
            let o = [0.0, 0.0, next.body().cap_length];
            let to = add3(lp.t.v, mul(&lp.r, &o));
            mass_above[i] = cap + mp_next;
            s[i] = add3(
                add3(scale3(cap, lp.c.v), scale3(mp_next, to)),
                mul(&lp.r, &sp_next),
            );
            let o_tau = add3(o, tau[i + 1]);
            tau[i] = add3(lp.t.v, mul(&lp.r, &o_tau));
            if !first_order {
                continue;
            }
            let mut dsp_next = [[0.0; 3]; CHAIN_DIM];
            let above = 4 * (i + 1);
            dsp_next[above..].copy_from_slice(&ds[i + 1][above..]);
            for j in 0..4 {
                dsp_next[above + j] = add3(dsp_next[above + j], scale3(m_next, nl.b.d[j]));
            }
            for j in 0..4 {
                let dto = add3(lp.t.d[j], mul(&lp.dr[j], &o));
                ds[i][own + j] = add3(
                    add3(scale3(cap, lp.c.d[j]), scale3(mp_next, dto)),
                    mul(&lp.dr[j], &sp_next),
                );
                dtau[i][own + j] = add3(lp.t.d[j], mul(&lp.dr[j], &o_tau));
                let (Some(d2), Some(lh)) = (d2.as_deref_mut(), hessians.get(i)) else {
                    continue;
                };
                for k in 0..4 {
                    let d2to = add3(lh.t[j][k], mul(&lh.r[j][k], &o));
                    d2.s[i][j][own + k] = add3(
                        add3(scale3(cap, lh.c[j][k]), scale3(mp_next, d2to)),
                        mul(&lh.r[j][k], &sp_next),
                    );
                    d2.tau[i][j][own + k] = add3(lh.t[j][k], mul(&lh.r[j][k], &o_tau));
                }
                for col in 4 * (i + 1)..CHAIN_DIM {
                    d2.s[i][j][col] = mul(&lp.dr[j], &dsp_next[col]);
                    d2.tau[i][j][col] = mul(&lp.dr[j], &dtau[i + 1][col]);
                }
            }
            for col in 4 * (i + 1)..CHAIN_DIM {
                ds[i][col] = mul(&lp.r, &dsp_next[col]);
                dtau[i][col] = mul(&lp.r, &dtau[i + 1][col]);
            }
        }
        // each segment: its own evaluation under its gravity, plus the
        // loads above it
        for i in 0..n {
            let link = &self.links[i];
            let own = 4 * i;
            let seg = &link.segment;
            // (a gravity that is not finite: the segment's own, as
            // `Segment::with_gravity` refuses it)
            let gi = if gam[i].iter().all(|v| v.is_finite()) {
                gam[i]
            } else {
                seg.gravity()
            };
            let ev = evaluate_under(
                seg,
                gi,
                &states[i],
                pressures[i],
                &memory[i],
                jacobian,
                near.map(|p| &p[i]),
            );
            out.paths[i] = ev.paths;
            out.dl_dq[i] = ev.jacobian.map_or([[0.0; 4]; MAX_PATHS], |d| d.dl_dq);
            out.splits_converged &= ev.splits_converged;
            for a in 0..4 {
                out.g[own + a] = ev.g[a];
            }
            let weighs = seg.features().gravity;
            let (gv, mw) = if weighs {
                (gam[i], mass_above[i])
            } else {
                ([0.0; 3], 0.0)
            };
            let f = frc[i];
            let lumped = seg.features().gravity_model == GravityModel::Lumped;
            let l = seg.body().length;
            let gd = if lumped {
                seg.state_map(
                    add3(cross(s[i], gv), cross(tau[i], f)),
                    add3(scale3(mw, gv), f),
                )
            } else {
                let q: [f64; 4] = core::array::from_fn(|j| {
                    let sw = if weighs {
                        dot3(&gv, &ds[i][own + j])
                    } else {
                        0.0
                    };
                    sw + dot3(&f, &dtau[i][own + j])
                });
                crate::gravity::as_resultant(seg, q)
            };
            for a in 0..4 {
                out.g[own + a] += gd[a];
            }
            let Some(jac) = out.jacobian.as_mut() else {
                continue;
            };
            if let Some(d) = &ev.jacobian {
                for a in 0..4 {
                    for b in 0..4 {
                        jac[(own + a, own + b)] = d.dg_dq[(a, b)];
                    }
                }
            }
            // the own weight's change with the gravity below: linear in g_i
            let gamma_cols = if weighs && i > 0 {
                let mid = Node::new(&states[i].to_array(), 0.5 * l, l).position();
                core::array::from_fn(|c| {
                    let mut e = [0.0; 3];
                    e[c] = 1.0;
                    let mut col = Vector4::zeros();
                    crate::gravity::add(seg, e, &states[i], mid, &[[0.0; 4]; 3], &mut col, None);
                    col
                })
            } else {
                [Vector4::zeros(); 3]
            };
            for col in 0..CHAIN_DIM {
                let below = col < own;
                if col >= 4 * n {
                    continue;
                }
                let dg: [f64; 4] = if below {
                    let (dgv, df) = (if weighs { dgam[i][col] } else { [0.0; 3] }, dfrc[i][col]);
                    let mut v = if lumped {
                        seg.state_map(
                            add3(cross(s[i], dgv), cross(tau[i], df)),
                            add3(scale3(mw, dgv), df),
                        )
                    } else {
                        let q: [f64; 4] = core::array::from_fn(|j| {
                            dot3(&dgv, &ds[i][own + j]) + dot3(&df, &dtau[i][own + j])
                        });
                        crate::gravity::as_resultant(seg, q)
                    };
                    for a in 0..4 {
                        v[a] += gamma_cols[0][a] * dgv[0]
                            + gamma_cols[1][a] * dgv[1]
                            + gamma_cols[2][a] * dgv[2];
                    }
                    v
                } else if lumped {
                    seg.state_map(
                        add3(cross(ds[i][col], gv), cross(dtau[i][col], f)),
                        [0.0; 3],
                    )
                } else {
                    // (distributed with the Jacobian: `d2` is there)
                    let q: [f64; 4] = core::array::from_fn(|j| {
                        let Some(d) = d2.as_deref() else {
                            return 0.0;
                        };
                        let sw = if weighs {
                            dot3(&gv, &d.s[i][j][col])
                        } else {
                            0.0
                        };
                        sw + dot3(&f, &d.tau[i][j][col])
                    });
                    crate::gravity::as_resultant(seg, q)
                };
                for a in 0..4 {
                    jac[(own + a, col)] += dg[a];
                }
            }
        }
    }

    /// The chain's equilibrium under `pressures` (Pa; per segment one per
    /// actuator, in path order) with the sensors' `memory` (per segment),
    /// from `start` (per segment; `None`: straight). A chain of one
    /// segment without loads is solved as that segment
    /// ([`mechanics::solve`]); any other by [`Chain::solve_stacked`].
    pub fn solve(
        &self,
        pressures: &[&[f64]],
        memory: &[SensorMemory],
        start: Option<&[State]>,
        settings: &EquilibriumSettings,
    ) -> Result<ChainEquilibrium, ChainError> {
        self.check_inputs(pressures, memory, start)?;
        if !self.is_plain_segment() {
            return self.solve_stacked(pressures, memory, start, settings);
        }
        let seg = &self.links[0].segment;
        let st = start.and_then(|s| s.first());
        match mechanics::solve(seg, pressures[0], &memory[0], Start::from(st), settings) {
            Ok(e) => {
                let mut out = ChainEquilibrium {
                    states: [State::STRAIGHT; MAX_SEGMENTS],
                    paths: [[PathState::default(); MAX_PATHS]; MAX_SEGMENTS],
                    n: 1,
                    report: e.report,
                    pressures: held(pressures),
                    sensitivity: e.sensitivity.map(|d| {
                        let mut m = SMatrix::<f64, CHAIN_DIM, PRESSURES>::zeros();
                        m.fixed_view_mut::<4, MAX_PATHS>(0, 0).copy_from(&d);
                        m
                    }),
                };
                out.states[0] = e.state;
                out.paths[0] = e.paths;
                Ok(out)
            }
            Err(MechanicsError::Input(error)) => Err(ChainError::Segment { segment: 0, error }),
            Err(MechanicsError::NotConverged { report, .. }) => {
                Err(ChainError::NotConverged { report })
            }
        }
    }

    /// The chain's equilibrium by Newton's method on the stacked states
    /// (`R(Q) = Q - G(Q) = 0`, exact Jacobian [`Chain::evaluate`]), each
    /// segment's step bounded as in [`mechanics::solve`] (the whole step
    /// scaled by the tightest), with a backtracking line search on
    /// `|R|^2 / 2`. Converged when `max |R| <= settings.tolerance`;
    /// otherwise [`ChainError::NotConverged`] with the status. (The single segment's semismooth step across an actuator's
    /// slack/taut kink is not carried over: a solve stuck there reports
    /// `LineSearchFailed`.)
    pub fn solve_stacked(
        &self,
        pressures: &[&[f64]],
        memory: &[SensorMemory],
        start: Option<&[State]>,
        settings: &EquilibriumSettings,
    ) -> Result<ChainEquilibrium, ChainError> {
        self.check_inputs(pressures, memory, start)?;
        let n = self.n;
        let mut states = [State::STRAIGHT; MAX_SEGMENTS];
        for i in 0..n {
            let q = start
                .and_then(|s| s.get(i))
                .copied()
                .unwrap_or(State::STRAIGHT);
            states[i] = self.links[i].segment.features().pin(q);
        }
        let mut x = stack(&states);
        // the current evaluation and the trial's, in place
        let mut evs = [ChainEvaluation::empty(), ChainEvaluation::empty()];
        let mut cur = 0;
        self.evaluate_into(&states, pressures, memory, true, None, &mut evs[0]);
        let mut evaluations = 1u32;
        let mut iterations = 0u32;
        let mut r = residual(&x, &evs[cur], n);
        let mut res = r.amax();
        // As in `mechanics::solve`: when the observed quadratic rate
        // predicts that the next step lands within the tolerance, the
        // trial is evaluated without its Jacobian (should it miss, the
        // Jacobian follows); `dG/dQ` of the last evaluation with one.
        let mut res_prev = f64::NAN;
        let mut dg_last = evs[cur].jacobian;
        let status = loop {
            if !res.is_finite() {
                break EquilibriumStatus::NonFinite;
            }
            if res <= settings.tolerance {
                break EquilibriumStatus::Converged;
            }
            if iterations >= settings.max_iterations {
                break EquilibriumStatus::MaxIterations;
            }
            iterations += 1;
            let Some(dg) = dg_last else {
                break EquilibriumStatus::SingularJacobian;
            };
            let predicted = res / (res_prev * res_prev) * res * res;
            let with_jacobian = predicted.is_nan() || predicted >= 0.1 * settings.tolerance;
            res_prev = res;
            let jac = StackMatrix::identity() - dg;
            let mut step = [r];
            if !solve_leading(&jac, &mut step, n) {
                break EquilibriumStatus::SingularJacobian;
            }
            let [step] = step;
            let mut dq = -step;
            let mut scale: f64 = 1.0;
            for i in 0..n {
                let block: Vector4<f64> = dq.fixed_rows::<4>(4 * i).into_owned();
                let l = self.links[i].segment.body().length;
                let (_, sc) = mechanics::bounded(block, settings, l);
                scale = scale.min(sc);
            }
            dq *= scale;
            let phi0 = 0.5 * r.norm_squared();
            let mut accepted = None;
            let mut t = 1.0;
            for _ in 0..30 {
                let trial = x + dq * t;
                let ts = unstack(&trial);
                if (0..n).all(|i| ts[i].lambda > 0.0) {
                    let (now, next) = buffers(&mut evs, cur);
                    self.evaluate_into(
                        &ts,
                        pressures,
                        memory,
                        with_jacobian,
                        Some(&now.paths),
                        next,
                    );
                    evaluations += 1;
                    let rt = residual(&trial, next, n);
                    let phi = 0.5 * rt.norm_squared();
                    if mechanics::accepts(phi, phi0, t, scale, rt.amax(), settings) {
                        accepted = Some((trial, rt));
                        break;
                    }
                }
                t *= 0.5;
            }
            let Some((trial, rt)) = accepted else {
                break if res <= mechanics::ROUNDING_FLOOR * settings.tolerance {
                    EquilibriumStatus::Converged
                } else {
                    EquilibriumStatus::LineSearchFailed
                };
            };
            x = trial;
            cur = 1 - cur;
            r = rt;
            res = r.amax();
            if !with_jacobian && res > settings.tolerance {
                let (now, next) = buffers(&mut evs, cur);
                let ts = unstack(&x);
                self.evaluate_into(&ts, pressures, memory, true, Some(&now.paths), next);
                evaluations += 1;
                cur = 1 - cur;
            }
            if let Some(d) = evs[cur].jacobian {
                dg_last = Some(d);
            }
        };
        let ev = &evs[cur];
        let states = unstack(&x);
        let report = mechanics::ended(status, iterations, evaluations, res, ev.splits_converged)
            .map_err(|report| ChainError::NotConverged { report })?;
        let sensitivity = dg_last.and_then(|dg| self.sensitivity(&dg, &ev.paths));
        Ok(ChainEquilibrium {
            states,
            paths: ev.paths,
            n,
            report,
            pressures: held(pressures),
            sensitivity,
        })
    }

    /// `dQ/dP = (I - dG/dQ)^-1 dG/dP`, where a segment's pressures move
    /// only its own `g` (`dg_i/dP_a = s_k dT_k/dP_a` for actuator `a`'s
    /// path `k`, as [`mechanics::Equilibrium::sensitivity`]'s).
    fn sensitivity(
        &self,
        dg: &StackMatrix,
        paths: &[[PathState; MAX_PATHS]; MAX_SEGMENTS],
    ) -> Option<SMatrix<f64, CHAIN_DIM, PRESSURES>> {
        let jac = StackMatrix::identity() - dg;
        let mut rhs = [Stack::zeros(); PRESSURES];
        let mut columns = [0usize; PRESSURES];
        let mut m = 0;
        // (only the chain's actuators' columns are solved: past them every
        // right-hand side is zero)
        for (i, link) in self.links().iter().enumerate() {
            let seg = &link.segment;
            for a in 0..seg.n_actuators() {
                let k = seg.actuator_path(a)?;
                let per = seg.cache(k).per_tension;
                for c in 0..4 {
                    rhs[m][4 * i + c] = per[c] * paths[i][k].dt_dp;
                }
                columns[m] = MAX_PATHS * i + a;
                m += 1;
            }
        }
        if !solve_leading(&jac, &mut rhs[..m], self.n) {
            return None;
        }
        let mut out = SMatrix::<f64, CHAIN_DIM, PRESSURES>::zeros();
        for (col, x) in columns.iter().zip(rhs.iter()).take(m) {
            out.set_column(*col, x);
        }
        crate::math::all_finite(&out).then_some(out)
    }
}

/// `A^-1 b` for each `b` of `rhs`, in place, where `A` is the stacked
/// Jacobian of a chain of `n` segments: only its leading `4 n` block is
/// factorised (past the chain's segments `A` is the identity and each `b`
/// zero, so the full LU's pivots and sums on that block are the same),
/// which on two segments is an eighth of the full factorisation's work.
/// False (`rhs` then partly solved) when it is singular.
fn solve_leading(a: &StackMatrix, rhs: &mut [Stack], n: usize) -> bool {
    // (a macro: nalgebra's LU wants its dimension's traits, which a
    // const-generic size does not carry)
    macro_rules! block {
        ($d:literal) => {{
            let lu = a.fixed_view::<$d, $d>(0, 0).into_owned().lu();
            for b in rhs.iter_mut() {
                let mut x = b.fixed_rows::<$d>(0).into_owned();
                if !lu.solve_mut(&mut x) {
                    return false;
                }
                b.fixed_rows_mut::<$d>(0).copy_from(&x);
            }
            true
        }};
    }
    match n {
        0 | 1 => block!(4),
        2 => block!(8),
        3 => block!(12),
        _ => block!(16),
    }
}

/// The second derivatives of the loads' first moment and tip point that
/// the distributed form's Jacobian needs: `s[i][j][col]` is `d/dQ_col` of
/// `dS_i/dq_ij` (kg m), `tau` the same of `dtau_i/dq_ij` (m), per state
/// unit squared.
struct SecondOrder {
    s: [[[[f64; 3]; CHAIN_DIM]; 4]; MAX_SEGMENTS],
    tau: [[[[f64; 3]; CHAIN_DIM]; 4]; MAX_SEGMENTS],
}

impl SecondOrder {
    const ZERO: Self = SecondOrder {
        s: [[[[0.0; 3]; CHAIN_DIM]; 4]; MAX_SEGMENTS],
        tau: [[[[0.0; 3]; CHAIN_DIM]; 4]; MAX_SEGMENTS],
    };
}

/// The solve's two evaluation buffers: the current one (`cur`) and the
/// other, to evaluate a trial into.
fn buffers(evs: &mut [ChainEvaluation; 2], cur: usize) -> (&ChainEvaluation, &mut ChainEvaluation) {
    let [a, b] = evs;
    if cur == 0 {
        (a, b)
    } else {
        (b, a)
    }
}

/// The stacked state of per-segment states.
fn stack(states: &[State; MAX_SEGMENTS]) -> Stack {
    let mut x = Stack::zeros();
    for (i, q) in states.iter().enumerate() {
        x.fixed_rows_mut::<4>(4 * i).copy_from(&q.to_vector());
    }
    x
}

/// The per-segment states of a stacked state.
fn unstack(x: &Stack) -> [State; MAX_SEGMENTS] {
    core::array::from_fn(|i| State::from_vector(&x.fixed_rows::<4>(4 * i).into_owned()))
}

/// `Q - G(Q)` over the chain's segments (zero past them).
fn residual(x: &Stack, ev: &ChainEvaluation, n: usize) -> Stack {
    let mut r = x - ev.g;
    for v in r.iter_mut().skip(4 * n) {
        *v = 0.0;
    }
    r
}
