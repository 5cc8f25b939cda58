//! Synthetic paired data for the thesis network's tests (feature `thesis`): smooth "music"
//! features and joint rotations that are a function of them, small enough to overfit in
//! seconds, a tiny config, and the lock that keeps burn's per-process seed to one test.

use std::ops::ControlFlow;

use thesis_lstm::{
    ChoreoConfig, ModelConfig, Sequence, SkeletonHeader, TrainOptions, TrainProgress, TrainSummary,
    TrainingConfig, TrainingData, WindowConfig,
};

/// Feature dimensions of the synthetic "music".
pub const INPUT_DIM: usize = 6;
/// Joints of the synthetic skeleton.
pub const JOINTS: usize = 2;

/// The synthetic skeleton's BVH header.
pub const SKELETON: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 1 0
    }
  }
}
";

/// A sequence whose features are sines of a few frequencies (phase-shifted by `phase`) and
/// whose joints rotate about z and x by angles proportional to two of the features.
pub fn sequence(frames: usize, phase: f32) -> Sequence {
    let mut features = Vec::with_capacity(frames * INPUT_DIM);
    let mut targets = Vec::with_capacity(frames * 4 * JOINTS);
    for f in 0..frames {
        let t = f as f32 * 0.15 + phase;
        let row: Vec<f32> = (0..INPUT_DIM)
            .map(|d| (t * (1.0 + d as f32 * 0.5)).sin() * 10.0 + 3.0)
            .collect();
        let a = (row[0] - 3.0) * 0.05;
        let b = (row[1] - 3.0) * 0.05;
        // joint 0 about z by a, joint 1 about x by b: (x, y, z, w)
        targets.extend_from_slice(&[0.0, 0.0, (a / 2.0).sin(), (a / 2.0).cos()]);
        targets.extend_from_slice(&[(b / 2.0).sin(), 0.0, 0.0, (b / 2.0).cos()]);
        features.extend(row);
    }
    Sequence::new(features, targets, frames).unwrap()
}

/// Two training sequences and one validation sequence of the synthetic data.
pub fn data() -> TrainingData {
    TrainingData {
        train: vec![sequence(48, 0.0), sequence(40, 1.3)],
        validation: vec![sequence(32, 2.1)],
        skeleton: SkeletonHeader::parse(SKELETON).unwrap(),
    }
}

/// A tiny network and a short training, for tests that train.
pub fn config() -> ChoreoConfig {
    let model = ModelConfig::new()
        .with_input_dim(INPUT_DIM)
        .with_joints(JOINTS)
        .with_hidden(16)
        .with_lstm_layers(2)
        .with_dropout(0.0);
    let training = TrainingConfig::new()
        .with_learning_rate(0.01)
        .with_epochs(4)
        .with_early_stopping_patience(0)
        .with_checkpoint_every_steps(3)
        .with_windows(
            WindowConfig::new()
                .with_length(16)
                .with_stride(8)
                .with_batch_size(2),
        );
    ChoreoConfig::new(model, training)
}

/// A progress callback that lets training run to its end.
pub fn keep_going(_: &TrainProgress) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

/// Trains into `dir` with the default options until the config says stop.
pub fn train_to_end(
    dir: &std::path::Path,
    data: &TrainingData,
    config: &ChoreoConfig,
) -> thesis_lstm::Result<TrainSummary> {
    thesis_lstm::train(dir, data, config, &TrainOptions::default(), keep_going)
}

/// A fresh folder `choreo-model-NAME-PID` in the temporary directory (removed if left over).
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("choreo-model-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// burn seeds its random generator per process, not per thread: tests that seed and draw
/// (initialisation, dropout) hold this lock so that parallel tests do not interleave draws.
pub fn serial() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}
