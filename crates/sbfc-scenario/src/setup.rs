//! [`Setup`]: the library objects a validated scenario is made of — robot, actuators,
//! disturbance, task, controller, what to measure, output and tuning settings — and the
//! visitors that call generic code with the concrete robot and controller types.

use sbfc::actuator::Actuators;
use sbfc::autotune::OnlineSettings;
use sbfc::control::{
    ComputedTorque, ComputedTorqueGains, Gains, Humaloja2021, PdGravity, PdGravityGains, Sbfc,
    SbfcGains, Su2020, Su2020Gains, Tunable,
};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::{Joint, LaneDynamics, Manipulator, SerialChain, TwoLink};
use sbfc::sim::summary::Evaluation;
use sbfc::sim::{JointStops, Payload, Plant, Task};
use sbfc::tune::Algorithm;

use crate::file::ControllerKind;

/// The library objects of a validated scenario (built from its file form by validation; a
/// [`crate::Scenario`] hands them out read-only).
#[derive(Clone, Debug)]
pub struct Setup {
    pub robot: Robot,
    pub actuators: Actuators,
    pub disturbance: Disturbance,
    pub entry: Entry,
    /// Stops and velocity limits in the plant (`[joint_limits]`).
    pub stops: JointStops,
    /// A payload picked up during the run (`[payload]`).
    pub payload: Option<Payload>,
    pub task: Task,
    pub controller: Controllers,
    /// The `I_min⁻¹` in use and whether it was computed (`auto`).
    pub i_min_inv: f64,
    pub i_min_auto: bool,
    /// Phases, fault onsets, settling band and cost window.
    pub evaluation: Evaluation,
    /// Write every `decimate`-th sample to the time series.
    pub decimate: u32,
    /// Write the plots.
    pub plots: bool,
    pub tune: TuneSetup,
}

impl Setup {
    /// The true plant for the concrete robot `robot`.
    pub fn plant<M: Manipulator>(&self, robot: M) -> Plant<M> {
        Plant {
            robot,
            actuators: self.actuators.clone(),
            disturbance: self.disturbance.clone(),
            entry: self.entry,
            stops: self.stops.clone(),
            payload: self.payload,
        }
    }

    /// The controller's logged signals ([`sbfc::control::Controller::signal_info`]).
    pub fn signals(&self) -> &'static [sbfc::control::Signal] {
        struct Signals;
        impl Visitor for Signals {
            type Output = &'static [sbfc::control::Signal];
            fn visit<M: LaneDynamics + Clone + 'static, C: Tunable + Clone + 'static>(
                self,
                _: &M,
                c: &C,
            ) -> Self::Output {
                c.signal_info()
            }
        }
        self.visit(Signals)
    }

    /// Calls `v` with the concrete robot and controller.
    pub fn visit<V: Visitor>(&self, v: V) -> V::Output {
        struct WithController<'a, V>(&'a Controllers, V);
        impl<V: Visitor> RobotVisitor for WithController<'_, V> {
            type Output = V::Output;
            fn visit<M: LaneDynamics + Clone + 'static>(self, robot: &M) -> V::Output {
                const OK: &str = "validated with this robot";
                match self.0 {
                    Controllers::Sbfc(c) => self.1.visit(robot, c),
                    Controllers::Humaloja2021(c) => self.1.visit(robot, c),
                    Controllers::Su2020(g) => self
                        .1
                        .visit(robot, &Su2020::new(robot.clone(), *g).expect(OK)),
                    Controllers::ComputedTorque(g) => self
                        .1
                        .visit(robot, &ComputedTorque::new(robot.clone(), *g).expect(OK)),
                    Controllers::PdGravity(g) => self
                        .1
                        .visit(robot, &PdGravity::new(robot.clone(), *g).expect(OK)),
                }
            }
        }
        self.robot.visit(WithController(&self.controller, v))
    }
}

/// The robot models a scenario can name.
#[derive(Clone, Debug)]
pub enum Robot {
    TwoLink(TwoLink),
    /// A serial chain read from URDF.
    Chain(SerialChain),
}

impl Robot {
    pub fn dof(&self) -> usize {
        match self {
            Self::TwoLink(r) => r.dof(),
            Self::Chain(r) => r.dof(),
        }
    }

    /// The moving joints in chain order.
    pub fn joints(&self) -> &[Joint] {
        match self {
            Self::TwoLink(r) => r.joints(),
            Self::Chain(r) => r.joints(),
        }
    }

    pub fn joint_names(&self) -> Vec<String> {
        self.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// The `auto` bound `I_min⁻¹`: closed form for the two-link arm, the trait's seeded
    /// sampling for URDF chains.
    pub fn inverse_inertia_bound(&self) -> f64 {
        match self {
            Self::TwoLink(r) => r.inverse_inertia_bound(),
            Self::Chain(r) => r.inverse_inertia_bound(),
        }
    }

    /// The points of a stick figure of the arm at `q` (m, root frame, z up).
    pub fn skeleton(&self, q: &[f64]) -> Vec<[f64; 3]> {
        match self {
            Self::TwoLink(r) => r.skeleton(q),
            Self::Chain(r) => r.skeleton(q),
        }
    }

    /// Calls `v` with the concrete robot type (the simulator is generic over it).
    pub fn visit<V: RobotVisitor>(&self, v: V) -> V::Output {
        match self {
            Self::TwoLink(r) => v.visit(r),
            Self::Chain(r) => v.visit(r),
        }
    }
}

/// Something to do with a robot of any concrete type.
pub trait RobotVisitor {
    type Output;
    fn visit<M: LaneDynamics + Clone + 'static>(self, robot: &M) -> Self::Output;
}

/// Something to do with a robot and a controller of any concrete types.
pub trait Visitor {
    type Output;
    fn visit<M: LaneDynamics + Clone + 'static, C: Tunable + Clone + 'static>(
        self,
        robot: &M,
        controller: &C,
    ) -> Self::Output;
}

/// The controller of a scenario, one variant per [`ControllerKind`]. Model-based baselines
/// are built for the concrete robot type inside [`Setup::visit`] (they hold a copy of its
/// nominal model); validation has built each once already, so that cannot fail.
#[derive(Clone, Debug)]
pub enum Controllers {
    Sbfc(Sbfc),
    Humaloja2021(Humaloja2021),
    Su2020(Su2020Gains),
    ComputedTorque(ComputedTorqueGains),
    PdGravity(PdGravityGains),
}

impl Controllers {
    /// Its kind.
    pub fn kind(&self) -> ControllerKind {
        match self {
            Self::Sbfc(_) => ControllerKind::Sbfc,
            Self::Humaloja2021(_) => ControllerKind::Humaloja2021,
            Self::Su2020(_) => ControllerKind::Su2020,
            Self::ComputedTorque(_) => ControllerKind::ComputedTorque,
            Self::PdGravity(_) => ControllerKind::PdGravity,
        }
    }

    /// The SBFC gains, if this is SBFC (for the rates of eq. 45).
    pub fn sbfc_gains(&self) -> Option<SbfcGains> {
        match self {
            Self::Sbfc(c) => Some(*c.gains()),
            _ => None,
        }
    }

    /// The gains as a vector.
    pub fn gain_vector(&self) -> Vec<f64> {
        match self {
            Self::Sbfc(c) => c.gain_vector(),
            Self::Humaloja2021(c) => c.gain_vector(),
            Self::Su2020(g) => g.to_vec(),
            Self::ComputedTorque(g) => g.to_vec(),
            Self::PdGravity(g) => g.to_vec(),
        }
    }
}

impl ControllerKind {
    /// The default tuning box `(name, lower, upper)` of this kind's gains.
    pub fn default_bounds(self) -> &'static [(&'static str, f64, f64)] {
        match self {
            Self::Sbfc => SbfcGains::BOUNDS.as_slice(),
            Self::Humaloja2021 => <sbfc::control::Humaloja2021Gains as Gains>::BOUNDS,
            Self::Su2020 => <Su2020Gains as Gains>::BOUNDS,
            Self::ComputedTorque => <ComputedTorqueGains as Gains>::BOUNDS,
            Self::PdGravity => <PdGravityGains as Gains>::BOUNDS,
        }
    }
}

/// A validated `[tune]` section.
#[derive(Clone, Debug)]
pub struct TuneSetup {
    /// `Some` in online mode: how to tune while the loop runs.
    pub online: Option<OnlineSetup>,
    pub algorithm: Algorithm,
    pub population: usize,
    pub generations: Option<u64>,
    pub evaluations: Option<u64>,
    pub stall: Option<u64>,
    pub target: Option<f64>,
    /// Episode length (s).
    pub episode: f64,
    pub cost: sbfc::sim::metrics::CostKind,
    pub cost_window: (f64, f64),
    pub include_start: bool,
    /// `(name, lower, upper)` per gain, in the controller's order.
    pub bounds: Vec<(String, f64, f64)>,
}

impl TuneSetup {
    /// The names of the gains searched.
    pub fn names(&self) -> Vec<&str> {
        self.bounds.iter().map(|b| b.0.as_str()).collect()
    }

    /// The search box as `(lower, upper)` pairs.
    pub fn boxes(&self) -> Vec<(f64, f64)> {
        self.bounds.iter().map(|b| (b.1, b.2)).collect()
    }
}

/// Online tuning: the library's settings, and the rollout model's mass factor.
#[derive(Clone, Debug)]
pub struct OnlineSetup {
    pub settings: OnlineSettings,
    /// The look-ahead model's masses and inertias times this (1: the scenario's robot).
    pub model_mass_scale: f64,
}
