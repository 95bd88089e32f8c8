//! Waypoint moves in joint space (docs/task.md, "Waypoint moves"): quintic polynomials with
//! `q, q̇, q̈` given at both ends of each segment, and synchronous trapezoidal velocity
//! profiles from rest to rest within per-joint `v_max`, `a_max`.

use super::Piecewise;
use crate::error::Error;

/// One waypoint: the joint position `q` (rad) at time `t` (s), and optionally the joint
/// velocity `qd` there (rad/s; quintic moves only, default rest).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Waypoint {
    pub t: f64,
    pub q: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub qd: Option<Vec<f64>>,
}

/// Finite times `t_0 ≥ 0`, strictly increasing; every `q` (and `qd`) of one length `n ≥ 1`,
/// finite. Returns `n`.
fn check_waypoints(w: &[Waypoint]) -> Result<usize, Error> {
    let Some(first) = w.first() else {
        return Err(Error::Model(
            "a waypoint move needs at least one waypoint".into(),
        ));
    };
    let n = first.q.len();
    if n == 0 {
        return Err(Error::Model("waypoint 1 has no joint positions".into()));
    }
    for (j, p) in w.iter().enumerate() {
        let at = |m: String| Error::Model(format!("waypoint {} (t = {} s): {m}", j + 1, p.t));
        if !p.t.is_finite() || (j == 0 && p.t < 0.0) {
            return Err(at("expected a finite time ≥ 0 (s)".into()));
        }
        if j > 0 && p.t <= w[j - 1].t {
            return Err(at(format!(
                "expected a time after the previous waypoint's {} s (times strictly increase)",
                w[j - 1].t
            )));
        }
        for (what, v) in [("q", Some(&p.q)), ("qd", p.qd.as_ref())] {
            let Some(v) = v else { continue };
            if v.len() != n {
                return Err(at(format!(
                    "`{what}` has {} entries, expected {n} (one per joint, as waypoint 1)",
                    v.len()
                )));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(at(format!("`{what}` of joint {} is not finite", i + 1)));
            }
        }
    }
    Ok(n)
}

/// Quintic segments: per segment `j` and joint `i` the coefficients `c_0..c_5` of
/// `q(τ) = Σ c_k τ^k`, `τ = t − t_j`, stored at `j·n + i`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Quintic {
    t: Vec<f64>,
    q: Vec<f64>,
    #[serde(skip)]
    c: Vec<[f64; 6]>,
    n: usize,
}

impl Quintic {
    /// The quintic with `q(0) = q0, q̇(0) = v0, q(T) = q1, q̇(T) = v1` and `q̈ = 0` at both ends:
    /// `c = [q0, v0, 0, (20D − (8v1 + 12v0)T)/(2T³), (−30D + (14v1 + 16v0)T)/(2T⁴),
    /// (12D − 6(v0 + v1)T)/(2T⁵)]`, `D = q1 − q0` (rest to rest: `10D/T³, −15D/T⁴, 6D/T⁵`).
    pub(crate) fn coefficients(q0: f64, v0: f64, q1: f64, v1: f64, t: f64) -> [f64; 6] {
        let d = q1 - q0;
        let (t2, t3) = (t * t, t * t * t);
        [
            q0,
            v0,
            0.0,
            (20.0 * d - (8.0 * v1 + 12.0 * v0) * t) / (2.0 * t3),
            (-30.0 * d + (14.0 * v1 + 16.0 * v0) * t) / (2.0 * t3 * t),
            (12.0 * d - 6.0 * (v0 + v1) * t) / (2.0 * t3 * t2),
        ]
    }

    pub(crate) fn new(w: &[Waypoint]) -> Result<Self, Error> {
        let n = check_waypoints(w)?;
        let velocity = |p: &Waypoint, i: usize| p.qd.as_ref().map_or(0.0, |v| v[i]);
        let mut c = Vec::with_capacity(n * w.len().saturating_sub(1));
        for pair in w.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            for i in 0..n {
                let (v0, v1) = (velocity(a, i), velocity(b, i));
                c.push(Self::coefficients(a.q[i], v0, b.q[i], v1, b.t - a.t));
            }
        }
        let (t, q) = knots(w);
        Ok(Self { t, q, c, n })
    }
}

/// The knot times and the knot-major positions (`q[j·n + i]`) of waypoints.
fn knots(w: &[Waypoint]) -> (Vec<f64>, Vec<f64>) {
    let t = w.iter().map(|p| p.t).collect();
    let q = w.iter().flat_map(|p| p.q.iter().copied()).collect();
    (t, q)
}

impl Piecewise for Quintic {
    fn grid(&self) -> (&[f64], &[f64], usize) {
        (&self.t, &self.q, self.n)
    }
    fn eval(&self, seg: usize, i: usize, tau: f64) -> [f64; 3] {
        let [c0, c1, c2, c3, c4, c5] = self.c[seg * self.n + i];
        let q = c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5))));
        let qd = c1 + tau * (2.0 * c2 + tau * (3.0 * c3 + tau * (4.0 * c4 + tau * 5.0 * c5)));
        let qdd = 2.0 * c2 + tau * (6.0 * c3 + tau * (12.0 * c4 + tau * 20.0 * c5));
        [q, qd, qdd]
    }
}

/// One joint's trapezoid on one segment: start `q0`, signed acceleration `acc` (±`a_max`, 0
/// when the joint does not move), acceleration time `ta`; the cruise velocity is `acc · ta`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
struct Trapezoid {
    q0: f64,
    q1: f64,
    acc: f64,
    ta: f64,
}

/// Synchronous trapezoidal segments from rest to rest (docs/task.md, "Trapezoidal").
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Trapezoidal {
    t: Vec<f64>,
    q: Vec<f64>,
    #[serde(skip)]
    p: Vec<Trapezoid>,
    n: usize,
}

/// The shortest time to move `d ≥ 0` from rest to rest within `v_max`, `a_max`: triangular
/// `2√(d/a)` when `d ≤ v²/a`, else `d/v + v/a`.
pub fn trapezoid_min_duration(d: f64, v_max: f64, a_max: f64) -> f64 {
    if d <= v_max * v_max / a_max {
        2.0 * (d / a_max).sqrt()
    } else {
        d / v_max + v_max / a_max
    }
}

impl Trapezoidal {
    pub(crate) fn new(w: &[Waypoint], v_max: &[f64], a_max: &[f64]) -> Result<Self, Error> {
        let n = check_waypoints(w)?;
        for (what, v) in [("v_max", v_max), ("a_max", a_max)] {
            crate::error::check_len(what, v.len(), n)?;
            if let Some(i) = v.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(Error::Model(format!(
                    "`{what}` of joint {} = {}: expected a finite number > 0",
                    i + 1,
                    v[i]
                )));
            }
        }
        if let Some(j) = w.iter().position(|p| p.qd.is_some()) {
            return Err(Error::Model(format!(
                "waypoint {}: a trapezoidal move is from rest to rest; `qd` is for quintic moves",
                j + 1
            )));
        }
        let mut p = Vec::with_capacity(n * w.len().saturating_sub(1));
        for (s, pair) in w.windows(2).enumerate() {
            let (a, b) = (&pair[0], &pair[1]);
            let t = b.t - a.t;
            for i in 0..n {
                let (q0, q1) = (a.q[i], b.q[i]);
                let d = (q1 - q0).abs();
                let (v, am) = (v_max[i], a_max[i]);
                // Accelerate at a_max and cruise at the lowest speed that arrives in time:
                // d = v_c (T − v_c/a), so v_c = 2d / (T + √(T² − 4d/a)) (no cancellation).
                let disc = t * t - 4.0 * d / am;
                let v_c = if d == 0.0 {
                    0.0
                } else if disc >= -1e-12 * t * t {
                    2.0 * d / (t + disc.max(0.0).sqrt())
                } else {
                    f64::INFINITY
                };
                if v_c > v * (1.0 + 1e-12) {
                    return Err(Error::Model(format!(
                        "segment {} (t = {} → {} s), joint {}: moving {d} rad from rest to \
                         rest takes at least {} s within v_max = {v}, a_max = {am}; the \
                         segment has {t} s",
                        s + 1,
                        a.t,
                        b.t,
                        i + 1,
                        trapezoid_min_duration(d, v, am)
                    )));
                }
                let sign = if q1 >= q0 { 1.0 } else { -1.0 };
                let (acc, ta) = if d == 0.0 {
                    (0.0, 0.0)
                } else {
                    (sign * am, (v_c / am).min(t / 2.0))
                };
                p.push(Trapezoid { q0, q1, acc, ta });
            }
        }
        let (t, q) = knots(w);
        Ok(Self { t, q, p, n })
    }
}

impl Piecewise for Trapezoidal {
    fn grid(&self) -> (&[f64], &[f64], usize) {
        (&self.t, &self.q, self.n)
    }
    /// Accelerate on `[0, ta)`, cruise on `[ta, T − ta)`, decelerate on `[T − ta, T]`; `q̈`
    /// at a switching instant is the following phase's (right-continuous).
    fn eval(&self, seg: usize, i: usize, tau: f64) -> [f64; 3] {
        let Trapezoid { q0, q1, acc, ta } = self.p[seg * self.n + i];
        let t = self.t[seg + 1] - self.t[seg];
        if tau < ta {
            [q0 + 0.5 * acc * tau * tau, acc * tau, acc]
        } else if tau < t - ta {
            [q0 + acc * ta * (tau - 0.5 * ta), acc * ta, 0.0]
        } else {
            let r = t - tau;
            [q1 - 0.5 * acc * r * r, acc * r, -acc]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wp(t: f64, q: &[f64]) -> Waypoint {
        Waypoint {
            t,
            q: q.to_vec(),
            qd: None,
        }
    }

    #[test]
    fn quintic_segment_meets_both_ends_exactly() {
        let w = [
            wp(0.0, &[0.0, 1.0]),
            Waypoint {
                t: 1.5,
                q: vec![0.7, -0.2],
                qd: Some(vec![0.3, -0.1]),
            },
            wp(4.0, &[-0.4, 0.5]),
        ];
        let p = Quintic::new(&w).unwrap();
        for seg in 0..2 {
            let t = w[seg + 1].t - w[seg].t;
            for i in 0..2 {
                let v = |p: &Waypoint| p.qd.as_ref().map_or(0.0, |v| v[i]);
                let [q, qd, qdd] = p.eval(seg, i, 0.0);
                assert_eq!([q, qd, qdd], [w[seg].q[i], v(&w[seg]), 0.0]);
                let [q, qd, qdd] = p.eval(seg, i, t);
                assert!((q - w[seg + 1].q[i]).abs() < 1e-12, "{q}");
                assert!((qd - v(&w[seg + 1])).abs() < 1e-12, "{qd}");
                assert!(qdd.abs() < 1e-12, "{qdd}");
            }
        }
    }

    #[test]
    fn trapezoid_ends_at_rest_at_the_next_waypoint() {
        let w = [wp(0.0, &[0.0, 0.0]), wp(2.0, &[1.0, -0.3])];
        let p = Trapezoidal::new(&w, &[1.0, 1.0], &[2.0, 2.0]).unwrap();
        for i in 0..2 {
            let [q, qd, _] = p.eval(0, i, 2.0);
            assert!((q - w[1].q[i]).abs() < 1e-15 && qd == 0.0);
        }
    }
}
