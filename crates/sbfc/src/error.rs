//! The library's one error type: every check of a number says which field, what was expected
//! and what was found; the errors of URDF parsing, tuning and online tuning are wrapped, and
//! an error about one joint says which.

use crate::autotune::OnlineError;
use crate::dynamics::UrdfError;
use crate::tune::TuneError;

/// An invalid setting or input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    /// A number outside its allowed range.
    #[error("`{field}` = {value}: expected {expected}")]
    Invalid {
        field: &'static str,
        expected: &'static str,
        value: f64,
    },
    /// Vectors or settings whose sizes disagree.
    #[error("`{what}` has {got} entries, expected {expected} (one per joint)")]
    Size {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    /// A model that cannot be simulated (e.g. its mass matrix is singular).
    #[error("{0}")]
    Model(String),
    /// Something about one joint (numbered from 1 in the message, 0-based in `joint`).
    #[error("joint {} (`{name}`): {source}", joint + 1)]
    Joint {
        joint: usize,
        name: String,
        source: Box<Error>,
    },
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    #[error(transparent)]
    Tune(#[from] TuneError),
    #[error(transparent)]
    Online(Box<OnlineError>),
}

impl From<OnlineError> for Error {
    fn from(e: OnlineError) -> Self {
        Self::Online(Box::new(e))
    }
}

impl Error {
    /// This error, said of joint `joint` (0-based) named `name`.
    pub fn at_joint(self, joint: usize, name: &str) -> Self {
        Self::Joint {
            joint,
            name: name.to_string(),
            source: Box::new(self),
        }
    }
}

/// `Ok` if `value` satisfies `ok`, else [`Error::Invalid`].
pub(crate) fn check(
    field: &'static str,
    value: f64,
    expected: &'static str,
    ok: impl Fn(f64) -> bool,
) -> Result<(), Error> {
    if ok(value) {
        Ok(())
    } else {
        Err(Error::Invalid {
            field,
            expected,
            value,
        })
    }
}

/// `Ok` if `got == expected`, else [`Error::Size`].
pub(crate) fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), Error> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::Size {
            what,
            got,
            expected,
        })
    }
}
