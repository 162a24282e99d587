//! How a real (`f64`) field is written in a JSON message, and how to read it back exactly.
//!
//! * A **finite** real is a JSON number in Rust's shortest round-trip form (what
//!   `serde_json` writes); parsed with `serde_json`'s `float_roundtrip` feature (enabled by
//!   this crate) it gives back the same bits, `-0.0` and subnormals included.
//! * A **non-finite** real (NaN of any payload, `+inf`, `-inf`), which JSON cannot hold, is
//!   left out of the message, and the message carries an object [`NONFINITE_KEY`] mapping
//!   the field's name to its IEEE-754 bits as `"0x"` and 16 lowercase hex digits:
//!
//!   ```json
//!   {"tick": 301, "time_s": 0.301, "delivered": true, "in_tick": 301, "in_upper_counts": 21488,
//!    "in_lower_counts": 26137, "in_brake_request": true,
//!    "nonfinite": {"in_true_mu": "0x7ff8000000000000"}}
//!   ```
//!
//!   The object is present only when at least one real of the message is not finite. Each
//!   channel's schema declares it and requires every real to be either a number or an entry
//!   of it, never both.
//!
//! Why the field is absent rather than `null`: Foxglove reads a JSON schema's `"type"` as one
//! string (`"number"`) and refuses a channel whose field allows `["number", "null"]`, while a
//! `"type": "number"` field rejects `null` under any validator. An absent field validates, and
//! Foxglove plots it as a gap, as it would a `null`.

/// The key of the per-message object that holds the bits of the non-finite reals.
pub const NONFINITE_KEY: &str = "nonfinite";

/// The regular expression (JSON schema `pattern`) of an entry of [`NONFINITE_KEY`].
pub const BITS_PATTERN: &str = "^0x[0-9a-f]{16}$";

/// Why a real could not be read back from a message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FieldError {
    /// The message is not a JSON object.
    #[error("the message is not a JSON object")]
    NotAnObject,
    /// Neither the field nor an entry of `nonfinite` for it is present.
    #[error("field '{0}' is missing (neither a number nor an entry of 'nonfinite')")]
    Missing(String),
    /// The field holds something other than a JSON number.
    #[error("field '{0}' is not a number")]
    NotANumber(String),
    /// The field's `nonfinite` entry is not `"0x"` and 16 hex digits.
    #[error("field '{field}' has malformed bits '{bits}' in 'nonfinite'")]
    BadBits {
        /// The field.
        field: String,
        /// What the entry held.
        bits: String,
    },
}

/// The `nonfinite` entry of `value`: `"0x"` and its 16 hex digits.
pub fn bits_string(value: f64) -> impl core::fmt::Display {
    BitsDisplay(value.to_bits())
}

struct BitsDisplay(u64);

impl core::fmt::Display for BitsDisplay {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "0x{:016x}", self.0)
    }
}

/// The real field `field` of a decoded message, exactly as the run had it: the number, or
/// the value whose bits the message's [`NONFINITE_KEY`] object holds.
///
/// # Errors
/// [`FieldError`] when the message is not an object, the field is missing from both places,
/// holds a non-number, or its bits are malformed.
pub fn decode_real(message: &serde_json::Value, field: &str) -> Result<f64, FieldError> {
    let object = message.as_object().ok_or(FieldError::NotAnObject)?;
    match object.get(field) {
        Some(serde_json::Value::Number(n)) => n
            .as_f64()
            .ok_or_else(|| FieldError::NotANumber(field.into())),
        Some(serde_json::Value::Null) | None => {
            let entry = object
                .get(NONFINITE_KEY)
                .and_then(|n| n.get(field))
                .ok_or_else(|| FieldError::Missing(field.into()))?;
            let text = entry.as_str().unwrap_or_default();
            parse_bits(text).ok_or_else(|| FieldError::BadBits {
                field: field.into(),
                bits: entry.to_string(),
            })
        }
        Some(_) => Err(FieldError::NotANumber(field.into())),
    }
}

fn parse_bits(text: &str) -> Option<f64> {
    let hex = text.strip_prefix("0x")?;
    let valid = hex.len() == 16 && hex.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'));
    valid
        .then(|| u64::from_str_radix(hex, 16).ok())
        .flatten()
        .map(f64::from_bits)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn numbers_and_bits_read_back() {
        let m = json!({"a": 0.1, "b": -0.0, "nonfinite": {"c": "0x7ff8000000000001"}});
        assert_eq!(decode_real(&m, "a").unwrap().to_bits(), 0.1f64.to_bits());
        assert_eq!(decode_real(&m, "b").unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(
            decode_real(&m, "c").unwrap().to_bits(),
            0x7ff8_0000_0000_0001
        );
        assert_eq!(
            bits_string(f64::NEG_INFINITY).to_string(),
            "0xfff0000000000000"
        );
        assert_eq!(decode_real(&m, "d"), Err(FieldError::Missing("d".into())));
        let bad = json!({"nonfinite": {"x": "0x7FF8000000000000"}, "y": true});
        assert!(matches!(
            decode_real(&bad, "x"),
            Err(FieldError::BadBits { .. })
        ));
        assert_eq!(
            decode_real(&bad, "y"),
            Err(FieldError::NotANumber("y".into()))
        );
        assert_eq!(decode_real(&json!(1), "y"), Err(FieldError::NotAnObject));
    }
}
