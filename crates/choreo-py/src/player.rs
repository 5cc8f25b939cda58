//! The HTML stick-figure player of a motion: the render crate's `player_page`, the same page
//! `choreo render -o dance.html` writes.

use std::path::Path;

use choreo_model::bvh::Bvh;
use choreo_model::render::{Figure, RenderError, RenderOptions, Scene, player_page};

/// The player page of `bvh`, with the part of the song at `audio` that plays with the motion
/// (its second `audio_offset` with the first frame) when given, on a `width` x `height` canvas.
pub fn html(
    bvh: &Bvh,
    audio: Option<&Path>,
    audio_offset: f64,
    width: u32,
    height: u32,
) -> Result<String, RenderError> {
    let figure = Figure::from_bvh(bvh)?;
    let options = RenderOptions {
        width,
        height,
        ..RenderOptions::default()
    };
    player_page(Scene::from(&figure), audio, audio_offset, &options)
}
