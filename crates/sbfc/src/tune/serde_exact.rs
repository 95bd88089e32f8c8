//! Exact, format-independent serde for `f64` in checkpoints.
//!
//! Every float is written as its shortest round-trip decimal string (Rust's `{:?}`: `"0.1"`,
//! `"1e-300"`, `"inf"`, `"NaN"`) and read back with `str::parse`, which is correctly rounded.
//! This keeps a resumed run bit-identical whatever the serde format: JSON has no `inf` (serde_json
//! would write `null`), and serde_json parses numbers exactly only with its `float_roundtrip`
//! feature.

use serde::{Deserialize, Deserializer, Serializer, de::Error as _};

/// `f64` ↔ exact string.
pub(crate) mod scalar {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format!("{v:?}"))
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        let text = String::deserialize(d)?;
        text.parse::<f64>()
            .map_err(|e| D::Error::custom(format!("bad float {text:?}: {e}")))
    }
}

/// `Vec<f64>` ↔ sequence of exact strings.
pub(crate) mod vec {
    use super::*;
    use serde::ser::SerializeSeq;

    pub(crate) fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(v.len()))?;
        for x in v {
            seq.serialize_element(&format!("{x:?}"))?;
        }
        seq.end()
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let texts = Vec::<String>::deserialize(d)?;
        texts
            .iter()
            .map(|t| {
                t.parse::<f64>()
                    .map_err(|e| D::Error::custom(format!("bad float {t:?}: {e}")))
            })
            .collect()
    }
}
