//! The style column and confusion table of the evaluation table ([`crate::table`]): how many
//! of a row's windows the [`StyleClassifier`] recognises as the style each dance should have
//! (its song's, or the style the row asked its generator for).

use crate::motion::PointMotion;
use crate::style::StyleClassifier;
use serde::Serialize;
use std::collections::BTreeMap;

/// A row's recognised styles against the styles its dances should have.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct StyleConfusion {
    /// The recognised styles, the columns of every line: the classifier's styles, then
    /// "still" (windows too still to be any style).
    pub recognised: Vec<String>,
    /// Per target style (the song's, or the asked one), the share of its windows recognised
    /// as each column (a line sums to 1).
    pub shares: BTreeMap<String, Vec<f64>>,
    /// Per target style, the windows counted.
    pub windows: BTreeMap<String, usize>,
}

/// The recognised style of every window of `motion`; `None` (and a warning) when the
/// classifier cannot read the motion (a missing joint).
pub fn window_styles(
    classifier: &StyleClassifier,
    motion: &PointMotion,
    warnings: &mut Vec<String>,
) -> Option<Vec<Option<usize>>> {
    match classifier.classify_windows(motion) {
        Ok(classes) => Some(classes),
        Err(e) => {
            warnings.push(format!("style: {e}"));
            None
        }
    }
}

/// The share of `classes` recognised as `style`; `None` (and a warning) without a window, or
/// for a style the classifier does not know (nothing could be recognised as it).
pub fn share_as(
    classifier: &StyleClassifier,
    classes: &[Option<usize>],
    style: &str,
    warnings: &mut Vec<String>,
) -> Option<f64> {
    let Some(index) = classifier.style_index(style) else {
        warnings.push(format!(
            "style: the classifier does not know the style \"{style}\" (it knows {})",
            classifier.styles.join(", ")
        ));
        return None;
    };
    if classes.is_empty() {
        warnings.push("style: the dance is shorter than a style window".into());
        return None;
    }
    Some(classes.iter().filter(|&&c| c == Some(index)).count() as f64 / classes.len() as f64)
}

impl StyleConfusion {
    /// The confusion of `(target style, window classes)` per dance.
    pub fn of<'a>(
        classifier: &StyleClassifier,
        dances: impl IntoIterator<Item = (&'a str, &'a [Option<usize>])>,
    ) -> StyleConfusion {
        let k = classifier.styles.len();
        let mut counts: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for (style, classes) in dances {
            let line = counts
                .entry(style.to_string())
                .or_insert_with(|| vec![0; k + 1]);
            for c in classes {
                line[c.unwrap_or(k).min(k)] += 1;
            }
        }
        let windows: BTreeMap<String, usize> = counts
            .iter()
            .map(|(s, line)| (s.clone(), line.iter().sum()))
            .collect();
        let shares = counts
            .into_iter()
            .map(|(s, line)| {
                let total = line.iter().sum::<usize>().max(1) as f64;
                (s, line.into_iter().map(|c| c as f64 / total).collect())
            })
            .collect();
        StyleConfusion {
            recognised: classifier
                .styles
                .iter()
                .cloned()
                .chain(["still".to_string()])
                .collect(),
            shares,
            windows,
        }
    }

    /// The confusion as text lines, one per target style: `indent<style>  <share %> ...`.
    pub fn to_text(&self, indent: &str) -> String {
        let width = self
            .recognised
            .iter()
            .map(String::len)
            .max()
            .unwrap_or(0)
            .max(6);
        let label = self
            .shares
            .keys()
            .map(String::len)
            .max()
            .unwrap_or(0)
            .max(6);
        let mut out = format!("{indent}{:<label$}", "");
        for r in &self.recognised {
            out.push_str(&format!("  {r:>width$}"));
        }
        out.push_str("  windows\n");
        for (style, line) in &self.shares {
            out.push_str(&format!("{indent}{style:<label$}"));
            for share in line {
                out.push_str(&format!("  {:>width$.1}", 100.0 * share));
            }
            out.push_str(&format!("  {:>7}\n", self.windows[style]));
        }
        out
    }
}
