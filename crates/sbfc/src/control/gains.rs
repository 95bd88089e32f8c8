//! A controller's gains as one idea: named positive numbers with a default, a default tuning
//! box, and a vector form for the optimizers ([`Gains`]); [`Tunable`](super::Tunable)'s vector
//! methods follow from it.

use std::fmt;

use crate::error::{Error, check};

/// A fixed set of named gains.
pub trait Gains: Copy + PartialEq + fmt::Debug + Default + Send + Sync + 'static {
    /// What they are, for errors (`"SBFC gains"`).
    const WHAT: &'static str;
    /// Their names, in vector order.
    const NAMES: &'static [&'static str];
    /// The default search box of tuning, `(name, lower, upper)`, in vector order.
    const BOUNDS: &'static [(&'static str, f64, f64)];

    /// The gains as a vector, in [`Gains::NAMES`] order.
    fn to_vec(&self) -> Vec<f64>;

    /// From a vector in [`Gains::NAMES`] order; an error if its length is wrong. The values
    /// are not checked: see [`Gains::validate`].
    fn from_slice(x: &[f64]) -> Result<Self, Error>;

    /// Every gain allowed: by default finite and `> 0`; the first that is not is named.
    fn validate(&self) -> Result<(), Error> {
        check_positive_gains(Self::NAMES, &self.to_vec())
    }

    /// [`Gains::BOUNDS`] as `(lower, upper)` pairs.
    fn default_bounds() -> Vec<(f64, f64)> {
        Self::BOUNDS.iter().map(|&(_, lo, hi)| (lo, hi)).collect()
    }
}

/// Every gain finite and `> 0`; the error names the first that is not.
pub fn check_positive_gains(names: &[&'static str], values: &[f64]) -> Result<(), Error> {
    for (name, &value) in names.iter().zip(values) {
        check(name, value, "a finite gain > 0", |v| {
            v.is_finite() && v > 0.0
        })?;
    }
    Ok(())
}

/// `x` as an array of `N` gains, or an [`Error::Size`] naming `what`.
pub fn gain_array<const N: usize>(what: &'static str, x: &[f64]) -> Result<[f64; N], Error> {
    x.try_into().map_err(|_| Error::Size {
        what,
        got: x.len(),
        expected: N,
    })
}

/// For a gains struct of `f64` fields with `DEFAULT` and `BOUNDS` consts: the array form
/// (`NAMES`, `to_array`, `from_array`), `Default`, and [`Gains`]. `validate = path` replaces
/// the default positivity check.
macro_rules! gains {
    ($ty:ident, $what:literal, [$($field:ident),+ $(,)?] $(, validate = $validate:path)?) => {
        impl $ty {
            /// Number of gains.
            pub const LEN: usize = [$(stringify!($field)),+].len();

            /// Names in the order of `to_array`.
            pub const NAMES: [&'static str; Self::LEN] = [$(stringify!($field)),+];

            /// The gains in [`Self::NAMES`] order.
            pub fn to_array(&self) -> [f64; Self::LEN] {
                [$(self.$field),+]
            }

            /// Inverse of `to_array`.
            pub fn from_array([$($field),+]: [f64; Self::LEN]) -> Self {
                Self { $($field),+ }
            }
        }

        impl Default for $ty {
            fn default() -> Self {
                Self::DEFAULT
            }
        }

        impl $crate::control::Gains for $ty {
            const WHAT: &'static str = $what;
            const NAMES: &'static [&'static str] = &<$ty>::NAMES;
            const BOUNDS: &'static [(&'static str, f64, f64)] = &<$ty>::BOUNDS;

            fn to_vec(&self) -> Vec<f64> {
                self.to_array().to_vec()
            }

            fn from_slice(x: &[f64]) -> Result<Self, $crate::Error> {
                Ok(Self::from_array($crate::control::gain_array($what, x)?))
            }

            $(
                fn validate(&self) -> Result<(), $crate::Error> {
                    $validate(self)
                }
            )?
        }
    };
}

pub(crate) use gains;
