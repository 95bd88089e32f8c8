//! Watching the real loop: its measured cost, window after window, and when tuning rests or
//! resumes.
//!
//! [`Watch`] measures `J` of the real loop over consecutive windows `[0, w)`, `[w, 2w)`, … from
//! its samples — measurements only. [`Arming`] turns that into the tuner's state: *armed* at
//! the start; *idle* once `stall` s pass without a switch and the loop has settled (its last two
//! watch windows agree within the factor `rearm`), with the **reference** level = the higher of
//! those two costs (the incumbent's own level, measured); *re-armed* by the first window that
//! ends while idle with a cost above `rearm × reference`.

use std::ops::ControlFlow;

use super::OnlineEvent;
use crate::sim::metrics::{CostAccumulator, CostKind};
use crate::sim::{Observer, Sample};

/// The real loop's cost over consecutive windows.
#[derive(Clone, Debug)]
pub struct Watch {
    kind: CostKind,
    window: u64,
    dt: f64,
    acc: CostAccumulator,
    count: u64,
    measured: Vec<(f64, f64)>,
}

impl Watch {
    /// Windows of `window` samples of `dt`, cost `kind`.
    pub fn new(kind: CostKind, window: u64, dt: f64) -> Self {
        Self {
            kind,
            window: window.max(1),
            dt,
            acc: CostAccumulator::new(kind, (0, u64::MAX), dt),
            count: 0,
            measured: Vec::new(),
        }
    }

    /// `(end of window, J)` of every window completed so far.
    pub fn measured(&self) -> &[(f64, f64)] {
        &self.measured
    }

    /// The measurements, for the result.
    pub fn into_measured(self) -> Vec<(f64, f64)> {
        self.measured
    }
}

impl Observer for Watch {
    #[inline]
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        self.acc.push(s.e_bar());
        self.count += 1;
        if self.count == self.window {
            self.measured
                .push(((s.k + 1) as f64 * self.dt, self.acc.cost()));
            self.acc = CostAccumulator::new(self.kind, (0, u64::MAX), self.dt);
            self.count = 0;
        }
        ControlFlow::Continue(())
    }

    #[inline]
    fn wants_signals(&self) -> bool {
        false
    }
}

/// Armed, idle or finished (module docs).
#[derive(Clone, Debug)]
pub(super) struct Arming {
    stall: Option<u64>,
    rearm: Option<f64>,
    dt: f64,
    armed: bool,
    finished: bool,
    /// Sample of the last switch (or of arming).
    since: u64,
    reference: f64,
    /// Watch windows already examined for re-arming.
    checked: usize,
}

impl Arming {
    /// Armed from sample 0; `stall` in samples.
    pub(super) fn new(stall: Option<u64>, rearm: Option<f64>, dt: f64) -> Self {
        Self {
            stall,
            rearm,
            dt,
            armed: true,
            finished: false,
            since: 0,
            reference: f64::INFINITY,
            checked: 0,
        }
    }

    /// Whether the tuner works now.
    pub(super) fn armed(&self) -> bool {
        self.armed && !self.finished
    }

    /// The incumbent changed at sample `k`.
    pub(super) fn switched(&mut self, k: u64) {
        self.since = k;
    }

    /// Tuning stops for good at sample `k` (a budget or `tune_until`).
    pub(super) fn finish(&mut self, k: u64, events: &mut Vec<OnlineEvent>) {
        if !self.finished {
            self.finished = true;
            events.push(OnlineEvent::Finished {
                t: k as f64 * self.dt,
            });
        }
    }

    /// At sample `k`, armed: go idle if `stall` has passed since the last switch and the loop
    /// is *settled*: its last two watch windows agree within the factor `rearm` (2 if re-arming
    /// is off), so a decaying start-up transient is not taken for the level to defend. The
    /// reference is the higher of the two.
    pub(super) fn maybe_idle(&mut self, k: u64, watch: &Watch, events: &mut Vec<OnlineEvent>) {
        let Some(stall) = self.stall else { return };
        if !self.armed() || k < self.since + stall {
            return;
        }
        let measured = watch.measured();
        let [.., (_, a), (_, b)] = measured else {
            return;
        };
        let (low, high) = (a.min(*b), a.max(*b));
        let settled = high <= self.rearm.unwrap_or(2.0) * low;
        if !settled {
            return;
        }
        self.armed = false;
        self.reference = high;
        self.checked = measured.len();
        events.push(OnlineEvent::Idle {
            t: k as f64 * self.dt,
            reference: high,
        });
    }

    /// At sample `k`, idle: re-arm if a window that ended since the last check cost more than
    /// `rearm × reference`. Returns whether it re-armed.
    pub(super) fn maybe_rearm(
        &mut self,
        k: u64,
        watch: &Watch,
        events: &mut Vec<OnlineEvent>,
    ) -> bool {
        let measured = watch.measured();
        let new = &measured[self.checked.min(measured.len())..];
        self.checked = measured.len();
        if self.armed || self.finished {
            return false;
        }
        let Some(factor) = self.rearm else {
            return false;
        };
        let Some(&(_, j)) = new.iter().find(|(_, j)| *j > factor * self.reference) else {
            return false;
        };
        self.armed = true;
        self.since = k;
        events.push(OnlineEvent::Rearm {
            t: k as f64 * self.dt,
            measured: j,
            reference: self.reference,
        });
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A watch with these window costs, one window per 0.5 s (dt = 1e-4).
    fn watch(costs: &[f64]) -> Watch {
        let mut w = Watch::new(CostKind::Rms, 5000, 1e-4);
        w.measured = costs
            .iter()
            .enumerate()
            .map(|(i, &j)| ((i + 1) as f64 * 0.5, j))
            .collect();
        w
    }

    fn arming() -> Arming {
        Arming::new(Some(20_000), Some(2.0), 1e-4)
    }

    #[test]
    fn rests_only_when_stalled_and_settled() {
        let mut events = Vec::new();
        // Stalled (2 s without a switch) but still decaying: stays armed.
        let mut a = arming();
        a.maybe_idle(20_000, &watch(&[5.0, 2.0, 0.8, 0.3]), &mut events);
        assert!(a.armed() && events.is_empty());
        // Settled but not stalled: stays armed.
        a.switched(10_000);
        a.maybe_idle(20_000, &watch(&[5.0, 0.31, 0.3]), &mut events);
        assert!(a.armed());
        // Stalled and settled: idle, the reference is the higher of the last two windows.
        a.maybe_idle(30_000, &watch(&[5.0, 0.31, 0.3]), &mut events);
        assert!(!a.armed());
        assert_eq!(
            events,
            [OnlineEvent::Idle {
                t: 3.0,
                reference: 0.31
            }]
        );
    }

    #[test]
    fn rearms_on_a_measured_rise_past_the_factor() {
        let mut events = Vec::new();
        let mut a = arming();
        let mut w = watch(&[0.3, 0.3]);
        a.maybe_idle(20_000, &w, &mut events);
        assert!(!a.armed());
        // Up to the factor: stays idle; windows are examined once.
        w.measured.push((1.5, 0.6));
        assert!(!a.maybe_rearm(30_000, &w, &mut events));
        w.measured.push((2.0, 0.61));
        assert!(a.maybe_rearm(40_000, &w, &mut events));
        assert!(a.armed());
        assert_eq!(
            events.last(),
            Some(&OnlineEvent::Rearm {
                t: 4.0,
                measured: 0.61,
                reference: 0.3
            })
        );
        // Re-arming restarts the stall clock.
        a.maybe_idle(50_000, &watch(&[0.6, 0.6]), &mut events);
        assert!(a.armed());
    }

    #[test]
    fn finished_tuning_never_rearms() {
        let mut events = Vec::new();
        let mut a = Arming::new(None, Some(2.0), 1e-4);
        a.finish(100, &mut events);
        assert!(!a.armed());
        assert!(!a.maybe_rearm(200, &watch(&[1.0, 100.0]), &mut events));
        a.finish(300, &mut events);
        assert_eq!(events, [OnlineEvent::Finished { t: 0.01 }]);
    }

    #[test]
    fn the_watch_measures_consecutive_windows() {
        use crate::actuator::Actuators;
        let act = Actuators::healthy(1, crate::actuator::TorqueLimit::CDC2024).output();
        let mut w = Watch::new(CostKind::Rms, 2, 0.5);
        for (k, e) in [3.0, 4.0, 0.0, 0.0, 1.0].into_iter().enumerate() {
            let z = [0.0];
            let e1 = [e];
            let _ = w.observe(&Sample {
                k: k as u64,
                t: k as f64 * 0.5,
                q: &z,
                qd: &z,
                q_m: &z,
                qd_m: &z,
                q_d: &z,
                qd_d: &z,
                e1: &e1,
                e2: &z,
                tc: &z,
                actuators: &act,
                signals: &[],
            });
        }
        assert_eq!(w.measured(), [(1.0, (12.5f64).sqrt()), (2.0, 0.0)]);
    }
}
