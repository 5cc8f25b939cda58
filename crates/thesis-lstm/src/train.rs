//! The training loop: masked MSE, Adam, validation every epoch, early stopping, checkpoints.
//!
//! Written by hand rather than on `burn-train`'s `Learner` because a kill at any moment must
//! leave a directory that loads: the Learner's file checkpointer writes the model, optimizer
//! and scheduler records as separate files with no pointer that switches them together, and it
//! records no data-loader position, so a resumed run would replay the epoch from its start.
//! The loop below keeps everything of one step in one snapshot directory (see [`crate::store`]).

use std::ops::ControlFlow;
use std::path::Path;
use std::time::{Duration, Instant};

use burn::module::Module;
use burn::optim::grad_clipping::GradientClippingConfig;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::Device;

use crate::config::ChoreoConfig;
use crate::data::{Sequence, Shuffler, Window, make_batch, masked_mse, plan_windows};
use crate::error::{Result, ThesisError};
use crate::model::DanceModel;
use crate::normaliser::Normaliser;
use crate::report::{LossPlot, write_loss_history};
use crate::skeleton::SkeletonHeader;
use crate::store::{
    HistoryRow, Pointer, SnapshotParts, TrainState, load_optimizer, load_snapshot,
    remove_unreferenced, set_pointer, write_snapshot,
};

/// Paired data for training: the training and validation splits and their skeleton.
#[derive(Clone, Debug)]
pub struct TrainingData {
    /// Sequences the model learns from (and the normaliser is fitted on).
    pub train: Vec<Sequence>,
    /// Sequences for the validation loss and early stopping (may be empty).
    pub validation: Vec<Sequence>,
    /// The skeleton of every target sequence.
    pub skeleton: SkeletonHeader,
}

/// What happened when a [`TrainProgress`] was reported.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrainEvent {
    /// An optimizer step finished.
    Step,
    /// An epoch finished and the validation loss was computed.
    EpochEnd,
    /// A checkpoint was written.
    Checkpoint,
    /// Training finished (all epochs, early stop or step limit).
    Finished,
}

/// A progress report, handed to the callback of [`train`].
#[derive(Clone, Debug)]
pub struct TrainProgress {
    /// Why this report was made.
    pub event: TrainEvent,
    /// Optimizer steps done.
    pub step: usize,
    /// Current epoch (0-based).
    pub epoch: usize,
    /// Epochs configured.
    pub epochs: usize,
    /// Batches done in the current epoch.
    pub batch: usize,
    /// Batches per epoch.
    pub batches_per_epoch: usize,
    /// Loss of the last batch.
    pub train_loss: Option<f64>,
    /// Last validation loss.
    pub val_loss: Option<f64>,
    /// Training time so far, over all runs.
    pub elapsed: Duration,
    /// Estimated time to the last epoch at the current speed.
    pub eta: Option<Duration>,
}

/// Options of one training run that are not hyper-parameters.
#[derive(Clone, Debug)]
pub struct TrainOptions {
    /// The device to train on (autodiff is enabled on it by [`train`]).
    pub device: Device,
    /// Continue from the directory's checkpoint instead of starting afresh.
    pub resume: bool,
    /// Stop after this many optimizer steps in total (for tests and time-boxed runs).
    pub max_steps: Option<usize>,
    /// Draws `loss_curve.png` beside `loss_history.csv` at every checkpoint (`None`: the CSV
    /// only). This crate draws nothing itself: the CLI and the Python package pass
    /// `choreo_evaluation::loss::loss_plot`.
    pub loss_plot: Option<LossPlot>,
}

impl Default for TrainOptions {
    fn default() -> Self {
        Self {
            device: crate::default_device(),
            resume: false,
            max_steps: None,
            loss_plot: None,
        }
    }
}

/// The outcome of [`train`].
#[derive(Clone, Debug)]
pub struct TrainSummary {
    /// Optimizer steps done in total.
    pub steps: usize,
    /// Epochs completed.
    pub epochs: usize,
    /// Best validation loss, if there was validation data.
    pub best_val_loss: Option<f64>,
    /// Mean training loss of the last epoch (or of the steps of an unfinished one).
    pub final_train_loss: Option<f64>,
    /// Whether early stopping ended training.
    pub stopped_early: bool,
    /// Whether the progress callback stopped training (see [`train`]).
    pub interrupted: bool,
    /// The whole loss history.
    pub history: Vec<HistoryRow>,
}

/// Trains a model into `dir` (created if missing), reporting progress to `on_progress`.
///
/// When `on_progress` returns [`ControlFlow::Break`] (the user pressed Ctrl-C, say), training
/// stops there: the last step is saved as the checkpoint (so `resume` continues from it), and
/// `train` returns `Ok` with [`TrainSummary::interrupted`] set. The `MODEL` snapshot stays the
/// best one so far.
///
/// With `options.resume`, training continues from the directory's checkpoint: weights,
/// optimizer state, loss history and the position in the epoch are restored, and the
/// configuration stored there is used.
///
/// Runs are deterministic for a seed, and a resumed run repeats the uninterrupted one step for
/// step. burn's random generator is seeded per process, so this holds while no other thread
/// draws random numbers from burn at the same time.
pub fn train(
    dir: &Path,
    data: &TrainingData,
    config: &ChoreoConfig,
    options: &TrainOptions,
    mut on_progress: impl FnMut(&TrainProgress) -> ControlFlow<()>,
) -> Result<TrainSummary> {
    std::fs::create_dir_all(dir).map_err(|e| ThesisError::io(dir, e))?;
    crate::allocator::keep_freed_memory();
    let device = options.device.clone().autodiff();
    let (run, mut model, mut optimizer, mut state) =
        Run::start(dir, data, config, options, &device)?;
    if !options.resume {
        run.save(
            &model,
            &optimizer,
            &state,
            &[Pointer::Checkpoint, Pointer::Model],
        )?;
    }
    let mut course = Course::default();
    let epochs = run.config.training.epochs;
    while !state.finished && state.epoch < epochs {
        let order = epoch_order(&run.windows, run.config.training.seed, state.epoch);
        let batches: Vec<&[Window]> = order
            .chunks(run.config.training.windows.batch_size)
            .collect();
        model = run.epoch_steps(
            model,
            &mut optimizer,
            &mut state,
            &batches,
            &mut course,
            &mut on_progress,
        )?;
        // The step limit or the callback stopped training mid-epoch (or before the epoch's
        // validation: a resumed run does that first, as `next_batch` is past the last batch).
        if course.interrupted || state.next_batch < batches.len() {
            break;
        }
        run.end_epoch(&model, &optimizer, &mut state, &mut course)?;
        if on_progress(&run.report(TrainEvent::EpochEnd, &state)).is_break() {
            course.interrupted = !state.finished;
            break;
        }
    }
    if course.steps_since_checkpoint > 0 {
        state.elapsed_seconds = run.elapsed().as_secs_f64();
        // Without validation data the model to use is simply the latest one.
        let pointers: &[Pointer] = if run.val_set.is_empty() {
            &[Pointer::Checkpoint, Pointer::Model]
        } else {
            &[Pointer::Checkpoint]
        };
        run.save(&model, &optimizer, &state, pointers)?;
    }
    // Training is over either way: a request to stop here changes nothing.
    let _ = on_progress(&run.report(TrainEvent::Finished, &state));
    Ok(TrainSummary {
        steps: state.step,
        epochs: state.epoch,
        best_val_loss: state.best_val_loss,
        final_train_loss: last_epoch_mean(&state.history),
        stopped_early: course.stopped_early,
        interrupted: course.interrupted,
        history: state.history,
    })
}

/// How a run has gone so far, beyond what a snapshot keeps.
#[derive(Default)]
struct Course {
    stopped_early: bool,
    interrupted: bool,
    steps_since_checkpoint: usize,
}

/// What one call of [`train`] works with: where it saves, the standardised data and its
/// windows, and its clock.
struct Run<'a> {
    dir: &'a Path,
    data: &'a TrainingData,
    options: &'a TrainOptions,
    device: Device,
    config: ChoreoConfig,
    normaliser: Normaliser,
    train_set: Vec<Sequence>,
    val_set: Vec<Sequence>,
    windows: Vec<Window>,
    batches_per_epoch: usize,
    started: Instant,
    /// Training time of the earlier runs this one resumes.
    elapsed_before: f64,
    steps_at_start: usize,
}

impl<'a> Run<'a> {
    /// A new model (seeded, its normaliser fitted on the training split) or the checkpoint of
    /// `dir` with its configuration, optimizer state and position, checked against `data`.
    fn start(
        dir: &'a Path,
        data: &'a TrainingData,
        config: &ChoreoConfig,
        options: &'a TrainOptions,
        device: &Device,
    ) -> Result<(Run<'a>, DanceModel, ModuleOptimizer, TrainState)> {
        let resumed = if options.resume {
            Some(load_snapshot(dir, Pointer::Checkpoint, device)?)
        } else {
            None
        };
        let config = resumed.as_ref().map_or(config, |r| &r.config).clone();
        config.model.validate()?;
        config.training.validate()?;
        check_data(data, &config)?;
        let mut optimizer = adam(&config);
        let (model, normaliser, state) = match resumed {
            Some(snapshot) => {
                optimizer = load_optimizer(&snapshot.path, optimizer)?;
                (snapshot.model, snapshot.normaliser, snapshot.state)
            }
            None => {
                device.seed(config.training.seed);
                let model = DanceModel::new(&config.model, device);
                let normaliser = Normaliser::fit(&data.train, config.model.input_dim)?;
                (model, normaliser, TrainState::default())
            }
        };
        let train_set = standardised(&data.train, &normaliser);
        let val_set = standardised(&data.validation, &normaliser);
        let frames: Vec<usize> = train_set.iter().map(|s| s.frames).collect();
        let windows = plan_windows(&frames, &config.training.windows);
        let batches_per_epoch = windows.len().div_ceil(config.training.windows.batch_size);
        let run = Run {
            dir,
            data,
            options,
            device: device.clone(),
            config,
            normaliser,
            train_set,
            val_set,
            windows,
            batches_per_epoch,
            started: Instant::now(),
            elapsed_before: state.elapsed_seconds,
            steps_at_start: state.step,
        };
        Ok((run, model, optimizer, state))
    }

    /// Writes a snapshot of everything and points `pointers` at it.
    fn save(
        &self,
        model: &DanceModel,
        optimizer: &ModuleOptimizer,
        state: &TrainState,
        pointers: &[Pointer],
    ) -> Result<()> {
        let parts = SnapshotParts {
            config: &self.config,
            normaliser: &self.normaliser,
            skeleton: &self.data.skeleton,
            optimizer: Some(optimizer),
            state,
        };
        let name = write_snapshot(self.dir, model, &parts)?;
        for &pointer in pointers {
            set_pointer(self.dir, pointer, &name)?;
        }
        remove_unreferenced(self.dir)?;
        write_loss_history(self.dir, &state.history, self.options.loss_plot)
    }

    /// Training time so far, over all runs.
    fn elapsed(&self) -> Duration {
        Duration::from_secs_f64(self.elapsed_before) + self.started.elapsed()
    }

    /// The time to the last epoch at this run's speed so far.
    fn eta(&self, state: &TrainState) -> Option<Duration> {
        let total_steps = self.config.training.epochs * self.batches_per_epoch;
        let done = state.step.saturating_sub(self.steps_at_start);
        (done > 0).then(|| {
            self.started
                .elapsed()
                .mul_f64(total_steps.saturating_sub(state.step) as f64 / done as f64)
        })
    }

    fn report(&self, event: TrainEvent, state: &TrainState) -> TrainProgress {
        TrainProgress {
            event,
            step: state.step,
            epoch: state.epoch,
            epochs: self.config.training.epochs,
            batch: state.next_batch,
            batches_per_epoch: self.batches_per_epoch,
            train_loss: state.history.last().map(|r| r.train_loss),
            val_loss: state.history.iter().rev().find_map(|r| r.val_loss),
            elapsed: self.elapsed(),
            eta: self.eta(state),
        }
    }

    /// The epoch's remaining batches, one optimizer step each, with a checkpoint every
    /// `checkpoint_every_steps`; stops early at the step limit or when the callback asks.
    fn epoch_steps(
        &self,
        mut model: DanceModel,
        optimizer: &mut ModuleOptimizer,
        state: &mut TrainState,
        batches: &[&[Window]],
        course: &mut Course,
        on_progress: &mut impl FnMut(&TrainProgress) -> ControlFlow<()>,
    ) -> Result<DanceModel> {
        while state.next_batch < batches.len() {
            if self.options.max_steps.is_some_and(|max| state.step >= max) {
                break;
            }
            model = self.step(model, optimizer, state, batches[state.next_batch]);
            course.interrupted = on_progress(&self.report(TrainEvent::Step, state)).is_break();
            course.steps_since_checkpoint += 1;
            if course.interrupted {
                break; // the checkpoint after the loop saves this step
            }
            let every = self.config.training.checkpoint_every_steps;
            if every > 0
                && course.steps_since_checkpoint >= every
                && state.next_batch < batches.len()
            {
                state.elapsed_seconds = self.elapsed().as_secs_f64();
                self.save(&model, optimizer, state, &[Pointer::Checkpoint])?;
                course.steps_since_checkpoint = 0;
                course.interrupted =
                    on_progress(&self.report(TrainEvent::Checkpoint, state)).is_break();
                if course.interrupted {
                    break;
                }
            }
        }
        Ok(model)
    }

    /// One optimizer step on `windows`: forward, masked MSE, backward, Adam.
    fn step(
        &self,
        model: DanceModel,
        optimizer: &mut ModuleOptimizer,
        state: &mut TrainState,
        windows: &[Window],
    ) -> DanceModel {
        let model_config = &self.config.model;
        // Seeding every step from (seed, step) makes dropout masks independent of where a run
        // was interrupted, so a resumed run continues exactly as an uninterrupted one.
        self.device.seed(
            self.config.training.seed ^ (state.step as u64 + 1).wrapping_mul(0x2545_F491_4F6C_DD1D),
        );
        let batch = make_batch(
            &self.train_set,
            windows,
            model_config.input_dim,
            model_config.output_dim(),
            &self.device,
        );
        let loss = masked_mse(model.forward(batch.features.clone()), &batch);
        let loss_value = f64::from(loss.clone().into_scalar::<f32>());
        let gradients = GradientsParams::from_grads(loss.backward(), &model);
        let model = optimizer.step(self.config.training.learning_rate, model, gradients);
        state.step += 1;
        state.next_batch += 1;
        state.history.push(HistoryRow {
            step: state.step,
            epoch: state.epoch,
            train_loss: loss_value,
            val_loss: None,
        });
        model
    }

    /// The end of an epoch: the validation loss, early stopping, and a snapshot when a
    /// checkpoint is due or the model is the best so far.
    fn end_epoch(
        &self,
        model: &DanceModel,
        optimizer: &ModuleOptimizer,
        state: &mut TrainState,
        course: &mut Course,
    ) -> Result<()> {
        let training = &self.config.training;
        let val_loss = validation_loss(model, &self.val_set, &self.config, &self.options.device);
        if let (Some(val), Some(last)) = (val_loss, state.history.last_mut()) {
            last.val_loss = Some(val);
        }
        let improved = match (val_loss, state.best_val_loss) {
            (Some(val), Some(best)) => val < best - training.early_stopping_min_delta,
            (Some(_), None) => true,
            (None, _) => true,
        };
        if improved {
            state.best_val_loss = val_loss.or(state.best_val_loss);
            state.epochs_without_improvement = 0;
        } else {
            state.epochs_without_improvement += 1;
        }
        state.epoch += 1;
        state.next_batch = 0;
        let patience = training.early_stopping_patience;
        course.stopped_early = patience > 0 && state.epochs_without_improvement >= patience;
        state.finished = course.stopped_early || state.epoch >= training.epochs;
        state.elapsed_seconds = self.elapsed().as_secs_f64();
        // A new best validation loss must be kept now; otherwise an epoch end is just a step,
        // and saving a snapshot after each one would dominate training in the thesis mode
        // (one step per epoch).
        let every = training.checkpoint_every_steps;
        let checkpoint_due = every == 0 || course.steps_since_checkpoint >= every || state.finished;
        let new_best = improved && val_loss.is_some();
        if checkpoint_due || new_best {
            let pointers: &[Pointer] = if improved {
                &[Pointer::Checkpoint, Pointer::Model]
            } else {
                &[Pointer::Checkpoint]
            };
            self.save(model, optimizer, state, pointers)?;
            course.steps_since_checkpoint = 0;
        }
        Ok(())
    }
}

fn adam(config: &ChoreoConfig) -> ModuleOptimizer {
    let clip = config.training.gradient_clip_norm;
    AdamConfig::new()
        .with_epsilon(config.training.adam_epsilon)
        .with_grad_clipping((clip > 0.0).then_some(GradientClippingConfig::Norm(clip)))
        .init()
}

fn check_data(data: &TrainingData, config: &ChoreoConfig) -> Result<()> {
    if data.train.is_empty() {
        return Err(ThesisError::NoData(
            "the training split holds no sequence".into(),
        ));
    }
    let joints = data.skeleton.joint_count();
    if joints != config.model.joints {
        return Err(ThesisError::Mismatch {
            path: "training data".into(),
            what: "joints of the skeleton vs joints of the model config".into(),
            expected: config.model.joints.to_string(),
            found: joints.to_string(),
        });
    }
    for sequence in data.train.iter().chain(&data.validation) {
        sequence.check_feature_dim(config.model.input_dim)?;
        sequence.check_target_dim(config.model.output_dim())?;
    }
    Ok(())
}

fn standardised(sequences: &[Sequence], normaliser: &Normaliser) -> Vec<Sequence> {
    sequences
        .iter()
        .map(|s| {
            let mut s = s.clone();
            normaliser.apply(&mut s.features);
            s
        })
        .collect()
}

/// The windows of an epoch in their shuffled order, a pure function of seed and epoch.
fn epoch_order(windows: &[Window], seed: u64, epoch: usize) -> Vec<Window> {
    let mut order = windows.to_vec();
    Shuffler::new(seed, epoch as u64).shuffle(&mut order);
    order
}

/// Frame-weighted MSE over whole validation sequences, one at a time, by the training model
/// without autodiff (and without dropout).
fn validation_loss(
    model: &DanceModel,
    sequences: &[Sequence],
    config: &ChoreoConfig,
    device: &Device,
) -> Option<f64> {
    if sequences.is_empty() {
        return None;
    }
    let model = model.valid();
    let mut squared = 0.0;
    let mut counted = 0;
    for (index, sequence) in sequences.iter().enumerate() {
        let window = [Window {
            sequence: index,
            start: 0,
            len: sequence.frames,
        }];
        let batch = make_batch(
            sequences,
            &window,
            config.model.input_dim,
            config.model.output_dim(),
            device,
        );
        let mse = masked_mse(model.forward(batch.features.clone()), &batch);
        squared += f64::from(mse.into_scalar::<f32>()) * batch.counted as f64;
        counted += batch.counted;
    }
    Some(squared / counted as f64)
}

fn last_epoch_mean(history: &[HistoryRow]) -> Option<f64> {
    let last = history.last()?.epoch;
    let losses: Vec<f64> = history
        .iter()
        .filter(|r| r.epoch == last)
        .map(|r| r.train_loss)
        .collect();
    Some(losses.iter().sum::<f64>() / losses.len() as f64)
}
