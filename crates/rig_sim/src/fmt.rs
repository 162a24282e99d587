//! Numbers and echoed input in messages, in a short, bounded form. The one implementation:
//! `rig_loop::fmt::number` and the application's messages use these.

use std::borrow::Cow;

/// `x` as Rust's shortest round-trip decimal, in scientific notation where the decimal
/// would be long: for `|x| >= 1e16` and `0 < |x| < 1e-6` (`{}` prints `1e300` as 301 digits,
/// `5e-324` as 326 characters). `number(1e300)` is `1e300`, `number(0.25)` is `0.25`,
/// `number(1.5e-7)` is `1.5e-7`.
pub fn number(x: f64) -> String {
    let magnitude = x.abs();
    if (magnitude >= 1e16 && magnitude.is_finite()) || (magnitude > 0.0 && magnitude < 1e-6) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Longest piece of a user's input that a message repeats (characters).
pub const ECHO_MAX_CHARS: usize = 200;

/// `text` cut to its first `max_chars` characters, with `…` where it was cut.
pub fn cut(text: &str, max_chars: usize) -> Cow<'_, str> {
    match text.char_indices().nth(max_chars) {
        Some((end, _)) => Cow::Owned(format!("{}…", &text[..end])),
        None => Cow::Borrowed(text),
    }
}

/// A TOML parser's error on `text`, bounded: the position, at most [`ECHO_MAX_CHARS`]
/// characters of the offending line around it (`…` where the line was cut) with a caret
/// under the spot, and the parser's message cut to [`ECHO_MAX_CHARS`] characters (it may
/// quote a key or a value). `toml`'s own `Display` repeats the whole line, however long.
pub fn toml_error(text: &str, error: &toml::de::Error) -> String {
    let message = cut(error.message().trim_end(), ECHO_MAX_CHARS);
    let Some(span) = error.span() else {
        return message.into_owned();
    };
    let start = floor_char_boundary(text, span.start.min(text.len()));
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line_no = text[..line_start].matches('\n').count() + 1;
    let line = text[line_start..line_end].trim_end_matches('\r');
    let column = text[line_start..start].chars().count();
    // a window of the line around the column
    let half = ECHO_MAX_CHARS / 2;
    let first = column.saturating_sub(half);
    let window: String = line.chars().skip(first).take(ECHO_MAX_CHARS).collect();
    let before = if first > 0 { "…" } else { "" };
    let after = if line.chars().count() > first + ECHO_MAX_CHARS {
        "…"
    } else {
        ""
    };
    let span_chars = text[start..floor_char_boundary(text, span.end.clamp(start, line_end))]
        .chars()
        .count();
    let caret_at = column - first + before.chars().count();
    let carets = span_chars.clamp(
        1,
        (window.chars().count() + 1).saturating_sub(caret_at).max(1),
    );
    let gutter = " ".repeat(line_no.to_string().len());
    format!(
        "TOML parse error at line {line_no}, column {}\n{gutter} |\n{line_no} | {before}{window}{after}\n{gutter} | {}{}\n{message}",
        column + 1,
        " ".repeat(caret_at),
        "^".repeat(carets),
    )
}

/// The largest char boundary of `text` at or below `i`.
fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_stay_short() {
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(150.0), "150");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(5e-324), "5e-324");
        assert_eq!(number(-1e300), "-1e300");
        assert_eq!(number(1e-5), "0.00001");
        assert_eq!(number(0.1 + 0.2), "0.30000000000000004");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(number(f64::INFINITY), "inf");
    }

    #[test]
    fn cut_keeps_short_text_and_marks_the_cut() {
        assert_eq!(cut("abc", 3), "abc");
        assert_eq!(cut("abcd", 3), "abc…");
        assert_eq!(cut("ééé", 2), "éé…");
    }

    fn parse_error(text: &str) -> String {
        let err = toml::from_str::<toml::Table>(text).unwrap_err();
        toml_error(text, &err)
    }

    #[test]
    fn the_parsers_echo_is_bounded() {
        let short = parse_error("a = 1\nb = 2 x\n");
        assert!(
            short.starts_with("TOML parse error at line 2, column 5"),
            "{short}"
        );
        assert!(short.contains("2 | b = 2 x\n  |     ^^^\n"), "{short}");
        let long = format!("x = 1 {}\n", "9".repeat(1_000_000));
        let msg = parse_error(&long);
        assert!(msg.len() < 700, "{} bytes", msg.len());
        assert!(msg.contains("1 | x = 1 999") && msg.contains("…"), "{msg}");
        let far = format!("x = \"{}\" y\n", "é".repeat(100_000));
        let msg = parse_error(&far);
        assert!(
            msg.len() < 1200 && msg.contains("…é") && msg.contains("\" y"),
            "{msg}"
        );
        let caret = msg.lines().nth(3).unwrap();
        let echoed = msg.lines().nth(2).unwrap();
        let at = caret.chars().position(|c| c == '^').unwrap();
        assert_eq!(echoed.chars().nth(at), Some('y'), "{msg}");
    }
}
