//! A recorded trajectory: samples `(t_k, q_k[, q̇_k[, q̈_k]])`, interpolated by cubic Hermite
//! polynomials on `(q, q̇)` with `q̈` linear between samples (docs/task.md, "Recorded").
//! Missing derivatives come from a local quadratic least-squares fit over a window of samples
//! (Savitzky–Golay for uniform sampling; the same fit handles non-uniform times).

use super::Piecewise;
use crate::error::Error;

/// How a recording is read.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RecordedOptions {
    /// Samples in the smoothing fit of a missing derivative: odd, ≥ 3 (default 5). Centred on
    /// the sample, shifted inwards within `(window − 1)/2` samples of either end.
    pub window: usize,
}

impl Default for RecordedOptions {
    fn default() -> Self {
        Self { window: 5 }
    }
}

/// Samples of `n` joints at strictly increasing times; `q`, `qd`, `qdd` at `k·n + i`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Recorded {
    t: Vec<f64>,
    #[serde(skip)]
    q: Vec<f64>,
    #[serde(skip)]
    qd: Vec<f64>,
    #[serde(skip)]
    qdd: Vec<f64>,
    n: usize,
}

/// The slope `b1` and twice the curvature `2 b2` of the least-squares fit
/// `y ≈ b0 + b1 x + b2 x²`, `x = t_j − t_k`, over the `window` samples around `k`.
fn local_fit(t: &[f64], y: impl Fn(usize) -> f64, k: usize, window: usize) -> (f64, f64) {
    let m = window / 2;
    let lo = k.saturating_sub(m).min(t.len() - window);
    // x scaled by the window's mean spacing for a well-conditioned 3×3 system.
    let h = (t[lo + window - 1] - t[lo]) / (window - 1) as f64;
    let (mut s, mut r) = ([0.0; 5], [0.0; 3]);
    for j in lo..lo + window {
        let x = (t[j] - t[k]) / h;
        let (x2, yj) = (x * x, y(j));
        for (p, sp) in s.iter_mut().enumerate() {
            *sp += x.powi(p as i32);
        }
        r[0] += yj;
        r[1] += yj * x;
        r[2] += yj * x2;
    }
    let a = [[s[0], s[1], s[2]], [s[1], s[2], s[3]], [s[2], s[3], s[4]]];
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    let replace = |c: usize| {
        let mut m = a;
        for (row, v) in m.iter_mut().zip(r) {
            row[c] = v;
        }
        det(m) / d
    };
    (replace(1) / h, 2.0 * replace(2) / (h * h))
}

impl Recorded {
    /// From samples: `t` strictly increasing and finite, `q[k]` the `n` positions at `t[k]`,
    /// `qd`, `qdd` the same shape if recorded. A missing `qd` is the local fit's slope of `q`;
    /// a missing `qdd` is the fit's curvature of `q` when `qd` is missing too, else its slope
    /// of `qd`.
    pub fn new(
        t: Vec<f64>,
        q: Vec<Vec<f64>>,
        qd: Option<Vec<Vec<f64>>>,
        qdd: Option<Vec<Vec<f64>>>,
        options: &RecordedOptions,
    ) -> Result<Self, Error> {
        let w = options.window;
        if w < 3 || w.is_multiple_of(2) {
            return Err(Error::Model(format!(
                "`window` = {w}: expected an odd number of samples ≥ 3"
            )));
        }
        let len = t.len();
        let n = q.first().map_or(0, Vec::len);
        if len < 2 || n == 0 {
            return Err(Error::Model(
                "a recording needs at least two samples of at least one joint".into(),
            ));
        }
        let derived = qd.is_none() || qdd.is_none();
        if derived && len < w {
            return Err(Error::Model(format!(
                "a recording without `qd` or `qdd` needs at least `window` = {w} samples for \
                 the smoothing derivative, got {len}"
            )));
        }
        for k in 0..len {
            let at = |m: String| Error::Model(format!("sample {} (t = {} s): {m}", k + 1, t[k]));
            if !t[k].is_finite() {
                return Err(at("expected a finite time (s)".into()));
            }
            if k > 0 && t[k] <= t[k - 1] {
                return Err(at(format!(
                    "expected a time after the previous sample's {} s",
                    t[k - 1]
                )));
            }
            for (what, v) in [("q", Some(&q)), ("qd", qd.as_ref()), ("qdd", qdd.as_ref())] {
                let Some(v) = v else { continue };
                let Some(row) = v.get(k) else {
                    return Err(at(format!(
                        "`{what}` has {} samples, expected {len}",
                        v.len()
                    )));
                };
                if row.len() != n {
                    return Err(at(format!(
                        "`{what}` has {} entries, expected {n}",
                        row.len()
                    )));
                }
                if let Some(i) = row.iter().position(|x| !x.is_finite()) {
                    return Err(at(format!("`{what}` of joint {} is not finite", i + 1)));
                }
            }
        }
        let flat = |v: &[Vec<f64>]| v.iter().flatten().copied().collect::<Vec<f64>>();
        let qf = flat(&q);
        let fit = |y: &[f64], i: usize| -> Vec<(f64, f64)> {
            (0..len)
                .map(|k| local_fit(&t, |j| y[j * n + i], k, w))
                .collect()
        };
        let mut qdf = vec![0.0; len * n];
        let mut qddf = vec![0.0; len * n];
        for i in 0..n {
            let of_q = if derived { fit(&qf, i) } else { Vec::new() };
            for k in 0..len {
                qdf[k * n + i] = match &qd {
                    Some(v) => v[k][i],
                    None => of_q[k].0,
                };
            }
            let of_qd = if qdd.is_none() && qd.is_some() {
                fit(&qdf, i)
            } else {
                Vec::new()
            };
            for k in 0..len {
                qddf[k * n + i] = match (&qdd, &qd) {
                    (Some(v), _) => v[k][i],
                    (None, None) => of_q[k].1,
                    (None, Some(_)) => of_qd[k].0,
                };
            }
        }
        Ok(Self {
            t,
            q: qf,
            qd: qdf,
            qdd: qddf,
            n,
        })
    }

    /// From CSV text (docs/task.md, "Recorded"): a header `t, q…[, qd…][, qdd…]` (column
    /// names beginning `q`, `qd`, `qdd`, in that order, as many of each), then one sample per
    /// line; `#` comment lines and blank lines are skipped. Errors name the line and column.
    pub fn from_csv(text: &str, options: &RecordedOptions) -> Result<Self, Error> {
        let fail = |line: usize, column: Option<usize>, m: String| {
            Error::Model(match column {
                Some(c) => format!("CSV line {line}, column {c}: {m}"),
                None => format!("CSV line {line}: {m}"),
            })
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(l, s)| (l + 1, s.trim()))
            .filter(|(_, s)| !s.is_empty() && !s.starts_with('#'));
        let Some((hl, header)) = lines.next() else {
            return Err(Error::Model("the CSV text has no header line".into()));
        };
        // 0 = t, 1 = q, 2 = qd, 3 = qdd, in non-decreasing order.
        let mut kinds = Vec::new();
        for (c, name) in header.split(',').map(str::trim).enumerate() {
            let kind = if c == 0 {
                if name != "t" {
                    return Err(fail(
                        hl,
                        Some(1),
                        format!("expected the column `t`, got `{name}`"),
                    ));
                }
                0
            } else if name.starts_with("qdd") {
                3
            } else if name.starts_with("qd") {
                2
            } else if name.starts_with('q') {
                1
            } else {
                return Err(fail(
                    hl,
                    Some(c + 1),
                    format!("expected a column named q…, qd… or qdd…, got `{name}`"),
                ));
            };
            if kinds.last().is_some_and(|&k| k > kind) {
                return Err(fail(
                    hl,
                    Some(c + 1),
                    format!("`{name}` after a later kind: expected the order t, q…, qd…, qdd…"),
                ));
            }
            kinds.push(kind);
        }
        let count = |k| kinds.iter().filter(|&&x| x == k).count();
        let n = count(1);
        if n == 0 {
            return Err(fail(hl, None, "expected at least one `q` column".into()));
        }
        for (k, name) in [(2, "qd"), (3, "qdd")] {
            if count(k) != 0 && count(k) != n {
                return Err(fail(
                    hl,
                    None,
                    format!(
                        "{} `{name}` columns, expected none or {n} (one per `q`)",
                        count(k)
                    ),
                ));
            }
        }
        let (mut t, mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (l, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != kinds.len() {
                return Err(fail(
                    l,
                    None,
                    format!(
                        "{} fields, expected {} (as the header)",
                        fields.len(),
                        kinds.len()
                    ),
                ));
            }
            let mut row = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
            for (c, (f, &k)) in fields.iter().zip(&kinds).enumerate() {
                let v = f
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        fail(
                            l,
                            Some(c + 1),
                            format!("expected a finite number, got `{f}`"),
                        )
                    })?;
                row[k].push(v);
            }
            if let Some(&prev) = t.last()
                && row[0][0] <= prev
            {
                return Err(fail(
                    l,
                    Some(1),
                    format!(
                        "t = {} is not after the previous sample's t = {prev}",
                        row[0][0]
                    ),
                ));
            }
            let [rt, rq, rqd, rqdd] = row;
            t.push(rt[0]);
            q.push(rq);
            qd.push(rqd);
            qdd.push(rqdd);
        }
        let some = |v: Vec<Vec<f64>>, k| (count(k) > 0).then_some(v);
        Self::new(t, q, some(qd, 2), some(qdd, 3), options)
    }

    /// The sample times (s).
    pub fn times(&self) -> &[f64] {
        &self.t
    }
}

impl Piecewise for Recorded {
    fn grid(&self) -> (&[f64], &[f64], usize) {
        (&self.t, &self.q, self.n)
    }
    /// Cubic Hermite on `(q, q̇)`, its derivative for `q̇`, `q̈` linear between the samples.
    fn eval(&self, seg: usize, i: usize, tau: f64) -> [f64; 3] {
        let n = self.n;
        let (a, b) = (seg * n + i, (seg + 1) * n + i);
        let h = self.t[seg + 1] - self.t[seg];
        let s = tau / h;
        let (s2, s3) = (s * s, s * s * s);
        let (q0, q1, v0, v1) = (self.q[a], self.q[b], self.qd[a], self.qd[b]);
        let q = (2.0 * s3 - 3.0 * s2 + 1.0) * q0
            + (s3 - 2.0 * s2 + s) * h * v0
            + (3.0 * s2 - 2.0 * s3) * q1
            + (s3 - s2) * h * v1;
        let qd = (6.0 * s2 - 6.0 * s) * (q0 - q1) / h
            + (3.0 * s2 - 4.0 * s + 1.0) * v0
            + (3.0 * s2 - 2.0 * s) * v1;
        let qdd = (1.0 - s) * self.qdd[a] + s * self.qdd[b];
        [q, qd, qdd]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_local_fit_is_exact_for_a_quadratic_on_any_times() {
        let t = [0.0, 0.1, 0.25, 0.3, 0.55, 0.6, 0.9];
        let y = |x: f64| 0.5 - 2.0 * x + 3.0 * x * x;
        for k in 0..t.len() {
            let (d1, d2) = local_fit(&t, |j| y(t[j]), k, 5);
            assert!((d1 - (-2.0 + 6.0 * t[k])).abs() < 1e-10, "{k}: {d1}");
            assert!((d2 - 6.0).abs() < 1e-9, "{k}: {d2}");
        }
    }
}
