//! What an online run returns: its history, events, timing, outcome, and why it could not start.

use crate::error::Error;
use crate::sim::Outcome;
use crate::sim::summary::Summary;
use crate::tune::TuneError;

/// One row of the history: after each look-ahead update, or each live generation.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct OnlineRecord {
    /// Look-ahead: the snapshot time. Live: the end of the generation's last trial (s).
    pub t: f64,
    /// Updates (look-ahead) or generations (live) so far, this one included; live
    /// generation 0 is the initial population.
    pub generation: u64,
    /// Look-ahead: the incumbent's rollout cost from this snapshot. Live: 1, the reference of
    /// the relative scores.
    pub incumbent_cost: f64,
    /// The best challenger's cost on the same footing (look-ahead: rollout cost; live: its
    /// score relative to the incumbent).
    pub best_cost: f64,
    /// Mean of the finite costs of the population.
    pub mean_cost: f64,
    /// Members of the population whose cost is `+∞`.
    pub infinite: usize,
    /// Whether the incumbent changed at this row.
    pub switched: bool,
    /// Look-ahead: whether the model was trusted (it predicted the incumbent's cost within
    /// `trust` × the last measured cost); a switch needs it. Live: always.
    pub trusted: bool,
    /// The incumbent after this row.
    pub gains: Vec<f64>,
}

/// What happened, when and why.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum OnlineEvent {
    /// A challenger won: from `t` on it drives the loop.
    Switch {
        t: f64,
        /// The incumbent's cost and the challenger's on the same footing (look-ahead: rollouts
        /// from one snapshot; live: the challenger's relative scores of its two trials, the
        /// incumbent's being 1).
        incumbent_cost: f64,
        challenger_cost: f64,
        gains: Vec<f64>,
    },
    /// No challenger won for `stall` s: tuning rests; `reference` is the highest watch cost
    /// measured while it settled.
    Idle { t: f64, reference: f64 },
    /// A watch window's cost rose past `rearm` × `reference`: tuning resumes.
    Rearm {
        t: f64,
        measured: f64,
        reference: f64,
    },
    /// Tuning stopped for good (`max_updates` or `tune_until`).
    Finished { t: f64 },
}

impl OnlineEvent {
    /// When it happened (s).
    pub fn t(&self) -> f64 {
        match *self {
            Self::Switch { t, .. }
            | Self::Idle { t, .. }
            | Self::Rearm { t, .. }
            | Self::Finished { t } => t,
        }
    }
}

/// Wall-clock measurements of a run (not reproducible; they never steer it).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct OnlineTiming {
    /// Time spent tuning: rollouts and optimizer (look-ahead), bookkeeping (live) (s).
    pub tuner_s: f64,
    /// The longest single look-ahead update (s).
    pub worst_update_s: f64,
    /// Simulated time of the real loop (s).
    pub simulated_s: f64,
}

impl OnlineTiming {
    /// Tuner wall time per simulated second: below 1 is faster than real time.
    pub fn real_time_factor(&self) -> f64 {
        if self.simulated_s > 0.0 {
            self.tuner_s / self.simulated_s
        } else {
            0.0
        }
    }
}

/// What an online run returns.
#[derive(Clone, Debug, serde::Serialize)]
pub struct OnlineResult {
    /// How the real loop ended (`Completed`, or `Diverged` / `Interrupted` with the samples
    /// observed).
    pub outcome: Outcome,
    /// One row per look-ahead update or live generation.
    pub history: Vec<OnlineRecord>,
    /// Switches, idles and re-arms, in time order.
    pub events: Vec<OnlineEvent>,
    /// `(t, gains)` each time the active gains change, `t` the first sample they drive; the
    /// first entry is `(0, start gains)`, so the list is the whole gain schedule.
    pub switches: Vec<(f64, Vec<f64>)>,
    /// The watch windows' costs on the real loop: `(end of window, J)`.
    pub measured: Vec<(f64, f64)>,
    /// The gains driving the loop at the end.
    pub final_gains: Vec<f64>,
    /// Look-ahead: rollouts simulated. Live: challenger windows driven.
    pub rollouts: u64,
    /// Of those, how many diverged (look-ahead) or were stopped by the guard (live).
    pub rejected: u64,
    /// Simulated steps of rollouts (look-ahead; 0 for live).
    pub rollout_steps: u64,
    /// Wall-clock measurements.
    #[serde(skip)]
    pub timing: OnlineTiming,
}

impl OnlineResult {
    /// Time of the last switch at or before `t` (s): when the gains driving at `t` were
    /// found; `None` if the start gains still drive.
    pub fn found_at(&self, t: f64) -> Option<f64> {
        self.switches
            .iter()
            .skip(1)
            .take_while(|(ts, _)| *ts <= t)
            .last()
            .map(|(ts, _)| *ts)
    }

    /// Switches of the gains (the start gains are not one).
    pub fn switch_count(&self) -> usize {
        self.switches.len() - 1
    }

    /// Times tuning went to rest.
    pub fn idle_count(&self) -> usize {
        self.events
            .iter()
            .filter(|e| matches!(e, OnlineEvent::Idle { .. }))
            .count()
    }

    /// Times tuning re-armed after a rest.
    pub fn rearm_count(&self) -> usize {
        self.events
            .iter()
            .filter(|e| matches!(e, OnlineEvent::Rearm { .. }))
            .count()
    }

    /// When the first phase's error settled (its start plus its tracking speed) and the last
    /// switch before that: the counterpart of the paper's "best SBFC gains obtained at 0.13
    /// seconds". `None` if the first phase never settles.
    pub fn settled(&self, summary: &Summary) -> Option<(f64, Option<f64>)> {
        let first = summary.phases.first()?;
        let settled = first.start + first.tracking_speed?;
        Some((settled, self.found_at(settled)))
    }

    /// The time, after `start`, of the last switch in `[start, end)` (s); `None` if there is
    /// none. Reported per phase beside the settling time (the paper's "0.13 s" is such a time).
    pub fn last_switch_in(&self, start: f64, end: f64) -> Option<f64> {
        self.switches
            .iter()
            .skip(1)
            .rev()
            .find(|(t, _)| *t >= start && *t < end)
            .map(|(t, _)| t - start)
    }
}

/// Why an online run could not start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OnlineError {
    /// Plant, task, controller or a setting is invalid.
    #[error(transparent)]
    Setup(#[from] Error),
    /// Bounds, population or thread settings are invalid.
    #[error(transparent)]
    Tune(#[from] TuneError),
    /// The bounds do not have one entry per gain.
    #[error("the controller has {gains} gains: got {len} bounds")]
    BoundsDimension { len: usize, gains: usize },
    /// The start gains do not have one entry per gain.
    #[error("the controller has {gains} gains: got {len} start gains")]
    StartDimension { len: usize, gains: usize },
    /// The start gains are not allowed by the controller.
    #[error("the start gains are rejected: {0}")]
    StartRejected(Error),
}
