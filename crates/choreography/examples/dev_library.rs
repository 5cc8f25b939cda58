//! Development driver: import the shared data (once), build a library, dance to the validation songs.
use choreography::*;
use dataset::{DataSet, Split};
use std::path::{Path, PathBuf};

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let data = PathBuf::from(std::env::var("CHOREO_DATA").unwrap_or("/work/shared/data".into()));
    let imported = Path::new("/tmp/dwm");
    if !imported.join("dataset.toml").is_file() {
        let t = std::time::Instant::now();
        dataset::dance_with_melody::import(
            &data.join("dance-with-melody"),
            imported,
            &Default::default(),
            |_| {},
        )?;
        eprintln!("import {:.1}s", t.elapsed().as_secs_f64());
    }
    let set = DataSet::open(imported)?;
    let t = std::time::Instant::now();
    let mut train = Vec::new();
    let mut val = Vec::new();
    for pair in &set.pairs {
        let motion = bvh::Bvh::from_path(&pair.motion)?;
        let (audio, _) = audio_features::load_mono(&pair.audio, Some(22_050), &Default::default())?;
        let start = (pair.audio_offset_s * 22_050.0).round() as usize;
        let end = (start + (motion.motion.duration() * 22_050.0) as usize).min(audio.samples.len());
        let tp = TrainingPair {
            name: pair.name.clone(),
            motion,
            samples: audio.samples[start.min(end)..end].to_vec(),
            sample_rate: 22_050,
        };
        if pair.split == Some(Split::Val) {
            val.push(tp)
        } else {
            train.push(tp)
        }
    }
    eprintln!(
        "load {:.1}s ({} train, {} val)",
        t.elapsed().as_secs_f64(),
        train.len(),
        val.len()
    );
    let t = std::time::Instant::now();
    let library = Library::train(&train, &GraphOptions::default(), 2, &mut |d, n| {
        eprint!("\r{d}/{n}")
    })?;
    eprintln!(
        "\ntrain {:.1}s stats {:?}",
        t.elapsed().as_secs_f64(),
        library.stats()
    );
    let mut metres = std::collections::BTreeMap::new();
    for u in &library.units {
        *metres
            .entry((
                library.clips[u.clip]
                    .name
                    .split('_')
                    .nth(1)
                    .unwrap()
                    .to_string(),
                u.beats_per_bar,
            ))
            .or_insert(0) += 1;
    }
    eprintln!("units by style and metre: {metres:?}");
    for (c, clip) in library.clips.iter().enumerate() {
        let us: Vec<_> = library.units.iter().filter(|u| u.clip == c).collect();
        let mut periods: Vec<f64> = us.iter().map(|u| u.end_s - u.start_s).collect();
        periods.sort_by(f64::total_cmp);
        let med = periods.get(periods.len() / 2).copied().unwrap_or(0.0);
        eprint!(
            "{} {}u p={:.3} m={} | ",
            clip.name,
            us.len(),
            med,
            us.first().map_or(0, |u| u.beats_per_bar)
        );
    }
    eprintln!();
    if std::env::var("DIST").is_ok() {
        let cuts: Vec<_> = library
            .clips
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let pair = &train[i];
                let song = analyse_song(&pair.samples, pair.sample_rate, false).unwrap();
                cut_units(i, c, &pair.motion, &song, 0)
            })
            .collect();
        let all: Vec<_> = cuts
            .iter()
            .flat_map(|c| c.units.iter().cloned().zip(c.boundaries.iter().cloned()))
            .collect();
        let mut nearest = Vec::new();
        for (a, (ua, ba)) in all.iter().enumerate().step_by(7) {
            let mut best = f64::INFINITY;
            for (b, (ub, bb)) in all.iter().enumerate() {
                if a == b
                    || ub.beats_per_bar != ua.beats_per_bar
                    || ub.bar_position != (ua.bar_position + 1) % ua.beats_per_bar
                    || ub.clip == ua.clip
                {
                    continue;
                }
                best = best.min(boundary_distance(&ba.1, &bb.0));
            }
            nearest.push(best);
        }
        nearest.sort_by(f64::total_cmp);
        let q = |f: f64| nearest[((nearest.len() - 1) as f64 * f) as usize];
        eprintln!(
            "nearest other-clip distance quantiles: 10% {:.1} 25% {:.1} 50% {:.1} 75% {:.1} 90% {:.1}",
            q(0.1),
            q(0.25),
            q(0.5),
            q(0.75),
            q(0.9)
        );
    }
    for pair in train.iter().filter(|p| !p.name.contains("_W_")) {
        let w = pair.motion.world_positions();
        let fps = pair.motion.motion.fps();
        let pts = w.point_count();
        let mut sp = 0.0;
        for f in 1..w.frame_count {
            for p in 0..pts {
                let a =
                    w.position(f - 1, p) - w.position(f - 1, 0) * glam::DVec3::new(1.0, 0.0, 1.0);
                let b = w.position(f, p) - w.position(f, 0) * glam::DVec3::new(1.0, 0.0, 1.0);
                sp += (b - a).length() * fps;
            }
        }
        eprint!(
            "{} {:.1} | ",
            pair.name,
            sp / (w.frame_count - 1) as f64 / pts as f64
        );
    }
    eprintln!();
    let out = Path::new("/tmp/choreo-dev");
    library.save(&out.join("library"))?;
    let reloaded = Library::load(&out.join("library"))?;
    for pair in &val {
        let t = std::time::Instant::now();
        let song = analyse_song(&pair.samples, pair.sample_rate, true)?;
        let d = dance(&reloaded, &song, &DanceOptions::default())?;
        let clips: std::collections::BTreeSet<_> = d.steps.iter().map(|s| s.clip.clone()).collect();
        let jumps = d.steps.iter().filter(|s| !s.continues).count();
        eprintln!(
            "{}: tempo {:.1} metre {} beats {} -> {} frames, {} clips, {} jumps, {:.2}s",
            pair.name,
            song.tempo_bpm,
            song.beats_per_bar,
            song.beats.len(),
            d.motion.motion.frame_count(),
            clips.len(),
            jumps,
            t.elapsed().as_secs_f64()
        );
        d.motion.save(
            &out.join(format!("{}.bvh", pair.name)),
            &bvh::WriteOptions::default(),
        )?;
        for (tag, m) in [("gen", &d.motion), ("real", &pair.motion)] {
            let w = m.world_positions();
            let fps = m.motion.fps();
            let n = w.frame_count;
            let pts = w.point_count();
            let mut speed = 0.0;
            let mut travel = 0.0;
            let mut turn = 0.0;
            for f in 1..n {
                for p in 0..pts {
                    let a = w.position(f - 1, p)
                        - w.position(f - 1, 0) * glam::DVec3::new(1.0, 0.0, 1.0);
                    let b = w.position(f, p) - w.position(f, 0) * glam::DVec3::new(1.0, 0.0, 1.0);
                    speed += (b - a).length() * fps;
                }
                let r = w.position(f, 0) - w.position(f - 1, 0);
                travel += r.x.hypot(r.z) * fps;
                turn +=
                    wrap_pi(heading(w.rotation(f, 0)) - heading(w.rotation(f - 1, 0))).abs() * fps;
            }
            let k = (n - 1) as f64;
            eprintln!(
                "  {tag}: joint speed {:.1} cm/s, root speed {:.1} cm/s, turn {:.0} deg/min",
                speed / k / pts as f64,
                travel / k,
                turn / k * 60.0 * 57.2958
            );
            let frames: Vec<Vec<[f64; 3]>> = (0..n)
                .step_by(2)
                .map(|f| w.frame(f).iter().map(|p| p.to_array()).collect())
                .collect();
            let json =
                serde_json::json!({"fps": fps/2.0, "parents": w.parents, "positions": frames});
            std::fs::write(
                out.join(format!("{}.{tag}.json", pair.name)),
                json.to_string(),
            )?;
        }
        pair.motion.save(
            &out.join(format!("{}_real.bvh", pair.name)),
            &bvh::WriteOptions::default(),
        )?;
    }
    Ok(())
}
