//! Reading the decimal numbers of a `MOTION` section fast, with the exact result of
//! `str::parse::<f64>`.
//!
//! Motion capture values have few digits (`-0.53398`, `5.1072e-06`). For those, the digits fit
//! a `u64` below 2^53 and the power of ten is at most 10^22, both exact in `f64`, so a single
//! multiplication or division rounds correctly (Clinger's fast path). Anything else — more
//! digits, bigger exponents, `nan`, malformed words — is left to the caller's `std` fallback.

/// Powers of ten exact in `f64`.
const POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Reads the number that starts at `bytes[start]` and ends at the next ASCII whitespace or the
/// end of `bytes`. Returns the value and the end offset, or `None` when the word is not a
/// plain decimal the fast path can convert exactly.
pub(crate) fn parse_decimal(bytes: &[u8], start: usize) -> Option<(f64, usize)> {
    let mut pos = start;
    let negative = match bytes.get(pos) {
        Some(b'-') => {
            pos += 1;
            true
        }
        Some(b'+') => {
            pos += 1;
            false
        }
        _ => false,
    };
    let mut mantissa: u64 = 0;
    let mut digits = 0;
    let mut exponent: i32 = 0;
    // Wrapping: a word of more than 19 digits (the writer's `1e300` in fixed notation) is
    // refused below, so a wrapped mantissa is never used; plain `*` panics in debug builds.
    while let Some(digit) = digit_at(bytes, pos) {
        mantissa = mantissa.wrapping_mul(10).wrapping_add(digit);
        digits += 1;
        pos += 1;
    }
    if bytes.get(pos) == Some(&b'.') {
        pos += 1;
        while let Some(digit) = digit_at(bytes, pos) {
            mantissa = mantissa.wrapping_mul(10).wrapping_add(digit);
            digits += 1;
            exponent -= 1;
            pos += 1;
        }
    }
    // 19 digits cannot overflow a u64; more go to the exact fallback.
    if digits == 0 || digits > 19 {
        return None;
    }
    if matches!(bytes.get(pos), Some(b'e' | b'E')) {
        pos += 1;
        let exponent_negative = match bytes.get(pos) {
            Some(b'-') => {
                pos += 1;
                true
            }
            Some(b'+') => {
                pos += 1;
                false
            }
            _ => false,
        };
        let mut written: i32 = 0;
        let exponent_start = pos;
        while let Some(digit) = digit_at(bytes, pos) {
            written = written * 10 + digit as i32;
            pos += 1;
            if pos - exponent_start > 4 {
                return None;
            }
        }
        if pos == exponent_start {
            return None;
        }
        exponent += if exponent_negative { -written } else { written };
    }
    if bytes.get(pos).is_some_and(|b| !b.is_ascii_whitespace()) {
        return None;
    }
    if mantissa > 1 << 53 {
        return None;
    }
    let scale = *POWERS_OF_TEN.get(exponent.unsigned_abs() as usize)?;
    let magnitude = if exponent < 0 {
        mantissa as f64 / scale
    } else {
        mantissa as f64 * scale
    };
    Some((if negative { -magnitude } else { magnitude }, pos))
}

fn digit_at(bytes: &[u8], pos: usize) -> Option<u64> {
    match bytes.get(pos) {
        Some(&byte @ b'0'..=b'9') => Some(u64::from(byte - b'0')),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The fast path, when it answers, answers exactly what `std` does, and consumes the
    /// whole word.
    fn assert_agrees_with_std(word: &str) {
        if let Some((value, end)) = parse_decimal(word.as_bytes(), 0) {
            let expected: f64 = word.parse().unwrap();
            assert_eq!(value.to_bits(), expected.to_bits(), "{word}");
            assert_eq!(end, word.len(), "{word}");
        }
    }

    #[test]
    fn reads_the_flavours_of_the_shared_files() {
        let cases = [
            ("0", 0.0),
            ("-0", -0.0),
            (".0083333", 0.0083333),
            ("-0.53398", -0.53398),
            ("5.1072e-06", 5.1072e-06),
            ("-3.0818e-15", -3.0818e-15),
            ("93.984", 93.984),
            ("+12.5E+2", 1250.0),
            ("17.", 17.0),
            ("-0.0000", -0.0),
        ];
        for (word, expected) in cases {
            let (value, end) = parse_decimal(word.as_bytes(), 0).unwrap();
            assert_eq!(value.to_bits(), f64::to_bits(expected), "{word}");
            assert_eq!(end, word.len());
        }
    }

    #[test]
    fn long_words_go_to_the_fallback_without_overflow() {
        // What the writer prints for 1.8e308 at 6 decimals: 309 digits before the point.
        let word = format!("{:.6}", f64::MAX);
        assert_eq!(parse_decimal(word.as_bytes(), 0), None);
        assert_eq!(parse_decimal(b"0.123456789012345678901234567890", 0), None);
    }

    #[test]
    fn stops_at_whitespace() {
        assert_eq!(parse_decimal(b"1.5 2", 0), Some((1.5, 3)));
        assert_eq!(parse_decimal(b"x -2\t", 2), Some((-2.0, 4)));
    }

    #[test]
    fn leaves_the_rest_to_the_fallback() {
        let words = [
            "",
            "-",
            ".",
            "e5",
            "1e",
            "1e-",
            "1.5.2",
            "1,5",
            "nan",
            "inf",
            "--1",
            "1x",
            "12345678901234567890",
            "9007199254740993",
            "1e23",
            "1e-400",
            "1e99999",
        ];
        for word in words {
            assert_eq!(parse_decimal(word.as_bytes(), 0), None, "{word}");
        }
    }

    proptest! {
        #[test]
        fn agrees_with_std_on_printed_floats(bits in any::<u64>(), precision in 0usize..12) {
            let value = f64::from_bits(bits);
            if value.is_finite() {
                assert_agrees_with_std(&format!("{value}"));
                assert_agrees_with_std(&format!("{value:e}"));
                assert_agrees_with_std(&format!("{value:.precision$}"));
                assert_agrees_with_std(&format!("{value:.precision$e}"));
            }
        }

        #[test]
        fn agrees_with_std_on_short_decimals(word in "[+-]?[0-9]{0,10}(\\.[0-9]{0,10})?([eE][+-]?[0-9]{1,3})?") {
            assert_agrees_with_std(&word);
        }

        #[test]
        fn takes_the_fast_path_for_motion_values(value in -1e4f64..1e4, precision in 0usize..7) {
            let word = format!("{value:.precision$}");
            prop_assert!(parse_decimal(word.as_bytes(), 0).is_some(), "{}", word);
            assert_agrees_with_std(&word);
        }
    }
}
