//! `choreo eval`, from crate `choreo-evaluation` (re-exported): every generator and control
//! dances the songs of one split and the metrics score them. This module only hands that
//! crate the facade's generators ([`Choreographer`]), its built-in models and its pair loader.

use std::ops::ControlFlow;
use std::path::Path;

use choreo_evaluation::Generators;
use choreography::{DanceOptions, Direction, TrainingPair};
use dataset::Split;
use metrics::style::StyleClassifier;
use thesis_lstm::ThesisNetwork;

pub use choreo_evaluation::{
    DanceEvaluation, Danced, Dancer, EvalProgress, NotScored, Novelty, evaluation_text, loss,
    report, split_heading, thesis_scores,
};

use crate::error::{ModelError, Result};
use crate::generator::{Choreographer, Method, load_choreography_pairs};

/// What `choreo eval` scores ([`choreo_evaluation::EvalOptions`] of the facade's generators).
pub type EvalOptions<'a> = choreo_evaluation::EvalOptions<'a, Choreographer>;

impl Dancer for Choreographer {
    type Error = ModelError;

    fn dance_samples(
        &self,
        samples: &[f32],
        sample_rate: u32,
        options: &DanceOptions,
        direction: &Direction,
    ) -> Result<Danced> {
        let dance = self.dance_to_samples_directed(samples, sample_rate, options, direction)?;
        Ok(Danced {
            motion: dance.motion,
            steps: dance.steps,
            beats_per_bar: dance.beats_per_bar,
        })
    }

    fn is_style_metre(error: &ModelError) -> bool {
        matches!(
            error,
            ModelError::Choreography(choreography::ChoreographyError::StyleMetre { .. })
        )
    }

    fn thesis(&self) -> Option<&ThesisNetwork> {
        Choreographer::thesis(self)
    }
}

/// The live dancer as a generator of whole songs: each song fed block by block, as `choreo
/// live --simulate` feeds it ([`choreography::live::dance_recording`]), in `metre` beats a
/// bar; for the tempo checks and scores of the offline dance on the live one.
pub struct LiveDancer<'a> {
    /// The choreography library it dances.
    pub library: &'a choreography::Library,
    /// Beats a bar.
    pub metre: usize,
}

impl Dancer for LiveDancer<'_> {
    type Error = ModelError;

    /// Only the options' seed is used: the live dance has its own settings.
    fn dance_samples(
        &self,
        samples: &[f32],
        sample_rate: u32,
        options: &DanceOptions,
        direction: &Direction,
    ) -> Result<Danced> {
        if *direction != Direction::default() {
            return Err(ModelError::InvalidConfig(
                "the live dance takes no direction (style, energy, area or keys)".into(),
            ));
        }
        let dance = choreography::live::dance_recording(
            self.library,
            samples,
            sample_rate,
            self.metre,
            options.seed,
        )?;
        Ok(Danced {
            motion: dance.motion,
            steps: dance.steps,
            beats_per_bar: dance.beats_per_bar,
        })
    }

    fn is_style_metre(_: &ModelError) -> bool {
        false
    }

    fn thesis(&self) -> Option<&ThesisNetwork> {
        None
    }
}

/// The facade's side of the evaluation: the built-in models and the pair loader.
struct Facade;

impl Generators for Facade {
    type Dancer = Choreographer;

    fn builtin_choreography(&self) -> Result<Choreographer> {
        Choreographer::builtin(Method::Choreography)
    }

    fn builtin_thesis(&self) -> Result<Choreographer> {
        Choreographer::builtin(Method::Thesis)
    }

    fn builtin_style_classifier(&self) -> Result<StyleClassifier> {
        crate::builtin::style_classifier()
    }

    fn pairs(&self, data_dir: &Path, split: Split) -> Result<Vec<TrainingPair>> {
        load_choreography_pairs(data_dir, split)
    }
}

/// Scores every generator and control on the songs of `options.split` of the data set in
/// `data_dir`, calling `on_progress(what)` before each piece of work.
pub fn evaluate_dances(
    data_dir: impl AsRef<Path>,
    options: &EvalOptions,
    on_progress: impl FnMut(&str),
) -> Result<DanceEvaluation> {
    choreo_evaluation::evaluate_dances(&Facade, data_dir, options, on_progress)
}

/// [`evaluate_dances`] with counted progress reports: `on_progress` is called before each
/// piece of work (and once more, with `done == total`, at the end); returning
/// `ControlFlow::Break` stops the evaluation there, and `Ok(None)` is returned.
pub fn evaluate_dances_with(
    data_dir: impl AsRef<Path>,
    options: &EvalOptions,
    on_progress: impl FnMut(&EvalProgress) -> ControlFlow<()>,
) -> Result<Option<DanceEvaluation>> {
    choreo_evaluation::evaluate_dances_with(&Facade, data_dir, options, on_progress)
}
