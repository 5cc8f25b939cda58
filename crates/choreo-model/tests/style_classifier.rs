//! The style classifier on the real dances of Dance-with-Melody (imported from
//! `$CHOREO_DATA/dance-with-melody`; skipped with a message when it is absent, a failure under
//! `CI=true`): leave-one-dance-out, at least 90 % of all windows are recognised as their
//! dance's style, and the built-in classifier is the one the training split makes.

use choreo_model::dataset::Split;
use choreo_model::dataset::dance_with_melody::{ImportOptions, import};
use choreo_model::style::{style_leave_one_out, styled_dances, train_style_classifier};

#[test]
fn leave_one_dance_out_recognises_nine_windows_in_ten_and_the_builtin_is_the_training_splits() {
    let test = "the style classifier on Dance-with-Melody";
    let Some(source) = test_support::shared_path(test, "dance-with-melody") else {
        return;
    };
    let data = tempfile::tempdir().unwrap();
    import(&source, data.path(), &ImportOptions::default(), |_| {}).unwrap();
    let dances = styled_dances(data.path(), None).unwrap();
    assert_eq!(dances.len(), 32);

    let report = style_leave_one_out(&dances).unwrap();
    let accuracy = report.accuracy();
    eprintln!("leave-one-dance-out accuracy: {:.1} %", 100.0 * accuracy);
    assert!(accuracy >= 0.9, "accuracy {accuracy}");
    // The tango has a single dance: held out, no tango is left to learn from. Every other
    // style is recognised on its own.
    let confusion = report.confusion();
    for (k, style) in report.styles.iter().enumerate() {
        if style != "tango" {
            assert!(confusion[k][k] >= 0.9, "{style}: {:?}", confusion[k]);
        }
    }

    // The embedded classifier: trained on the training split only, as `choreo train` does.
    let builtin = choreo_model::builtin_style_classifier().unwrap();
    let retrained = train_style_classifier(data.path()).unwrap();
    assert_eq!(builtin.styles, retrained.styles);
    assert_eq!(builtin.training_windows, retrained.training_windows);
    let close = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-6 * (1.0 + x.abs()))
    };
    assert!(close(&builtin.mean, &retrained.mean));
    for (a, b) in builtin.weights.iter().zip(&retrained.weights) {
        assert!(
            close(a, b),
            "the built-in classifier is not the training split's"
        );
    }
    let validation: Vec<_> = dances.iter().filter(|d| d.split == Split::Val).collect();
    assert_eq!(validation.len(), 4);
    for dance in validation {
        assert_eq!(
            builtin.classify_windows(&dance.motion).unwrap(),
            retrained.classify_windows(&dance.motion).unwrap(),
            "{}",
            dance.name
        );
    }
}
