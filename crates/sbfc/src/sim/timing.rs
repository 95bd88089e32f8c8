//! When a command reaches the actuators: a measurement-to-actuation delay and its jitter
//! (docs/simulation.md, "Timing"). [`Timing::default`] applies each command at its own sample.
//!
//! The command computed at control sample `m` (step `k = m · control_every`) arrives at step
//! `a_m = max(k + delay · control_every + j_m, a_{m−1})`, `j_m` uniform in `0..=jitter`: a
//! command never overtakes the one before it (a jittered command that would arrive earlier
//! waits for it; two arriving at one step, the later one wins). The actuators hold the last
//! command that arrived; before the first arrives they hold `T_c = 0` (the loop's initial
//! held torque). `j_m` is drawn from ChaCha8 stream `m` of [`Timing::seed`] (one 64-bit word
//! `w`, `j = ⌊w (jitter + 1) / 2⁶⁴⌋`), so it is a function of the seed and `m` alone.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Delay and jitter of the control loop. The control rate itself is `Task::control_every`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Timing {
    /// A command computed at a control sample reaches the actuators this many control periods
    /// later.
    pub delay: u32,
    /// Up to this many extra plant steps, drawn uniformly per command (seeded).
    pub jitter: u32,
    /// Seed of the jitter.
    pub seed: u64,
}

impl Timing {
    /// Whether each command is applied at its own sample.
    pub fn is_ideal(&self) -> bool {
        self.delay == 0 && self.jitter == 0
    }

    /// The commands in flight of `n` joints with a controller every `control_every` steps
    /// (`≥ 1`) over runs of `steps` steps, allocated once: at most
    /// `delay + ⌊jitter / control_every⌋ + 1` can be, and no more than the run's control
    /// samples; one more is kept spare.
    pub fn queue(&self, n: usize, control_every: u32, steps: u64) -> CommandQueue {
        let every = u64::from(control_every.max(1));
        let in_flight = u64::from(self.delay) + u64::from(self.jitter) / every;
        let capacity = (in_flight.min(steps / every) + 2) as usize;
        CommandQueue {
            n,
            latency: u64::from(self.delay) * every,
            jitter: u64::from(self.jitter),
            issued: vec![0.0; n],
            arrivals: vec![0; capacity],
            commands: vec![0.0; capacity * n],
            head: 0,
            len: 0,
            last_arrival: None,
            rng: ChaCha8Rng::seed_from_u64(self.seed),
        }
    }
}

/// The commands sent and not yet applied, in order of arrival (a ring of fixed capacity).
/// Made by [`Timing::queue`].
#[derive(Clone, Debug)]
pub struct CommandQueue {
    n: usize,
    /// `delay · control_every` (steps).
    latency: u64,
    jitter: u64,
    /// The controller's latest output, before it is sent.
    issued: Vec<f64>,
    arrivals: Vec<u64>,
    /// Row `i` (of `n`) is the command arriving at `arrivals[i]`.
    commands: Vec<f64>,
    head: usize,
    len: usize,
    last_arrival: Option<u64>,
    /// Stream 0 of the seed, never advanced: each draw clones it onto its own stream.
    rng: ChaCha8Rng,
}

impl CommandQueue {
    /// Where the controller writes its command (its output of the last control sample until
    /// then).
    pub fn issued_mut(&mut self) -> &mut [f64] {
        &mut self.issued
    }

    /// The controller's latest output.
    pub fn issued(&self) -> &[f64] {
        &self.issued
    }

    /// The step at which the command of control sample `m`, computed at step `k`, arrives
    /// (module docs), ignoring the commands before it.
    pub fn nominal_arrival(&self, k: u64, m: u64) -> u64 {
        let j = if self.jitter == 0 {
            0
        } else {
            let mut rng = self.rng.clone();
            rng.set_stream(m);
            ((u128::from(rng.next_u64()) * u128::from(self.jitter + 1)) >> 64) as u64
        };
        k + self.latency + j
    }

    /// Sends [`CommandQueue::issued`], computed at step `k` (control sample `m`). Does not
    /// allocate.
    pub fn send(&mut self, k: u64, m: u64) {
        let arrival = self
            .nominal_arrival(k, m)
            .max(self.last_arrival.unwrap_or(0));
        let capacity = self.arrivals.len();
        if self.len == capacity {
            // Only past the horizon the queue was sized for: the oldest command is dropped
            // rather than any memory grown.
            self.head = (self.head + 1) % capacity;
            self.len -= 1;
        }
        let slot = (self.head + self.len) % capacity;
        self.arrivals[slot] = arrival;
        self.commands[slot * self.n..(slot + 1) * self.n].copy_from_slice(&self.issued);
        self.len += 1;
        self.last_arrival = Some(arrival);
    }

    /// Every command arriving by step `k`, in order, into `applied` (so the last one to
    /// arrive is held); `applied` is unchanged if none does.
    pub fn deliver(&mut self, k: u64, applied: &mut [f64]) {
        let capacity = self.arrivals.len();
        while self.len > 0 && self.arrivals[self.head] <= k {
            let h = self.head;
            applied.copy_from_slice(&self.commands[h * self.n..(h + 1) * self.n]);
            self.head = (h + 1) % capacity;
            self.len -= 1;
        }
    }

    /// Commands in flight.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no command is in flight.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Nothing in flight, nothing issued (`T_c = 0`): the queue at `t = 0`.
    pub fn reset(&mut self) {
        self.issued.fill(0.0);
        self.head = 0;
        self.len = 0;
        self.last_arrival = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A command per control sample; returns the command applied at each step.
    fn applied(timing: Timing, every: u32, steps: u64) -> Vec<f64> {
        let mut q = timing.queue(1, every, steps);
        let mut tc = [0.0];
        let mut out = Vec::new();
        for k in 0..steps {
            if k % u64::from(every) == 0 {
                q.issued_mut()[0] = k as f64 + 1.0;
                q.send(k, k / u64::from(every));
            }
            q.deliver(k, &mut tc);
            out.push(tc[0]);
        }
        out
    }

    #[test]
    fn no_delay_applies_each_command_at_its_own_step() {
        let a = applied(Timing::default(), 3, 9);
        assert_eq!(a, [1.0, 1.0, 1.0, 4.0, 4.0, 4.0, 7.0, 7.0, 7.0]);
    }

    #[test]
    fn a_delay_of_two_periods_shifts_by_two_periods() {
        let t = Timing {
            delay: 2,
            ..Timing::default()
        };
        let a = applied(t, 2, 10);
        assert_eq!(a, [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 3.0, 3.0, 5.0, 5.0]);
    }

    #[test]
    fn jittered_commands_never_overtake_and_the_queue_never_overflows() {
        let t = Timing {
            delay: 1,
            jitter: 7,
            seed: 3,
        };
        let a = applied(t, 2, 2000);
        // Monotone: a later command never arrives before an earlier one.
        assert!(a.windows(2).all(|w| w[1] >= w[0]));
        // A command arrives 2 to 2 + 7 steps after it was computed and is held until the next
        // (computed 2 steps later) arrives: the one applied is 2 to 2 + 7 + 1 steps old.
        for (k, &c) in a.iter().enumerate() {
            if c > 0.0 {
                let age = k as f64 - (c - 1.0);
                assert!((2.0..=10.0).contains(&age), "step {k}: command {c}");
            }
        }
    }
}
