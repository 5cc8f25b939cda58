//! Fixed-length arrays in `library.json` read with an error that says what is wrong: serde's
//! own reading of `[f32; 12]` from a JSON array of 13 numbers says only "trailing
//! characters".

use serde::{Deserialize, Deserializer, de::Error};

/// `#[serde(deserialize_with = "crate::exact_array::exactly")]`: a JSON array of exactly `N`
/// values, or an error "an array of 13 values, expected 12" (with serde_json's line and
/// column).
pub(crate) fn exactly<'de, D, T, const N: usize>(deserializer: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    let values = Vec::<T>::deserialize(deserializer)?;
    let found = values.len();
    values
        .try_into()
        .map_err(|_| D::Error::custom(format!("an array of {found} values, expected {N}")))
}

#[cfg(test)]
mod tests {
    #[derive(serde::Deserialize, Debug)]
    struct Pair {
        #[serde(deserialize_with = "super::exactly")]
        values: [f32; 2],
    }

    #[test]
    fn only_the_exact_length_is_read_and_a_wrong_one_is_named() {
        let pair: Pair = serde_json::from_str(r#"{"values": [1, 2.5]}"#).unwrap();
        assert_eq!(pair.values, [1.0, 2.5]);
        for (json, found) in [(r#"{"values": [1, 2, 3]}"#, 3), (r#"{"values": [1]}"#, 1)] {
            let error = serde_json::from_str::<Pair>(json).unwrap_err().to_string();
            assert!(
                error.contains(&format!("an array of {found} values, expected 2")),
                "{error}"
            );
        }
    }
}
