//! The model directory on disk and its crash-safe snapshots.
//!
//! ```text
//! MODEL_DIR/
//!   MODEL                 name of the snapshot to generate with (best validation loss so far)
//!   CHECKPOINT            name of the snapshot to resume training from (the latest)
//!   snapshots/<name>/     config.toml, normaliser.json, skeleton.bvh, weights.bpk,
//!                         optimizer.bpk, progress.json and manifest.json (fingerprints of the rest)
//!   loss_history.csv      train and validation loss per step
//!   loss_curve.png        the same as a plot (drawn by the caller's `TrainOptions::loss_plot`)
//! ```
//!
//! A snapshot is written into a temporary directory ([`atomic_file::AtomicDir`]: everything in
//! it fsynced, then renamed into place whole), and only then do the pointer files (replaced
//! atomically) name it. So a process killed at any moment leaves both pointers naming complete
//! snapshots.
//!
//! The file names, the manifest and the pointers' rules are `thesis-files`'s, which reads and
//! checks them without burn.

use std::fs;
use std::path::{Path, PathBuf};

use atomic_file::AtomicDir;
use burn::module::Module;
use burn::optim::ModuleOptimizer;
use burn::tensor::Device;
use serde::{Deserialize, Serialize};

use crate::config::ChoreoConfig;
use crate::error::{Result, ThesisError, WeightsError};
use crate::fsutil::{read_bytes, read_text, write_atomic};
use crate::model::DanceModel;
use crate::normaliser::Normaliser;
use crate::skeleton::SkeletonHeader;

use thesis_files::{
    CONFIG, MANIFEST, Manifest, NORMALISER, OPTIMIZER, PROGRESS, SKELETON, SNAPSHOTS, WEIGHTS,
    fingerprint,
};

/// Which snapshot a pointer file names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pointer {
    /// The model used for generation (`MODEL`).
    Model,
    /// The latest training state (`CHECKPOINT`).
    Checkpoint,
}

impl Pointer {
    fn file_name(self) -> &'static str {
        match self {
            Pointer::Model => "MODEL",
            Pointer::Checkpoint => "CHECKPOINT",
        }
    }
}

/// One row of the loss history.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    /// Optimizer steps done, this one included.
    pub step: usize,
    /// Epoch of the step (0-based).
    pub epoch: usize,
    /// Training loss of the step's batch.
    pub train_loss: f64,
    /// Validation loss, on the last step of an epoch when there is validation data.
    pub val_loss: Option<f64>,
}

/// Where training stands: what resuming needs besides weights and optimizer state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainState {
    /// Optimizer steps done.
    pub step: usize,
    /// The epoch in progress (0-based).
    pub epoch: usize,
    /// Index, in the epoch's shuffled order, of the next batch to train on.
    pub next_batch: usize,
    /// Best validation loss so far.
    pub best_val_loss: Option<f64>,
    /// Epochs since the validation loss last improved.
    pub epochs_without_improvement: usize,
    /// Training seconds spent before this snapshot, over all runs.
    pub elapsed_seconds: f64,
    /// Whether training has finished (epochs done or stopped early).
    pub finished: bool,
    /// The loss history up to this snapshot.
    pub history: Vec<HistoryRow>,
}

/// What a snapshot holds besides the network.
pub(crate) struct SnapshotParts<'a> {
    pub config: &'a ChoreoConfig,
    pub normaliser: &'a Normaliser,
    pub skeleton: &'a SkeletonHeader,
    pub optimizer: Option<&'a ModuleOptimizer>,
    pub state: &'a TrainState,
}

/// A model read back from a snapshot, with everything checked to belong together.
pub(crate) struct LoadedSnapshot {
    pub path: PathBuf,
    pub config: ChoreoConfig,
    pub normaliser: Normaliser,
    pub skeleton: SkeletonHeader,
    pub model: DanceModel,
    pub state: TrainState,
}

/// Writes a complete snapshot of `model` and `parts` and returns its name (not yet pointed to).
pub(crate) fn write_snapshot(
    dir: &Path,
    model: &DanceModel,
    parts: &SnapshotParts<'_>,
) -> Result<String> {
    let snapshots = dir.join(SNAPSHOTS);
    fs::create_dir_all(&snapshots).map_err(|e| ThesisError::io(&snapshots, e))?;
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let name = format!("step-{:09}-{nanos}", parts.state.step);
    let final_path = snapshots.join(&name);
    let snapshot = AtomicDir::create(&final_path).map_err(|e| ThesisError::io(&final_path, e))?;
    let temp = snapshot.path().to_path_buf();
    let write = |file: &str, bytes: &[u8]| {
        snapshot
            .write_file(file, bytes)
            .map_err(|e| ThesisError::io(temp.join(file), e))
    };

    let config_text = parts
        .config
        .to_toml()
        .map_err(|e| ThesisError::format(temp.join(CONFIG), e))?;
    let normaliser_text =
        serde_json::to_string(parts.normaliser).map_err(json_error(&temp.join(NORMALISER)))?;
    let state_text =
        serde_json::to_string(parts.state).map_err(json_error(&temp.join(PROGRESS)))?;
    write(CONFIG, config_text.as_bytes())?;
    write(NORMALISER, normaliser_text.as_bytes())?;
    let skeleton_text = parts
        .skeleton
        .to_bvh_text(parts.config.fps)
        .map_err(|e| e.with_path(&temp.join(SKELETON)))?;
    write(SKELETON, skeleton_text.as_bytes())?;
    write(PROGRESS, state_text.as_bytes())?;
    // burn writes its files by path; committing syncs them with the rest.
    let weights = temp.join(WEIGHTS);
    model
        .clone()
        .save_file(&weights)
        .map_err(|e| weights_error(&weights, e))?;
    let mut files = vec![CONFIG, NORMALISER, SKELETON, PROGRESS, WEIGHTS];
    if let Some(optimizer) = parts.optimizer {
        let path = temp.join(OPTIMIZER);
        optimizer.save(&path).map_err(|e| weights_error(&path, e))?;
        files.push(OPTIMIZER);
    }
    let manifest = Manifest {
        input_dim: parts.config.model.input_dim,
        joints: parts.config.model.joints,
        step: parts.state.step,
        files: files
            .iter()
            .map(|f| Ok((f.to_string(), file_fingerprint(&temp.join(f))?)))
            .collect::<Result<_>>()?,
    };
    let manifest_text = manifest
        .to_json()
        .map_err(|e| ThesisError::format(temp.join(MANIFEST), e))?;
    write(MANIFEST, manifest_text.as_bytes())?;
    snapshot
        .commit_new()
        .map_err(|e| ThesisError::io(&final_path, e))?;
    Ok(name)
}

/// Points `pointer` at snapshot `name`, atomically.
pub(crate) fn set_pointer(dir: &Path, pointer: Pointer, name: &str) -> Result<()> {
    write_atomic(
        &dir.join(pointer.file_name()),
        format!("{name}\n").as_bytes(),
    )
}

/// The snapshot `pointer` names, if the pointer exists.
pub(crate) fn read_pointer(dir: &Path, pointer: Pointer) -> Result<Option<PathBuf>> {
    let path = dir.join(pointer.file_name());
    match read_text(&path) {
        Ok(text) => {
            let name =
                thesis_files::snapshot_name(&text).map_err(|e| ThesisError::format(&path, e))?;
            Ok(Some(dir.join(SNAPSHOTS).join(name)))
        }
        Err(ThesisError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
            Ok(None)
        }
        Err(e) => Err(e),
    }
}

/// Removes snapshots no pointer names and temporary directories of interrupted writes.
pub(crate) fn remove_unreferenced(dir: &Path) -> Result<()> {
    let keep: Vec<PathBuf> = [Pointer::Model, Pointer::Checkpoint]
        .into_iter()
        .filter_map(|p| read_pointer(dir, p).transpose())
        .collect::<Result<_>>()?;
    let snapshots = dir.join(SNAPSHOTS);
    let entries = fs::read_dir(&snapshots).map_err(|e| ThesisError::io(&snapshots, e))?;
    for entry in entries.flatten() {
        let path = entry.path();
        if !keep.contains(&path) {
            fs::remove_dir_all(&path).map_err(|e| ThesisError::io(&path, e))?;
        }
    }
    Ok(())
}

/// Reads the snapshot `pointer` names and checks that its parts belong together.
pub(crate) fn load_snapshot(
    dir: &Path,
    pointer: Pointer,
    device: &Device,
) -> Result<LoadedSnapshot> {
    let path = read_pointer(dir, pointer)?.ok_or_else(|| ThesisError::NoModel {
        path: dir.to_path_buf(),
        reason: format!(
            "no {} file; train a model into this directory first",
            pointer.file_name()
        ),
    })?;
    let config_path = path.join(CONFIG);
    let config = ChoreoConfig::from_model_file_text(&read_text(&config_path)?)
        .map_err(|e| ThesisError::format(&config_path, e))?;
    let normaliser_path = path.join(NORMALISER);
    let normaliser: Normaliser = serde_json::from_str(&read_text(&normaliser_path)?)
        .map_err(json_error(&normaliser_path))?;
    normaliser
        .validate()
        .map_err(|message| ThesisError::invalid(&normaliser_path, message))?;
    if normaliser.dim() != config.model.input_dim || normaliser.std.len() != normaliser.dim() {
        return Err(ThesisError::Mismatch {
            path: normaliser_path,
            what: "feature dimension of the normaliser vs input_dim of config.toml".into(),
            expected: config.model.input_dim.to_string(),
            found: format!(
                "{} means, {} deviations",
                normaliser.dim(),
                normaliser.std.len()
            ),
        });
    }
    let skeleton_path = path.join(SKELETON);
    let skeleton = SkeletonHeader::parse(&read_text(&skeleton_path)?)
        .map_err(|e| e.with_path(&skeleton_path))?;
    if skeleton.joint_count() != config.model.joints {
        return Err(ThesisError::Mismatch {
            path: skeleton_path,
            what: "joints of the skeleton vs joints of config.toml".into(),
            expected: config.model.joints.to_string(),
            found: skeleton.joint_count().to_string(),
        });
    }
    let progress_path = path.join(PROGRESS);
    let state: TrainState =
        serde_json::from_str(&read_text(&progress_path)?).map_err(json_error(&progress_path))?;
    // Before burn opens the weights by name: the manifest check reads every file it lists as a
    // regular file of bounded size.
    check_manifest(&path, &config, &state)?;
    let weights_path = path.join(WEIGHTS);
    let model = DanceModel::new(&config.model, device)
        .try_load_file(&weights_path)
        .map_err(|e| weights_error(&weights_path, e))?;
    Ok(LoadedSnapshot {
        path,
        config,
        normaliser,
        skeleton,
        model,
        state,
    })
}

/// Loads the optimizer state stored with a snapshot into `optimizer`.
pub(crate) fn load_optimizer(
    snapshot: &Path,
    optimizer: ModuleOptimizer,
) -> Result<ModuleOptimizer> {
    let path = snapshot.join(OPTIMIZER);
    optimizer.load(&path).map_err(|e| weights_error(&path, e))
}

/// Checks every file against the fingerprint the snapshot recorded when it was written, and the
/// manifest's own record of the model against the config and progress actually loaded.
fn check_manifest(snapshot: &Path, config: &ChoreoConfig, state: &TrainState) -> Result<()> {
    let path = snapshot.join(MANIFEST);
    // Its names are checked (plain snapshot files only, the loaded ones all vouched for)
    // before any file it names is opened.
    let manifest =
        Manifest::parse(&read_text(&path)?).map_err(|e| ThesisError::format(&path, e))?;
    for (what, recorded, loaded) in [
        ("input_dim", manifest.input_dim, config.model.input_dim),
        ("joints", manifest.joints, config.model.joints),
        ("step", manifest.step, state.step),
    ] {
        if recorded != loaded {
            return Err(ThesisError::Mismatch {
                path: path.clone(),
                what: format!("{what} of manifest.json vs the snapshot's config and progress"),
                expected: loaded.to_string(),
                found: recorded.to_string(),
            });
        }
    }
    for (file, expected) in &manifest.files {
        let found = file_fingerprint(&snapshot.join(file))?;
        if &found != expected {
            return Err(ThesisError::Mismatch {
                path: snapshot.join(file),
                what: "fingerprint recorded in manifest.json (the file was replaced)".into(),
                expected: expected.clone(),
                found,
            });
        }
    }
    Ok(())
}

fn file_fingerprint(path: &Path) -> Result<String> {
    read_bytes(path).map(|bytes| fingerprint(&bytes))
}

fn json_error(path: &Path) -> impl Fn(serde_json::Error) -> ThesisError + '_ {
    move |e| ThesisError::format(path, e)
}

fn weights_error(path: &Path, error: burn::store::RecordError) -> ThesisError {
    ThesisError::Weights {
        path: path.to_path_buf(),
        source: WeightsError::Record(error),
    }
}
