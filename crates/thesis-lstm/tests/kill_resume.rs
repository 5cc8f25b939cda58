//! SIGKILL at arbitrary moments of training never leaves a model directory that fails to load,
//! and resuming continues the loss curve exactly where the checkpoint left it.
//!
//! The test re-runs its own binary as the training child (`child_trains_until_killed` does the
//! work only when `CHOREO_MODEL_KILL_DIR` is set).

use test_support::thesis as common;

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use thesis_lstm::{ChoreoConfig, ThesisError, ThesisNetwork, TrainOptions, default_device, train};

const DIR_VAR: &str = "CHOREO_MODEL_KILL_DIR";
const TOTAL_STEPS: usize = 120;

fn config() -> ChoreoConfig {
    let mut config = common::config();
    config.training.epochs = 100;
    config.training.checkpoint_every_steps = 1;
    config.model.dropout = 0.2;
    config
}

fn options(resume: bool) -> TrainOptions {
    TrainOptions {
        resume,
        max_steps: Some(TOTAL_STEPS),
        ..TrainOptions::default()
    }
}

#[test]
fn child_trains_until_killed() {
    let Ok(dir) = std::env::var(DIR_VAR) else {
        return;
    };
    train(
        Path::new(&dir),
        &common::data(),
        &config(),
        &options(false),
        common::keep_going,
    )
    .unwrap();
}

#[test]
fn killed_training_loads_and_resumes_where_it_stopped() {
    let reference_dir = common::temp_dir("kill-reference");
    let reference = train(
        &reference_dir,
        &common::data(),
        &config(),
        &options(false),
        common::keep_going,
    )
    .unwrap();
    assert_eq!(reference.steps, TOTAL_STEPS);

    let exe = std::env::current_exe().unwrap();
    for (attempt, delay_ms) in [150u64, 400, 800].into_iter().enumerate() {
        let dir = common::temp_dir(&format!("kill-{attempt}"));
        let mut child = Command::new(&exe)
            .args(["--exact", "child_trains_until_killed", "--test-threads=1"])
            .env(DIR_VAR, &dir)
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        child.kill().unwrap(); // SIGKILL on Unix
        child.wait().unwrap();

        match ThesisNetwork::load(&dir, &default_device()) {
            Ok(_) => {}
            // Killed before the first snapshot: nothing was claimed yet.
            Err(ThesisError::NoModel { .. }) => assert!(!dir.join("CHECKPOINT").exists()),
            Err(e) => panic!("a killed run left a directory that fails to load: {e}"),
        }
        if !dir.join("CHECKPOINT").exists() {
            continue;
        }
        let resumed = train(
            &dir,
            &common::data(),
            &config(),
            &options(true),
            common::keep_going,
        )
        .unwrap();
        assert_eq!(resumed.steps, TOTAL_STEPS);
        // The history is the uninterrupted run's, step for step: no restart from step 0, and the
        // same batches, dropout masks and Adam state after the resume point.
        assert_eq!(resumed.history.len(), reference.history.len());
        for (r, e) in resumed.history.iter().zip(&reference.history) {
            assert_eq!(r.step, e.step);
            let tolerance = 1e-5 * e.train_loss.abs().max(1e-3);
            assert!(
                (r.train_loss - e.train_loss).abs() < tolerance,
                "attempt {attempt}, step {}: resumed loss {} vs uninterrupted {}",
                r.step,
                r.train_loss,
                e.train_loss
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::remove_dir_all(reference_dir).unwrap();
}
