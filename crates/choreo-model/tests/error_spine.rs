//! The facade's errors wrap the errors of the crates below instead of copying them: walking
//! `source()` from a `ModelError` reaches the thesis network's error and, below it, the BVH
//! error with the file and line that failed.

use choreo_model::{Choreographer, ErrorKind, Method, ModelError};
use std::error::Error;
use test_support::model_dirs::thesis_model_with_a_broken_skeleton;

/// `error` and each of its causes, outermost first.
fn chain<'a>(error: &'a ModelError) -> Vec<&'a (dyn Error + 'static)> {
    let mut causes: Vec<&'a (dyn Error + 'static)> = Vec::new();
    let mut next: Option<&'a (dyn Error + 'static)> = Some(error);
    while let Some(cause) = next {
        causes.push(cause);
        next = cause.source();
    }
    causes
}

#[test]
fn a_bad_bvh_in_a_model_folder_is_reached_through_the_facades_sources() {
    let dir = tempfile::tempdir().unwrap();
    let broken = thesis_model_with_a_broken_skeleton(dir.path());
    let (skeleton, line) = (&broken.skeleton, broken.line);
    let error = Choreographer::load(&broken.model, Some(Method::Thesis))
        .expect_err("a broken skeleton must not load");

    let causes = chain(&error);
    let thesis = causes
        .iter()
        .position(|e| e.downcast_ref::<thesis_lstm::ThesisError>().is_some())
        .expect("the thesis network's error is a cause");
    let bvh = causes
        .iter()
        .position(|e| e.downcast_ref::<bvh::BvhError>().is_some())
        .expect("the BVH error is a cause");
    assert!(
        thesis > 0 && bvh > thesis,
        "facade, then thesis, then BVH: {causes:?}"
    );
    let bvh_error = causes[bvh].downcast_ref::<bvh::BvhError>().unwrap();
    assert_eq!(bvh_error.path(), Some(skeleton.as_path()));
    assert_eq!(bvh_error.line(), Some(line));

    // The facade answers from the wrapped error: the skeleton is the model's file, not the
    // caller's BVH, and it still carries the file and line for a binding to show.
    assert_eq!(error.kind(), ErrorKind::Model);
    assert_eq!(error.bvh_error().and_then(|e| e.line()), Some(line));
    assert!(error.missing_path().is_none());
    let message = error.to_string();
    assert!(
        message.contains(&format!("{}:{line}:", skeleton.display())),
        "{message}"
    );
}

#[test]
fn a_missing_model_file_is_a_missing_path_through_the_wrapped_error() {
    let dir = tempfile::tempdir().unwrap();
    let broken = thesis_model_with_a_broken_skeleton(dir.path());
    let skeleton = &broken.skeleton;
    std::fs::remove_file(skeleton).unwrap();
    let error = Choreographer::load(&broken.model, Some(Method::Thesis))
        .expect_err("a model without its skeleton must not load");
    assert!(
        chain(&error)
            .iter()
            .any(|e| e.downcast_ref::<thesis_lstm::ThesisError>().is_some()),
        "{error:?}"
    );
    assert_eq!(error.missing_path(), Some(skeleton.as_path()), "{error:?}");
    assert_eq!(error.kind(), ErrorKind::Model);
}
