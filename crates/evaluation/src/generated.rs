//! The `--generated` row of `choreo eval`: the BVH files of a folder, one per song, and the
//! songs whose file could not be scored.

use std::path::Path;

use bvh::Bvh;
use choreography::TrainingPair;
use metrics::PointMotion;
use metrics::table::EvalRow;

use crate::dances::NotScored;
use crate::error::{EvalError, Result};

/// The row of the BVH files `<pair name>.bvh` of `folder`, one per song, and the songs whose
/// file was not scored. An error naming `folder` when it is missing, not a folder, unreadable,
/// or gives no dance to score.
pub(crate) fn generated_dances(
    folder: &Path,
    songs: &[TrainingPair],
) -> Result<(EvalRow, Vec<NotScored>)> {
    match std::fs::metadata(folder) {
        Ok(metadata) if !metadata.is_dir() => {
            return Err(EvalError::io(
                folder,
                std::io::Error::new(
                    std::io::ErrorKind::NotADirectory,
                    "not a folder of generated dances",
                ),
            ));
        }
        Ok(_) => {}
        Err(error) => return Err(EvalError::io(folder, error)),
    }
    std::fs::read_dir(folder).map_err(|error| EvalError::io(folder, error))?;
    let mut not_scored = Vec::new();
    let motions: Vec<Option<PointMotion>> = songs
        .iter()
        .map(|song| {
            let path = folder.join(format!("{}.bvh", song.name));
            match generated_dance(&path) {
                Ok(motion) => Some(PointMotion::from_bvh(&motion)),
                Err(reason) => {
                    not_scored.push(NotScored {
                        song: song.name.clone(),
                        file: path.display().to_string(),
                        reason,
                    });
                    None
                }
            }
        })
        .collect();
    if motions.iter().all(Option::is_none) {
        return Err(EvalError::NothingScored {
            path: folder.to_path_buf(),
            reasons: not_scored
                .iter()
                .take(3)
                .map(|n| format!("{}: {}", n.song, n.reason))
                .chain((not_scored.len() > 3).then(|| format!("{} more", not_scored.len() - 3)))
                .collect::<Vec<_>>()
                .join("; "),
        });
    }
    let row = EvalRow {
        name: format!("generated ({})", folder.display()),
        motions,
        ..EvalRow::default()
    };
    Ok((row, not_scored))
}

/// The dance in the file `path`, or why it cannot be scored.
fn generated_dance(path: &Path) -> std::result::Result<Bvh, String> {
    let link = match std::fs::symlink_metadata(path) {
        Ok(metadata) => metadata.file_type().is_symlink(),
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => {
            return Err("no such file".into());
        }
        Err(error) => return Err(error.to_string()),
    };
    match std::fs::metadata(path) {
        Ok(metadata) if !metadata.is_file() => Err("not a regular file".into()),
        Ok(_) => Bvh::from_path(path).map_err(|error| error.to_string()),
        Err(error) if link && error.kind() == std::io::ErrorKind::NotFound => {
            Err("a dangling symbolic link".into())
        }
        #[cfg(unix)]
        Err(error) if link && error.raw_os_error() == Some(libc::ELOOP) => {
            Err("a symbolic link that loops".into())
        }
        Err(error) => Err(error.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A song of the split named `name` (its dance and samples do not matter here).
    fn song(name: &str) -> TrainingPair {
        let text = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation \
                    Yrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 2\n\
                    Frame Time: 0.04\n0 0 0\n0 10 0\n";
        TrainingPair {
            name: name.into(),
            motion: Bvh::parse(text).unwrap(),
            samples: Vec::new(),
            sample_rate: 22_050,
            style: None,
        }
    }

    #[cfg(unix)]
    #[test]
    fn each_generated_dance_is_scored_or_reported_with_its_reason() {
        let folder = tempfile::tempdir().unwrap();
        let dir = folder.path();
        song("good")
            .motion
            .save(dir.join("good.bvh"), &Default::default())
            .unwrap();
        std::os::unix::fs::symlink("nowhere.bvh", dir.join("dangling.bvh")).unwrap();
        std::os::unix::fs::symlink("looping.bvh", dir.join("looping.bvh")).unwrap();
        std::fs::create_dir(dir.join("folder.bvh")).unwrap();
        std::fs::write(dir.join("broken.bvh"), "HIERARCHY\nROOT").unwrap();
        let names = ["good", "missing", "dangling", "looping", "folder", "broken"];
        let songs: Vec<TrainingPair> = names.iter().map(|name| song(name)).collect();
        let (row, not_scored) = generated_dances(dir, &songs).unwrap();
        let scored: Vec<bool> = row.motions.iter().map(Option::is_some).collect();
        assert_eq!(scored, [true, false, false, false, false, false]);
        let reasons: Vec<(&str, &str)> = not_scored
            .iter()
            .map(|n| (n.song.as_str(), n.reason.as_str()))
            .collect();
        assert_eq!(
            &reasons[..4],
            [
                ("missing", "no such file"),
                ("dangling", "a dangling symbolic link"),
                ("looping", "a symbolic link that loops"),
                ("folder", "not a regular file"),
            ]
        );
        assert_eq!(reasons[4].0, "broken");
        assert!(not_scored[4].file.ends_with("broken.bvh"));
        // Nothing to score at all: an error naming the folder and the first reasons.
        let error = generated_dances(dir, &songs[1..]).unwrap_err().to_string();
        assert!(
            error.contains("no generated dance could be scored")
                && error.contains("missing: no such file")
                && error.contains("2 more"),
            "{error}"
        );
    }
}
