//! [`Algorithm`]: choose JAYA, SAMP-JAYA or TLBO at run time (e.g. from a scenario file), with
//! one checkpoint type for all three.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::error::TuneError;
use super::jaya::Jaya;
use super::optimizer::{Generation, Optimizer};
use super::samp_jaya::{SampJaya, SampJayaState};
use super::tlbo::Tlbo;

/// One of the three optimizers, selected at run time. Behaves exactly like the concrete type
/// (same random-number order, same results). Serialised as its name (`"jaya"`, `"samp-jaya"`,
/// `"tlbo"`); an unknown name is an error that lists the three.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// [`Jaya`] (Rao 2016).
    Jaya,
    /// [`SampJaya`] (Rao & Saroj 2017), the paper's multi-population JAYA.
    SampJaya,
    /// [`Tlbo`] (Rao, Savsani & Vakharia 2011), used for the baselines.
    Tlbo,
}

/// The state of an [`Algorithm`], tagged by algorithm.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AlgorithmState {
    /// JAYA is stateless.
    Jaya,
    /// SAMP-JAYA's number of sub-populations.
    SampJaya(SampJayaState),
    /// TLBO is stateless.
    Tlbo,
}

impl Algorithm {
    /// All algorithms, in a fixed order.
    pub const ALL: [Algorithm; 3] = [Algorithm::Jaya, Algorithm::SampJaya, Algorithm::Tlbo];
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Parses `"jaya"`, `"samp-jaya"` or `"tlbo"`; the error lists the accepted names.
impl FromStr for Algorithm {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Algorithm::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| format!("unknown algorithm {s:?}: expected jaya, samp-jaya or tlbo"))
    }
}

impl<'de> Deserialize<'de> for Algorithm {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

/// `$call` on the concrete optimizer `$o` that `$a` selects.
macro_rules! on_each {
    ($a:expr, $o:ident => $call:expr) => {
        match $a {
            Algorithm::Jaya => {
                let $o = Jaya;
                $call
            }
            Algorithm::SampJaya => {
                let $o = SampJaya;
                $call
            }
            Algorithm::Tlbo => {
                let $o = Tlbo;
                $call
            }
        }
    };
}

impl Optimizer for Algorithm {
    type State = AlgorithmState;

    fn name(&self) -> &'static str {
        on_each!(self, o => o.name())
    }

    fn min_population(&self) -> usize {
        on_each!(self, o => o.min_population())
    }

    fn check_bounds(&self, bounds: &[(f64, f64)]) -> Result<(), TuneError> {
        on_each!(self, o => o.check_bounds(bounds))
    }

    fn evaluations_per_generation(&self, population: usize) -> u64 {
        on_each!(self, o => o.evaluations_per_generation(population))
    }

    fn init_state(&self, population: usize) -> AlgorithmState {
        match self {
            Algorithm::Jaya => AlgorithmState::Jaya,
            Algorithm::SampJaya => AlgorithmState::SampJaya(SampJaya.init_state(population)),
            Algorithm::Tlbo => AlgorithmState::Tlbo,
        }
    }

    fn state_matches(&self, state: &AlgorithmState) -> bool {
        matches!(
            (self, state),
            (Algorithm::Jaya, AlgorithmState::Jaya)
                | (Algorithm::SampJaya, AlgorithmState::SampJaya(_))
                | (Algorithm::Tlbo, AlgorithmState::Tlbo)
        )
    }

    /// # Panics
    /// If `state` belongs to another algorithm ([`Executor::resume`](super::Executor::resume)
    /// rejects such a checkpoint with an error before stepping).
    fn generation(&self, state: &mut AlgorithmState, g: &mut Generation<'_>) {
        match (self, state) {
            (Algorithm::Jaya, AlgorithmState::Jaya) => Jaya.generation(&mut (), g),
            (Algorithm::SampJaya, AlgorithmState::SampJaya(s)) => SampJaya.generation(s, g),
            (Algorithm::Tlbo, AlgorithmState::Tlbo) => Tlbo.generation(&mut (), g),
            (a, s) => panic!("state {s:?} does not belong to algorithm {a}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for a in Algorithm::ALL {
            assert_eq!(a.to_string().parse::<Algorithm>(), Ok(a));
        }
        assert!(
            "pso"
                .parse::<Algorithm>()
                .unwrap_err()
                .contains("samp-jaya")
        );
    }

    #[test]
    fn state_matching() {
        assert!(Algorithm::SampJaya.state_matches(&Algorithm::SampJaya.init_state(6)));
        assert!(!Algorithm::Jaya.state_matches(&AlgorithmState::Tlbo));
    }
}
