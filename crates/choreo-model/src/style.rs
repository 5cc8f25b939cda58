//! The style classifier of issue 24 on a data set: the real dances of a data set with their
//! style labels ([`dataset::PairSource::style`]), a classifier trained on its training split
//! ([`train_style_classifier`], what `choreo train` saves beside the choreography library), and
//! the leave-one-dance-out check of the classifier over all of them
//! ([`style_leave_one_out`]).

use std::path::{Path, PathBuf};

use ::metrics::PointMotion;
use ::metrics::style::{LeaveOneOut, StyleClassifier, StyleConfig, window_features};
use dataset::{DataSet, Split};

use crate::error::{ModelError, Result};

/// The file of a model directory that holds its style classifier.
pub const STYLE_CLASSIFIER_FILE: &str = "style-classifier.json";

/// Where a model directory keeps its style classifier: `<dir>/style-classifier.json`.
pub fn style_classifier_path(model_dir: impl AsRef<Path>) -> PathBuf {
    model_dir.as_ref().join(STYLE_CLASSIFIER_FILE)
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
        let pair_split = pair.split.unwrap_or(Split::Train);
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
/// The data set's; [`ModelError::NoData`] when its training split has dances of fewer than two
/// styles.
pub fn train_style_classifier(data_dir: impl AsRef<Path>) -> Result<StyleClassifier> {
    let data_dir = data_dir.as_ref();
    let dances = styled_dances(data_dir, Some(Split::Train))?;
    let examples: Vec<(&str, &PointMotion)> = dances
        .iter()
        .map(|d| (d.style.as_str(), &d.motion))
        .collect();
    StyleClassifier::train(&examples, &StyleConfig::default()).map_err(|e| match e {
        ::metrics::MetricsError::Training(message) => ModelError::NoData(format!(
            "{}: the style classifier cannot be trained on its training split: {message}",
            data_dir.display()
        )),
        other => other.into(),
    })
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
