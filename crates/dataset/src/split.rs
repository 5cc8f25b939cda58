//! A deterministic split of sequences into training and held-out validation sets.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

/// Which part of a data set a pair belongs to.
///
/// Its one spelling is [`Split::name`] (`train`, `val`, `test`): in `dataset.toml`, JSON
/// reports, the command line and Python. Reading also accepts the long forms `training`,
/// `validation` and `testing`: [`str::parse`] in any case, `dataset.toml` in lower case.
///
/// ```
/// use dataset::Split;
///
/// assert_eq!(Split::Val.name(), "val");
/// assert_eq!(Split::Val.to_string(), "val");
/// assert_eq!("validation".parse::<Split>().unwrap(), Split::Val);
/// assert!("holdout".parse::<Split>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// Used to fit the model.
    #[serde(alias = "training")]
    Train,
    /// Held out to choose models and stop training.
    #[serde(alias = "validation")]
    Val,
    /// Held out for the final evaluation.
    #[serde(alias = "testing")]
    Test,
}

impl Split {
    /// Every split, in the order train, val, test.
    pub const ALL: [Split; 3] = [Split::Train, Split::Val, Split::Test];

    /// Its name: `"train"`, `"val"` or `"test"`.
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Val => "val",
            Split::Test => "test",
        }
    }
}

impl fmt::Display for Split {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl FromStr for Split {
    type Err = ParseSplitError;

    /// A split by its [name](Split::name) or long form (`training`, `validation`, `testing`),
    /// in any case.
    fn from_str(text: &str) -> Result<Split, ParseSplitError> {
        match text.to_ascii_lowercase().as_str() {
            "train" | "training" => Ok(Split::Train),
            "val" | "validation" => Ok(Split::Val),
            "test" | "testing" => Ok(Split::Test),
            _ => Err(ParseSplitError(text.to_string())),
        }
    }
}

/// A name that is no [`Split`]'s.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseSplitError(String);

impl fmt::Display for ParseSplitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown split {:?}, expected train, val or test", self.0)
    }
}

impl std::error::Error for ParseSplitError {}

/// Splits sequences by style: `validation_count` sequences are held out for validation, taken
/// in turns from the styles with at least two sequences (most sequences first, then by name),
/// from the end of each style's list; a style never gives up its last training sequence.
///
/// `sequences` are `(name, style)` in a fixed order (e.g. sorted by style and number); the
/// result gives each its split, in the same order.
///
/// ```
/// use dataset::{Split, split_by_style};
///
/// let sequences = [("C1", "C"), ("C2", "C"), ("T1", "T"), ("W1", "W"), ("W2", "W"), ("W3", "W")];
/// let splits = split_by_style(&sequences, 3);
/// // W (3 sequences) gives W3, C gives C2, then W gives W2; T's only sequence stays in train.
/// assert_eq!(splits, [Split::Train, Split::Val, Split::Train, Split::Train, Split::Val, Split::Val]);
/// ```
pub fn split_by_style<N: AsRef<str>, S: AsRef<str>>(
    sequences: &[(N, S)],
    validation_count: usize,
) -> Vec<Split> {
    let mut by_style: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (index, (_, style)) in sequences.iter().enumerate() {
        by_style.entry(style.as_ref()).or_default().push(index);
    }
    let mut styles: Vec<(&str, Vec<usize>)> = by_style.into_iter().collect();
    styles.sort_by(|a, b| b.1.len().cmp(&a.1.len()).then(a.0.cmp(b.0)));

    let mut splits = vec![Split::Train; sequences.len()];
    let mut held_out = 0;
    while held_out < validation_count {
        let mut progressed = false;
        for (_, members) in &mut styles {
            if held_out == validation_count {
                break;
            }
            if members.len() >= 2 {
                let index = members.pop().expect("two or more members");
                splits[index] = Split::Val;
                held_out += 1;
                progressed = true;
            }
        }
        if !progressed {
            break;
        }
    }
    splits
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_style_keeps_a_training_sequence_and_big_styles_give_one_each() {
        let mut sequences = Vec::new();
        for (style, count) in [("C", 4), ("R", 5), ("T", 1), ("W", 22)] {
            for n in 0..count {
                sequences.push((format!("{style}{n}"), style.to_string()));
            }
        }
        let splits = split_by_style(&sequences, 4);
        let held: Vec<&str> = sequences
            .iter()
            .zip(&splits)
            .filter(|(_, split)| **split == Split::Val)
            .map(|((name, _), _)| name.as_str())
            .collect();
        assert_eq!(held, ["C3", "R4", "W20", "W21"]);
        for style in ["C", "R", "T", "W"] {
            assert!(
                sequences
                    .iter()
                    .zip(&splits)
                    .any(|((_, s), split)| s == style && *split == Split::Train)
            );
        }
    }

    #[test]
    fn names_parse_back_and_serde_agrees() {
        for split in Split::ALL {
            assert_eq!(split.name().parse::<Split>(), Ok(split));
            assert_eq!(split.name().to_uppercase().parse::<Split>(), Ok(split));
            let json = serde_json::to_string(&split).unwrap();
            assert_eq!(json, format!("\"{split}\""));
        }
        for (long, split) in [
            ("training", Split::Train),
            ("validation", Split::Val),
            ("testing", Split::Test),
        ] {
            assert_eq!(long.parse::<Split>(), Ok(split));
            let read: Split = serde_json::from_str(&format!("\"{long}\"")).unwrap();
            assert_eq!(read, split);
        }
        let error = "dev".parse::<Split>().unwrap_err().to_string();
        assert!(
            error.contains("\"dev\"") && error.contains("train, val or test"),
            "{error}"
        );
        assert_eq!(format!("{:<5}|", Split::Val), "val  |");
    }

    #[test]
    fn asking_for_more_than_possible_holds_out_what_it_can() {
        let sequences = [("a", "x"), ("b", "x"), ("c", "y")];
        assert_eq!(
            split_by_style(&sequences, 5),
            [Split::Train, Split::Val, Split::Train]
        );
    }
}
