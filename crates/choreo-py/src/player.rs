//! The HTML stick-figure player of a motion: the render crate's `html_player`, the same page
//! `choreo render -o dance.html` writes.

use std::path::Path;

use choreo_model::bvh::Bvh;
use choreo_model::render::{AudioClip, Figure, RenderError, RenderOptions, Scene, html_player};

/// The player page of `bvh`, with the song at `audio` (its second `audio_offset` playing with
/// the first frame) when given, on a `width` x `height` canvas.
pub fn html(
    bvh: &Bvh,
    audio: Option<&Path>,
    audio_offset: f64,
    width: u32,
    height: u32,
) -> Result<String, RenderError> {
    let figure = Figure::from_bvh(bvh)?;
    let clip = audio
        .map(|path| AudioClip::from_file(path, audio_offset))
        .transpose()?;
    let options = RenderOptions {
        width,
        height,
        ..RenderOptions::default()
    };
    html_player(Scene::from(&figure), clip.as_ref(), &options)
}
