//! What a model directory holds ([`ModelDir`]) and which generator a training makes
//! ([`Method::to_train`]): the two decisions the CLI and Python leave to the facade.

use choreo_model::{ErrorKind, Method, ModelDir, ModelError};

fn builtin() -> std::path::PathBuf {
    test_support::workspace_root().join("models/builtin")
}

#[test]
fn the_builtin_folder_holds_both_generators_the_library_first() {
    let dir = ModelDir::open(builtin()).unwrap();
    assert_eq!(dir.methods(), [Method::Choreography, Method::Thesis]);
    assert!(dir.holds(Method::Thesis));
    for method in dir.methods() {
        assert!(ModelDir::trained_marker(dir.path(), *method).is_file());
    }
    assert!(matches!(
        dir.load(None).unwrap(),
        choreo_model::Choreographer::Choreography(_)
    ));
}

#[test]
fn a_folder_with_only_a_thesis_network_holds_only_it() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::copy(builtin().join("MODEL"), tmp.path().join("MODEL")).unwrap();
    let dir = ModelDir::open(tmp.path()).unwrap();
    assert_eq!(dir.methods(), [Method::Thesis]);
    assert!(!dir.holds(Method::Choreography));
}

#[test]
fn a_missing_empty_or_file_folder_is_no_model_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("missing");
    let file = tmp.path().join("file");
    std::fs::write(&file, "not a folder").unwrap();
    for (path, reason) in [
        (missing.as_path(), "does not exist"),
        (tmp.path(), "neither a choreography library"),
        (file.as_path(), "not a folder"),
    ] {
        let error = ModelDir::open(path).unwrap_err();
        assert!(matches!(error, ModelError::NoModel { .. }), "{error:?}");
        assert_eq!(error.kind(), ErrorKind::Model);
        let message = error.to_string();
        assert!(message.contains(&path.display().to_string()), "{message}");
        assert!(message.contains(reason), "{message}");
    }
}

#[test]
fn a_training_makes_the_asked_method_or_the_one_its_options_imply() {
    let ask = "add --method thesis";
    assert_eq!(
        Method::to_train(None, &[], ask).unwrap(),
        Method::Choreography
    );
    assert_eq!(
        Method::to_train(None, &["--epochs"], ask).unwrap(),
        Method::Thesis
    );
    assert_eq!(
        Method::to_train(Some(Method::Thesis), &[], ask).unwrap(),
        Method::Thesis
    );
    assert_eq!(
        Method::to_train(Some(Method::Choreography), &[], ask).unwrap(),
        Method::Choreography
    );
    let error =
        Method::to_train(Some(Method::Choreography), &["--epochs", "--resume"], ask).unwrap_err();
    assert_eq!(error.kind(), ErrorKind::InvalidArgument);
    let message = error.to_string();
    assert!(
        message.contains("--epochs, --resume train the thesis network: add --method thesis"),
        "{message}"
    );
}
