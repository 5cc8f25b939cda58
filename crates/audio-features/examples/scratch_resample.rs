fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rate: Option<u32> = args[2].parse().ok();
    let (audio, report) = audio_features::load_mono(std::path::Path::new(&args[1]), rate, &Default::default()).unwrap();
    println!("{:?} {}", report.source_frames, audio.samples.len());
    let f = audio_features::Features { frames: audio.samples.len(), dim: 1, data: audio.samples };
    f.write_npy(std::path::Path::new(&args[3])).unwrap();
}
