//! Times GIF, MP4 and HTML output of a dance at 640x480 and prints seconds and the ratio to
//! the goals (GIF < 10 s and MP4 < 20 s for 60 s of motion).
//!
//! cargo run --release -p choreo-render --example render_timings [-- DANCE.bvh]
//!
//! Default: the shared data's 63-second `dataset-1_dance-short_normal_001.bvh`.

use choreo_render::{Figure, RenderOptions, Scene, html_player, write_gif, write_mp4};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            let data = std::env::var_os("CHOREO_DATA")
                .map(PathBuf::from)
                .unwrap_or_else(|| {
                    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"))
                });
            data.join("bvh/bandai-namco/dataset-1_dance-short_normal_001.bvh")
        });
    let figure = Figure::from_bvh(&bvh::Bvh::from_path(&path)?)?;
    let scene = Scene::from(&figure);
    let options = RenderOptions::default();
    let folder = std::env::temp_dir().join(format!("choreo-render-timings-{}", std::process::id()));
    std::fs::create_dir_all(&folder)?;
    println!(
        "{}: {} frames at {} fps ({:.1} s), {} points, {}x{}",
        path.display(),
        figure.frame_count(),
        figure.frames_per_second(),
        figure.duration(),
        figure.point_count(),
        options.width,
        options.height
    );
    let per_minute = 60.0 / figure.duration();

    let started = Instant::now();
    write_gif(scene, &options, &folder.join("dance.gif"))?;
    let gif = started.elapsed().as_secs_f64();
    println!(
        "gif:  {gif:.2} s ({:.2} s per 60 s of motion; goal 10 s: ratio {:.2})",
        gif * per_minute,
        gif * per_minute / 10.0
    );

    let orbit = RenderOptions {
        camera: choreo_render::CameraMode::Orbit,
        ..options
    };
    let started = Instant::now();
    write_gif(scene, &orbit, &folder.join("orbit.gif"))?;
    let gif = started.elapsed().as_secs_f64();
    println!(
        "gif, orbiting camera (every frame changes whole): {gif:.2} s ({:.2} s per 60 s of motion)",
        gif * per_minute
    );

    let started = Instant::now();
    match write_mp4(scene, &options, None, &folder.join("dance.mp4")) {
        Ok(()) => {
            let mp4 = started.elapsed().as_secs_f64();
            println!(
                "mp4:  {mp4:.2} s ({:.2} s per 60 s of motion; goal 20 s: ratio {:.2})",
                mp4 * per_minute,
                mp4 * per_minute / 20.0
            );
        }
        Err(error) => println!("mp4:  not measured: {error}"),
    }

    let started = Instant::now();
    let page = html_player(scene, None, &options)?;
    println!(
        "html: {:.3} s, {} bytes",
        started.elapsed().as_secs_f64(),
        page.len()
    );
    std::fs::remove_dir_all(&folder)?;
    Ok(())
}
