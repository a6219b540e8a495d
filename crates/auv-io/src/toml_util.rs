//! Helpers shared by the TOML readers: turning `toml` errors into [`InputError`]s that name the
//! key, and checking vector lengths.

use crate::InputError;

/// Parses `text` into `T`, reporting errors with the offending key: the exact path that
/// serde was at (`serde_path_to_error`: `current.stretches[1].to_m`, inside inline tables and
/// arrays of tables too), with the field a `missing field` error names appended; for a
/// syntax error, the key of the line it is on.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    source_name: &str,
    text: &str,
) -> Result<T, InputError> {
    serde_path_to_error::deserialize(toml::de::Deserializer::new(text)).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let msg = inner.message().trim().to_string();
        if path == "." {
            return toml_error(source_name, text, &inner);
        }
        // An unknown field is in the path already; a missing one is not (the path is its
        // table).
        let mut key = path;
        let marker = "missing field `";
        if let Some(rest) = msg.find(marker).map(|i| &msg[i + marker.len()..]) {
            if let Some(end) = rest.find('`') {
                key = format!("{key}.{}", &rest[..end]);
            }
        }
        let line = inner
            .span()
            .map(|sp| text[..sp.start.min(text.len())].matches('\n').count() + 1);
        match line {
            Some(l) => InputError::key(source_name, key, format!("line {l}: {msg}")),
            None => InputError::key(source_name, key, msg),
        }
    })
}

fn toml_error(source_name: &str, text: &str, e: &toml::de::Error) -> InputError {
    let msg = e.message().trim().to_string();
    // A table header given twice: the key is the table, not a key inside it.
    if msg.contains("invalid table header") {
        if let Some(span) = e.span() {
            let start = span.start.min(text.len());
            let line_no = text[..start].matches('\n').count() + 1;
            let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
            let line = text[line_start..].lines().next().unwrap_or("").trim();
            let name = line.trim_matches(|c| c == '[' || c == ']').trim();
            if msg.contains("duplicate key") && !name.is_empty() {
                return InputError::key(
                    source_name,
                    name,
                    format!("line {line_no}: the table [{name}] is given twice; give it once"),
                );
            }
        }
    }
    // serde names missing and unknown fields in backticks: use that name as the key.
    for marker in ["missing field `", "unknown field `", "duplicate key `"] {
        if let Some(rest) = msg.find(marker).map(|i| &msg[i + marker.len()..]) {
            if let Some(end) = rest.find('`') {
                let mut key = rest[..end].to_string();
                if let Some(table) = enclosing_table(text, e.span()) {
                    key = format!("{table}.{key}");
                }
                return InputError::key(source_name, key, msg);
            }
        }
    }
    // Otherwise the span points at a value: take the key from its line.
    if let Some(span) = e.span() {
        let start = span.start.min(text.len());
        let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_no = text[..start].matches('\n').count() + 1;
        let line = text[line_start..].lines().next().unwrap_or("");
        if let Some((k, _)) = line.split_once('=') {
            let k = k.trim().trim_matches('"');
            let key = match enclosing_table(text, Some(span)) {
                Some(t) => format!("{t}.{k}"),
                None => k.to_string(),
            };
            return InputError::key(source_name, key, format!("line {line_no}: {msg}"));
        }
        return InputError::file(source_name, format!("line {line_no}: {msg}"));
    }
    InputError::file(source_name, msg)
}

/// The `[table]` header in force at `span`, if any.
fn enclosing_table(text: &str, span: Option<std::ops::Range<usize>>) -> Option<String> {
    let span = span?;
    // Up to the end of the line where the span starts (a span may start at a header).
    let start = span.start.min(text.len());
    let end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let before = &text[..end];
    before.lines().rev().find_map(|l| {
        let l = l.split('#').next().unwrap_or("").trim();
        if !l.starts_with('[') || l.contains('=') {
            return None;
        }
        let name = l.trim_matches(|c| c == '[' || c == ']').trim();
        (!name.is_empty()).then(|| name.to_string())
    })
}

/// Checks that `values` has exactly `n` elements, all finite.
pub fn fixed<const N: usize>(
    source_name: &str,
    key: &str,
    values: &[f64],
) -> Result<[f64; N], InputError> {
    if values.len() != N {
        return Err(InputError::key(
            source_name,
            key,
            format!("expected {N} numbers, got {}", values.len()),
        ));
    }
    finite_all(source_name, key, values)?;
    let mut out = [0.0; N];
    out.copy_from_slice(values);
    Ok(out)
}

/// Checks that every element is finite and within the bound of `key` (see
/// [`crate::limits`]).
pub fn finite_all(source_name: &str, key: &str, values: &[f64]) -> Result<(), InputError> {
    for (i, v) in values.iter().enumerate() {
        crate::limits::check(source_name, key, *v).map_err(|e| InputError {
            reason: format!("element {i}: {}", e.reason),
            ..e
        })?;
    }
    Ok(())
}

/// Checks that `v` is finite and within the bound of `key` (see [`crate::limits`]).
pub fn finite(source_name: &str, key: &str, v: f64) -> Result<f64, InputError> {
    crate::limits::check(source_name, key, v)
}

/// Deserializes a table already read (a section whose shape depends on one of its keys, like
/// `[current]` by its `kind`) into `T`, reporting errors with the exact key under `prefix`
/// (`current.stretches[1].to_m`), as [`parse_toml`] does for a whole file.
pub fn parse_table<T: serde::de::DeserializeOwned>(
    source_name: &str,
    prefix: &str,
    table: toml::Table,
) -> Result<T, InputError> {
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let path = e.path().to_string();
        let msg = e.inner().message().trim().to_string();
        let mut key = if path == "." {
            prefix.to_string()
        } else {
            format!("{prefix}.{path}")
        };
        let marker = "missing field `";
        if let Some(rest) = msg.find(marker).map(|i| &msg[i + marker.len()..]) {
            if let Some(end) = rest.find('`') {
                key = format!("{key}.{}", &rest[..end]);
            }
        }
        InputError::key(source_name, key, msg)
    })
}

/// A number from a TOML value read without a schema (an integer is a number too), or an error
/// naming `key`.
pub fn number(source_name: &str, key: &str, v: toml::Value) -> Result<f64, InputError> {
    match v {
        toml::Value::Float(x) => Ok(x),
        toml::Value::Integer(i) => Ok(i as f64),
        other => Err(InputError::key(
            source_name,
            key,
            format!("expected a number, got {}", other.type_str()),
        )),
    }
}
