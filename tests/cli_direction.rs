//! `choreo dance --style / --force / --energy` (issue 24) on a real waltz of the shared
//! Dance-with-Melody data (`$CHOREO_DATA`, default `/work/shared/data`; without it the tests
//! print "skipped", or fail under `CI=true`): a style of another metre is refused naming both
//! metres and writing nothing, `--force` dances it, an unknown style lists the model's, and a
//! bad energy names the option.

use std::path::PathBuf;
use std::process::{Command, Output};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

/// The validation waltz's song (heard in three), or `None` after a skip.
fn waltz(test: &str) -> Option<PathBuf> {
    test_support::shared_path(test, "dance-with-melody/DANCE_W_25/audio.mp3")
}

fn choreo(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(CHOREO).args(args).output().unwrap()
}

#[test]
fn a_style_of_another_metre_is_refused_naming_both_and_force_dances_it() {
    let Some(song) = waltz("a_style_of_another_metre_is_refused_naming_both_and_force_dances_it")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rumba.bvh");
    let args = |extra: &[&str]| {
        let mut args: Vec<&std::ffi::OsStr> = vec![
            "dance".as_ref(),
            song.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
        ];
        args.extend(extra.iter().map(std::ffi::OsStr::new));
        choreo(&args)
    };
    let refused = args(&["--style", "rumba"]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success());
    assert!(
        stderr.contains("option `style` = \"rumba\"")
            && stderr.contains("rumba is danced in 4 beats a bar and the song is heard in 3")
            && stderr.contains("--force"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing is written");

    let forced = args(&["--style", "rumba", "--force", "--verbose"]);
    let stderr = String::from_utf8_lossy(&forced.stderr);
    assert!(forced.status.success(), "{stderr}");
    assert!(out.is_file());
    assert!(
        stderr.contains("forced") && stderr.contains("danced rumba (asked)"),
        "{stderr}"
    );
    // Every clip it danced is a rumba.
    assert!(
        stderr.contains("DANCE_R_")
            && !stderr.contains("DANCE_W_1 ")
            && !stderr.contains("DANCE_C_"),
        "{stderr}"
    );

    let unknown = args(&["--style", "salsa"]);
    let stderr = String::from_utf8_lossy(&unknown.stderr);
    assert!(!unknown.status.success());
    assert!(
        stderr.contains("\"salsa\"") && stderr.contains("cha-cha, rumba, tango, waltz"),
        "{stderr}"
    );
}

#[test]
fn an_energy_outside_zero_to_one_is_refused_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.bvh");
    for energy in ["1.5", "-0.2", "NaN", "loud"] {
        // The value is checked before the song is read: any song name will do.
        let output = choreo(&[
            "dance".as_ref(),
            "song.wav".as_ref(),
            "-o".as_ref(),
            out.as_os_str(),
            "--energy".as_ref(),
            energy.as_ref(),
        ]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success());
        assert!(stderr.contains("--energy"), "{energy}: {stderr}");
        assert!(!out.exists());
    }
}
