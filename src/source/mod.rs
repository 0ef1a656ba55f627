//! Source time profiles.
