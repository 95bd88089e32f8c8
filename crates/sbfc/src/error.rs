//! The library's error type: every check of a number says which field, what was expected and
//! what was found.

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
