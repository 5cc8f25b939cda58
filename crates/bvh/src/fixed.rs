//! Fixed-point number formatting, the same text as `format!("{value:.precision$}")` but several
//! times faster for the values motion files hold.
//!
//! The fast path scales by `10^precision`, rounds to an integer and prints its digits. The
//! product is rounded once, so it can only decide the wrong way when it lies within an ulp of a
//! halfway point; those values, and the ones too large for the integer, go to `std`'s exact
//! algorithm.

use std::io::Write;

/// Powers of ten that are exact in `f64`, as many as the fast path handles.
const POWERS_OF_TEN: [f64; 16] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
];

/// `"00" "01" ... "99"`: two digits per division.
const DIGIT_PAIRS: &[u8; 200] = b"\
0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// Appends `value` with `precision` decimals, exactly as `format!("{value:.precision$}")`.
pub(crate) fn push_fixed(out: &mut Vec<u8>, value: f64, precision: usize) {
    match rounded_scaled(value, precision) {
        Some(scaled) => push_digits(out, value.is_sign_negative(), scaled, precision),
        None => {
            // Writing to a Vec cannot fail.
            let _ = write!(out, "{value:.precision$}");
        }
    }
}

/// `|value| x 10^precision` rounded to the nearest integer, when the fast path is sure of it.
fn rounded_scaled(value: f64, precision: usize) -> Option<u64> {
    let scale = *POWERS_OF_TEN.get(precision)?;
    let scaled = value.abs() * scale;
    if !scaled.is_finite() || scaled >= (1u64 << 52) as f64 {
        return None;
    }
    // Truncation is the floor here, and exact: scaled is below 2^52.
    let floor = scaled as u64;
    let fraction = scaled - floor as f64;
    // The product is within half an ulp (at most scaled * EPSILON / 2) of the exact one.
    if (fraction - 0.5).abs() <= scaled * f64::EPSILON {
        return None;
    }
    Some(floor + u64::from(fraction > 0.5))
}

/// Appends `scaled / 10^precision` with `precision` decimals and a leading `-` if `negative`.
fn push_digits(out: &mut Vec<u8>, negative: bool, scaled: u64, precision: usize) {
    let divisor = 10u64.pow(precision as u32);
    let mut integer = scaled / divisor;
    let mut decimals = scaled % divisor;
    let integer_digits = integer.checked_ilog10().map_or(1, |log| log as usize + 1);
    let point = usize::from(precision > 0);
    let len = usize::from(negative) + integer_digits + point + precision;
    // At most a sign, 16 digits before the point (2^52 has 16), the point and 15 decimals.
    // Appending a fixed-size block of zeros, filling it in place from the back and cutting
    // the tail off again is faster than copying a variable-length slice.
    let start = out.len();
    out.extend_from_slice(&[b'0'; 40]);
    let text = &mut out[start..start + len];
    let mut end = len;
    let mut remaining = precision;
    while remaining >= 2 {
        let pair = 2 * (decimals % 100) as usize;
        decimals /= 100;
        text[end - 2..end].copy_from_slice(&DIGIT_PAIRS[pair..pair + 2]);
        end -= 2;
        remaining -= 2;
    }
    if remaining == 1 {
        text[end - 1] = b'0' + decimals as u8;
        end -= 1;
    }
    if point == 1 {
        text[end - 1] = b'.';
        end -= 1;
    }
    while integer >= 10 {
        let pair = 2 * (integer % 100) as usize;
        integer /= 100;
        text[end - 2..end].copy_from_slice(&DIGIT_PAIRS[pair..pair + 2]);
        end -= 2;
    }
    if end > usize::from(negative) {
        text[end - 1] = b'0' + integer as u8;
    }
    if negative {
        text[0] = b'-';
    }
    out.truncate(start + len);
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn fixed(value: f64, precision: usize) -> String {
        let mut out = Vec::new();
        push_fixed(&mut out, value, precision);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn matches_std_on_hand_picked_values() {
        let values = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            1.5,
            2.5,
            -2.5,
            0.125,
            0.0000005,
            0.0000015,
            1e-7,
            -1e-9,
            5.1072e-06,
            93.984,
            -452.225,
            1e15,
            4.5e15,
            1e300,
            -1e-300,
            123456.7890125,
            f64::MAX,
            f64::MIN_POSITIVE,
            0.1 + 0.2,
        ];
        for value in values {
            for precision in [0, 1, 2, 3, 4, 6, 9, 15, 16, 20] {
                assert_eq!(
                    fixed(value, precision),
                    format!("{value:.precision$}"),
                    "{value:e} with {precision} decimals"
                );
            }
        }
    }

    #[test]
    fn takes_the_fast_path_for_motion_values_and_not_for_ties() {
        assert_eq!(rounded_scaled(93.984, 6), Some(93_984_000));
        assert_eq!(rounded_scaled(-5.1072e-06, 6), Some(5));
        assert_eq!(rounded_scaled(0.5, 0), None);
        assert_eq!(rounded_scaled(1e300, 6), None);
    }

    #[test]
    fn falls_back_for_non_finite_values() {
        assert_eq!(fixed(f64::NAN, 3), "NaN");
        assert_eq!(fixed(f64::INFINITY, 3), "inf");
        assert_eq!(fixed(f64::NEG_INFINITY, 3), "-inf");
    }

    proptest! {
        #[test]
        fn matches_std_for_any_bits(bits in any::<u64>(), precision in 0usize..18) {
            let value = f64::from_bits(bits);
            prop_assert_eq!(fixed(value, precision), format!("{value:.precision$}"));
        }

        #[test]
        fn matches_std_for_motion_like_values(value in -1e5f64..1e5, precision in 0usize..10) {
            prop_assert_eq!(fixed(value, precision), format!("{value:.precision$}"));
        }

        // Values that are (nearly) halfway between two outputs: the hardest case for rounding.
        #[test]
        fn matches_std_near_halfway(
            integer in -10_000_000i64..10_000_000,
            precision in 0usize..8,
            nudge in -3i64..=3,
        ) {
            let halfway = (integer as f64 + 0.5) / POWERS_OF_TEN[precision];
            let value = f64::from_bits((halfway.to_bits() as i64 + nudge) as u64);
            prop_assert_eq!(fixed(value, precision), format!("{value:.precision$}"));
        }
    }
}
