//! Actuators: faults first, then the torque limit (eq. 3, 4, 6–9, 99, 11; docs/actuators.md).
//!
//! ```text
//! T    = T_c + ε (T_sat − T_c)            fault model (eq. 3)
//! S(T) = s1 T + s2                        torque limit (eq. 7), applied to the faulty torque
//! λ̄    = s1 (1 − ε),  s_max = s2 + s1 ε T_sat      effective authority and offset (eq. 11)
//! ```
//!
//! so that `S(T) = λ̄ T_c + s_max` (eq. 99) and a faulty actuator can never exceed its bound.

pub mod fault;
pub mod limit;

pub use fault::{FaultEvent, JointFaults};
pub use limit::{Limited, TorqueLimit};

use crate::error::{Error, check_len};

/// Every actuator of a robot: per joint its faults and its torque limit.
#[derive(Clone, Debug, PartialEq)]
pub struct Actuators {
    faults: Vec<JointFaults>,
    limits: Vec<TorqueLimit>,
}

/// What the actuators did at one sample, per joint. Sized once by [`Actuators::output`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ActuatorOutput {
    /// Fault level `ε_i(t)`.
    pub epsilon: Vec<f64>,
    /// Torque after the fault, `T_i` (N·m).
    pub t: Vec<f64>,
    /// Applied torque `S(T_i)` (N·m).
    pub s: Vec<f64>,
    /// Effective authority `λ̄_i = s1_i (1 − ε_i)` (eq. 11).
    pub lambda_bar: Vec<f64>,
    /// Offset `s_max_i = s2_i + s1_i ε_i T_sat_i` (N·m, eq. 11).
    pub s_max: Vec<f64>,
    /// Whether `S(T_i) ≠ T_i` (the limit is active).
    pub saturated: Vec<bool>,
}

impl Actuators {
    /// One entry per joint in each list.
    pub fn new(faults: Vec<JointFaults>, limits: Vec<TorqueLimit>) -> Result<Self, Error> {
        check_len("faults", faults.len(), limits.len())?;
        Ok(Self { faults, limits })
    }

    /// `n` healthy actuators with the same limit.
    pub fn healthy(n: usize, limit: TorqueLimit) -> Self {
        Self {
            faults: vec![JointFaults::healthy(); n],
            limits: vec![limit; n],
        }
    }

    /// Number of actuators.
    pub fn len(&self) -> usize {
        self.limits.len()
    }

    /// True when there are no actuators.
    pub fn is_empty(&self) -> bool {
        self.limits.is_empty()
    }

    /// Per-joint faults.
    pub fn faults(&self) -> &[JointFaults] {
        &self.faults
    }

    /// Per-joint limits.
    pub fn limits(&self) -> &[TorqueLimit] {
        &self.limits
    }

    /// The same actuators without any fault (the nominal plant a controller may know).
    pub fn without_faults(&self) -> Self {
        Self {
            faults: vec![JointFaults::healthy(); self.len()],
            limits: self.limits.clone(),
        }
    }

    /// A buffer for [`Actuators::apply`].
    pub fn output(&self) -> ActuatorOutput {
        let n = self.len();
        ActuatorOutput {
            epsilon: vec![0.0; n],
            t: vec![0.0; n],
            s: vec![0.0; n],
            lambda_bar: vec![0.0; n],
            s_max: vec![0.0; n],
            saturated: vec![false; n],
        }
    }

    /// Commanded torque `tc` at time `t` through faults and limits into `out`.
    #[inline]
    pub fn apply(&self, t: f64, tc: &[f64], out: &mut ActuatorOutput) {
        debug_assert_eq!(tc.len(), self.len());
        // The same loop for any `n`; with `n = 2` a constant the compiler unrolls it.
        if self.len() == 2 {
            self.apply_n(2, t, tc, out);
        } else {
            self.apply_n(self.len(), t, tc, out);
        }
    }

    #[inline(always)]
    fn apply_n(&self, n: usize, t: f64, tc: &[f64], out: &mut ActuatorOutput) {
        // Equal lengths up front, so the loop needs no bounds checks.
        let (faults, limits, tc) = (&self.faults[..n], &self.limits[..n], &tc[..n]);
        let _ = (
            &out.epsilon[..n],
            &out.t[..n],
            &out.s[..n],
            &out.lambda_bar[..n],
        );
        let _ = (&out.s_max[..n], &out.saturated[..n]);
        for i in 0..n {
            let (eps, t_sat) = faults[i].at(t);
            let torque = tc[i] + eps * (t_sat - tc[i]);
            let lim = limits[i].apply(torque);
            out.epsilon[i] = eps;
            out.t[i] = torque;
            out.s[i] = lim.torque;
            out.lambda_bar[i] = lim.s1 * (1.0 - eps);
            out.s_max[i] = lim.s2 + lim.s1 * eps * t_sat;
            out.saturated[i] = lim.torque != torque;
        }
    }
}
