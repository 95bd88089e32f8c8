//! Tuning controllers: the optimizers of [`crate::tune`] applied to closed loops.
//!
//! * [`Episode`]: offline (episodic) tuning — a candidate's cost is one closed-loop episode
//!   from the task's initial state, `J` over a window (the paper's Algorithm 1, lines 11–13,
//!   run before the robot moves);
//! * [`OnlineTuner`]: online tuning — the gains are tuned while the one loop runs, with paired
//!   comparisons against an incumbent (strategies `lookahead` and `live`; module [`online`]).

mod episode;
pub mod online;

pub use episode::Episode;
pub use online::{
    OnlineError, OnlineEvent, OnlineRecord, OnlineResult, OnlineSettings, OnlineStrategy,
    OnlineTiming, OnlineTuner, RolloutModel, Start, UncertaintyEstimator, Watch,
};
