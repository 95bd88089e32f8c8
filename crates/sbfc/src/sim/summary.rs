//! The summary of one run — what Table I reports, and what every consumer (the command line,
//! the reports, the Python package, campaigns) reads: how the run ended, the metrics of each
//! phase, the recoveries after faults, the cost `J`, and the stability figures (Lemma 1, the
//! rates Ψ of eq. 32, 41, 45 and the measured decay of `‖Q‖`).

use serde::Serialize;

use super::metrics::{
    Band, CostKind, JointAccumulator, JointMetrics, Phase, PhaseMetrics, Recorder, Recovery,
    Stability,
};
use super::{Divergence, Outcome};
use crate::control::{SbfcGains, Signal};

/// The largest first-phase tracking error (rad, or m) of an arm that tracked: above it there
/// is no healthy accuracy to recover to, and every recovery time is `None` (docs/metrics.md,
/// D14). An arm that never tracked (e.g. 7 rad off) would otherwise "recover" in 0 s to twice
/// its own error.
pub const TRACKED_MAX: f64 = 0.1;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Every step was taken.
    Completed,
    /// The state diverged (see [`Summary::divergence`]).
    Diverged,
    /// An observer (Ctrl-C) stopped it.
    Interrupted,
}

impl Status {
    /// `"completed"`, `"diverged"` or `"interrupted"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::Diverged => "diverged",
            Self::Interrupted => "interrupted",
        }
    }
}

/// The cost `J` of the configured window.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cost {
    pub kind: CostKind,
    /// `[start, end)` (s).
    pub window: (f64, f64),
    pub value: f64,
}

/// Lemma 1 and eq. 45: the guaranteed and the measured rates.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StabilitySummary {
    #[serde(flatten)]
    pub measured: Stability,
    /// `Ψ1 = min(δ1, k1 σ1)`.
    pub psi1: Option<f64>,
    /// `Ψ2` with `λ̄_min` over all samples, and over unsaturated samples only.
    pub psi2_all: Option<f64>,
    pub psi2_unsaturated: Option<f64>,
    /// `Ψ2 / 2`, the rate `‖Q‖` is guaranteed to decay at (unsaturated `λ̄_min`).
    pub q_rate_guaranteed: Option<f64>,
}

/// The summary of one run (module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub status: Status,
    /// End of the simulated window `[0, t_stop)` (s).
    pub t_stop: f64,
    pub divergence: Option<Divergence>,
    /// One entry per phase that holds at least one sample.
    pub phases: Vec<PhaseMetrics>,
    /// One entry per fault onset before `t_stop`.
    pub recoveries: Vec<Recovery>,
    pub cost: Cost,
    pub stability: StabilitySummary,
    /// Per-joint figures over the whole run `[0, t_stop)` (docs/metrics.md, "Per joint"), when
    /// asked for ([`Evaluation::per_joint`]); each phase then has its own in
    /// [`PhaseMetrics::joints`]. `None` too when the recorder was not built by
    /// [`Evaluation::recorder`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joints: Option<JointMetrics>,
    /// What the position stops did (docs/simulation.md, "Joint limits"); `None` without stops.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_stops: Option<super::StopSummary>,
}

/// What to measure of a run: the phases, the fault onsets, the settling band and the cost.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub phases: Vec<Phase>,
    /// Every fault onset `(joint, start)`, by time.
    pub onsets: Vec<(usize, f64)>,
    pub band: Band,
    pub cost: CostKind,
    /// `[start, end)` of `J` (s).
    pub cost_window: (f64, f64),
    /// Per-joint figures (docs/metrics.md, "Per joint"): `Some` with each joint's position
    /// limits `(lo, hi)` (rad or m; `None` for a joint without), e.g. from
    /// [`Evaluation::position_limits`]; `None` (the default) measures none of them.
    pub per_joint: Option<Vec<Option<(f64, f64)>>>,
}

impl Evaluation {
    /// Each joint's position limits, as [`Evaluation::per_joint`] takes them.
    pub fn position_limits(joints: &[crate::dynamics::Joint]) -> Vec<Option<(f64, f64)>> {
        joints.iter().map(|j| j.position).collect()
    }

    /// The recorder of a run to [`summarize`](Evaluation::summarize): [`Recorder::new`] for
    /// `n` joints sampled every `dt`, with room for `capacity` samples, the controller's
    /// `signals`; with [`Evaluation::per_joint`], also one [`JointAccumulator`] per phase, in
    /// order, and one over the whole run, last.
    pub fn recorder(&self, n: usize, dt: f64, capacity: usize, signals: &[Signal]) -> Recorder {
        let recorder = Recorder::new(n, dt, capacity, signals);
        let Some(limits) = &self.per_joint else {
            return recorder;
        };
        let joints = self
            .phases
            .iter()
            .map(|p| (p.start, p.end))
            .chain([(0.0, f64::INFINITY)])
            .map(|w| JointAccumulator::over(limits.clone(), w, dt))
            .collect();
        recorder.with_joints(joints)
    }

    /// The summary of a run recorded by `recorder` that ended with `outcome`; the rates of
    /// eq. 45 are those of `gains` (SBFC's), if given.
    pub fn summarize(
        &self,
        recorder: &Recorder,
        outcome: Outcome,
        dt: f64,
        gains: Option<&SbfcGains>,
    ) -> Summary {
        // Per-joint figures as `Evaluation::recorder` lays them out: the phases, then the run.
        let joints = recorder.joints();
        let per_joint = self.per_joint.is_some() && joints.len() == self.phases.len() + 1;
        let joint_metrics = |i: usize| per_joint.then(|| joints[i].metrics()).flatten();
        let phases: Vec<PhaseMetrics> = self
            .phases
            .iter()
            .enumerate()
            .filter_map(|(i, p)| {
                let mut m = recorder.phase(p, self.band, self.cost)?;
                m.joints = joint_metrics(i);
                Some(m)
            })
            .collect();
        let healthy = phases.first().map_or(0.0, |p| p.tracking_error);
        // Faults that start after the end of the simulated window have nothing to recover from.
        let t_stop = outcome.samples() as f64 * dt;
        let onsets: Vec<(usize, f64)> = self
            .onsets
            .iter()
            .copied()
            .filter(|&(_, start)| start < t_stop)
            .collect();
        let mut recoveries = recorder.recoveries(&onsets, (2.0 * healthy).max(1e-4));
        // Written so that a NaN error never tracked either.
        let tracked = healthy <= TRACKED_MAX;
        if !tracked {
            recoveries.iter_mut().for_each(|r| r.recovery_time = None);
        }
        let measured = recorder.stability(self.phases.first());
        let psi = |l: Option<f64>| Some(gains?.psi2(l?));
        let stability = StabilitySummary {
            psi1: gains.map(|g| g.psi1()),
            psi2_all: psi(measured.lambda_bar_min),
            psi2_unsaturated: psi(measured.lambda_bar_min_unsaturated),
            q_rate_guaranteed: psi(measured.lambda_bar_min_unsaturated).map(|p| p / 2.0),
            measured,
        };
        let (status, divergence) = match outcome {
            Outcome::Completed { .. } => (Status::Completed, None),
            Outcome::Diverged(d) => (Status::Diverged, Some(d)),
            Outcome::Interrupted { .. } => (Status::Interrupted, None),
        };
        let (a, b) = self.cost_window;
        Summary {
            status,
            t_stop,
            divergence,
            phases,
            recoveries,
            cost: Cost {
                kind: self.cost,
                window: self.cost_window,
                value: recorder.cost(self.cost, a, b),
            },
            stability,
            joints: joint_metrics(self.phases.len()),
            joint_stops: None,
        }
    }
}
