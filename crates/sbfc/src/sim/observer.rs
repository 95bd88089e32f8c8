//! What a run shows as it goes: each step-start [`Sample`], seen by [`Observer`]s (metrics,
//! recorders, Ctrl-C), which can stop the run.

use std::ops::ControlFlow;

use crate::actuator::ActuatorOutput;

/// One step-start sample, as observers see it. Every slice has one entry per joint.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    pub k: u64,
    pub t: f64,
    pub q: &'a [f64],
    pub qd: &'a [f64],
    /// What the controller measured at the last control sample (docs/sensors.md); `q` itself
    /// with ideal sensors.
    pub q_m: &'a [f64],
    /// The measured `q̇` (`qd` itself with ideal sensors).
    pub qd_m: &'a [f64],
    pub q_d: &'a [f64],
    pub qd_d: &'a [f64],
    /// `e1 = q − x_d` (eq. 14), of the true `q` whatever the sensors read.
    pub e1: &'a [f64],
    /// `e2 = q̇ − ẋ_d` (eq. 14).
    pub e2: &'a [f64],
    /// Commanded torque `T_c` at the actuators (with a delay, the last command to arrive).
    pub tc: &'a [f64],
    /// Faults and limits at this sample: `ε`, `T`, `S(T)`, `λ̄`, `s_max`.
    pub actuators: &'a ActuatorOutput,
    /// The controller's [`Controller::signals`](crate::control::Controller::signals).
    pub signals: &'a [f64],
}

impl Sample<'_> {
    /// `‖e1‖∞` (rad).
    #[inline]
    pub fn e1_inf(&self) -> f64 {
        self.e1.iter().fold(0.0, |m, e| m.max(e.abs()))
    }

    /// `ē = sqrt(‖e1‖² + ‖e2‖²)`, the paper's cost integrand.
    #[inline]
    pub fn e_bar(&self) -> f64 {
        let s: f64 = self.e1.iter().chain(self.e2).map(|e| e * e).sum();
        s.sqrt()
    }
}

/// Receives every step-start sample. `Break` stops the run after this sample.
pub trait Observer {
    fn observe(&mut self, sample: &Sample<'_>) -> ControlFlow<()>;

    /// Whether [`Observer::observe`] reads [`Sample::signals`]. When it returns `false` the
    /// simulator skips [`Controller::signals`](crate::control::Controller::signals) and `sample.signals` holds unspecified values
    /// (zeros or those of an earlier sample). The default, `true`, is always correct.
    #[inline]
    fn wants_signals(&self) -> bool {
        true
    }
}

/// No observer.
impl Observer for () {
    #[inline]
    fn observe(&mut self, _: &Sample<'_>) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }

    #[inline]
    fn wants_signals(&self) -> bool {
        false
    }
}

impl<O: Observer + ?Sized> Observer for &mut O {
    #[inline]
    fn observe(&mut self, sample: &Sample<'_>) -> ControlFlow<()> {
        (**self).observe(sample)
    }

    #[inline]
    fn wants_signals(&self) -> bool {
        (**self).wants_signals()
    }
}

/// An observer that may be absent: `None` observes nothing.
impl<O: Observer> Observer for Option<O> {
    #[inline]
    fn observe(&mut self, sample: &Sample<'_>) -> ControlFlow<()> {
        match self {
            Some(o) => o.observe(sample),
            None => ControlFlow::Continue(()),
        }
    }

    #[inline]
    fn wants_signals(&self) -> bool {
        self.as_ref().is_some_and(O::wants_signals)
    }
}

/// Both observe every sample; the run stops if either asks.
impl<A: Observer, B: Observer> Observer for (A, B) {
    #[inline]
    fn observe(&mut self, sample: &Sample<'_>) -> ControlFlow<()> {
        let a = self.0.observe(sample);
        let b = self.1.observe(sample);
        if a.is_break() || b.is_break() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }

    #[inline]
    fn wants_signals(&self) -> bool {
        self.0.wants_signals() || self.1.wants_signals()
    }
}
