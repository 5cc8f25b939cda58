//! The style classifier of issue 24 on a data set: the real dances of a data set with their
//! style labels ([`dataset::PairSource::style`]), a classifier trained on its training split
//! ([`train_style_classifier`], what `choreo train` saves beside the choreography library), and
//! the leave-one-dance-out check of the classifier over all of them
//! ([`style_leave_one_out`]).

use std::collections::BTreeMap;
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
            return Err(ModelError::InvalidConfig(format!(
                "--style {style}: not a style the style classifier knows ({})",
                classifier.styles.join(", ")
            )));
        }
    }
    Ok(())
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

/// The style confusion of every row of an evaluation table as text: per row, target style
/// (the song's, or the asked one) x recognised style, % of the target's windows.
pub fn confusion_text(table: &::metrics::EvalTable) -> String {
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
