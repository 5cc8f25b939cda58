//! Cutting the song segment that an HTML page embeds.

use choreo_render::AudioClip;
use std::io::Cursor;

#[test]
fn segment_holds_the_songs_samples_from_its_start() {
    let folder = tempfile::tempdir().unwrap();
    let song_path = folder.path().join("song.wav");
    let rate = 22_050;
    // A song whose every sample tells its own time: a slow ramp from -0.5 to 0.5.
    let song: Vec<f32> = (0..6 * rate)
        .map(|i| i as f32 / (6 * rate) as f32 - 0.5)
        .collect();
    std::fs::write(
        &song_path,
        AudioClip::from_samples(&song, rate as u32).unwrap().bytes(),
    )
    .unwrap();

    let clip = AudioClip::segment_of_song(&song_path, 1.5, 2.0, rate as u32).unwrap();
    let reader = hound::WavReader::new(Cursor::new(clip.bytes())).unwrap();
    assert_eq!(reader.duration(), 2 * rate as u32);
    let samples: Vec<f32> = reader
        .into_samples::<i16>()
        .map(|s| s.unwrap() as f32 / 32767.0)
        .collect();
    let first = (1.5 * rate as f64) as usize;
    for k in [0, 1000, samples.len() - 1] {
        assert!((samples[k] - song[first + k]).abs() < 1e-3, "sample {k}");
    }

    // Asking past the end gives what is there; asking after the end is an error naming the file.
    let tail = AudioClip::segment_of_song(&song_path, 5.0, 3.0, rate as u32).unwrap();
    assert_eq!(
        hound::WavReader::new(Cursor::new(tail.bytes()))
            .unwrap()
            .duration(),
        rate as u32
    );
    let error = AudioClip::segment_of_song(&song_path, 7.0, 1.0, rate as u32).unwrap_err();
    assert!(error.to_string().contains("song.wav"), "{error}");
}
