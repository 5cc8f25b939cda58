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

/// `player_page` (the page of `choreo render -o x.html` and of Python's `Motion.to_html`)
/// holds the part of the song that plays with the dance, as a WAV at `PLAYER_SAMPLE_RATE`.
#[test]
fn the_player_page_holds_the_segment_of_the_song_that_plays() {
    use base64::Engine;
    use choreo_render::{Figure, PLAYER_SAMPLE_RATE, RenderOptions, Scene, player_page};

    let folder = tempfile::tempdir().unwrap();
    let song_path = folder.path().join("song.wav");
    let song = vec![0.25f32; 8_000 * 5];
    std::fs::write(
        &song_path,
        AudioClip::from_samples(&song, 8_000).unwrap().bytes(),
    )
    .unwrap();
    // 20 frames at 10 fps: 2 seconds.
    let positions = (0..20)
        .flat_map(|frame| [[0.0, 0.0, 0.0], [0.0, 1.0, frame as f32 * 0.01]])
        .collect();
    let figure = Figure::new(
        10.0,
        vec!["root".into(), "head".into()],
        vec![None, Some(0)],
        positions,
    )
    .unwrap();
    let options = RenderOptions {
        width: 64,
        height: 48,
        ..RenderOptions::default()
    };
    let page = player_page(Scene::from(&figure), Some(&song_path), 1.0, &options).unwrap();
    let start = page.find("data:audio/wav;base64,").unwrap() + "data:audio/wav;base64,".len();
    let end = start + page[start..].find('"').unwrap();
    let wav = base64::engine::general_purpose::STANDARD
        .decode(&page[start..end])
        .unwrap();
    let reader = hound::WavReader::new(Cursor::new(wav)).unwrap();
    assert_eq!(reader.spec().sample_rate, PLAYER_SAMPLE_RATE);
    assert_eq!(reader.duration(), 2 * PLAYER_SAMPLE_RATE);
    assert!(
        page.contains(r#""audioStart":0.0"#),
        "the segment starts with the dance"
    );

    let silent = player_page(Scene::from(&figure), None, 1.0, &options).unwrap();
    assert!(!silent.contains("<audio"));
    let missing = folder.path().join("missing.wav");
    let error = player_page(Scene::from(&figure), Some(&missing), 0.0, &options).unwrap_err();
    assert!(error.to_string().contains("missing.wav"), "{error}");
}
