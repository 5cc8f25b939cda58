//! The style column of `choreo eval` and its classifier on a data set (issue 24): the real
//! dances of a data set with their style labels ([`dataset::PairSource::style`]), the
//! classifier trained on its training split ([`train_style_classifier`], what `choreo train`
//! saves beside the choreography library), the leave-one-dance-out check of the classifier
//! over all of them ([`style_leave_one_out`]), each song's style, the asked styles checked
//! against the classifier, and the confusion of each row as text.

use std::collections::BTreeMap;
use std::path::Path;

use dataset::{DataSet, Split};
use metrics::style::{LeaveOneOut, StyleClassifier, StyleConfig, window_features};
use metrics::{EvalTable, PointMotion};

use crate::error::{EvalError, Result};

/// Each pair's style by name, as the data set in `data_dir` gives it (pairs without one are
/// left out).
pub fn pair_styles(data_dir: impl AsRef<Path>) -> Result<BTreeMap<String, String>> {
    let set = DataSet::open(data_dir.as_ref())?;
    Ok(set
        .pairs
        .into_iter()
        .filter_map(|p| Some((p.name, p.style?)))
        .collect())
}

/// Refuses an asked style (`choreo eval --style`) that `classifier` cannot recognise, naming
/// the styles it knows, before anything is danced.
pub fn check_asked_styles(classifier: &StyleClassifier, styles: &[String]) -> Result<()> {
    for style in styles {
        if classifier.style_index(style).is_none() {
            return Err(EvalError::InvalidConfig(format!(
                "--style {style}: not a style the style classifier knows ({})",
                classifier.styles.join(", ")
            )));
        }
    }
    Ok(())
}

/// The style confusion of every row of an evaluation table as text: per row, target style
/// (the song's, or the asked one) x recognised style, % of the target's windows.
pub fn confusion_text(table: &EvalTable) -> String {
    let mut text = String::new();
    for row in &table.rows {
        if let Some(confusion) = &row.style_confusion {
            if text.is_empty() {
                text.push_str(
                    "\nstyle recognised (rows: the style each dance should have, columns: the \
                     style classifier's answer, % of windows):\n",
                );
            }
            text.push_str(&format!("  {}\n", row.name));
            text.push_str(&confusion.to_text("    "));
        }
    }
    text
}

/// One real dance of a data set with its style.
#[derive(Debug, Clone)]
pub struct StyledDance {
    /// The pair's name, e.g. `DANCE_W_3`.
    pub name: String,
    /// Its style, e.g. "waltz".
    pub style: String,
    /// Its split (pairs without one count as training).
    pub split: Split,
    /// Its world positions.
    pub motion: PointMotion,
}

/// The dances of the data set in `data_dir` that have a style (those without are skipped: a
/// classifier can learn nothing from them), in data-set order; only the `split` ones when
/// given. Motions only: no song is decoded.
pub fn styled_dances(data_dir: impl AsRef<Path>, split: Option<Split>) -> Result<Vec<StyledDance>> {
    let set = DataSet::open(data_dir.as_ref())?;
    let mut dances = Vec::new();
    for pair in &set.pairs {
        let pair_split = pair.split_or_train();
        if split.is_some_and(|s| s != pair_split) {
            continue;
        }
        let Some(style) = &pair.style else { continue };
        let motion = dataset::read_motion(&pair.motion)?;
        dances.push(StyledDance {
            name: pair.name.clone(),
            style: style.clone(),
            split: pair_split,
            motion: PointMotion::from_bvh(&motion),
        });
    }
    Ok(dances)
}

/// Trains the style classifier on the training split of the data set in `data_dir`.
///
/// # Errors
/// The data set's; [`EvalError::NoData`] when its training split has dances of fewer than two
/// styles.
pub fn train_style_classifier(data_dir: impl AsRef<Path>) -> Result<StyleClassifier> {
    let data_dir = data_dir.as_ref();
    let dances = styled_dances(data_dir, Some(Split::Train))?;
    let examples: Vec<(&str, &PointMotion)> = dances
        .iter()
        .map(|d| (d.style.as_str(), &d.motion))
        .collect();
    StyleClassifier::train(&examples, &StyleConfig::default()).map_err(|e| match e {
        metrics::MetricsError::Training(message) => EvalError::NoData(format!(
            "{}: the style classifier cannot be trained on its training split: {message}",
            data_dir.display()
        )),
        other => other.into(),
    })
}

/// [`train_style_classifier`] when the training split has dances of at least two styles,
/// else `None` (a data set of unlabelled dances trains a generator without a classifier).
pub fn train_style_classifier_if_styled(
    data_dir: impl AsRef<Path>,
) -> Result<Option<StyleClassifier>> {
    let dances = styled_dances(data_dir.as_ref(), Some(Split::Train))?;
    let mut styles: Vec<&str> = dances.iter().map(|d| d.style.as_str()).collect();
    styles.sort_unstable();
    styles.dedup();
    if styles.len() < 2 {
        return Ok(None);
    }
    train_style_classifier(data_dir).map(Some)
}

/// Leave-one-dance-out over `dances` (every split): each dance's windows classified by a
/// classifier trained on all the other dances.
pub fn style_leave_one_out(dances: &[StyledDance]) -> Result<LeaveOneOut> {
    let config = StyleConfig::default();
    let labelled = dances
        .iter()
        .map(|d| Ok((d.style.clone(), window_features(&d.motion, &config)?)))
        .collect::<Result<Vec<_>>>()?;
    Ok(LeaveOneOut::run(&labelled, &config)?)
}
