//! Reading `kernel.b`: a number or the string `"auto"`, with an error that says so
//! (serde's untagged enums only say that no variant matched).

use super::spec::{AutoTag, SmoothingSpec};
use serde::de::{self, Visitor};
use std::fmt;

/// Visitor of [`SmoothingSpec`].
pub struct SmoothingVisitor;

impl<'de> Visitor<'de> for SmoothingVisitor {
    type Value = SmoothingSpec;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number (b/dx) or \"auto\"")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<SmoothingSpec, E> {
        Ok(SmoothingSpec::Ratio(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<SmoothingSpec, E> {
        Ok(SmoothingSpec::Ratio(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<SmoothingSpec, E> {
        Ok(SmoothingSpec::Ratio(v as f64))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<SmoothingSpec, E> {
        if v == "auto" {
            Ok(SmoothingSpec::Auto(AutoTag::Auto))
        } else {
            Err(E::custom(format!(
                "expected a number (b/dx) or \"auto\", got the string \"{}\"",
                v.escape_debug()
            )))
        }
    }
}
