//! # sbfc — subsystem-based fault-tolerant control of n-DoF manipulators
//!
//! A library implementation of M. Heydari Shahna and J. Mattila, *Exponential Auto-Tuning
//! Fault-Tolerant Control of N Degrees-of-Freedom Manipulators Subject to Torque Constraints*,
//! IEEE CDC 2024: manipulator dynamics, actuator faults and torque limits, the SBFC controller,
//! a fixed-step closed-loop simulator with the paper's metrics, and gain tuning.
//!
//! The library does no file I/O and prints nothing; the `sbfc` binary does both.

pub mod control;
pub mod dynamics;
pub mod math;
