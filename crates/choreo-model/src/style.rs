//! The style classifier of issue 24 in a model directory ([`STYLE_CLASSIFIER_FILE`], written
//! and loaded here) and on a data set: the styled dances, the training and the
//! leave-one-dance-out check are `choreo_evaluation::style`'s, re-exported with the facade's
//! error.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ::metrics::style::{LeaveOneOut, StyleClassifier};
use dataset::Split;

use crate::error::{ModelError, Result};

/// The file of a model directory that holds its style classifier.
pub const STYLE_CLASSIFIER_FILE: &str = "style-classifier.json";

/// Where a model directory keeps its style classifier: `<dir>/style-classifier.json`.
pub fn style_classifier_path(model_dir: impl AsRef<Path>) -> PathBuf {
    model_dir.as_ref().join(STYLE_CLASSIFIER_FILE)
}

pub use choreo_evaluation::style::StyledDance;

/// The dances of the data set in `data_dir` that have a style, in data-set order; only the
/// `split` ones when given ([`choreo_evaluation::style::styled_dances`]).
pub fn styled_dances(data_dir: impl AsRef<Path>, split: Option<Split>) -> Result<Vec<StyledDance>> {
    Ok(choreo_evaluation::style::styled_dances(data_dir, split)?)
}

/// Trains the style classifier on the training split of the data set in `data_dir`
/// ([`choreo_evaluation::style::train_style_classifier`]).
///
/// # Errors
/// The data set's; [`ModelError::NoData`] when its training split has dances of fewer than two
/// styles.
pub fn train_style_classifier(data_dir: impl AsRef<Path>) -> Result<StyleClassifier> {
    Ok(choreo_evaluation::style::train_style_classifier(data_dir)?)
}

/// Leave-one-dance-out over `dances` (every split): each dance's windows classified by a
/// classifier trained on all the other dances.
pub fn style_leave_one_out(dances: &[StyledDance]) -> Result<LeaveOneOut> {
    Ok(choreo_evaluation::style::style_leave_one_out(dances)?)
}

/// Each pair's style by name, as the data set in `data_dir` gives it (pairs without one are
/// left out).
pub fn pair_styles(data_dir: impl AsRef<Path>) -> Result<BTreeMap<String, String>> {
    Ok(choreo_evaluation::style::pair_styles(data_dir)?)
}

/// Refuses an asked style (`choreo eval --style`) that `classifier` cannot recognise, naming
/// the styles it knows, before anything is danced.
pub fn check_asked_styles(classifier: &StyleClassifier, styles: &[String]) -> Result<()> {
    Ok(choreo_evaluation::style::check_asked_styles(
        classifier, styles,
    )?)
}

/// [`train_style_classifier`] when the training split has dances of at least two styles,
/// else `None` (a data set of unlabelled dances trains a generator without a classifier).
pub fn train_style_classifier_if_styled(
    data_dir: impl AsRef<Path>,
) -> Result<Option<StyleClassifier>> {
    Ok(choreo_evaluation::style::train_style_classifier_if_styled(
        data_dir,
    )?)
}

/// Writes `classifier` into the model directory ([`style_classifier_path`], whole or not at
/// all); with `None` removes a classifier left there by an earlier training, which would
/// belong to other data.
pub fn write_style_classifier(
    model_dir: impl AsRef<Path>,
    classifier: Option<&StyleClassifier>,
) -> Result<()> {
    let path = style_classifier_path(model_dir);
    match classifier {
        Some(classifier) => Ok(classifier.save(&path)?),
        None => match std::fs::remove_file(&path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(ModelError::io(path, e)),
            _ => Ok(()),
        },
    }
}

/// The style classifier of a model directory, `None` when it has none.
pub fn load_style_classifier(model_dir: impl AsRef<Path>) -> Result<Option<StyleClassifier>> {
    let path = style_classifier_path(model_dir);
    if !path.exists() {
        return Ok(None);
    }
    Ok(Some(StyleClassifier::load(&path)?))
}

pub use choreo_evaluation::confusion_text;
