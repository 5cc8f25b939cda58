//! Training, masking, saving and loading on a tiny synthetic data set.

use test_support::thesis as common;

use thesis_lstm::data::{Window, make_batch, masked_mse};
use thesis_lstm::{
    DanceModel, ThesisError, ThesisNetwork, TrainOptions, default_device, metrics, train,
};

#[test]
fn overfits_a_tiny_pair() {
    let _serial = common::serial();
    let dir = common::temp_dir("overfit");
    let mut data = common::data();
    data.train.truncate(1);
    let mut config = common::config();
    config.training.epochs = 150;
    config.training.checkpoint_every_steps = 0;
    let summary = common::train_to_end(&dir, &data, &config).unwrap();
    let first = summary.history[0].train_loss;
    let last = summary.final_train_loss.unwrap();
    // The targets' variance is about 0.01; a model that learned nothing stays near it.
    assert!(last < 2e-4, "final training loss {last} (first {first})");
    assert!(last < first / 20.0);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn padding_does_not_change_the_loss() {
    let _serial = common::serial();
    let device = default_device();
    device.seed(1);
    let config = common::config();
    let model = DanceModel::new(&config.model, &device);
    let data = common::data();
    let (input, output) = (config.model.input_dim, config.model.output_dim());
    let short = Window {
        sequence: 1,
        start: 0,
        len: 40,
    };
    let long = Window {
        sequence: 0,
        start: 0,
        len: 48,
    };
    // The short sequence alone, and in a batch where it is padded to 48 frames.
    let alone = make_batch(&data.train, &[short], input, output, &device);
    let padded = make_batch(&data.train, &[long, short], input, output, &device);
    let loss_alone: f32 = masked_mse(model.forward(alone.features.clone()), &alone).into_scalar();
    let loss_long: f32 = {
        let b = make_batch(&data.train, &[long], input, output, &device);
        masked_mse(model.forward(b.features.clone()), &b).into_scalar()
    };
    let loss_padded: f32 =
        masked_mse(model.forward(padded.features.clone()), &padded).into_scalar();
    // Frame-weighted mean of the two rows, padding excluded.
    let expected = (loss_alone * 40.0 + loss_long * 48.0) / 88.0;
    assert!(
        (loss_padded - expected).abs() < 1e-6 * expected.max(1.0),
        "{loss_padded} vs {expected}"
    );
    // And a loss that counted the padding would differ: padding frames predict non-zero.
    let unmasked: f32 = {
        let pred = model.forward(padded.features.clone());
        (pred - padded.targets.clone())
            .square()
            .mean()
            .into_scalar()
    };
    assert!((unmasked - loss_padded).abs() > 1e-4);
}

#[test]
fn training_is_deterministic_for_a_seed() {
    let _serial = common::serial();
    let data = common::data();
    let mut config = common::config();
    config.training.epochs = 2;
    config.model.dropout = 0.3;
    let run = |name: &str| {
        let dir = common::temp_dir(name);
        let s = common::train_to_end(&dir, &data, &config).unwrap();
        std::fs::remove_dir_all(dir).unwrap();
        s.history.iter().map(|r| r.train_loss).collect::<Vec<_>>()
    };
    assert_eq!(run("det-a"), run("det-b"));
}

#[test]
fn save_then_load_gives_identical_outputs_and_reports_progress() {
    let _serial = common::serial();
    let dir = common::temp_dir("roundtrip");
    let data = common::data();
    let config = common::config();
    let mut events = Vec::new();
    // The loss curve is the caller's to draw (choreo-evaluation's `loss_plot`, whose PNG is
    // tested there): this one writes the rows it is handed, so the file shows what training
    // handed it at the last checkpoint.
    let options = TrainOptions {
        loss_plot: Some(|history| Ok(format!("{} rows", history.len()).into_bytes())),
        ..TrainOptions::default()
    };
    let summary = train(&dir, &data, &config, &options, |p| {
        events.push(p.event);
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(summary.epochs, config.training.epochs);
    assert!(events.contains(&thesis_lstm::TrainEvent::EpochEnd));
    assert!(dir.join("loss_history.csv").exists());
    let curve = std::fs::read_to_string(dir.join("loss_curve.png")).unwrap();
    assert_eq!(curve, format!("{} rows", summary.steps));
    let csv = std::fs::read_to_string(dir.join("loss_history.csv")).unwrap();
    assert_eq!(csv.lines().count(), summary.steps + 1);

    let device = default_device();
    let a = ThesisNetwork::load(&dir, &device).unwrap();
    let b = ThesisNetwork::load(&dir, &device).unwrap();
    let features = &data.validation[0].features;
    let pa = a.predict(features).unwrap();
    assert_eq!(pa, b.predict(features).unwrap());
    // Chunked prediction carries the LSTM state: equal to one pass.
    let chunked = a.predict_chunked(features, 5, |_, _| {}).unwrap();
    for (x, y) in pa.iter().zip(&chunked) {
        assert!((x - y).abs() < 1e-5);
    }
    // Generation: unit quaternions, signs continuous per joint.
    let dance = a.generate(features).unwrap();
    assert_eq!((dance.frames, dance.joints), (32, common::JOINTS));
    for q in &dance.rotations {
        assert!((q.length() - 1.0).abs() < 1e-9);
    }
    for f in 1..dance.frames {
        for j in 0..dance.joints {
            assert!(dance.frame(f)[j].dot(dance.frame(f - 1)[j]) >= 0.0);
        }
    }
    // The model beats predicting zeros on its own validation data; metrics sanity.
    let target = &data.validation[0].targets;
    assert!(metrics::mse(&pa, target) < metrics::mse(&vec![0.0; target.len()], target));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn wrong_feature_dimension_fails_clearly() {
    let _serial = common::serial();
    let dir = common::temp_dir("wrongdim");
    let data = common::data();
    let mut config = common::config();
    config.training.epochs = 1;
    common::train_to_end(&dir, &data, &config).unwrap();
    let model = ThesisNetwork::load(&dir, &default_device()).unwrap();
    let err = model.predict(&[0.0; 7]).unwrap_err();
    assert!(matches!(err, ThesisError::Shape { .. }), "{err}");
    assert!(err.to_string().contains("feature dimension 6"), "{err}");

    // Training data whose features have another dimension than the config.
    let mut bad = config.clone();
    bad.model.input_dim = 5;
    let other_dir = common::temp_dir("wrongdim2");
    let err = common::train_to_end(&other_dir, &data, &bad).unwrap_err();
    let _ = std::fs::remove_dir_all(&other_dir);
    assert!(
        err.to_string()
            .contains("audio feature dimension does not match: expected 5"),
        "{err}"
    );

    // A normaliser of another dimension in the model directory.
    let snapshot = std::fs::read_to_string(dir.join("MODEL")).unwrap();
    let normaliser = dir
        .join("snapshots")
        .join(snapshot.trim())
        .join("normaliser.json");
    std::fs::write(&normaliser, r#"{"mean":[0,0,0],"std":[1,1,1]}"#).unwrap();
    let err = ThesisNetwork::load(&dir, &default_device()).unwrap_err();
    assert!(err.to_string().contains("normaliser.json"), "{err}");
    assert!(err.to_string().contains("expected 6, found 3"), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn mismatched_skeleton_fails_clearly() {
    let _serial = common::serial();
    let mut data = common::data();
    let config = common::config();
    // A skeleton with one joint for a two-joint model.
    data.skeleton = thesis_lstm::SkeletonHeader::parse(
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n}\n",
    )
    .unwrap();
    let dir = common::temp_dir("skel");
    let err = common::train_to_end(&dir, &data, &config).unwrap_err();
    assert!(err.to_string().contains("joints of the skeleton"), "{err}");
    assert!(err.to_string().contains("expected 2, found 1"), "{err}");

    // A model directory whose skeleton was swapped for one with another joint count.
    let data = common::data();
    let mut short = config.clone();
    short.training.epochs = 1;
    common::train_to_end(&dir, &data, &short).unwrap();
    let snapshot = std::fs::read_to_string(dir.join("MODEL")).unwrap();
    let skeleton = dir
        .join("snapshots")
        .join(snapshot.trim())
        .join("skeleton.bvh");
    std::fs::write(
        &skeleton,
        common::SKELETON.replace(
            "JOINT Spine",
            "JOINT Spine\n  {\n    OFFSET 0 1 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n  }\n  JOINT Neck",
        ),
    )
    .unwrap();
    let err = ThesisNetwork::load(&dir, &default_device()).unwrap_err();
    assert!(err.to_string().contains("skeleton.bvh"), "{err}");
    assert!(err.to_string().contains("expected 2, found 3"), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn baselines_behave_as_defined() {
    let _serial = common::serial();
    let device = default_device();
    let data = common::data();
    let output = 4 * common::JOINTS;
    let mean = metrics::mean_pose(&data.train, output);
    // Mean of component 3 (w of joint 0) lies between the extremes of the training targets.
    let w: Vec<f32> = data
        .train
        .iter()
        .flat_map(|s| s.targets.chunks(output).map(|f| f[3]))
        .collect();
    let (lo, hi) = w
        .iter()
        .fold((1.0f32, -1.0f32), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(mean[3] > lo && mean[3] < hi);
    // Nearest neighbour of a training frame is itself.
    let nn = metrics::NearestNeighbour::new(&data.train, common::INPUT_DIM, output, &device);
    let predicted = nn.predict(&data.train[0].features);
    assert_eq!(predicted, data.train[0].targets);
    // Angle error: identical rotations 0, a 90 degree turn about z gives 90.
    let id = [0.0, 0.0, 0.0, 1.0];
    let s = std::f32::consts::FRAC_1_SQRT_2;
    assert!(metrics::mean_angle_error_degrees(&id, &id) < 1e-6);
    assert!((metrics::mean_angle_error_degrees(&[0.0, 0.0, s, s], &id) - 90.0).abs() < 1e-4);
    // q and -q are the same rotation.
    assert!(metrics::mean_angle_error_degrees(&[0.0, 0.0, 0.0, -1.0], &id) < 1e-6);
}

#[test]
fn a_callback_that_breaks_saves_that_step_and_resuming_continues_exactly() {
    use std::ops::ControlFlow;
    let _serial = common::serial();
    let data = common::data();
    let config = common::config();
    let reference_dir = common::temp_dir("break-reference");
    let reference = common::train_to_end(&reference_dir, &data, &config).unwrap();
    // 9 windows in batches of 2: 5 batches per epoch. Step 5 ends epoch 0 before its
    // validation; step 7 is mid-epoch, after the checkpoint of step 6.
    for stop in [5, 7] {
        let dir = common::temp_dir(&format!("break-{stop}"));
        let mut last_step = 0;
        let stopped = train(&dir, &data, &config, &TrainOptions::default(), |p| {
            last_step = p.step;
            if p.step == stop {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
        assert!(stopped.interrupted);
        assert_eq!((stopped.steps, last_step), (stop, stop));
        ThesisNetwork::load(&dir, &default_device()).unwrap();

        let mut first_step = None;
        let options = TrainOptions {
            resume: true,
            ..TrainOptions::default()
        };
        let resumed = train(&dir, &data, &config, &options, |p| {
            first_step.get_or_insert(p.step);
            ControlFlow::Continue(())
        })
        .unwrap();
        assert!(!resumed.interrupted);
        // The stopped step itself was checkpointed: the resumed run goes on after it (step 5
        // first finishes epoch 0 with its validation, reported at step 5).
        let expected_first = if stop == 5 { 5 } else { stop + 1 };
        assert_eq!(first_step, Some(expected_first), "stop at {stop}");
        assert_eq!(resumed.history.len(), reference.history.len());
        for (r, e) in resumed.history.iter().zip(&reference.history) {
            assert_eq!(r.step, e.step);
            assert!((r.train_loss - e.train_loss).abs() < 1e-5 * e.train_loss.abs().max(1e-3));
            assert_eq!(
                r.val_loss.is_some(),
                e.val_loss.is_some(),
                "step {}",
                r.step
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::remove_dir_all(reference_dir).unwrap();
}
