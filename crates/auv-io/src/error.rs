//! The one error type for bad input: a file (or a command-line flag), a key, a reason.

use std::fmt;

/// Input that cannot be used, naming where it came from, the key and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct InputError {
    /// The file path, preset or flag that held the input.
    pub source_name: String,
    /// The key (dotted for nested tables, e.g. `current.period_s`), when one is known.
    pub key: Option<String>,
    /// Why it is rejected.
    pub reason: String,
}

impl InputError {
    /// An error about `key` in `source_name`.
    pub fn key(source_name: &str, key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            source_name: source_name.to_string(),
            key: Some(key.into()),
            reason: reason.into(),
        }
    }
    /// An error about the whole of `source_name`.
    pub fn file(source_name: &str, reason: impl Into<String>) -> Self {
        Self {
            source_name: source_name.to_string(),
            key: None,
            reason: reason.into(),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.key {
            Some(k) => write!(f, "{}: key `{}`: {}", self.source_name, k, self.reason),
            None => write!(f, "{}: {}", self.source_name, self.reason),
        }
    }
}
