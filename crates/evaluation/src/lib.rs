//! choreo's evaluation (design §6): every generator and control dances the songs of one split,
//! the `metrics` crate scores them against the real dances ([`evaluate_dances_with`], the
//! table of `choreo eval`), the tempo checks ([`tempo_checks`]), and the report folder with its
//! plots ([`report::write_report`], drawn through `render`), the thesis network's loss
//! curve ([`loss`]) and its scores against its baselines ([`thesis_scores`]).
//!
//! It sits above the generators (`choreography`, `thesis-lstm`) and below the facade
//! (`choreo-model`): the generators it dances with come through [`Dancer`], and what only the
//! facade knows (the built-in models, how a data set's pairs are loaded for the choreography
//! generator) through [`Generators`]. The facade implements both and re-exports this API.
#![warn(missing_docs)]

mod controls;
mod dances;
pub mod error;
mod generated;
pub mod loss;
pub mod report;
pub mod style;
pub mod tempo_checks;
mod text;
pub mod thesis_scores;

use std::path::Path;

use bvh::Bvh;
use choreography::{DanceOptions, Direction, Step, TrainingPair};
use dataset::Split;
use metrics::style::StyleClassifier;
use thesis_lstm::ThesisNetwork;

pub use dances::{
    DanceEvaluation, EvalOptions, EvalProgress, NotScored, Novelty, evaluate_dances,
    evaluate_dances_with,
};
pub use error::{EvalError, Result};
pub use style::confusion_text;
pub use text::{evaluation_text, split_heading};

/// A dance as the evaluation scores it: the motion and, for the choreography generator, the
/// steps it was cut to.
#[derive(Debug, Clone)]
pub struct Danced {
    /// The motion.
    pub motion: Bvh,
    /// One step per beat (empty for the thesis network).
    pub steps: Vec<Step>,
    /// Beats per bar the steps were danced in (0 for the thesis network).
    pub beats_per_bar: usize,
}

/// A generator the evaluation dances with (the facade's `Choreographer`).
pub trait Dancer {
    /// Its error; the evaluation's own errors become one.
    type Error: From<EvalError>;

    /// Dances to a mono signal as `direction` asks.
    fn dance_samples(
        &self,
        samples: &[f32],
        sample_rate: u32,
        options: &DanceOptions,
        direction: &Direction,
    ) -> std::result::Result<Danced, Self::Error>;

    /// Whether `error` says that an asked style does not fit the song's metre (a waltz on a
    /// song in four): that song is left out of the style's row, not an error.
    fn is_style_metre(error: &Self::Error) -> bool;

    /// The thesis network, when this generator is one (the nearest-neighbour control uses its
    /// features and normaliser).
    fn thesis(&self) -> Option<&ThesisNetwork>;
}

/// What the evaluation needs from the layer above it.
pub trait Generators {
    /// The generator type.
    type Dancer: Dancer;

    /// The built-in choreography generator (scored when [`EvalOptions::choreography`] is
    /// `None`).
    fn builtin_choreography(
        &self,
    ) -> std::result::Result<Self::Dancer, <Self::Dancer as Dancer>::Error>;

    /// The built-in thesis network (scored when [`EvalOptions::thesis`] is `None`).
    fn builtin_thesis(&self) -> std::result::Result<Self::Dancer, <Self::Dancer as Dancer>::Error>;

    /// The built-in style classifier (when [`EvalOptions::style_classifier`] is `None`).
    fn builtin_style_classifier(
        &self,
    ) -> std::result::Result<StyleClassifier, <Self::Dancer as Dancer>::Error>;

    /// The pairs of `split` of the data set in `data_dir`, as the choreography generator
    /// learns from them (mono songs from motion frame 0).
    fn pairs(
        &self,
        data_dir: &Path,
        split: Split,
    ) -> std::result::Result<Vec<TrainingPair>, <Self::Dancer as Dancer>::Error>;
}

/// The error of a [`Generators`]' dancer.
pub type Error<G> = <<G as Generators>::Dancer as Dancer>::Error;
