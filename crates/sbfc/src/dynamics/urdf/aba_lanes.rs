//! The articulated-body algorithm of [`super::aba`] on any [`Real`]: [`Lanes<L>`] (one
//! closed loop per lane, for [`LaneDynamics`](crate::dynamics::LaneDynamics)) or `f64`
//! (docs/performance.md, "URDF chains").
//!
//! Exactness is the point: every value is computed by the operations `aba` performs through
//! `spatial` and nalgebra, in the same order, so lane `j` of the `Lanes<L>` result has the bits
//! of the scalar `aba` on lane `j`'s state. nalgebra's order, which this file restates: a
//! `3 × 3` matrix times a vector is `y_i = (a_i0 x_0 + a_i1 x_1) + a_i2 x_2` (gemv, one
//! column at a time), a product of matrices is that per column, `Aᵀ x` and dot products are
//! `(a_0 b_0 + a_1 b_1) + a_2 b_2`, an outer product `a_i b_j`. Zeros of the scalar algebra
//! (`skew`, `m 1`, `Motion::ZERO`) are kept and multiplied, never skipped: skipping `0 · x`
//! could change a signed zero or an `∞ · 0`. The test `aba_lanes_equals_aba` checks it bit for
//! bit, on `f64` too. A NaN is a NaN on both paths, but not always with the same sign bit
//! (which operand's NaN an operation passes on depends on the operand order the compiler picks).
//!
//! The scalar [`forward_dynamics`](crate::dynamics::Manipulator::forward_dynamics) keeps
//! `aba.rs` (or `aba_avx2.rs`, the same bits, on a CPU with AVX2): this code's `f64` instance
//! has the same bits and ~2 % fewer instructions but runs ~11 % slower there
//! (docs/performance.md, "URDF chains"), so one source does not serve both.

use super::spatial::{M3 as NM3, RigidInertia, V3 as NV3};
use super::{JointAxis, SerialChain};
use crate::math::Real;
use crate::math::lanes::Lanes;

type V<T> = [T; 3];

/// A `3 × 3` matrix, column-major: `m[c][r]` is row `r` of column `c`.
type M<T> = [[T; 3]; 3];

#[inline(always)]
fn zero<T: Real>() -> T {
    T::splat(0.0)
}

#[inline(always)]
fn vadd<T: Real>(a: V<T>, b: V<T>) -> V<T> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
fn vsub<T: Real>(a: V<T>, b: V<T>) -> V<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
fn vneg<T: Real>(a: V<T>) -> V<T> {
    [-a[0], -a[1], -a[2]]
}

#[inline(always)]
fn vscale<T: Real>(a: V<T>, s: T) -> V<T> {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline(always)]
fn dot<T: Real>(a: V<T>, b: V<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross<T: Real>(a: V<T>, b: V<T>) -> V<T> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a × ẑ s = (a_y s, −a_x s, 0)` (`spatial::cross_z`).
#[inline(always)]
fn cross_z<T: Real>(a: V<T>, s: T) -> V<T> {
    [a[1] * s, -a[0] * s, zero()]
}

/// `A x`.
#[inline(always)]
fn mv<T: Real>(a: &M<T>, x: V<T>) -> V<T> {
    let row = |i: usize| a[0][i] * x[0] + a[1][i] * x[1] + a[2][i] * x[2];
    [row(0), row(1), row(2)]
}

/// `Aᵀ x`.
#[inline(always)]
fn mtv<T: Real>(a: &M<T>, x: V<T>) -> V<T> {
    [dot(a[0], x), dot(a[1], x), dot(a[2], x)]
}

/// `A B`.
#[inline(always)]
fn mm<T: Real>(a: &M<T>, b: &M<T>) -> M<T> {
    [mv(a, b[0]), mv(a, b[1]), mv(a, b[2])]
}

#[inline(always)]
fn transpose<T: Real>(a: &M<T>) -> M<T> {
    [
        [a[0][0], a[1][0], a[2][0]],
        [a[0][1], a[1][1], a[2][1]],
        [a[0][2], a[1][2], a[2][2]],
    ]
}

#[inline(always)]
fn madd<T: Real>(a: &M<T>, b: &M<T>) -> M<T> {
    [vadd(a[0], b[0]), vadd(a[1], b[1]), vadd(a[2], b[2])]
}

#[inline(always)]
fn msub<T: Real>(a: &M<T>, b: &M<T>) -> M<T> {
    [vsub(a[0], b[0]), vsub(a[1], b[1]), vsub(a[2], b[2])]
}

/// `a bᵀ`.
#[inline(always)]
fn outer<T: Real>(a: V<T>, b: V<T>) -> M<T> {
    [vscale(a, b[0]), vscale(a, b[1]), vscale(a, b[2])]
}

/// `[a]×` (`spatial::skew`).
#[inline(always)]
fn skew<T: Real>(a: V<T>) -> M<T> {
    let z = zero();
    [[z, a[2], -a[1]], [-a[2], z, a[0]], [a[1], -a[0], z]]
}

/// `R S Rᵀ` for a symmetric `S` (`spatial::rotate_symmetric`).
#[inline(always)]
fn rotate_symmetric<T: Real>(r: &M<T>, s: &M<T>) -> M<T> {
    let t = mm(r, s);
    let e = |i: usize, j: usize| t[0][i] * r[0][j] + t[1][i] * r[1][j] + t[2][i] * r[2][j];
    let (xx, xy, xz, yy, yz, zz) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
    [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
}

#[inline(always)]
fn v_of<T: Real>(v: &NV3) -> V<T> {
    [T::splat(v.x), T::splat(v.y), T::splat(v.z)]
}

#[inline(always)]
fn m_of<T: Real>(m: &NM3) -> M<T> {
    let col = |c: usize| {
        [
            T::splat(m[(0, c)]),
            T::splat(m[(1, c)]),
            T::splat(m[(2, c)]),
        ]
    };
    [col(0), col(1), col(2)]
}

/// A spatial motion `[ω; v]` or force `[n; f]`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sv<T> {
    a: V<T>,
    b: V<T>,
}

impl<T: Real> Sv<T> {
    #[inline(always)]
    fn zero() -> Self {
        Sv {
            a: [zero(); 3],
            b: [zero(); 3],
        }
    }

    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Sv {
            a: vadd(self.a, o.a),
            b: vadd(self.b, o.b),
        }
    }

    /// `self ×* f` (`Motion::cross_force`).
    #[inline(always)]
    fn cross_force(&self, f: &Self) -> Self {
        Sv {
            a: vadd(cross(self.a, f.a), cross(self.b, f.b)),
            b: cross(self.a, f.b),
        }
    }

    /// `ω·n + v·f` (`Motion::dot`).
    #[inline(always)]
    fn dot(&self, f: &Self) -> T {
        dot(self.a, f.a) + dot(self.b, f.b)
    }
}

/// A placement `(R, p)` (`spatial::Pose`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Px<T> {
    rot: M<T>,
    pos: V<T>,
}

impl<T: Real> Px<T> {
    /// `Pose::motion_to_child`.
    #[inline(always)]
    fn motion_to_child(&self, m: &Sv<T>) -> Sv<T> {
        Sv {
            a: mtv(&self.rot, m.a),
            b: mtv(&self.rot, vadd(m.b, cross(m.a, self.pos))),
        }
    }

    /// `Pose::force_to_parent`.
    #[inline(always)]
    fn force_to_parent(&self, f: &Sv<T>) -> Sv<T> {
        let fp = mv(&self.rot, f.b);
        Sv {
            a: vadd(mv(&self.rot, f.a), cross(self.pos, fp)),
            b: fp,
        }
    }

    /// `Pose::articulated_to_parent`.
    #[inline(always)]
    fn articulated_to_parent(&self, y: &Ai<T>) -> Ai<T> {
        let r = &self.rot;
        let rt = transpose(r);
        let a = rotate_symmetric(r, &y.a);
        let b = mm(&mm(r, &y.b), &rt);
        let c = rotate_symmetric(r, &y.c);
        let px = skew(self.pos);
        let pc = mm(&px, &c);
        let bp = mm(&b, &px);
        Ai {
            a: msub(&msub(&msub(&a, &bp), &transpose(&bp)), &mm(&pc, &px)),
            b: madd(&b, &pc),
            c,
        }
    }
}

/// An articulated-body inertia `[a b; bᵀ c]` (`spatial::ArticulatedInertia`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ai<T> {
    a: M<T>,
    b: M<T>,
    c: M<T>,
}

impl<T: Real> Ai<T> {
    /// `ArticulatedInertia::apply`.
    #[inline(always)]
    fn apply(&self, m: &Sv<T>) -> Sv<T> {
        Sv {
            a: vadd(mv(&self.a, m.a), mv(&self.b, m.b)),
            b: vadd(mtv(&self.b, m.a), mv(&self.c, m.b)),
        }
    }

    /// `ArticulatedInertia::project`.
    #[inline(always)]
    fn project(&self, u: &Sv<T>, d: T) -> Self {
        let s = T::splat(1.0) / d;
        let un = vscale(u.a, s);
        let uf = vscale(u.b, s);
        Ai {
            a: msub(&self.a, &outer(un, u.a)),
            b: msub(&self.b, &outer(un, u.b)),
            c: msub(&self.c, &outer(uf, u.b)),
        }
    }

    #[inline(always)]
    fn add_assign(&mut self, o: &Self) {
        self.a = madd(&self.a, &o.a);
        self.b = madd(&self.b, &o.b);
        self.c = madd(&self.c, &o.c);
    }
}

/// A body's rigid inertia `(m, h, i)` as `T`.
#[derive(Clone, Copy, Debug)]
struct RigidT<T> {
    m: T,
    h: V<T>,
    i: M<T>,
}

impl<T: Real> RigidT<T> {
    #[inline(always)]
    fn of(y: &RigidInertia) -> Self {
        RigidT {
            m: T::splat(y.m),
            h: v_of(&y.h),
            i: m_of(&y.i),
        }
    }

    /// `RigidInertia::apply`.
    #[inline(always)]
    fn apply(&self, m: &Sv<T>) -> Sv<T> {
        Sv {
            a: vadd(mv(&self.i, m.a), cross(self.h, m.b)),
            b: vsub(vscale(m.b, self.m), cross(self.h, m.a)),
        }
    }

    /// `ArticulatedInertia::from_rigid`.
    #[inline(always)]
    fn articulated(&self) -> Ai<T> {
        let z = zero();
        Ai {
            a: self.i,
            b: skew(self.h),
            c: [[self.m, z, z], [z, self.m, z], [z, z, self.m]],
        }
    }
}

/// `Body::joint_pose`: `X_T · Rz(q)` or `X_T · Trans(q ẑ)`.
#[inline(always)]
fn joint_pose<T: Real>(tree: &Px<T>, axis: JointAxis, q: T) -> Px<T> {
    let r = &tree.rot;
    match axis {
        JointAxis::Revolute => {
            let (s, c) = q.sin_cos();
            let x = vadd(vscale(r[0], c), vscale(r[1], s));
            let y = vsub(vscale(r[1], c), vscale(r[0], s));
            Px {
                rot: [x, y, r[2]],
                pos: tree.pos,
            }
        }
        JointAxis::Prismatic => Px {
            rot: *r,
            pos: vadd(tree.pos, vscale(r[2], q)),
        },
    }
}

/// `m += S s` (`rnea::add_s`).
#[inline(always)]
fn add_s<T: Real>(axis: JointAxis, m: &mut Sv<T>, s: T) {
    match axis {
        JointAxis::Revolute => m.a[2] = m.a[2] + s,
        JointAxis::Prismatic => m.b[2] = m.b[2] + s,
    }
}

/// `Sᵀ f` (`rnea::project`).
#[inline(always)]
fn project<T: Real>(axis: JointAxis, f: &Sv<T>) -> T {
    match axis {
        JointAxis::Revolute => f.a[2],
        JointAxis::Prismatic => f.b[2],
    }
}

/// The per-evaluation buffers of [`aba`], sized once. The model's constants are not kept
/// here but read from the chain at each call (a workspace stays valid for any chain of its
/// size, e.g. one from `with_mass_scale`).
#[derive(Clone, Debug)]
pub(crate) struct AbaWorkspace<T> {
    x: Vec<Px<T>>,
    v: Vec<Sv<T>>,
    c: Vec<Sv<T>>,
    pa: Vec<Sv<T>>,
    ia: Vec<Ai<T>>,
    u: Vec<Sv<T>>,
    d: Vec<T>,
    uu: Vec<T>,
}

impl<T: Real> AbaWorkspace<T> {
    pub(crate) fn new(n: usize) -> Self {
        let zs = Sv::zero();
        let z = zero();
        let zm = [[z; 3]; 3];
        AbaWorkspace {
            x: vec![
                Px {
                    rot: zm,
                    pos: [z; 3]
                };
                n
            ],
            v: vec![zs; n],
            c: vec![zs; n],
            pa: vec![zs; n],
            ia: vec![
                Ai {
                    a: zm,
                    b: zm,
                    c: zm
                };
                n
            ],
            u: vec![zs; n],
            d: vec![z; n],
            uu: vec![z; n],
        }
    }
}

/// `q̈` into `qdd`, by the operations of [`super::aba::aba`] in its order (the module docs).
#[inline(always)]
pub(crate) fn aba<T: Real>(
    chain: &SerialChain,
    ws: &mut AbaWorkspace<T>,
    q: &[T],
    qd: &[T],
    tau: &[T],
    qdd: &mut [T],
) {
    let n = chain.bodies.len();
    let (q, qd, tau, qdd) = (&q[..n], &qd[..n], &tau[..n], &mut qdd[..n]);
    assert!(
        ws.x.len() == n,
        "a workspace for {} joints, not {n}",
        ws.x.len()
    );
    // Every buffer has n entries (`AbaWorkspace::new`); slicing them to n here lets indexing
    // by i < n go unchecked.
    let bodies = &chain.bodies[..n];
    let x = &mut ws.x[..n];
    let (vel, bias, pa) = (&mut ws.v[..n], &mut ws.c[..n], &mut ws.pa[..n]);
    let (art, us, ds, uu) = (
        &mut ws.ia[..n],
        &mut ws.u[..n],
        &mut ws.d[..n],
        &mut ws.uu[..n],
    );
    for i in 0..n {
        let body = &bodies[i];
        let tree = Px {
            rot: m_of(&body.tree.rot),
            pos: v_of(&body.tree.pos),
        };
        x[i] = joint_pose(&tree, body.axis, q[i]);
    }
    for i in 0..n {
        let body = RigidT::of(&bodies[i].inertia);
        let mut v = if i == 0 {
            Sv::zero()
        } else {
            x[i].motion_to_child(&vel[i - 1])
        };
        let s = qd[i];
        let c = match bodies[i].axis {
            JointAxis::Revolute => {
                v.a[2] = v.a[2] + s;
                Sv {
                    a: cross_z(v.a, s),
                    b: cross_z(v.b, s),
                }
            }
            JointAxis::Prismatic => {
                v.b[2] = v.b[2] + s;
                Sv {
                    a: [zero(); 3],
                    b: cross_z(v.a, s),
                }
            }
        };
        pa[i] = v.cross_force(&body.apply(&v));
        art[i] = body.articulated();
        vel[i] = v;
        bias[i] = c;
    }
    for i in (0..n).rev() {
        let axis = bodies[i].axis;
        let (parents, rest) = art.split_at_mut(i);
        let ia = &rest[0];
        let u_vec = match axis {
            JointAxis::Revolute => Sv {
                a: ia.a[2],
                b: [ia.b[0][2], ia.b[1][2], ia.b[2][2]],
            },
            JointAxis::Prismatic => Sv {
                a: ia.b[2],
                b: ia.c[2],
            },
        };
        let d = project(axis, &u_vec);
        let u = tau[i] - project(axis, &pa[i]);
        us[i] = u_vec;
        ds[i] = d;
        uu[i] = u;
        if i > 0 {
            let ia_a = ia.project(&u_vec, d);
            let k = u / d;
            let mut p = pa[i];
            p = p.add(ia_a.apply(&bias[i]));
            p.a = vadd(p.a, vscale(u_vec.a, k));
            p.b = vadd(p.b, vscale(u_vec.b, k));
            let ia_parent = x[i].articulated_to_parent(&ia_a);
            parents[i - 1].add_assign(&ia_parent);
            pa[i - 1] = pa[i - 1].add(x[i].force_to_parent(&p));
        }
    }
    let mut ap = Sv {
        a: [zero(); 3],
        b: vneg(v_of(&chain.gravity)),
    };
    for i in 0..n {
        let mut a = x[i].motion_to_child(&ap).add(bias[i]);
        qdd[i] = (uu[i] - a.dot(&us[i])) / ds[i];
        add_s(bodies[i].axis, &mut a, qdd[i]);
        ap = a;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Manipulator;
    use crate::dynamics::urdf::ChainOptions;

    fn chains() -> Vec<SerialChain> {
        let panda = ChainOptions {
            locked_joints: vec![
                ("panda_finger_joint1".into(), 0.0),
                ("panda_finger_joint2".into(), 0.0),
            ],
            ..ChainOptions::default()
        };
        vec![
            SerialChain::from_urdf_str(
                include_str!("../../../../../fixtures/urdf/ur5_robot.urdf"),
                &ChainOptions::default(),
            )
            .unwrap(),
            SerialChain::from_urdf_str(
                include_str!("../../../../../fixtures/urdf/panda.urdf"),
                &panda,
            )
            .unwrap(),
            SerialChain::from_urdf_str(
                include_str!("../../../../../fixtures/urdf/mixed.urdf"),
                &ChainOptions::default(),
            )
            .unwrap(),
        ]
    }

    /// A state per lane and call from a small LCG: angles to ±6, rates to ±8, torques to ±60,
    /// and now and then an exact zero (signed zeros are where a reordering would show).
    fn states(n: usize, lanes: usize, seed: u64) -> Vec<[Vec<f64>; 3]> {
        let mut s = seed;
        let mut next = |scale: f64| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            if s >> 60 == 0 {
                0.0
            } else {
                (2.0 * u - 1.0) * scale
            }
        };
        (0..lanes)
            .map(|_| {
                [
                    (0..n).map(|_| next(6.0)).collect(),
                    (0..n).map(|_| next(8.0)).collect(),
                    (0..n).map(|_| next(60.0)).collect(),
                ]
            })
            .collect()
    }

    fn check<const L: usize>(chain: &SerialChain, seed: u64) {
        let n = chain.dof();
        let mut scalar_ws = chain.workspace();
        let mut ws = AbaWorkspace::<Lanes<L>>::new(n);
        let mut f64_ws = AbaWorkspace::<f64>::new(n);
        for call in 0..40 {
            let st = states(n, L, seed + call);
            let lane = |k: usize, i: usize| Lanes::<L>::from_fn(|j| st[j][k][i]);
            let q: Vec<_> = (0..n).map(|i| lane(0, i)).collect();
            let qd: Vec<_> = (0..n).map(|i| lane(1, i)).collect();
            let tau: Vec<_> = (0..n).map(|i| lane(2, i)).collect();
            let mut qdd = vec![Lanes::<L>::default(); n];
            aba(chain, &mut ws, &q, &qd, &tau, &mut qdd);
            for (j, [q, qd, tau]) in st.iter().enumerate() {
                let mut want = vec![0.0; n];
                super::super::aba::aba(chain, &mut scalar_ws, q, qd, tau, &mut want);
                let mut got = vec![0.0; n];
                aba(chain, &mut f64_ws, q, qd, tau, &mut got);
                for i in 0..n {
                    assert_eq!(
                        qdd[i].0[j].to_bits(),
                        want[i].to_bits(),
                        "lane {j} joint {i}"
                    );
                    assert_eq!(got[i].to_bits(), want[i].to_bits(), "f64, joint {i}");
                }
            }
        }
    }

    #[test]
    fn aba_lanes_equals_aba() {
        for (k, chain) in chains().iter().enumerate() {
            check::<1>(chain, 10 * k as u64);
            check::<2>(chain, 10 * k as u64 + 1);
            check::<4>(chain, 10 * k as u64 + 2);
            check::<8>(chain, 10 * k as u64 + 3);
        }
    }
}

/// [`aba`] on `L` lanes, compiled once per width for the instructions that width needs
/// (AVX-512F for 8 lanes, AVX2 for 4, when the CPU has them) and called, not inlined: a
/// chain's ABA is long, and inlining it into every RK4 stage of every kernel of the batched
/// simulator multiplied the build time many times over for nothing (the call costs a few ns
/// of an ABA's hundreds).
#[inline(never)]
pub(crate) fn aba_compiled<const L: usize>(
    chain: &SerialChain,
    ws: &mut AbaWorkspace<Lanes<L>>,
    q: &[Lanes<L>],
    qd: &[Lanes<L>],
    tau: &[Lanes<L>],
    qdd: &mut [Lanes<L>],
) {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        if L == 8 && is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F (checked).
            return unsafe { aba_avx512(chain, ws, q, qd, tau, qdd) };
        }
        if L == 4 && is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked).
            return unsafe { aba_avx2(chain, ws, q, qd, tau, qdd) };
        }
    }
    aba(chain, ws, q, qd, tau, qdd)
}

/// [`aba`] compiled for `$feature`: one definition for each width's instructions. The
/// caller checks that the CPU has them.
macro_rules! aba_for {
    ($name:ident, $feature:literal) => {
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        #[target_feature(enable = $feature)]
        fn $name<const L: usize>(
            chain: &SerialChain,
            ws: &mut AbaWorkspace<Lanes<L>>,
            q: &[Lanes<L>],
            qd: &[Lanes<L>],
            tau: &[Lanes<L>],
            qdd: &mut [Lanes<L>],
        ) {
            aba(chain, ws, q, qd, tau, qdd)
        }
    };
}

aba_for!(aba_avx512, "avx512f");
aba_for!(aba_avx2, "avx2");
