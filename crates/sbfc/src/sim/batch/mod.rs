//! The batched simulator: many closed loops of one plant and one task in lock-step, one loop
//! per SIMD lane, each lane bit for bit the run of [`Simulator`] (docs/batch.md).
//!
//! A [`BatchSimulator`] runs SBFC controllers (eq. 14–24, 212), each [`Lane`] with its own
//! gains, optionally its own actuators (faults of eq. 3–4, limits of eq. 6–9) and its own
//! start (a [`LoopState`] snapshot, for look-ahead rollouts). The loops are cut into chunks of
//! `L` lanes ([`Width`]) and each chunk runs the reference discretisation of [`super`] on
//! structure-of-arrays state, [`Lanes<L>`](crate::math::lanes::Lanes) as the number type:
//! the same IEEE operations in the same order as the scalar step, so lane `j` of every value
//! has the bits the scalar simulator computes for loop `j`. The reference is sampled once per
//! step and shared; a fault level `ε(t)` once per step and distinct set of actuators.
//!
//! A lane whose state becomes non-finite or leaves the bound stops with the scalar run's
//! [`Divergence`](super::Divergence) (step, time, joint, value); it then takes a copy of a
//! running lane, so the others go on without a branch on its values. The chunk ends when
//! every lane has.
//!
//! Other controllers have no lane form: callers run them with the scalar simulator, one loop
//! per candidate (docs/batch.md, "What falls back").

mod control;
mod kernel;
mod plant;

use super::metrics::{CostAccumulator, CostKind};
use super::{LoopState, Observer, Outcome, Plant, Simulator, Task};
use crate::actuator::Actuators;
use crate::control::{Controller, Sbfc, SbfcState};
use crate::dynamics::LaneDynamics;
use crate::error::{Error, check_len};
use crate::math::lanes::Lanes;

/// The loop state of an SBFC closed loop.
pub type SbfcLoopState = LoopState<SbfcState>;

/// Lanes per chunk. The results never depend on it; the speed does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Width {
    /// One lane: the portable kernel at scalar width.
    One,
    /// Two lanes: one SSE2 register (every x86-64 CPU).
    Two,
    /// Four lanes: one AVX2 register (when the CPU has AVX2; plain code otherwise).
    Four,
    /// Eight lanes: one AVX-512 register (when the CPU has AVX-512F; plain code otherwise).
    Eight,
}

impl Width {
    /// The number of lanes.
    pub fn lanes(self) -> usize {
        match self {
            Self::One => 1,
            Self::Two => 2,
            Self::Four => 4,
            Self::Eight => 8,
        }
    }

    /// `1`, `2`, `4` or `8` lanes.
    pub fn from_lanes(lanes: usize) -> Option<Self> {
        match lanes {
            1 => Some(Self::One),
            2 => Some(Self::Two),
            4 => Some(Self::Four),
            8 => Some(Self::Eight),
            _ => None,
        }
    }

    /// The widest width with its own instructions on this CPU: 8 with AVX-512F, 4 with AVX2,
    /// else 2.
    pub fn native() -> Self {
        if Self::Eight.has_instructions() {
            Self::Eight
        } else if Self::Four.has_instructions() {
            Self::Four
        } else {
            Self::Two
        }
    }

    /// Whether this CPU has the instructions this width is compiled for (`avx512f` for 8,
    /// `avx2` for 4; 1 and 2 always). Any width runs on any CPU, without them more slowly.
    pub fn has_instructions(self) -> bool {
        match self {
            Self::One | Self::Two => true,
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Self::Four => is_x86_feature_detected!("avx2"),
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Self::Eight => is_x86_feature_detected!("avx512f"),
            #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
            Self::Four | Self::Eight => false,
        }
    }

    /// The environment variable that forces a width: `SBFC_LANES=1|2|4|8`.
    pub const ENV: &'static str = "SBFC_LANES";

    /// The width to use: `SBFC_LANES` if set to 1, 2, 4 or 8, else [`Width::native`].
    pub fn from_env() -> Self {
        std::env::var(Self::ENV)
            .ok()
            .and_then(|v| v.trim().parse().ok())
            .and_then(Self::from_lanes)
            .unwrap_or_else(Self::native)
    }
}

/// One closed loop of a batch.
#[derive(Clone, Copy, Debug)]
pub struct Lane<'c> {
    /// Its controller (gains, `I_min⁻¹`, φ̂(0), adaptive law).
    pub controller: &'c Sbfc,
    /// Its actuators; `None`: the plant's.
    pub actuators: Option<&'c Actuators>,
    /// Where it starts; `None`: `t = 0` from the task's initial state. Every lane of a batch
    /// starts at the same step.
    pub start: Option<&'c SbfcLoopState>,
}

impl<'c> Lane<'c> {
    /// `controller` on the plant's actuators from `t = 0`.
    pub fn new(controller: &'c Sbfc) -> Self {
        Self {
            controller,
            actuators: None,
            start: None,
        }
    }

    /// The same lane driven through `actuators`.
    pub fn with_actuators(self, actuators: &'c Actuators) -> Self {
        Self {
            actuators: Some(actuators),
            ..self
        }
    }

    /// The same lane started from `state` (e.g. a snapshot of a running loop).
    pub fn from_state(self, state: &'c SbfcLoopState) -> Self {
        Self {
            start: Some(state),
            ..self
        }
    }
}

/// How one lane's run ended: what the scalar run returns, its cost accumulator and state.
#[derive(Clone, Debug, PartialEq)]
pub struct LaneResult {
    /// The scalar `run_until`'s outcome.
    pub outcome: Outcome,
    /// The batch's cost window fed with every sample the lane observed.
    pub cost: CostAccumulator,
    /// The largest `‖e1‖∞` (rad) over the cost window's samples (0 if none).
    pub peak_e1: f64,
    /// The loop state where it stopped.
    pub state: SbfcLoopState,
}

impl LaneResult {
    fn empty(kind: CostKind, window: (u64, u64), dt: f64) -> Self {
        Self {
            outcome: Outcome::Completed { k: 0 },
            cost: CostAccumulator::new(kind, window, dt),
            peak_e1: 0.0,
            state: LoopState {
                k: 0,
                q: Vec::new(),
                qd: Vec::new(),
                tc: Vec::new(),
                controller: SbfcState { phi_hat: [0.0; 2] },
            },
        }
    }
}

/// Runs batches of SBFC closed loops of one plant on one task (module docs).
#[derive(Clone, Debug)]
pub struct BatchSimulator<'a, M: LaneDynamics> {
    plant: &'a Plant<M>,
    task: &'a Task,
    kind: CostKind,
    /// Scored samples `[ka, kb)`.
    window: (u64, u64),
    width: Width,
}

impl<'a, M: LaneDynamics> BatchSimulator<'a, M> {
    /// The checks of [`Simulator::new`]; the cost is the RMS over the whole task, the width
    /// [`Width::from_env`]. A task with non-ideal sensors or timing is refused: the lanes
    /// measure the exact state and apply each command at its own sample, so callers run such
    /// tasks on the scalar [`Simulator`] (docs/batch.md, "What falls back").
    pub fn new(plant: &'a Plant<M>, task: &'a Task) -> Result<Self, Error> {
        Simulator::new(plant, task)?;
        // Joint limits, a payload and a sum of disturbances run on the scalar simulator only
        // (docs/batch.md): callers fall back to it on this error.
        if !plant.stops.is_none() || plant.payload.is_some() {
            return Err(Error::Model(
                "the batched simulator has no joint stops, velocity limits or payload; use the \
                 scalar simulator"
                    .into(),
            ));
        }
        if matches!(plant.disturbance, crate::disturbance::Disturbance::Sum(_)) {
            return Err(Error::Model(
                "the batched simulator has no sum of disturbances; use the scalar simulator".into(),
            ));
        }
        if !task.sensors.is_ideal() {
            return Err(Error::Model(
                "`task.sensors`: the batched simulator expects ideal sensors (its lanes see \
                 the exact state); run this task on the scalar simulator"
                    .into(),
            ));
        }
        if !task.timing.is_ideal() {
            return Err(Error::Model(
                "`task.timing`: the batched simulator expects no delay and no jitter; run \
                 this task on the scalar simulator"
                    .into(),
            ));
        }
        Ok(Self {
            plant,
            task,
            kind: CostKind::Rms,
            window: (0, task.steps()),
            width: Width::from_env(),
        })
    }

    /// The same simulator scoring `kind` over the samples `[ka, kb)`.
    pub fn with_cost(self, kind: CostKind, window: (u64, u64)) -> Self {
        Self {
            kind,
            window,
            ..self
        }
    }

    /// The same simulator with chunks of `width` lanes.
    pub fn with_width(self, width: Width) -> Self {
        Self { width, ..self }
    }

    /// Lanes per chunk.
    pub fn width(&self) -> Width {
        self.width
    }

    /// The plant.
    pub fn plant(&self) -> &'a Plant<M> {
        self.plant
    }

    /// The task.
    pub fn task(&self) -> &'a Task {
        self.task
    }

    /// Buffers for the results of `count` lanes.
    pub fn results(&self, count: usize) -> Vec<LaneResult> {
        (0..count)
            .map(|_| LaneResult::empty(self.kind, self.window, self.task.dt))
            .collect()
    }

    /// What [`Simulator::initial_state`] checks, for every lane; and that they start together.
    fn check(&self, lanes: &[Lane<'_>], out: usize) -> Result<(), Error> {
        let n = self.plant.robot.dof();
        check_len("results", out, lanes.len())?;
        let k0 = lanes.first().and_then(|l| l.start).map_or(0, |s| s.k);
        for lane in lanes {
            check_len("controller", lane.controller.dof(), n)?;
            lane.controller.check_period(self.task.control_period())?;
            if let Some(a) = lane.actuators {
                check_len("actuators", a.len(), n)?;
            }
            let k = lane.start.map_or(0, |s| s.k);
            if k != k0 {
                return Err(Error::Invalid {
                    field: "start.k",
                    expected: "the same step for every lane of a batch",
                    value: k as f64,
                });
            }
            if let Some(s) = lane.start {
                check_len("start.q", s.q.len(), n)?;
                check_len("start.qd", s.qd.len(), n)?;
                check_len("start.tc", s.tc.len(), n)?;
            }
        }
        Ok(())
    }

    /// Runs every lane from its start until `k_end` (exclusive), a divergence, into `out`
    /// (one per lane, e.g. from [`BatchSimulator::results`]): lane `j` as
    /// `Simulator::run_until` runs `lanes[j]` with its cost window as observer.
    pub fn run(&self, lanes: &[Lane<'_>], k_end: u64, out: &mut [LaneResult]) -> Result<(), Error> {
        self.check(lanes, out.len())?;
        self.dispatch::<()>(lanes, k_end, None, out);
        Ok(())
    }

    /// [`BatchSimulator::run`] with a scalar observer per lane, shown that lane's samples as
    /// the scalar simulator shows them (gathered from the lanes; `ActuatorOutput` and the
    /// signals by the scalar calls). An observer's `Break` stops its lane only.
    pub fn run_observed<O: Observer>(
        &self,
        lanes: &[Lane<'_>],
        k_end: u64,
        observers: &mut [O],
        out: &mut [LaneResult],
    ) -> Result<(), Error> {
        self.check(lanes, out.len())?;
        check_len("observers", observers.len(), lanes.len())?;
        self.dispatch(lanes, k_end, Some(observers), out);
        Ok(())
    }

    /// Every chunk at this simulator's width, compiled for its instructions when the CPU
    /// has them; a last, partial chunk at the narrowest width that holds it (fewer idle
    /// lanes; the width changes no value).
    fn dispatch<O: Observer>(
        &self,
        lanes: &[Lane<'_>],
        k_end: u64,
        mut observers: Option<&mut [O]>,
        out: &mut [LaneResult],
    ) {
        let l = self.width.lanes();
        let full = lanes.len() / l * l;
        let tail = lanes.len() - full;
        if full > 0 {
            let obs = observers.as_deref_mut().map(|o| &mut o[..full]);
            self.dispatch_at(self.width, &lanes[..full], k_end, obs, &mut out[..full]);
        }
        if tail > 0 {
            let w = [Width::One, Width::Two, Width::Four, Width::Eight]
                .into_iter()
                .find(|w| w.lanes() >= tail)
                .expect("tail < 8");
            let obs = observers.map(|o| &mut o[full..]);
            self.dispatch_at(w, &lanes[full..], k_end, obs, &mut out[full..]);
        }
    }

    /// The chunks of `width` lanes.
    fn dispatch_at<O: Observer>(
        &self,
        width: Width,
        lanes: &[Lane<'_>],
        k_end: u64,
        observers: Option<&mut [O]>,
        out: &mut [LaneResult],
    ) {
        match width {
            Width::Eight => {
                #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
                if Width::Eight.has_instructions() {
                    // SAFETY: the CPU has AVX-512F (checked above).
                    unsafe { chunks_avx512(self, lanes, k_end, observers, out) };
                    return;
                }
                chunks::<M, O, 8>(self, lanes, k_end, observers, out)
            }
            Width::Four => {
                #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
                if Width::Four.has_instructions() {
                    // SAFETY: the CPU has AVX2 (checked above).
                    unsafe { chunks_avx2(self, lanes, k_end, observers, out) };
                    return;
                }
                chunks::<M, O, 4>(self, lanes, k_end, observers, out)
            }
            Width::Two => chunks::<M, O, 2>(self, lanes, k_end, observers, out),
            Width::One => chunks::<M, O, 1>(self, lanes, k_end, observers, out),
        }
    }
}

/// The lanes in chunks of `L`; robot types with two joints by construction
/// ([`LaneDynamics::FIXED_DOF`]) with `n` known at compile time.
#[inline(always)]
fn chunks<M: LaneDynamics, O: Observer, const L: usize>(
    sim: &BatchSimulator<'_, M>,
    lanes: &[Lane<'_>],
    k_end: u64,
    mut observers: Option<&mut [O]>,
    out: &mut [LaneResult],
) {
    debug_assert!(M::FIXED_DOF.is_none_or(|n| n == sim.plant.robot.dof()));
    for (c, (lanes, out)) in lanes.chunks(L).zip(out.chunks_mut(L)).enumerate() {
        let obs = observers
            .as_deref_mut()
            .map(|o| &mut o[c * L..c * L + lanes.len()]);
        // A constant condition: the branch not taken is not compiled for this `M`.
        if const { matches!(M::FIXED_DOF, Some(2)) } {
            kernel::run_chunk::<M, O, [Lanes<L>; 2], L>(sim, lanes, k_end, obs, out);
        } else {
            kernel::run_chunk::<M, O, Vec<Lanes<L>>, L>(sim, lanes, k_end, obs, out);
        }
    }
}

/// [`chunks`] of `$lanes` lanes compiled for `$feature`: one definition for each width's
/// instructions. The caller checks that the CPU has them.
macro_rules! chunks_for {
    ($name:ident, $feature:literal, $lanes:literal) => {
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        #[target_feature(enable = $feature)]
        fn $name<M: LaneDynamics, O: Observer>(
            sim: &BatchSimulator<'_, M>,
            lanes: &[Lane<'_>],
            k_end: u64,
            observers: Option<&mut [O]>,
            out: &mut [LaneResult],
        ) {
            chunks::<M, O, $lanes>(sim, lanes, k_end, observers, out)
        }
    };
}

chunks_for!(chunks_avx512, "avx512f", 8);
chunks_for!(chunks_avx2, "avx2", 4);

/// The costs of SBFC controllers over `window` (samples `[ka, kb)`) of whole episodes from
/// `t = 0`, into `costs`: `J` for a completed run, `+∞` for one that diverged or a controller
/// the task rejects (e.g. forward Euler at this control period), each in its own slot.
pub fn run_sbfc_costs<M: LaneDynamics>(
    plant: &Plant<M>,
    task: &Task,
    controllers: &[Sbfc],
    kind: CostKind,
    window: (u64, u64),
    costs: &mut [f64],
) -> Result<(), Error> {
    check_len("costs", costs.len(), controllers.len())?;
    let sim = BatchSimulator::new(plant, task)?.with_cost(kind, window);
    let ts = task.control_period();
    let n = plant.robot.dof();
    let mut slots = Vec::with_capacity(controllers.len());
    let mut lanes = Vec::with_capacity(controllers.len());
    for (i, c) in controllers.iter().enumerate() {
        costs[i] = f64::INFINITY;
        if c.dof() == n && c.check_period(ts).is_ok() {
            slots.push(i);
            lanes.push(Lane::new(c));
        }
    }
    let mut out = sim.results(lanes.len());
    sim.run(&lanes, task.steps(), &mut out)?;
    for (slot, r) in slots.into_iter().zip(&out) {
        if let Outcome::Completed { .. } = r.outcome {
            costs[slot] = r.cost.cost();
        }
    }
    Ok(())
}
