//! Checked scenario values: each type validates itself while it is read, so an error carries
//! the file's line and column and says what was expected.

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;

macro_rules! number {
    ($(#[$doc:meta])* $name:ident, $expected:literal, $ok:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Serialize)]
        #[serde(transparent)]
        pub struct $name(pub f64);

        impl $name {
            /// `Some` if `v` is allowed.
            pub fn new(v: f64) -> Option<Self> {
                let ok: fn(f64) -> bool = $ok;
                ok(v).then_some(Self(v))
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let v = f64::deserialize(d)?;
                Self::new(v).ok_or_else(|| {
                    de::Error::custom(format!("expected {}, got {}", $expected, v))
                })
            }
        }
    };
}

number!(
    /// Any finite number.
    Finite, "a finite number", |v| v.is_finite()
);
number!(
    /// A finite number `> 0`.
    Positive, "a finite number > 0", |v| v.is_finite() && v > 0.0
);
number!(
    /// A finite number `≥ 0`.
    NonNegative, "a finite number ≥ 0", |v| v.is_finite() && v >= 0.0
);
number!(
    /// A fraction in `[0, 1)`.
    Fraction, "a fraction in [0, 1)", |v| (0.0..1.0).contains(&v)
);
number!(
    /// A fraction in `[0, 1]`.
    Share, "a fraction in [0, 1]", |v| (0.0..=1.0).contains(&v)
);
number!(
    /// A finite factor `> 1`, or `0` for "never".
    FactorOrZero, "a factor > 1, or 0 for never", |v| v == 0.0 || (v.is_finite() && v > 1.0)
);
number!(
    /// A finite factor `> 1`.
    Factor, "a finite factor > 1", |v| v.is_finite() && v > 1.0
);
number!(
    /// A finite factor `≥ 1`.
    AtLeastOne, "a finite factor ≥ 1", |v| v.is_finite() && v >= 1.0
);
number!(
    /// A fault level `ε_max ∈ [0, 1)` (Remark 1).
    FaultLevel,
    "0 ≤ epsilon_max < 1 (Remark 1: ε = 1 means the joint cannot be controlled)",
    |v| (0.0..1.0).contains(&v)
);

/// A number or `"auto"`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AutoOr {
    Auto,
    Value(f64),
}

impl Serialize for AutoOr {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Auto => s.serialize_str("auto"),
            Self::Value(v) => s.serialize_f64(*v),
        }
    }
}

impl<'de> Deserialize<'de> for AutoOr {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = AutoOr;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"auto\" or a finite number > 0")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<AutoOr, E> {
                if s == "auto" {
                    Ok(AutoOr::Auto)
                } else {
                    Err(E::custom(format!(
                        "expected \"auto\" or a finite number > 0, got \"{s}\""
                    )))
                }
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<AutoOr, E> {
                Positive::new(v).map(|p| AutoOr::Value(p.0)).ok_or_else(|| {
                    E::custom(format!("expected \"auto\" or a finite number > 0, got {v}"))
                })
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<AutoOr, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<AutoOr, E> {
                self.visit_f64(v as f64)
            }
        }
        d.deserialize_any(V)
    }
}

/// One finite number for every joint, or one list with an entry per joint.
#[derive(Clone, Debug, PartialEq)]
pub enum PerJoint {
    All(f64),
    Each(Vec<f64>),
}

impl PerJoint {
    /// The value for each of `n` joints; `Err(len)` if a list has the wrong length.
    pub fn expand(&self, n: usize) -> Result<Vec<f64>, usize> {
        match self {
            Self::All(v) => Ok(vec![*v; n]),
            Self::Each(v) if v.len() == n => Ok(v.clone()),
            Self::Each(v) => Err(v.len()),
        }
    }
}

impl Serialize for PerJoint {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::All(v) => s.serialize_f64(*v),
            Self::Each(v) => v.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for PerJoint {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NumberOrList {
            expecting: "a finite number or a list of finite numbers, one per joint",
            number: |v| {
                Finite::new(v)
                    .map(|v| PerJoint::All(v.0))
                    .ok_or_else(|| format!("expected a finite number, got {v}"))
            },
            list: |v| Ok(PerJoint::Each(v)),
        })
    }
}

/// Reads a number or a list of finite numbers (keys that take one value for every joint or
/// a list), then `number` or `list` makes the value; their errors are the key's errors.
struct NumberOrList<T> {
    expecting: &'static str,
    number: fn(f64) -> Result<T, String>,
    list: fn(Vec<f64>) -> Result<T, String>,
}

impl<'de, T> Visitor<'de> for NumberOrList<T> {
    type Value = T;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.expecting)
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<T, E> {
        (self.number)(v).map_err(E::custom)
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<T, E> {
        self.visit_f64(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<T, E> {
        self.visit_f64(v as f64)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<T, A::Error> {
        let mut out = Vec::new();
        while let Some(v) = seq.next_element::<Finite>()? {
            out.push(v.0);
        }
        (self.list)(out).map_err(de::Error::custom)
    }
}

/// A list of exactly `N` values: serde reads `[T; N]` from the first `N` elements and drops
/// the rest silently, so every fixed-length key of a scenario reads through this instead.
struct Exact<T, const N: usize>([T; N]);

impl<'de, T: de::DeserializeOwned, const N: usize> Deserialize<'de> for Exact<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // The length first: `[0.1, 0.5, -99]` for two numbers is a list of the wrong length,
        // whatever its third number.
        let v = toml::Value::deserialize(d)?;
        if let Some(len) = v.as_array().map(Vec::len)
            && len != N
        {
            return Err(wrong_length::<D::Error, N>(len));
        }
        let v = Vec::<T>::deserialize(v).map_err(|e| de::Error::custom(e.message()))?;
        let len = v.len();
        <[T; N]>::try_from(v)
            .map(Exact)
            .map_err(|_| wrong_length::<D::Error, N>(len))
    }
}

fn wrong_length<E: de::Error, const N: usize>(len: usize) -> E {
    E::custom(format!("expected a list of {N} numbers, got {len}"))
}

/// `#[serde(deserialize_with)]` of a fixed-length key: `[T; N]`, a list of any other length
/// refused.
pub(crate) fn exact<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: de::DeserializeOwned,
{
    Exact::deserialize(d).map(|e| e.0)
}

/// [`exact`] for an optional key.
pub(crate) fn exact_option<'de, D, T, const N: usize>(d: D) -> Result<Option<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: de::DeserializeOwned,
{
    exact(d).map(Some)
}

/// [`exact`] for every value of a table (`[tune.bounds]`).
pub(crate) fn exact_values<'de, D, T, const N: usize>(
    d: D,
) -> Result<std::collections::BTreeMap<String, [T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: de::DeserializeOwned,
{
    let m = std::collections::BTreeMap::<String, Exact<T, N>>::deserialize(d)?;
    Ok(m.into_iter().map(|(k, v)| (k, v.0)).collect())
}

/// A joint, by 1-based index or by name.
#[derive(Clone, Debug, PartialEq)]
pub enum JointRef {
    Index(usize),
    Name(String),
}

impl fmt::Display for JointRef {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Self::Index(i) => write!(f, "{i}"),
            Self::Name(n) => write!(f, "\"{n}\""),
        }
    }
}

impl Serialize for JointRef {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Index(i) => s.serialize_u64(*i as u64),
            Self::Name(n) => s.serialize_str(n),
        }
    }
}

impl<'de> Deserialize<'de> for JointRef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = JointRef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a joint number ≥ 1 or a joint name")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<JointRef, E> {
                if v >= 1 {
                    Ok(JointRef::Index(v as usize))
                } else {
                    Err(E::custom(format!(
                        "expected a joint number ≥ 1 (joints count from 1) or a joint name, got {v}"
                    )))
                }
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<JointRef, E> {
                self.visit_i64(v as i64)
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<JointRef, E> {
                Ok(JointRef::Name(s.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

/// The reference frequency: `"pi/4"`, `"1/(4pi)"` (the two readings of the paper's
/// `sin(t/4π)`, docs/task.md D12) or a number in rad/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OmegaValue(pub sbfc::reference::Omega);

impl Serialize for OmegaValue {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use sbfc::reference::Omega;
        match self.0 {
            Omega::PiOver4 => s.serialize_str("pi/4"),
            Omega::OneOver4Pi => s.serialize_str("1/(4pi)"),
            Omega::Value(v) => s.serialize_f64(v),
        }
    }
}

impl<'de> Deserialize<'de> for OmegaValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use sbfc::reference::Omega;
        struct V;
        impl Visitor<'_> for V {
            type Value = OmegaValue;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"pi/4\", \"1/(4pi)\" or a finite frequency ≥ 0 (rad/s)")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<OmegaValue, E> {
                match s {
                    "pi/4" => Ok(OmegaValue(Omega::PiOver4)),
                    "1/(4pi)" => Ok(OmegaValue(Omega::OneOver4Pi)),
                    _ => Err(E::custom(format!(
                        "expected \"pi/4\", \"1/(4pi)\" or a number (rad/s), got \"{s}\""
                    ))),
                }
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<OmegaValue, E> {
                NonNegative::new(v)
                    .map(|v| OmegaValue(Omega::Value(v.0)))
                    .ok_or_else(|| {
                        E::custom(format!(
                            "expected \"pi/4\", \"1/(4pi)\" or a finite frequency ≥ 0, got {v}"
                        ))
                    })
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<OmegaValue, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<OmegaValue, E> {
                self.visit_f64(v as f64)
            }
        }
        d.deserialize_any(V)
    }
}

/// `[robot] gravity`: a magnitude `g ≥ 0` (m/s²) along the model's "down" (−y for the planar
/// two-link presets, −z for URDF robots), or a vector `[x, y, z]` (m/s², URDF robots only, in
/// the root link's frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GravityValue {
    Magnitude(f64),
    Vector([f64; 3]),
}

impl Serialize for GravityValue {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Magnitude(g) => s.serialize_f64(*g),
            Self::Vector(v) => v.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for GravityValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        const EXPECTED: &str =
            "a magnitude ≥ 0 (m/s², downwards) or a vector [x, y, z] of finite numbers (m/s²)";
        d.deserialize_any(NumberOrList {
            expecting: EXPECTED,
            number: |v| {
                NonNegative::new(v)
                    .map(|g| GravityValue::Magnitude(g.0))
                    .ok_or_else(|| format!("expected {EXPECTED}, got {v}"))
            },
            list: |out| {
                <[f64; 3]>::try_from(out.as_slice())
                    .map(GravityValue::Vector)
                    .map_err(|_| {
                        format!(
                            "expected a vector [x, y, z] of 3 numbers, got {} numbers",
                            out.len()
                        )
                    })
            },
        })
    }
}

/// A closed set of names in a scenario file, as an enum: `Display`, `FromStr` and serde with
/// the names as written, and an error that lists the names allowed.
macro_rules! names {
    ($(#[$meta:meta])* $ty:ident, $what:literal, { $($(#[$vmeta:meta])* $variant:ident => $name:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $ty {
            $($(#[$vmeta])* $variant),+
        }

        impl $ty {
            /// Every name, in the order the docs list them.
            pub const ALL: &'static [$ty] = &[$($ty::$variant),+];

            /// The name as written in a scenario file.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $ty {
            type Err = String;

            fn from_str(s: &str) -> Result<Self, String> {
                Self::ALL.iter().copied().find(|v| v.name() == s).ok_or_else(|| {
                    let names: Vec<String> = Self::ALL.iter().map(|v| format!("\"{v}\"")).collect();
                    format!("unknown {} \"{s}\", expected one of {}", $what, names.join(", "))
                })
            }
        }

        impl serde::Serialize for $ty {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.name())
            }
        }

        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let s = String::deserialize(d)?;
                s.parse().map_err(serde::de::Error::custom)
            }
        }
    };
}

pub(crate) use names;
