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

/// A number for a message: Rust's shortest round-trip text (`{}`), or its `{:e}` form where
/// that is long (`1e300`, not 301 digits; `1e-300`, not 302 characters).
pub fn echo_f64(x: f64) -> String {
    let plain = x.to_string();
    if plain.len() <= 24 {
        plain
    } else {
        format!("{x:e}")
    }
}

/// Entries of a list echoed in a message: at most this many, then how many more.
pub const MAX_ECHO_ENTRIES: usize = 12;

/// Items for a message, joined by ", ": the first [`MAX_ECHO_ENTRIES`], then "… and N more".
pub fn echo_list(items: &[String]) -> String {
    let mut shown = items
        .iter()
        .take(MAX_ECHO_ENTRIES)
        .cloned()
        .collect::<Vec<_>>();
    if items.len() > MAX_ECHO_ENTRIES {
        shown.push(format!("… and {} more", items.len() - MAX_ECHO_ENTRIES));
    }
    shown.join(", ")
}

/// Ascending indices for a message: runs of three or more as ranges (`4-99999`), through
/// [`echo_list`]; 100 000 missing shards stay one short line.
pub fn echo_indices(ix: &[usize]) -> String {
    let mut items = Vec::new();
    let mut i = 0;
    while i < ix.len() {
        let mut j = i;
        while j + 1 < ix.len() && ix[j + 1] == ix[j] + 1 {
            j += 1;
        }
        if j - i >= 2 {
            items.push(format!("{}-{}", ix[i], ix[j]));
        } else {
            items.extend(ix[i..=j].iter().map(|k| k.to_string()));
        }
        i = j + 1;
    }
    echo_list(&items)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_lists_are_echoed_short() {
        assert_eq!(echo_f64(1e300), "1e300");
        assert_eq!(echo_f64(-1e-300), "-1e-300");
        assert_eq!(echo_f64(1.884955592153876e303), "1.884955592153876e303");
        // What `{}` writes short stays as it is.
        for x in [2.5e-5, 1416.6666666666665, 0.1, -3.0, 1e20] {
            assert_eq!(echo_f64(x), x.to_string());
        }
        for x in [1e300, 1e-300, 123456789.123e200] {
            assert_eq!(echo_f64(x).parse::<f64>(), Ok(x), "round-trips");
        }
        assert_eq!(echo_indices(&[1, 2]), "1, 2");
        assert_eq!(echo_indices(&[0, 2, 3, 4, 9]), "0, 2-4, 9");
        let all: Vec<usize> = (1..100_000).collect();
        assert_eq!(echo_indices(&all), "1-99999");
        let odd: Vec<usize> = (0..1000).map(|k| 2 * k + 1).collect();
        let text = echo_indices(&odd);
        assert!(
            text.len() < 120 && text.ends_with("… and 988 more"),
            "{text}"
        );
    }
}
