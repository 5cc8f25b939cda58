//! How the transition graph's build grows with the library (issue 27's "at most linear"
//! goal), apart from decoding and analysing the songs: the shared data's units cut once, then
//! listed N times (as `choreo train` of a data set that lists its pairs N times), and
//! `build_graph` timed on each (median of 3).
//!
//!     cargo run --release --example graph_growth -- DATA_SET_DIR [N ...]
//!
//! DATA_SET_DIR is an imported data set (`choreo dataset import dance-with-melody ...`).
//! Prints seconds and the growth against the first N, beside the growth in units.

use std::path::PathBuf;
use std::time::Instant;

use choreography::{GraphOptions, build_graph, cut_units, load_analysed_pairs};
use dataset::Split;

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(
        args.next()
            .expect("usage: graph_growth DATA_SET_DIR [N ...]"),
    );
    let mut times: Vec<usize> = args.map(|a| a.parse().expect("N is a count")).collect();
    if times.is_empty() {
        times = vec![1, 4, 16];
    }
    let pairs = load_analysed_pairs(&dir, Split::Train, |_, _| {}).expect("the data set loads");
    let options = GraphOptions::default();
    let mut first: Option<(usize, f64)> = None;
    println!(
        "{:>4} {:>8} {:>10} {:>12} {:>13}",
        "N", "units", "seconds", "time growth", "units growth"
    );
    for &n in &times {
        let (mut units, mut boundaries) = (Vec::new(), Vec::new());
        for copy in 0..n {
            for (index, pair) in pairs.iter().enumerate() {
                let clip = copy * pairs.len() + index;
                let cut = cut_units(clip, &pair.clip, &pair.motion, &pair.song, units.len());
                units.extend(cut.units);
                boundaries.extend(cut.boundaries);
            }
        }
        let mut seconds: Vec<f64> = (0..3)
            .map(|_| {
                let start = Instant::now();
                std::hint::black_box(build_graph(&units, &boundaries, &options));
                start.elapsed().as_secs_f64()
            })
            .collect();
        seconds.sort_by(f64::total_cmp);
        let (base_units, base_seconds) = *first.get_or_insert((units.len(), seconds[1]));
        println!(
            "{n:>4} {:>8} {:>10.3} {:>11.1}x {:>12.1}x",
            units.len(),
            seconds[1],
            seconds[1] / base_seconds,
            units.len() as f64 / base_units as f64
        );
    }
}
