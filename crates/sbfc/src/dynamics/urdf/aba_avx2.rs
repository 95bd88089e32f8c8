//! The articulated-body algorithm of [`super::aba`] hand-vectorised for AVX2 (no FMA), with
//! the scalar bits (docs/performance.md, "URDF chains").
//!
//! Every 3-vector, and every column of a `3 × 3` block, is one `__m256d`: lanes 0–2 hold the
//! entries, lane 3 is padding that no result ever reads. Matrices are kept by columns, so
//! nalgebra's `A x = (a_0 x_0 + a_1 x_1) + a_2 x_2` (one column at a time, [`comb`]) is three
//! `vmulpd` and two `vaddpd` on broadcasts of `x`: per lane exactly the scalar operations in
//! the scalar order. `Aᵀ x` (nalgebra: `(a_0j x_0 + a_1j x_1) + a_2j x_2` per entry `j`) is
//! the same on the rows of `A`, so `Rᵀ` is kept beside `R` and the two blocks whose transpose is
//! needed are transposed in registers. Nothing is skipped: the zeros of `skew`, of `m 1` and
//! of the zero motion are multiplied as the scalar code multiplies them, and the symmetric
//! blocks of `rotate_symmetric` are the scalar's six upper entries, mirrored (the lower ones
//! of a full product round differently). Pass 3 is scalar arithmetic on these buffers: it is
//! a chain of dependent operations, which the vector form's shuffles lengthened.
//! `tests/aba_avx2.rs` compares the bits with the portable `aba.rs`
//! (`SerialChain::forward_dynamics_portable`).

use std::arch::x86_64::*;

use super::spatial::{M3, V3};
use super::{ChainWorkspace, JointAxis, SerialChain};
use crate::math::trig::avx2::sin_cos_x4;

type V = __m256d;

/// One 3-vector in a register's layout (lane 3 padding), aligned for `vmovapd`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct Quad([f64; 4]);

/// One body's buffers: its placement, and ABA's per-body quantities (as in `aba.rs`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct BodyQuads {
    /// `R`'s columns, its rows (`Rᵀ`'s columns), `p`.
    r: [Quad; 3],
    rt: [Quad; 3],
    p: Quad,
    /// `c_i`, `p^A_i = [n; f]`.
    c: [Quad; 2],
    pa: [Quad; 2],
    /// `I^A_i`: the columns of `a`, `b`, `c`.
    ia: [Quad; 9],
    /// `U_i = [n; f]`.
    u: [Quad; 2],
}

/// Whether [`aba`] may run: decided once, when a workspace is made.
pub(crate) fn available() -> bool {
    is_x86_feature_detected!("avx2")
}

#[inline]
#[target_feature(enable = "avx2")]
fn ld(q: &Quad) -> V {
    // SAFETY: a `Quad` is four `f64` aligned to 32 bytes.
    unsafe { _mm256_load_pd(q.0.as_ptr()) }
}

#[inline]
#[target_feature(enable = "avx2")]
fn st(q: &mut Quad, v: V) {
    // SAFETY: a `Quad` is four `f64` aligned to 32 bytes.
    unsafe { _mm256_store_pd(q.0.as_mut_ptr(), v) }
}

/// `q += v`.
#[inline]
#[target_feature(enable = "avx2")]
fn acc(q: &mut Quad, v: V) {
    let sum = add(ld(q), v);
    st(q, sum);
}

/// Three `f64` into lanes 0–2, lane 3 zero.
#[inline]
#[target_feature(enable = "avx2")]
fn ld3(a: &[f64; 3]) -> V {
    // SAFETY: the mask reads lanes 0–2 only, the three `f64` of `a`.
    unsafe { _mm256_maskload_pd(a.as_ptr(), _mm256_set_epi64x(0, -1, -1, -1)) }
}

#[inline]
#[target_feature(enable = "avx2")]
fn ldv(v: &V3) -> V {
    ld3(&v.data.0[0])
}

#[inline]
#[target_feature(enable = "avx2")]
fn ldm(m: &M3) -> [V; 3] {
    let c = &m.data.0;
    [ld3(&c[0]), ld3(&c[1]), ld3(&c[2])]
}

#[inline]
#[target_feature(enable = "avx2")]
fn bc(x: &f64) -> V {
    _mm256_broadcast_sd(x)
}

#[inline]
#[target_feature(enable = "avx2")]
fn splat(x: f64) -> V {
    _mm256_set1_pd(x)
}

#[inline]
#[target_feature(enable = "avx2")]
fn add(a: V, b: V) -> V {
    _mm256_add_pd(a, b)
}

#[inline]
#[target_feature(enable = "avx2")]
fn sub(a: V, b: V) -> V {
    _mm256_sub_pd(a, b)
}

#[inline]
#[target_feature(enable = "avx2")]
fn mul(a: V, b: V) -> V {
    _mm256_mul_pd(a, b)
}

/// `−a`: the sign bits flipped, as `f64` negation does.
#[inline]
#[target_feature(enable = "avx2")]
fn neg(a: V) -> V {
    _mm256_xor_pd(a, splat(-0.0))
}

#[inline]
#[target_feature(enable = "avx2")]
fn lane<const K: i32>(a: V) -> V {
    _mm256_permute4x64_pd::<K>(a)
}

/// The broadcasts of lanes 0, 1, 2 of a register.
#[inline]
#[target_feature(enable = "avx2")]
fn lanes3(a: V) -> [V; 3] {
    [lane::<0x00>(a), lane::<0x55>(a), lane::<0xAA>(a)]
}

/// `(c_0 x_0 + c_1 x_1) + c_2 x_2` with `x_k` broadcast: `C x` in nalgebra's order.
#[inline]
#[target_feature(enable = "avx2")]
fn comb(c: &[V; 3], x: [V; 3]) -> V {
    add(add(mul(c[0], x[0]), mul(c[1], x[1])), mul(c[2], x[2]))
}

/// The broadcasts of entries 0–2 of `q` (from memory).
#[inline]
#[target_feature(enable = "avx2")]
fn bcq(q: &Quad) -> [V; 3] {
    [bc(&q.0[0]), bc(&q.0[1]), bc(&q.0[2])]
}

/// `A B` with `b[m][k]` the broadcast of `B`'s entry `(m, k)`: column by column.
#[inline]
#[target_feature(enable = "avx2")]
fn mm(a: &[V; 3], b: &[[V; 3]; 3]) -> [V; 3] {
    [comb(a, b[0]), comb(a, b[1]), comb(a, b[2])]
}

/// `(a_1, a_2, a_0)`.
#[inline]
#[target_feature(enable = "avx2")]
fn yzx(a: V) -> V {
    lane::<0b11_00_10_01>(a)
}

/// `a × b` with nalgebra's products and differences: `(a b.yzx − a.yzx b).yzx` is
/// `(a_1 b_2 − a_2 b_1, a_2 b_0 − a_0 b_2, a_0 b_1 − a_1 b_0)`.
#[inline]
#[target_feature(enable = "avx2")]
fn cross(a: V, b: V) -> V {
    yzx(sub(mul(a, yzx(b)), mul(yzx(a), b)))
}

/// `spatial::cross_z`: `(a_1 s, −a_0 s, 0)` (`(−a_0) s` and `a_0 (−s)` are the same number).
#[inline]
#[target_feature(enable = "avx2")]
fn cross_z(a: V, s: f64) -> V {
    let sm = _mm256_xor_pd(splat(s), _mm256_set_pd(-0.0, 0.0, -0.0, 0.0));
    let t = mul(_mm256_permute_pd::<0b0101>(a), sm);
    _mm256_blend_pd::<0b1100>(t, _mm256_setzero_pd())
}

/// `a` with `a_2 + s` in lane 2; lanes 0 and 1 untouched (adding a zero there could turn a
/// `−0` into `+0`).
#[inline]
#[target_feature(enable = "avx2")]
fn add_z(a: V, s: f64) -> V {
    _mm256_blend_pd::<0b0100>(a, add(a, splat(s)))
}

/// Rows of a `3 × 3` matrix from its columns (lane 3 of the rows: whatever).
#[inline]
#[target_feature(enable = "avx2")]
fn transpose(c: &[V; 3]) -> [V; 3] {
    let t0 = _mm256_unpacklo_pd(c[0], c[1]); // c00 c10 c02 c12
    let t1 = _mm256_unpackhi_pd(c[0], c[1]); // c01 c11 c03 c13
    let t3 = _mm256_unpackhi_pd(c[2], c[2]); // c21 c21 c23 c23
    [
        _mm256_permute2f128_pd::<0x20>(t0, c[2]),
        _mm256_permute2f128_pd::<0x20>(t1, t3),
        _mm256_permute2f128_pd::<0x31>(t0, c[2]),
    ]
}

/// `spatial::rotate_symmetric`: `E = T Rᵀ` with `T = R S`, `e(i, j) = Σ_k t(i, k) r(j, k)`;
/// `rb[j][k]` is the broadcast of `r(j, k)`, `s[m][k]` of `s(m, k)`. Only columns of `E`
/// are computed, and the result takes the upper entries `e(i, j)`, `i ≤ j`, from them.
#[inline]
#[target_feature(enable = "avx2")]
fn rotate_symmetric(r: &[V; 3], rb: &[[V; 3]; 3], s: &[[V; 3]; 3]) -> [V; 3] {
    let t = mm(r, s);
    let e = mm(&t, rb);
    // (e00, e01, e02), (e01, e11, e12), (e02, e12, e22).
    let c0 = _mm256_blend_pd::<0b0100>(_mm256_unpacklo_pd(e[0], e[1]), lane::<0x00>(e[2]));
    let c1 = _mm256_blend_pd::<0b0100>(e[1], lane::<0x10>(e[2]));
    [c0, c1, e[2]]
}

/// The broadcasts of the entries of the matrix with columns `c`, stored in `buf` so that they
/// are loads: `out[k][m]` is entry `(m, k)`.
#[inline]
#[target_feature(enable = "avx2")]
fn entries(buf: &mut [Quad; 3], c: &[V; 3]) -> [[V; 3]; 3] {
    st(&mut buf[0], c[0]);
    st(&mut buf[1], c[1]);
    st(&mut buf[2], c[2]);
    [bcq(&buf[0]), bcq(&buf[1]), bcq(&buf[2])]
}

/// `q̈` into `qdd` by the operations of [`super::aba::aba`] in its order (the module docs).
/// `ws.quads` has one entry per body (`ChainWorkspace::new`, when AVX2 is present).
#[target_feature(enable = "avx2")]
pub(crate) fn aba(
    chain: &SerialChain,
    ws: &mut ChainWorkspace,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) {
    let n = chain.bodies.len();
    assert!(q.len() == n && qd.len() == n && tau.len() == n && qdd.len() == n);
    let bodies = &chain.bodies[..n];
    let js = &mut ws.quads[..n];
    let (ds, uus) = (&mut ws.d[..n], &mut ws.uu[..n]);

    // Pass 0: X_i(q_i) = X_T · Rz(q_i) or X_T · Trans(q_i ẑ) (`Body::joint_pose`), the
    // sines and cosines of four joints at a time (`sin_cos`'s bits in every lane).
    let (mut sines, mut cosines) = ([0.0; 4], [0.0; 4]);
    for i in 0..n {
        if i % 4 == 0 {
            let mut angles = [0.0; 4];
            let m = (n - i).min(4);
            angles[..m].copy_from_slice(&q[i..i + m]);
            (sines, cosines) = sin_cos_x4(angles);
        }
        let body = &bodies[i];
        let r = ldm(&body.tree.rot);
        let mut p = ldv(&body.tree.pos);
        let rot = match body.axis {
            JointAxis::Revolute => {
                let (s, c) = (splat(sines[i % 4]), splat(cosines[i % 4]));
                let x = add(mul(r[0], c), mul(r[1], s));
                let y = sub(mul(r[1], c), mul(r[0], s));
                [x, y, r[2]]
            }
            JointAxis::Prismatic => {
                p = add(p, mul(r[2], splat(q[i])));
                r
            }
        };
        let j = &mut js[i];
        let rt = transpose(&rot);
        for k in 0..3 {
            st(&mut j.r[k], rot[k]);
            st(&mut j.rt[k], rt[k]);
        }
        st(&mut j.p, p);
    }

    // Pass 1: velocities, velocity-product accelerations, bias forces, rigid inertias. The
    // parent's velocity stays in registers: the recursion is this pass's critical path.
    let (mut pw, mut pv) = (_mm256_setzero_pd(), _mm256_setzero_pd());
    for i in 0..n {
        let body = &bodies[i];
        let j = &mut js[i];
        let (mut w, mut v) = if i == 0 {
            (pw, pv)
        } else {
            // `Pose::motion_to_child`: [Rᵀω; Rᵀ(v + ω × p)].
            let rt = [ld(&j.rt[0]), ld(&j.rt[1]), ld(&j.rt[2])];
            let w = comb(&rt, lanes3(pw));
            let t = add(pv, cross(pw, ld(&j.p)));
            (w, comb(&rt, lanes3(t)))
        };
        let s = qd[i];
        let c = match body.axis {
            JointAxis::Revolute => {
                w = add_z(w, s);
                [cross_z(w, s), cross_z(v, s)]
            }
            JointAxis::Prismatic => {
                v = add_z(v, s);
                [_mm256_setzero_pd(), cross_z(w, s)]
            }
        };
        // `RigidInertia::apply`, then `Motion::cross_force`.
        let y = &body.inertia;
        let inertia = ldm(&y.i);
        let h = ldv(&y.h);
        let fn_ = add(comb(&inertia, lanes3(w)), cross(h, v));
        let ff = sub(mul(v, splat(y.m)), cross(h, w));
        let pn = add(cross(w, fn_), cross(v, ff));
        let pf = cross(w, ff);
        (pw, pv) = (w, v);
        st(&mut j.c[0], c[0]);
        st(&mut j.c[1], c[1]);
        st(&mut j.pa[0], pn);
        st(&mut j.pa[1], pf);
        // `ArticulatedInertia::from_rigid`: [i [h]×; [h]×ᵀ m 1].
        let (hx, hy, hz, m) = (y.h.x, y.h.y, y.h.z, y.m);
        for k in 0..3 {
            st(&mut j.ia[k], inertia[k]);
        }
        j.ia[3] = Quad([0.0, hz, -hy, 0.0]);
        j.ia[4] = Quad([-hz, 0.0, hx, 0.0]);
        j.ia[5] = Quad([hy, -hx, 0.0, 0.0]);
        j.ia[6] = Quad([m, 0.0, 0.0, 0.0]);
        j.ia[7] = Quad([0.0, m, 0.0, 0.0]);
        j.ia[8] = Quad([0.0, 0.0, m, 0.0]);
    }

    // Pass 2: articulated inertias and bias forces, from the tip.
    let mut scratch = [Quad::default(); 3];
    for i in (0..n).rev() {
        let axis = bodies[i].axis;
        let (parents, rest) = js.split_at_mut(i);
        let j = &mut rest[0];
        let ia = &j.ia;
        // U = I^A S: `apply_rz` = [a col 2; b row 2], `apply_pz` = [b col 2; c col 2];
        // `un[k]`, `uf[k]` the broadcasts of its entries.
        let (un, uf, unb, ufb, d, u) = match axis {
            JointAxis::Revolute => (
                ld(&ia[2]),
                _mm256_set_pd(0.0, ia[5].0[2], ia[4].0[2], ia[3].0[2]),
                bcq(&ia[2]),
                [bc(&ia[3].0[2]), bc(&ia[4].0[2]), bc(&ia[5].0[2])],
                ia[2].0[2],
                tau[i] - j.pa[0].0[2],
            ),
            JointAxis::Prismatic => (
                ld(&ia[5]),
                ld(&ia[8]),
                bcq(&ia[5]),
                bcq(&ia[8]),
                ia[8].0[2],
                tau[i] - j.pa[1].0[2],
            ),
        };
        ds[i] = d;
        uus[i] = u;
        if i > 0 {
            // `ArticulatedInertia::project`: I^a = I^A − U Uᵀ / D, as (U s) Uᵀ with s = 1/D.
            let sc = splat(1.0 / d);
            let (uns, ufs) = (mul(un, sc), mul(uf, sc));
            let mut a = [_mm256_setzero_pd(); 3];
            let mut b = a;
            let mut c = a;
            for k in 0..3 {
                a[k] = sub(ld(&ia[k]), mul(uns, unb[k]));
                b[k] = sub(ld(&ia[3 + k]), mul(uns, ufb[k]));
                c[k] = sub(ld(&ia[6 + k]), mul(ufs, ufb[k]));
            }
            // p^a = p^A + I^a c + U u / D.
            let k = splat(u / d);
            let (cw, cv) = (bcq(&j.c[0]), bcq(&j.c[1]));
            let bt = transpose(&b);
            let pn = add(ld(&j.pa[0]), add(comb(&a, cw), comb(&b, cv)));
            let pf = add(ld(&j.pa[1]), add(comb(&bt, cw), comb(&c, cv)));
            let pn = add(pn, mul(un, k));
            let pf = add(pf, mul(uf, k));

            // `Pose::articulated_to_parent`: with A', B', C' rotated by R and P = [p]×,
            // C = C', B = B' + P C', A = A' − B' P − (B' P)ᵀ − P C' P.
            let r = [ld(&j.r[0]), ld(&j.r[1]), ld(&j.r[2])];
            // rb[j][k] = r(j, k), which is R's column k, row j.
            let rb = [
                [bc(&j.r[0].0[0]), bc(&j.r[1].0[0]), bc(&j.r[2].0[0])],
                [bc(&j.r[0].0[1]), bc(&j.r[1].0[1]), bc(&j.r[2].0[1])],
                [bc(&j.r[0].0[2]), bc(&j.r[1].0[2]), bc(&j.r[2].0[2])],
            ];
            let ae = entries(&mut scratch, &a);
            let a2 = rotate_symmetric(&r, &rb, &ae);
            let be = entries(&mut scratch, &b);
            let b2 = mm(&mm(&r, &be), &rb);
            let ce = entries(&mut scratch, &c);
            let c2 = rotate_symmetric(&r, &rb, &ce);
            let (px, py, pz) = (bc(&j.p.0[0]), bc(&j.p.0[1]), bc(&j.p.0[2]));
            let (nx, ny, nz) = (neg(px), neg(py), neg(pz));
            let z = _mm256_setzero_pd();
            // `skew(p)`: columns (0, z, −y), (−z, 0, x), (y, −x, 0); `pxe` its entries.
            let pxc = [
                _mm256_set_pd(0.0, -j.p.0[1], j.p.0[2], 0.0),
                _mm256_set_pd(0.0, j.p.0[0], 0.0, -j.p.0[2]),
                _mm256_set_pd(0.0, 0.0, -j.p.0[0], j.p.0[1]),
            ];
            let pxe = [[z, pz, ny], [nz, z, px], [py, nx, z]];
            let c2e = entries(&mut scratch, &c2);
            let pc = mm(&pxc, &c2e);
            let bp = mm(&b2, &pxe);
            let bpt = transpose(&bp);
            let pcp = mm(&pc, &pxe);
            let parent = &mut parents[i - 1];
            for k in 0..3 {
                let ak = sub(sub(sub(a2[k], bp[k]), bpt[k]), pcp[k]);
                acc(&mut parent.ia[k], ak);
                let bk = add(b2[k], pc[k]);
                acc(&mut parent.ia[3 + k], bk);
                acc(&mut parent.ia[6 + k], c2[k]);
            }
            // `Pose::force_to_parent`: [R n + p × R f; R f].
            let fp = comb(&r, lanes3(pf));
            let np = add(comb(&r, lanes3(pn)), cross(ld(&j.p), fp));
            acc(&mut parent.pa[0], np);
            acc(&mut parent.pa[1], fp);
        }
        st(&mut j.u[0], un);
        st(&mut j.u[1], uf);
    }

    // Pass 3: accelerations from the root, a_0 = −a_g, in scalar arithmetic: this pass is a
    // chain of dependent operations (through the division by D_i), which shuffles would
    // lengthen, and it is a small share of the work.
    let g = &chain.gravity;
    let (mut aw, mut av) = ([0.0; 3], [-g.x, -g.y, -g.z]);
    for i in 0..n {
        let j = &js[i];
        let (r, p) = (&j.r, &j.p.0);
        // `Pose::motion_to_child`, `Rᵀ x` by nalgebra's `tr_mul`: `(R_0j x_0 + R_1j x_1) + R_2j x_2`.
        let rtx = |x: [f64; 3]| {
            let e = |c: usize| r[c].0[0] * x[0] + r[c].0[1] * x[1] + r[c].0[2] * x[2];
            [e(0), e(1), e(2)]
        };
        let t = [
            av[0] + (aw[1] * p[2] - aw[2] * p[1]),
            av[1] + (aw[2] * p[0] - aw[0] * p[2]),
            av[2] + (aw[0] * p[1] - aw[1] * p[0]),
        ];
        let (w0, v0) = (rtx(aw), rtx(t));
        let (cw, cv) = (&j.c[0].0, &j.c[1].0);
        let mut w = [w0[0] + cw[0], w0[1] + cw[1], w0[2] + cw[2]];
        let mut v = [v0[0] + cv[0], v0[1] + cv[1], v0[2] + cv[2]];
        let (un, uf) = (&j.u[0].0, &j.u[1].0);
        let dot = (w[0] * un[0] + w[1] * un[1] + w[2] * un[2])
            + (v[0] * uf[0] + v[1] * uf[1] + v[2] * uf[2]);
        let qdd_i = (uus[i] - dot) / ds[i];
        qdd[i] = qdd_i;
        match bodies[i].axis {
            JointAxis::Revolute => w[2] += qdd_i,
            JointAxis::Prismatic => v[2] += qdd_i,
        }
        (aw, av) = (w, v);
    }
}
