//! Where the time of `choreo dance SONG` goes (issue 27): each stage of the default dance
//! timed on its own, median of `RUNS` runs, with the whole job (the facade's
//! `Choreographer::dance` and the BVH written) beside it. A benchmark, not a test.
//!
//! ```sh
//! cargo run --release -p choreo-model --example dance_breakdown -- SONG.mp3 [RUNS]
//! ```
//!
//! The stages, as the CLI runs them: decoding to mono at the file's rate; decoding and
//! resampling to the analysis rate (the two overlap on two threads in the real pipeline, so
//! "resample" is the difference); the spectral pass (per-frame flux, chroma and band powers);
//! beats, tempo, metre and downbeats from those frames; the synthesis (units chosen, warped,
//! blended, feet locked); the BVH text written. In the real pipeline decoding runs on its own
//! thread while the rest runs on the calling one, so the whole job takes less than the sum.

use choreo_model::audio_features::rhythm::frames::FrameAnalyser;
use choreo_model::audio_features::rhythm::{ANALYSIS_SAMPLE_RATE, analyse_frames};
use choreo_model::audio_features::{DecodeOptions, decode_mono_chunks, load_mono};
use choreo_model::bvh::WriteOptions;
use choreo_model::{Choreographer, DanceOptions, Direction, Method};
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let song = PathBuf::from(args.next().ok_or("usage: dance_breakdown SONG [RUNS]")?);
    let runs: usize = args.next().map_or(Ok(5), |r| r.parse())?;
    let options = DecodeOptions::default();
    let generator = Choreographer::builtin(Method::Choreography)?;
    let library = match &generator {
        Choreographer::Choreography(library) => library,
        Choreographer::Thesis(_) => return Err("the built-in model has no library".into()),
    };

    let decode = median(runs, || {
        decode_mono_chunks(&song, &options, |_| {}, |_| {}).map(|_| ())
    })?;
    let decode_resample = median(runs, || {
        load_mono(&song, Some(ANALYSIS_SAMPLE_RATE), &options).map(|_| ())
    })?;
    let (audio, _) = load_mono(&song, Some(ANALYSIS_SAMPLE_RATE), &options)?;
    let duration_s = audio.duration_seconds();
    let frames_time = median(runs, || {
        let mut analyser = FrameAnalyser::new(ANALYSIS_SAMPLE_RATE);
        analyser.push(&audio.samples);
        std::hint::black_box(analyser.finish());
        Ok::<(), std::convert::Infallible>(())
    })?;
    let mut analyser = FrameAnalyser::new(ANALYSIS_SAMPLE_RATE);
    analyser.push(&audio.samples);
    let frames = analyser.finish();
    let beats_time = median(runs, || {
        std::hint::black_box(analyse_frames(frames.clone(), duration_s));
        Ok::<(), std::convert::Infallible>(())
    })?;
    let rhythm = analyse_frames(frames, duration_s);
    let analysed = choreo_model::choreography::song_from_rhythm(&rhythm, true);
    let synthesis = median(runs, || {
        choreo_model::choreography::dance_directed(
            library,
            &analysed,
            &DanceOptions::default(),
            &Direction::default(),
        )
        .map(|_| ())
    })?;
    let dance = generator.dance(&song, &DanceOptions::default())?;
    let write = median(runs, || {
        dance
            .motion
            .to_bvh_string(&WriteOptions::default())
            .map(|text| drop(std::hint::black_box(text)))
    })?;
    let whole = median(runs, || {
        let dance = generator.dance(&song, &DanceOptions::default())?;
        dance.motion.to_bvh_string(&WriteOptions::default())?;
        Ok::<(), Box<dyn std::error::Error>>(())
    })?;

    println!(
        "{} ({duration_s:.0} s), median of {runs} runs, seconds:",
        song.display()
    );
    let rows = [
        ("decode (to mono, file rate)", decode),
        (
            "resample (to 22.05 kHz)",
            decode_resample.saturating_sub(decode),
        ),
        ("spectral frames", frames_time),
        ("beats, tempo, metre", beats_time),
        ("synthesis", synthesis),
        ("write BVH text", write),
    ];
    for (stage, time) in rows {
        println!("  {stage:<30} {:>7.3}", time.as_secs_f64());
    }
    let sum: Duration = rows.iter().map(|(_, t)| *t).sum();
    println!("  {:<30} {:>7.3}", "sum of the stages", sum.as_secs_f64());
    println!(
        "  {:<30} {:>7.3}  (decoding overlapped with the rest)",
        "whole dance, in this process",
        whole.as_secs_f64()
    );
    Ok(())
}

/// The median wall time of `runs` calls of `work` (its first error returned).
fn median<E>(runs: usize, mut work: impl FnMut() -> Result<(), E>) -> Result<Duration, E> {
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs.max(1) {
        let start = Instant::now();
        work()?;
        times.push(start.elapsed());
    }
    times.sort();
    Ok(times[times.len() / 2])
}
