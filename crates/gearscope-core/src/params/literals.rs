//! Parameter values as written: numbers an f64 cannot hold are refused, and what is echoed
//! back in a message is cut to a readable length.

use super::ParamError;

/// Longest value echoed in a message [characters]: a huge input is cut, not printed whole.
pub(super) const MAX_ECHO_CHARS: usize = 120;

/// `text` cut to [`MAX_ECHO_CHARS`] for a message.
pub(super) fn clip(text: &str) -> String {
    if text.chars().count() <= MAX_ECHO_CHARS {
        return text.to_string();
    }
    let cut: String = text.chars().take(MAX_ECHO_CHARS).collect();
    format!("{cut}… ({} characters)", text.chars().count())
}

/// Parses a number as written, refusing what an f64 cannot hold: a literal that overflows to
/// ±inf, or one with a non-zero digit that underflows to 0 (`1e-400` is not 0 unless it is
/// written 0).
pub fn parse_f64_exact(raw: &str) -> Result<f64, &'static str> {
    let t = raw.trim().replace('_', "");
    let x: f64 = t.parse().map_err(|_| "not a number")?;
    let is_literal_inf = {
        let l = t.trim_start_matches(['+', '-']).to_ascii_lowercase();
        l == "inf" || l == "infinity"
    };
    if x.is_infinite() && !is_literal_inf {
        return Err("too large for a 64-bit float (it overflows to infinity)");
    }
    if x == 0.0 {
        let mantissa = t.split(['e', 'E']).next().unwrap_or("");
        if mantissa.chars().any(|c| c.is_ascii_digit() && c != '0') {
            return Err("too small for a 64-bit float (it underflows to 0; write 0 for zero)");
        }
    }
    Ok(x)
}

/// A parser message with every line cut to [`MAX_ECHO_CHARS`] (it quotes the offending line).
pub(super) fn clip_lines(text: &str) -> String {
    text.lines().map(clip).collect::<Vec<_>>().join("\n")
}

/// Refuses float literals of a parameter file that an f64 cannot hold (the TOML reader turns
/// `1e-400` into 0 and gives no way to tell): every `key = number` line is read as written.
pub(super) fn check_float_literals(text: &str) -> Result<(), ParamError> {
    let mut section = String::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            section = name.trim().to_string();
            continue;
        }
        let Some((key, value)) = line.split_once('=') else {
            continue;
        };
        let value = value.trim();
        // An inline table `gear = { z1 = 50, rho1 = 1e-5 }`: each of its pairs.
        if let Some(inner) = value
            .strip_prefix('{')
            .and_then(|v| v.trim_end().strip_suffix('}'))
        {
            for pair in inner.split(',') {
                if let Some((k, v)) = pair.split_once('=') {
                    check_literal(&format!("{}.{}", key.trim(), k.trim()), v.trim())?;
                }
            }
            continue;
        }
        check_literal(&format!("{section}.{}", key.trim()), value)?;
    }
    Ok(())
}

/// One `key = value` of a file: a number literal an f64 cannot hold is refused.
fn check_literal(key: &str, value: &str) -> Result<(), ParamError> {
    let numeric = value
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_digit() || c == '+' || c == '-' || c == '.');
    if !numeric
        || !value
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "+-._".contains(c))
    {
        return Ok(());
    }
    match parse_f64_exact(value) {
        Err(why) if why != "not a number" => Err(ParamError::OutOfRange {
            key: clip(key),
            value: clip(value),
            allowed: format!("a number a 64-bit float can hold: this one is {why}"),
        }),
        _ => Ok(()),
    }
}
