//! # sbfc — subsystem-based fault-tolerant control of n-DoF manipulators
//!
//! A library implementation of M. Heydari Shahna and J. Mattila, *Exponential Auto-Tuning
//! Fault-Tolerant Control of N Degrees-of-Freedom Manipulators Subject to Torque Constraints*,
//! IEEE CDC 2024: manipulator dynamics, actuator faults and torque limits, the SBFC controller,
//! a fixed-step closed-loop simulator with the paper's metrics, and gain tuning.
//!
//! The library does no file I/O and prints nothing; the `sbfc` binary does both.
//!
//! ```
//! use sbfc::actuator::{Actuators, TorqueLimit};
//! use sbfc::control::{Adaptation, Sbfc, SbfcGains};
//! use sbfc::disturbance::{Disturbance, Entry};
//! use sbfc::dynamics::{Manipulator, TwoLink};
//! use sbfc::reference::{Omega, Reference};
//! use sbfc::sim::{Plant, Simulator, StateBound, Task, metrics::{CostAccumulator, CostKind}};
//!
//! let robot = TwoLink::cdc2024();
//! let i_min_inv = robot.inverse_inertia_bound();
//! let plant = Plant {
//!     actuators: Actuators::healthy(2, TorqueLimit::CDC2024),
//!     robot,
//!     disturbance: Disturbance::Cdc2024,
//!     entry: Entry::Torque,
//!     stops: Default::default(),
//!     payload: None,
//! };
//! let task = Task {
//!     reference: Reference::cdc2024(Omega::PiOver4),
//!     q0: vec![0.0; 2],
//!     qd0: vec![0.0; 2],
//!     dt: 1e-4,
//!     duration: 2.0,
//!     control_every: 1,
//!     bound: StateBound::default(),
//!     sensors: Default::default(),
//!     timing: Default::default(),
//! };
//! let sbfc = Sbfc::new(2, SbfcGains::CDC2024, i_min_inv, [0.1, 0.1], Adaptation::Euler)?;
//! // J over [1.5 s, 2 s): RMS of ē, the paper's cost integrand.
//! let mut cost = CostAccumulator::new(CostKind::Rms, (15_000, 20_000), task.dt);
//! let outcome = Simulator::new(&plant, &task)?.run(&sbfc, &mut cost)?;
//! assert_eq!(outcome.samples(), 20_000);
//! assert!(cost.cost() < 0.05);
//! # Ok::<(), sbfc::Error>(())
//! ```
//!
//! ## References
//! - M. Heydari Shahna, J. Mattila, IEEE CDC 2024 (the paper; equation numbers are its labels).
//! - R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008.

// Index loops over joints read like the equations they implement.
#![allow(clippy::needless_range_loop)]

pub mod actuator;
pub mod autotune;
pub mod case_study;
pub mod control;
pub mod disturbance;
pub mod dynamics;
mod error;
// Our own sin/cos and trigonometric caches: internal, public only for the trig benchmark
// (`cargo bench -p sbfc --bench trig --features internals`).
#[cfg(feature = "internals")]
pub mod math;
#[cfg(not(feature = "internals"))]
pub(crate) mod math;
pub mod reference;
pub mod sim;
pub mod tune;

pub use error::Error;
