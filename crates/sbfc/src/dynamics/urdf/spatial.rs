//! Spatial (6D) vector algebra in Featherstone's notation, *Rigid Body Dynamics Algorithms*
//! (2008), ch. 2, with fixed-size 3D blocks instead of 6 × 6 matrices.
//!
//! A motion vector is `[ω; v]` (angular first; rad/s and m/s, or their derivatives), a force
//! vector `[n; f]` (N·m and N), both expressed in some body frame with `v` and `n` taken at that
//! frame's origin. A [`Pose`] `(R, p)` places a child frame in its parent frame (columns of `R`
//! are the child's axes in parent coordinates, `p` the child's origin in parent coordinates);
//! it acts as the Plücker transform `X = [Rᵀ 0; −Rᵀ[p]× Rᵀ]` from parent to child
//! coordinates for motions (eq. 2.24) and `Xᵀ` from child to parent for forces.

use nalgebra::{Matrix3, Vector3};

use crate::math::sin_cos;

pub(crate) type V3 = Vector3<f64>;
pub(crate) type M3 = Matrix3<f64>;

/// `a × ẑ = (a_y, −a_x, 0)`: the cross product with the joint axis of every body frame.
#[inline(always)]
pub(crate) fn cross_z(a: &V3, s: f64) -> V3 {
    V3::new(a.y * s, -a.x * s, 0.0)
}

/// `[a]×`, the skew-symmetric matrix with `[a]× b = a × b`.
#[inline(always)]
fn skew(a: &V3) -> M3 {
    M3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// `R S Rᵀ` for a symmetric `S`, computing the six distinct entries only.
#[inline(always)]
fn rotate_symmetric(r: &M3, s: &M3) -> M3 {
    let t = r * s;
    let e =
        |i: usize, j: usize| t[(i, 0)] * r[(j, 0)] + t[(i, 1)] * r[(j, 1)] + t[(i, 2)] * r[(j, 2)];
    let (xx, xy, xz, yy, yz, zz) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
    M3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// A spatial motion vector `[ω; v]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Motion {
    pub w: V3,
    pub v: V3,
}

/// A spatial force vector `[n; f]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Force {
    pub n: V3,
    pub f: V3,
}

impl Motion {
    pub const ZERO: Motion = Motion {
        w: V3::new(0.0, 0.0, 0.0),
        v: V3::new(0.0, 0.0, 0.0),
    };

    #[cfg(test)]
    /// Motion cross product `self × m = [ω × ω'; ω × v' + v × ω']` (eq. 2.31).
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            w: self.w.cross(&m.w),
            v: self.w.cross(&m.v) + self.v.cross(&m.w),
        }
    }

    /// Force cross product `self ×* f = [ω × n + v × f; ω × f]` (eq. 2.32).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }

    /// The scalar product with a force, `ω·n + v·f` (power, W).
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline(always)]
    fn add(self, o: Motion) -> Motion {
        Motion {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }
}

impl std::ops::AddAssign for Force {
    #[inline(always)]
    fn add_assign(&mut self, o: Force) {
        self.n += o.n;
        self.f += o.f;
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline(always)]
    fn add(self, o: Force) -> Force {
        Force {
            n: self.n + o.n,
            f: self.f + o.f,
        }
    }
}

/// `R = Rz(yaw) Ry(pitch) Rx(roll)`, URDF's `rpy`, with our `sin_cos` (the C library's differs
/// between CPUs, docs/simulation.md "Determinism"). The products are nalgebra's
/// `Rotation3::from_euler_angles`.
pub(crate) fn rpy(roll: f64, pitch: f64, yaw: f64) -> M3 {
    let ((sr, cr), (sp, cp), (sy, cy)) = (sin_cos(roll), sin_cos(pitch), sin_cos(yaw));
    M3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// The rotation by `angle` about the unit axis `a` (Rodrigues), with our `sin_cos`; the
/// products are nalgebra's `Rotation3::from_axis_angle`.
pub(crate) fn axis_angle(a: &V3, angle: f64) -> M3 {
    if angle == 0.0 {
        return M3::identity();
    }
    let (ux, uy, uz) = (a.x, a.y, a.z);
    let (sqx, sqy, sqz) = (ux * ux, uy * uy, uz * uz);
    let (sin, cos) = sin_cos(angle);
    let one_m_cos = 1.0 - cos;
    M3::new(
        sqx + (1.0 - sqx) * cos,
        ux * uy * one_m_cos - uz * sin,
        ux * uz * one_m_cos + uy * sin,
        ux * uy * one_m_cos + uz * sin,
        sqy + (1.0 - sqy) * cos,
        uy * uz * one_m_cos - ux * sin,
        ux * uz * one_m_cos - uy * sin,
        uy * uz * one_m_cos + ux * sin,
        sqz + (1.0 - sqz) * cos,
    )
}

/// Placement `(R, p)` of a child frame in its parent frame. See the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Pose {
    pub rot: M3,
    pub pos: V3,
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        rot: M3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: V3::new(0.0, 0.0, 0.0),
    };

    /// `self ∘ child`: the placement of `child`'s frame in `self`'s parent frame.
    #[inline(always)]
    pub fn compose(&self, child: &Pose) -> Pose {
        Pose {
            rot: self.rot * child.rot,
            pos: self.pos + self.rot * child.pos,
        }
    }

    /// `X m`: a motion from parent to child coordinates, `[Rᵀω; Rᵀ(v + ω × p)]`.
    #[inline(always)]
    pub fn motion_to_child(&self, m: &Motion) -> Motion {
        Motion {
            w: self.rot.tr_mul(&m.w),
            v: self.rot.tr_mul(&(m.v + m.w.cross(&self.pos))),
        }
    }

    /// `Xᵀ f`: a force from child to parent coordinates, `[R n + p × R f; R f]`.
    #[inline(always)]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let fp = self.rot * f.f;
        Force {
            n: self.rot * f.n + self.pos.cross(&fp),
            f: fp,
        }
    }

    #[cfg(test)]
    /// A motion from child to parent coordinates, `[Rω; R v + p × Rω]` (`X⁻¹ m`).
    #[inline(always)]
    pub fn motion_to_parent(&self, m: &Motion) -> Motion {
        let w = self.rot * m.w;
        Motion {
            w,
            v: self.rot * m.v + self.pos.cross(&w),
        }
    }

    /// `Xᵀ I X`: a rigid-body inertia from child to parent coordinates (eq. 2.66), without
    /// forming 6 × 6 matrices. With `h_r = R h`:
    /// `h' = h_r + m p`, `I' = R I Rᵀ − (h_r pᵀ + p h_rᵀ + m p pᵀ) + (2 p·h_r + m p·p) 1`.
    #[inline(always)]
    pub fn inertia_to_parent(&self, y: &RigidInertia) -> RigidInertia {
        let p = &self.pos;
        let hr = self.rot * y.h;
        let rir = rotate_symmetric(&self.rot, &y.i);
        let hp = hr * p.transpose();
        let pp = p * p.transpose();
        let d = 2.0 * p.dot(&hr) + y.m * p.dot(p);
        let mut i = rir - hp - hp.transpose() - pp * y.m;
        i[(0, 0)] += d;
        i[(1, 1)] += d;
        i[(2, 2)] += d;
        RigidInertia {
            m: y.m,
            h: hr + p * y.m,
            i,
        }
    }

    /// `Xᵀ I X` for a general (articulated-body) inertia, block-wise: with `A', B', C'` the
    /// blocks rotated by `R` and `P = [p]×`,
    /// `C = C'`, `B = B' + P C'`, `A = A' + P B'ᵀ − B' P − P C' P`.
    #[inline(always)]
    pub fn articulated_to_parent(&self, y: &ArticulatedInertia) -> ArticulatedInertia {
        let r = &self.rot;
        let rt = r.transpose();
        let a = rotate_symmetric(r, &y.a);
        let b = r * y.b * rt;
        let c = rotate_symmetric(r, &y.c);
        let px = skew(&self.pos);
        let pc = px * c;
        let bp = b * px;
        ArticulatedInertia {
            a: a - bp - bp.transpose() - pc * px,
            b: b + pc,
            c,
        }
    }
}

/// A rigid-body spatial inertia about a frame's origin, in that frame's coordinates: mass `m`
/// (kg), first moment `h = m c` (kg·m, `c` the centre of mass) and rotational inertia `i` about
/// the origin (kg·m²); `I = [i [h]×; [h]×ᵀ m1]` (eq. 2.63).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RigidInertia {
    pub m: f64,
    pub h: V3,
    pub i: M3,
}

impl RigidInertia {
    pub const ZERO: RigidInertia = RigidInertia {
        m: 0.0,
        h: V3::new(0.0, 0.0, 0.0),
        i: M3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// A body of mass `m` with centre of mass `c` and rotational inertia `i_com` about its
    /// centre of mass (parallel-axis theorem, eq. 2.63): `i = i_com + m ([c]×[c]×)ᵀ`.
    pub fn from_com(m: f64, c: &V3, i_com: &M3) -> RigidInertia {
        let cc = c * c.transpose();
        let mut i = i_com - cc * m;
        let d = m * c.dot(c);
        i[(0, 0)] += d;
        i[(1, 1)] += d;
        i[(2, 2)] += d;
        RigidInertia { m, h: c * m, i }
    }

    /// `I m = [i ω + h × v; m v − h × ω]` (momentum).
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        Force {
            n: self.i * m.w + self.h.cross(&m.v),
            f: m.v * self.m - self.h.cross(&m.w),
        }
    }

    /// Componentwise sum (the inertia of two bodies rigidly joined, eq. 2.65).
    #[inline(always)]
    pub fn add(&self, o: &RigidInertia) -> RigidInertia {
        RigidInertia {
            m: self.m + o.m,
            h: self.h + o.h,
            i: self.i + o.i,
        }
    }
}

/// A general symmetric spatial inertia `[a b; bᵀ c]` (articulated-body inertia, eq. 7.1),
/// `a, c` symmetric 3 × 3.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct ArticulatedInertia {
    pub a: M3,
    pub b: M3,
    pub c: M3,
}

impl ArticulatedInertia {
    /// The 6 × 6 form of a rigid-body inertia.
    #[inline(always)]
    pub fn from_rigid(y: &RigidInertia) -> Self {
        ArticulatedInertia {
            a: y.i,
            b: skew(&y.h),
            c: M3::from_diagonal_element(y.m),
        }
    }

    /// `I m = [a ω + b v; bᵀ ω + c v]`.
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        Force {
            n: self.a * m.w + self.b * m.v,
            f: self.b.tr_mul(&m.w) + self.c * m.v,
        }
    }

    /// `I − U Uᵀ / d` with `U = [u_n; u_f]` (the rank-one projection of eq. 7.31).
    #[inline(always)]
    pub fn project(&self, u: &Force, d: f64) -> Self {
        let s = 1.0 / d;
        let un = u.n * s;
        let uf = u.f * s;
        ArticulatedInertia {
            a: self.a - un * u.n.transpose(),
            b: self.b - un * u.f.transpose(),
            c: self.c - uf * u.f.transpose(),
        }
    }

    #[inline(always)]
    pub fn add_assign(&mut self, o: &Self) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }

    /// `I S` for `S = [ẑ; 0]` (revolute about z).
    #[inline(always)]
    pub fn apply_rz(&self) -> Force {
        Force {
            n: self.a.column(2).into_owned(),
            f: self.b.row(2).transpose(),
        }
    }

    /// `I S` for `S = [0; ẑ]` (prismatic along z).
    #[inline(always)]
    pub fn apply_pz(&self) -> Force {
        Force {
            n: self.b.column(2).into_owned(),
            f: self.c.column(2).into_owned(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix6, Rotation3, Vector6};

    /// `rpy` and `axis_angle` are nalgebra's rotations to rounding (its `sin_cos` is the C
    /// library's), orthonormal, and `axis_angle` turns its axis into itself.
    #[test]
    fn rotations_are_nalgebras() {
        let close = |a: &M3, b: &M3| (a - b).abs().max() <= 4e-16;
        for (r, p, y) in [
            (0.0, 0.0, 0.0),
            (0.3, -1.1, 2.0),
            (-3.0, 1.4, 0.7),
            (1e-9, 2.9, -2.9),
        ] {
            let m = rpy(r, p, y);
            assert!(
                close(&m, Rotation3::from_euler_angles(r, p, y).matrix()),
                "rpy {r} {p} {y}"
            );
            assert!(close(&(m * m.transpose()), &M3::identity()));
        }
        for (a, angle) in [
            (V3::new(0.0, 0.0, 1.0), 0.6),
            (V3::new(1.0, 2.0, -2.0) / 3.0, -2.3),
            (V3::new(0.6, 0.0, 0.8), 1e-3),
        ] {
            let m = axis_angle(&a, angle);
            let reference = Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(a), angle);
            assert!(close(&m, reference.matrix()), "axis {a:?}, angle {angle}");
            assert!((m * a - a).abs().max() <= 4e-16);
        }
        assert_eq!(axis_angle(&V3::new(0.0, 1.0, 0.0), 0.0), M3::identity());
    }

    fn to6(m: &Motion) -> Vector6<f64> {
        Vector6::new(m.w.x, m.w.y, m.w.z, m.v.x, m.v.y, m.v.z)
    }
    fn f6(f: &Force) -> Vector6<f64> {
        Vector6::new(f.n.x, f.n.y, f.n.z, f.f.x, f.f.y, f.f.z)
    }
    fn x6(p: &Pose) -> Matrix6<f64> {
        let e = p.rot.transpose();
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(-e * skew(&p.pos)));
        x
    }
    fn i6(y: &ArticulatedInertia) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&y.a);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&y.b);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&y.b.transpose());
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&y.c);
        m
    }
    fn pose() -> Pose {
        Pose {
            rot: *Rotation3::from_euler_angles(0.3, -1.1, 2.0).matrix(),
            pos: V3::new(0.2, -0.5, 0.9),
        }
    }
    fn inertia() -> RigidInertia {
        let i_com = M3::new(0.3, 0.01, -0.02, 0.01, 0.2, 0.03, -0.02, 0.03, 0.25);
        RigidInertia::from_com(2.5, &V3::new(0.1, -0.3, 0.4), &i_com)
    }

    #[test]
    fn symmetric_rotation() {
        let r = pose().rot;
        let s = inertia().i;
        assert!((rotate_symmetric(&r, &s) - r * s * r.transpose()).amax() < 1e-15);
    }

    fn close6(a: &Matrix6<f64>, b: &Matrix6<f64>) -> bool {
        (a - b).amax() <= 1e-12 * b.amax().max(1.0)
    }

    /// The block formulas equal the 6 × 6 Plücker products they replace.
    #[test]
    fn transforms_match_6x6_forms() {
        let p = pose();
        let x = x6(&p);
        let m = Motion {
            w: V3::new(0.4, -1.2, 0.7),
            v: V3::new(-0.3, 0.8, 2.0),
        };
        let f = Force {
            n: V3::new(1.0, 2.0, -3.0),
            f: V3::new(-0.5, 0.25, 4.0),
        };
        assert!((to6(&p.motion_to_child(&m)) - x * to6(&m)).amax() < 1e-14);
        assert!((f6(&p.force_to_parent(&f)) - x.transpose() * f6(&f)).amax() < 1e-13);
        let back = p.motion_to_parent(&p.motion_to_child(&m));
        assert!((to6(&back) - to6(&m)).amax() < 1e-14);

        let y = inertia();
        let ya = ArticulatedInertia::from_rigid(&y);
        assert!((f6(&y.apply(&m)) - i6(&ya) * to6(&m)).amax() < 1e-14);
        assert!((f6(&ya.apply(&m)) - i6(&ya) * to6(&m)).amax() < 1e-14);
        let expect = x.transpose() * i6(&ya) * x;
        let rigid = ArticulatedInertia::from_rigid(&p.inertia_to_parent(&y));
        assert!(close6(&i6(&rigid), &expect));
        assert!(close6(&i6(&p.articulated_to_parent(&ya)), &expect));
    }

    /// Cross products against the 6 × 6 operators `crm` and `crf = −crmᵀ` (eq. 2.31–2.32).
    #[test]
    fn cross_products_match_operators() {
        let m = Motion {
            w: V3::new(0.4, -1.2, 0.7),
            v: V3::new(-0.3, 0.8, 2.0),
        };
        let mut crm = Matrix6::zeros();
        crm.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&m.w));
        crm.fixed_view_mut::<3, 3>(3, 3).copy_from(&skew(&m.w));
        crm.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&m.v));
        let n = Motion {
            w: V3::new(1.5, 0.1, -0.2),
            v: V3::new(0.0, -2.0, 1.0),
        };
        let f = Force { n: n.w, f: n.v };
        assert!((to6(&m.cross_motion(&n)) - crm * to6(&n)).amax() < 1e-14);
        assert!((f6(&m.cross_force(&f)) + crm.transpose() * f6(&f)).amax() < 1e-14);
        let z = Motion {
            w: V3::z() * 0.7,
            v: V3::zeros(),
        };
        let cz = m.cross_motion(&z);
        assert_eq!(cz.w, cross_z(&m.w, 0.7));
        assert_eq!(cz.v, cross_z(&m.v, 0.7));
    }

    #[test]
    fn subspace_columns() {
        let ya = ArticulatedInertia::from_rigid(&inertia());
        let rz = Motion {
            w: V3::z(),
            v: V3::zeros(),
        };
        let pz = Motion {
            w: V3::zeros(),
            v: V3::z(),
        };
        assert_eq!(ya.apply_rz(), ya.apply(&rz));
        assert_eq!(ya.apply_pz(), ya.apply(&pz));
    }
}
