//! The metrics of Table I and of the cost `J` (docs/metrics.md), computed from every step-start
//! sample.
//!
//! A window `[a, b)` holds the samples `k ∈ [round(a/dt), round(b/dt))`. Per named [`Phase`]:
//! - *tracking error* (rad): the largest `‖e1‖∞` over the last 25 % of the phase;
//! - *tracking speed* (s), a settling time: with `e_ss` the tracking error and `e_peak` the largest
//!   `‖e1‖∞` in the phase, the band is `max(e_ss + 0.02 (e_peak − e_ss), 1e-4)` rad (or an absolute
//!   band); the time from the phase start until `‖e1‖∞` enters the band for good. `None` ("not
//!   settled") if `e_peak` lies in the last 25 % — the error is still growing;
//! - RMS of `‖e1‖`, peak `|S(T)|`, saturated fraction (any joint, and per joint), cost `J`.
//!
//! Per fault event, the *recovery time*: from its onset until `‖e1‖∞` is back within
//! `max(2 × the first phase's tracking error, 1e-4)` rad and stays there until the next onset or
//! the end; `None` ("not recovered") otherwise, and for every fault of an arm that never
//! tracked (a first-phase tracking error over [`TRACKED_MAX`](super::summary::TRACKED_MAX)).
//!
//! Opt-in, per window and per joint `i` ([`JointAccumulator`], docs/metrics.md, "Per joint"):
//! RMS and max of `|e1_i|`, RMS of `S_i`, the drive's absolute work `dt Σ |S_i q̇_i|`, the time
//! at a position limit and the number of saturated samples.

use std::ops::ControlFlow;

use super::{Observer, Sample};
use crate::control::{Signal, SignalKind};

/// A named time window `[start, end)` (s).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Phase {
    pub name: String,
    pub start: f64,
    pub end: f64,
}

/// The cost `J` of a window, a functional of `ē = sqrt(‖e1‖² + ‖e2‖²)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CostKind {
    /// RMS of `ē` (default, **Decision**: a constant offset must count).
    #[default]
    Rms,
    /// Standard deviation of `ē` (the paper's wording).
    Std,
    /// Integral of `ē` over the window (IAE, rad·s).
    Iae,
}

impl CostKind {
    /// The name in tables and messages: `RMS`, `std`, `IAE` (the serialised names stay
    /// `rms`, `std`, `iae`).
    pub fn label(self) -> &'static str {
        match self {
            Self::Rms => "RMS",
            Self::Std => "std",
            Self::Iae => "IAE",
        }
    }
}

impl std::fmt::Display for CostKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// A time on the sample grid, `samples · dt`, to the nanosecond: 2206 samples of 0.1 ms are
/// 0.2206 s in every output, not 0.22060000000000002 (the rounding error of the product).
fn sample_time(samples: usize, dt: f64) -> f64 {
    (samples as f64 * dt * 1e9).round() / 1e9
}

/// The settling band of the tracking speed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Band {
    /// `max(e_ss + fraction (e_peak − e_ss), floor)` (docs/metrics.md, D14: 0.02 and 1e-4 rad).
    Relative { fraction: f64, floor: f64 },
    /// A fixed band (rad).
    Absolute(f64),
}

impl Default for Band {
    fn default() -> Self {
        Self::Relative {
            fraction: 0.02,
            floor: 1e-4,
        }
    }
}

/// Running cost of one window, without storing samples: the tuner's cheap observer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostAccumulator {
    kind: CostKind,
    window: (u64, u64),
    dt: f64,
    count: u64,
    mean: f64,
    m2: f64,
    sum_sq: f64,
}

impl CostAccumulator {
    /// Cost of the samples `k ∈ [ka, kb)` taken every `dt`.
    pub fn new(kind: CostKind, window: (u64, u64), dt: f64) -> Self {
        Self {
            kind,
            window,
            dt,
            count: 0,
            mean: 0.0,
            m2: 0.0,
            sum_sq: 0.0,
        }
    }

    /// The accumulator that [`CostAccumulator::push`] would have left after `count` samples
    /// with these running sums (`sim::batch` runs the same arithmetic on lanes).
    pub(crate) fn from_parts(
        kind: CostKind,
        window: (u64, u64),
        dt: f64,
        count: u64,
        [mean, m2, sum_sq]: [f64; 3],
    ) -> Self {
        Self {
            kind,
            window,
            dt,
            count,
            mean,
            m2,
            sum_sq,
        }
    }

    /// Adds one value of `ē` (Welford's update for the standard deviation).
    #[inline]
    pub fn push(&mut self, e_bar: f64) {
        self.count += 1;
        let delta = e_bar - self.mean;
        self.mean += delta / self.count as f64;
        self.m2 += delta * (e_bar - self.mean);
        self.sum_sq += e_bar * e_bar;
    }

    /// `J`; `+∞` for an empty window.
    pub fn cost(&self) -> f64 {
        if self.count == 0 {
            return f64::INFINITY;
        }
        let n = self.count as f64;
        match self.kind {
            CostKind::Rms => (self.sum_sq / n).sqrt(),
            CostKind::Std => (self.m2 / n).sqrt(),
            CostKind::Iae => self.mean * n * self.dt,
        }
    }
}

impl Observer for CostAccumulator {
    #[inline]
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        if (self.window.0..self.window.1).contains(&s.k) {
            self.push(s.e_bar());
        }
        ControlFlow::Continue(())
    }

    /// Only errors are accumulated.
    #[inline]
    fn wants_signals(&self) -> bool {
        false
    }
}

/// Full-rate record of what the metrics need; an [`Observer`]. Memory: about 5 numbers per
/// sample (12 MB for 30 s at 10 kHz).
#[derive(Clone, Debug, Default)]
pub struct Recorder {
    n: usize,
    dt: f64,
    e1_inf: Vec<f64>,
    e1_norm: Vec<f64>,
    e_bar: Vec<f64>,
    torque_peak: Vec<f64>,
    /// Per sample and joint, row-major: `S(T) ≠ T`.
    saturated: Vec<bool>,
    q_norm_index: Option<usize>,
    q_norm: Vec<f64>,
    phi_index: Vec<(String, usize)>,
    phi_min: Vec<f64>,
    lambda_bar_min: f64,
    lambda_bar_min_unsaturated: f64,
    /// Per-joint figures of some windows (none unless [`Recorder::with_joints`]).
    joints: Vec<JointAccumulator>,
}

impl Recorder {
    /// A recorder for `n` joints, sampled every `dt`, with room for `capacity` samples.
    /// `signals` are the controller's ([`Controller::signal_info`]): adaptive estimates are
    /// tracked for Lemma 1 and `‖Q‖` for the measured decay rate, found by their kind.
    ///
    /// [`Controller::signal_info`]: crate::control::Controller::signal_info
    pub fn new(n: usize, dt: f64, capacity: usize, signals: &[Signal]) -> Self {
        let q_norm_index = signals.iter().position(|s| s.kind == SignalKind::QNorm);
        let phi_index: Vec<(String, usize)> = signals
            .iter()
            .enumerate()
            .filter(|(_, s)| s.kind == SignalKind::AdaptiveEstimate)
            .map(|(i, s)| (s.name.to_string(), i))
            .collect();
        Self {
            n,
            dt,
            e1_inf: Vec::with_capacity(capacity),
            e1_norm: Vec::with_capacity(capacity),
            e_bar: Vec::with_capacity(capacity),
            torque_peak: Vec::with_capacity(capacity),
            saturated: Vec::with_capacity(capacity * n),
            q_norm: Vec::with_capacity(if q_norm_index.is_some() { capacity } else { 0 }),
            q_norm_index,
            phi_min: vec![f64::INFINITY; phi_index.len()],
            phi_index,
            lambda_bar_min: f64::INFINITY,
            lambda_bar_min_unsaturated: f64::INFINITY,
            joints: Vec::new(),
        }
    }

    /// The recorder that also feeds every sample to `accumulators` (per-joint figures of their
    /// windows; none by default, and then nothing of theirs runs).
    pub fn with_joints(mut self, accumulators: Vec<JointAccumulator>) -> Self {
        self.joints = accumulators;
        self
    }

    /// The per-joint accumulators given to [`Recorder::with_joints`].
    pub fn joints(&self) -> &[JointAccumulator] {
        &self.joints
    }

    /// Bytes [`Recorder::new`] holds per sample for `n` joints and `signals`: four numbers,
    /// `‖Q‖` if the controller exposes it, and one flag per joint (for a memory estimate
    /// before a run).
    pub fn bytes_per_sample(n: usize, signals: &[Signal]) -> usize {
        let q_norm = signals.iter().any(|s| s.kind == SignalKind::QNorm);
        (4 + usize::from(q_norm)) * size_of::<f64>() + n * size_of::<bool>()
    }

    /// Number of samples recorded.
    pub fn len(&self) -> usize {
        self.e1_inf.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.e1_inf.is_empty()
    }

    /// `‖e1‖∞` per sample.
    pub fn e1_inf(&self) -> &[f64] {
        &self.e1_inf
    }

    /// `ē` per sample.
    pub fn e_bar(&self) -> &[f64] {
        &self.e_bar
    }

    /// `‖Q‖` per sample, if the controller exposes it.
    pub fn q_norm(&self) -> Option<&[f64]> {
        self.q_norm_index.map(|_| self.q_norm.as_slice())
    }

    fn range(&self, start: f64, end: f64) -> (usize, usize) {
        let idx = |t: f64| ((t / self.dt).round().max(0.0) as usize).min(self.len());
        let (a, b) = (idx(start), idx(end));
        (a, b.max(a))
    }

    /// `J` over `[start, end)`.
    pub fn cost(&self, kind: CostKind, start: f64, end: f64) -> f64 {
        let (a, b) = self.range(start, end);
        let mut acc = CostAccumulator::new(kind, (a as u64, b as u64), self.dt);
        self.e_bar[a..b].iter().for_each(|&e| acc.push(e));
        acc.cost()
    }

    /// The metrics of one phase; `None` if no sample falls in it.
    pub fn phase(&self, phase: &Phase, band: Band, cost: CostKind) -> Option<PhaseMetrics> {
        let (a, b) = self.range(phase.start, phase.end);
        if b <= a {
            return None;
        }
        let err = &self.e1_inf[a..b];
        let tail = (3 * err.len()) / 4;
        let tracking_error = err[tail..].iter().fold(0.0_f64, |m, &e| m.max(e));
        let (peak_at, e_peak) =
            err.iter()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |(im, m), (i, &e)| {
                        if e > m { (i, e) } else { (im, m) }
                    },
                );
        let band = match band {
            Band::Relative { fraction, floor } => {
                (tracking_error + fraction * (e_peak - tracking_error)).max(floor)
            }
            Band::Absolute(b) => b,
        };
        let tracking_speed = (peak_at < tail).then(|| {
            err.iter()
                .rposition(|&e| e > band)
                .map_or(0.0, |j| sample_time(j + 1, self.dt))
        });
        let len = (b - a) as f64;
        let rms_e1 = (self.e1_norm[a..b].iter().map(|e| e * e).sum::<f64>() / len).sqrt();
        let peak_torque = self.torque_peak[a..b]
            .iter()
            .fold(0.0_f64, |m, &s| m.max(s));
        let sat = &self.saturated[a * self.n..b * self.n];
        let any = sat.chunks(self.n).filter(|c| c.contains(&true)).count();
        let per_joint = (0..self.n)
            .map(|j| sat.chunks(self.n).filter(|c| c[j]).count() as f64 / len)
            .collect();
        Some(PhaseMetrics {
            name: phase.name.clone(),
            start: phase.start,
            end: phase.end,
            tracking_error,
            tracking_speed,
            band,
            e_peak,
            rms_e1,
            peak_torque,
            saturated_fraction: any as f64 / len,
            saturated_fraction_per_joint: per_joint,
            cost: self.cost(cost, phase.start, phase.end),
            joints: None,
        })
    }

    /// Recovery time of each fault onset `(joint, start)` (docs/metrics.md, D14), `threshold` in
    /// rad. Onsets must be sorted by time; onsets at the same time share the window up to the next
    /// later onset.
    pub fn recoveries(&self, onsets: &[(usize, f64)], threshold: f64) -> Vec<Recovery> {
        onsets
            .iter()
            .enumerate()
            .map(|(i, &(joint, start))| {
                let next = onsets[i + 1..]
                    .iter()
                    .map(|o| o.1)
                    .find(|&s| s > start)
                    .unwrap_or(f64::INFINITY);
                let (a, b) = self.range(start, next.min(self.len() as f64 * self.dt));
                let err = &self.e1_inf[a..b];
                let recovery_time = match err.iter().rposition(|&e| e > threshold) {
                    None if err.is_empty() => None,
                    None => Some(0.0),
                    Some(j) if j + 1 == err.len() => None,
                    Some(j) => Some(sample_time(j + 1, self.dt)),
                };
                Recovery {
                    joint,
                    start,
                    threshold,
                    recovery_time,
                }
            })
            .collect()
    }

    /// Lemma 1 and the rates of eq. 45: min φ̂, min λ̄ and the measured decay rate of `‖Q‖`.
    /// `first_phase` gives the final-phase level of `‖Q‖` (its last 25 %).
    pub fn stability(&self, first_phase: Option<&Phase>) -> Stability {
        let phi_hat_min = self
            .phi_index
            .iter()
            .zip(&self.phi_min)
            .map(|((name, _), &m)| (name.clone(), m))
            .collect::<Vec<_>>();
        let lemma1 = (!phi_hat_min.is_empty()).then(|| phi_hat_min.iter().all(|(_, m)| *m > 0.0));
        let finite = |v: f64| v.is_finite().then_some(v);
        Stability {
            lemma1,
            phi_hat_min,
            lambda_bar_min: finite(self.lambda_bar_min),
            lambda_bar_min_unsaturated: finite(self.lambda_bar_min_unsaturated),
            decay: first_phase.and_then(|p| self.decay_rate(p)),
        }
    }

    /// Least-squares slope of `ln ‖Q(t)‖` from the end of the initial saturation to the first
    /// time `‖Q‖` falls within 10× its level over the last 25 % of `phase` (docs/metrics.md, I4).
    /// `None` when that window is shorter than 10 samples, e.g. when `‖Q‖` reaches its final level
    /// while the torque is still saturated.
    fn decay_rate(&self, phase: &Phase) -> Option<DecayRate> {
        let q = self.q_norm()?;
        let (a, b) = self.range(phase.start, phase.end);
        if b <= a + 4 {
            return None;
        }
        let tail = &q[a + (3 * (b - a)) / 4..b];
        let level = (tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64).sqrt();
        let to = (a..b).find(|&k| q[k] <= 10.0 * level)?;
        let saturated = |k: usize| self.saturated[k * self.n..(k + 1) * self.n].contains(&true);
        let from = (a..to).rev().find(|&k| saturated(k)).map_or(a, |k| k + 1);
        if to < from + 10 || q[from..to].iter().any(|&v| v.is_nan() || v <= 0.0) {
            return None;
        }
        let (mut st, mut sy, mut stt, mut sty) = (0.0, 0.0, 0.0, 0.0);
        for (k, &v) in q.iter().enumerate().take(to).skip(from) {
            let (t, y) = (k as f64 * self.dt, crate::math::ln(v));
            st += t;
            sy += y;
            stt += t * t;
            sty += t * y;
        }
        let m = (to - from) as f64;
        let slope = (m * sty - st * sy) / (m * stt - st * st);
        Some(DecayRate {
            from: from as f64 * self.dt,
            to: to as f64 * self.dt,
            level,
            rate: -slope,
        })
    }
}

impl Observer for Recorder {
    #[inline]
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        self.e1_inf.push(s.e1_inf());
        self.e1_norm
            .push(s.e1.iter().map(|e| e * e).sum::<f64>().sqrt());
        self.e_bar.push(s.e_bar());
        let act = s.actuators;
        self.torque_peak
            .push(act.s.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
        self.saturated.extend_from_slice(&act.saturated);
        if let Some(i) = self.q_norm_index {
            self.q_norm.push(s.signals[i]);
        }
        for ((_, i), m) in self.phi_index.iter().zip(&mut self.phi_min) {
            *m = m.min(s.signals[*i]);
        }
        let lambda_min = act.lambda_bar.iter().fold(f64::INFINITY, |m, &l| m.min(l));
        self.lambda_bar_min = self.lambda_bar_min.min(lambda_min);
        if !act.saturated.contains(&true) {
            self.lambda_bar_min_unsaturated = self.lambda_bar_min_unsaturated.min(lambda_min);
        }
        for j in &mut self.joints {
            j.push(s);
        }
        ControlFlow::Continue(())
    }
}

/// Table I's quantities for one phase.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PhaseMetrics {
    pub name: String,
    pub start: f64,
    pub end: f64,
    /// Max `‖e1‖∞` over the last 25 % of the phase (rad).
    pub tracking_error: f64,
    /// Settling time from the phase start (s); `None` = not settled.
    pub tracking_speed: Option<f64>,
    /// The settling band used (rad).
    pub band: f64,
    /// Largest `‖e1‖∞` in the phase (rad).
    pub e_peak: f64,
    /// RMS of `‖e1‖₂` (rad).
    pub rms_e1: f64,
    /// Largest `|S(T)|` over joints (N·m).
    pub peak_torque: f64,
    /// Fraction of samples where any joint is saturated.
    pub saturated_fraction: f64,
    pub saturated_fraction_per_joint: Vec<f64>,
    /// Cost `J` over the phase.
    pub cost: f64,
    /// Per-joint figures (docs/metrics.md, "Per joint"), when asked for (`[metrics] per_joint`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joints: Option<JointMetrics>,
}

/// Recovery after one fault onset.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Recovery {
    /// Joint index (0-based); written counting from 1, like [`Divergence::joint`].
    ///
    /// [`Divergence::joint`]: super::Divergence::joint
    #[serde(serialize_with = "super::outcome::one_based")]
    pub joint: usize,
    /// Onset (s).
    pub start: f64,
    /// Healthy accuracy used (rad).
    pub threshold: f64,
    /// Time from the onset until `‖e1‖∞` stays within `threshold` (s); `None` = not recovered.
    pub recovery_time: Option<f64>,
}

/// Lemma 1 and the measured exponential rate.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Stability {
    /// `min φ̂_j > 0` for every adaptive estimate (Lemma 1); `None` if the controller has none.
    pub lemma1: Option<bool>,
    /// `(name, min over the run)` per estimate.
    pub phi_hat_min: Vec<(String, f64)>,
    /// `min λ̄_i` over joints and samples (eq. 11).
    pub lambda_bar_min: Option<f64>,
    /// The same over samples where no joint saturates.
    pub lambda_bar_min_unsaturated: Option<f64>,
    pub decay: Option<DecayRate>,
}

/// Measured exponential decay rate of `‖Q‖`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DecayRate {
    /// Fit window (s).
    pub from: f64,
    pub to: f64,
    /// `‖Q‖`'s final level in the first phase.
    pub level: f64,
    /// `−d ln‖Q‖ / dt` (1/s); compare with `Ψ2 / 2`.
    pub rate: f64,
}

/// The per-joint figures of a window `[ka, kb)` of samples, accumulated as the run goes
/// (docs/metrics.md, "Per joint"); an [`Observer`]. Memory: six numbers per joint, whatever the
/// run's length; no allocation after [`JointAccumulator::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct JointAccumulator {
    window: (u64, u64),
    dt: f64,
    /// Position limits `(lo, hi)` per joint (rad or m); `None` for a joint without.
    limits: Vec<Option<(f64, f64)>>,
    count: u64,
    /// Per joint: `Σ e1_i²`, `max |e1_i|`, `Σ S_i²`, `Σ |S_i q̇_i|`.
    sum_e1_sq: Vec<f64>,
    max_e1: Vec<f64>,
    sum_s_sq: Vec<f64>,
    sum_power: Vec<f64>,
    /// Per joint: samples with `q_i ≤ lo_i` or `q_i ≥ hi_i`, and with `S_i(T) ≠ T_i`.
    at_limit: Vec<u64>,
    saturated: Vec<u64>,
}

impl JointAccumulator {
    /// The figures of the samples `k ∈ [ka, kb)` taken every `dt`, for joints with position
    /// `limits` (one entry per joint; `None` = no limit, its time at a limit is `None`).
    pub fn new(limits: Vec<Option<(f64, f64)>>, window: (u64, u64), dt: f64) -> Self {
        let n = limits.len();
        Self {
            window,
            dt,
            limits,
            count: 0,
            sum_e1_sq: vec![0.0; n],
            max_e1: vec![0.0; n],
            sum_s_sq: vec![0.0; n],
            sum_power: vec![0.0; n],
            at_limit: vec![0; n],
            saturated: vec![0; n],
        }
    }

    /// The figures of the window `[start, end)` (s), by the metrics' rule: the samples
    /// `k ∈ [round(start/dt), round(end/dt))` (`end = +∞`: to the end of the run).
    pub fn over(limits: Vec<Option<(f64, f64)>>, (start, end): (f64, f64), dt: f64) -> Self {
        let k = |t: f64| (t / dt).round().max(0.0) as u64;
        Self::new(limits, (k(start), k(end)), dt)
    }

    /// `[ka, kb)`, in samples.
    pub fn window(&self) -> (u64, u64) {
        self.window
    }

    /// Number of samples accumulated.
    pub fn len(&self) -> u64 {
        self.count
    }

    /// True when no sample fell in the window.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Adds `s` if it lies in the window.
    #[inline]
    pub fn push(&mut self, s: &Sample<'_>) {
        if !(self.window.0..self.window.1).contains(&s.k) {
            return;
        }
        debug_assert_eq!(s.e1.len(), self.limits.len());
        self.count += 1;
        let act = s.actuators;
        for i in 0..self.limits.len() {
            let e = s.e1[i];
            self.sum_e1_sq[i] += e * e;
            self.max_e1[i] = self.max_e1[i].max(e.abs());
            let torque = act.s[i];
            self.sum_s_sq[i] += torque * torque;
            self.sum_power[i] += (torque * s.qd[i]).abs();
            if let Some((lo, hi)) = self.limits[i]
                && (s.q[i] <= lo || s.q[i] >= hi)
            {
                self.at_limit[i] += 1;
            }
            self.saturated[i] += u64::from(act.saturated[i]);
        }
    }

    /// The figures; `None` if no sample fell in the window.
    pub fn metrics(&self) -> Option<JointMetrics> {
        if self.count == 0 {
            return None;
        }
        let n = self.count as f64;
        let rms = |v: &[f64]| v.iter().map(|s| (s / n).sqrt()).collect();
        Some(JointMetrics {
            rms_e1: rms(&self.sum_e1_sq),
            max_e1: self.max_e1.clone(),
            rms_torque: rms(&self.sum_s_sq),
            energy: self.sum_power.iter().map(|p| p * self.dt).collect(),
            time_at_limit: self
                .limits
                .iter()
                .zip(&self.at_limit)
                .map(|(l, &c)| l.map(|_| sample_time(c as usize, self.dt)))
                .collect(),
            saturated_samples: self.saturated.clone(),
        })
    }
}

impl Observer for JointAccumulator {
    #[inline]
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        self.push(s);
        ControlFlow::Continue(())
    }

    /// Only the state, errors and actuator outputs are read.
    #[inline]
    fn wants_signals(&self) -> bool {
        false
    }
}

/// Per-joint figures of one window (docs/metrics.md, "Per joint"): one value per joint in each
/// list.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct JointMetrics {
    /// RMS of `e1_i` (rad or m).
    pub rms_e1: Vec<f64>,
    /// Largest `|e1_i|` (rad or m).
    pub max_e1: Vec<f64>,
    /// RMS of the applied torque `S_i(T)` (N·m or N).
    pub rms_torque: Vec<f64>,
    /// Absolute work of the drive, `dt Σ_k |S_i q̇_i|` (J).
    pub energy: Vec<f64>,
    /// Time with `q_i` at or beyond a position limit, `samples · dt` (s); `None` for a joint
    /// without limits.
    pub time_at_limit: Vec<Option<f64>>,
    /// Samples with `S_i(T) ≠ T_i`.
    pub saturated_samples: Vec<u64>,
}
