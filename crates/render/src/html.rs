//! The HTML player: one self-contained page (no network) that draws the dance on a `<canvas>`,
//! with play/pause, a time slider, a frame counter and the song.
//!
//! The page's script and style are `assets/player.js` and `assets/player.css`, compiled in;
//! the camera is fitted here (the same as for GIF and MP4) and handed to the script with the
//! figures, as base64 of little-endian `f32` positions.

use crate::atomic::write_file;
use crate::audio::AudioClip;
use crate::draw::{BACKGROUND, FrameRenderer, GRID, RenderOptions};
use crate::error::{RenderError, Result};
use crate::scene::{FIGURE_COLOURS, Scene};
use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

const TEMPLATE: &str = include_str!("../assets/player.html");
const SCRIPT: &str = include_str!("../assets/player.js");
const STYLE: &str = include_str!("../assets/player.css");

/// What the page's script reads (the JSON block `.choreo-data`).
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct PlayerData<'a> {
    width: u32,
    height: u32,
    frames_per_second: f64,
    duration: f64,
    camera: crate::camera::Camera,
    grid: String,
    background: String,
    grid_colour: String,
    line_width: f32,
    audio_start: f64,
    figures: Vec<FigureData<'a>>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct FigureData<'a> {
    frames_per_second: f64,
    frames: usize,
    points: usize,
    names: &'a [String],
    parents: &'a [Option<usize>],
    colour: String,
    positions: String,
}

/// The HTML page of a player for `scene`, with `audio` playing in sync when given (its
/// [`start_seconds`](AudioClip::start_seconds) plays with the first frame).
///
/// The canvas has the size of `options`; its camera is the one GIF and MP4 use. Opening the
/// page with `#t=SECONDS` in its address shows that moment.
///
/// ```
/// use choreo_render::{Figure, RenderOptions, Scene, html_player};
///
/// let figure = Figure::new(30.0, vec!["hip".into(), "head".into()], vec![None, Some(0)],
///     vec![[0.0, 1.0, 0.0], [0.0, 1.8, 0.0]])?;
/// let page = html_player(Scene::from(&figure), None, &RenderOptions::default())?;
/// assert!(page.starts_with("<!DOCTYPE html>"));
/// assert!(!page.contains("http://") && !page.contains("https://"));
/// # Ok::<(), choreo_render::RenderError>(())
/// ```
pub fn html_player(
    scene: Scene<'_>,
    audio: Option<&AudioClip>,
    options: &RenderOptions,
) -> Result<String> {
    let renderer = FrameRenderer::new(scene, options)?;
    let grid: Vec<f32> = renderer
        .grid()
        .iter()
        .flat_map(|line| line.iter().flat_map(|end| end.to_array()))
        .collect();
    let figures = scene
        .figures()
        .iter()
        .enumerate()
        .map(|(index, figure)| FigureData {
            frames_per_second: figure.frames_per_second(),
            frames: figure.frame_count(),
            points: figure.point_count(),
            names: figure.names(),
            parents: figure.parents(),
            colour: hex(FIGURE_COLOURS[index % FIGURE_COLOURS.len()]),
            positions: base64_floats(figure.positions().iter().flatten().copied()),
        })
        .collect();
    let data = PlayerData {
        width: options.width,
        height: options.height,
        frames_per_second: scene.frames_per_second(),
        duration: scene.duration(),
        camera: *renderer.camera(),
        grid: base64_floats(grid),
        background: hex(BACKGROUND),
        grid_colour: hex(GRID),
        line_width: renderer.line_width(),
        audio_start: audio.map_or(0.0, AudioClip::start_seconds),
        figures,
    };
    // Serialising plain numbers, strings and lists cannot fail.
    let json = serde_json::to_string(&data).unwrap_or_default();
    // `<` never appears raw inside the script block, so no name can close it early.
    let json = json.replace('<', "\\u003c");
    let audio_element = audio.map_or_else(String::new, |clip| {
        format!(
            r#"<audio class="choreo-audio" preload="auto" src="data:{};base64,{}"></audio>"#,
            clip.mime(),
            BASE64.encode(clip.bytes())
        )
    });
    let last_frame = (scene.duration() * scene.frames_per_second())
        .round()
        .max(1.0)
        - 1.0;
    Ok(fill(
        TEMPLATE,
        &[
            ("{{CSS}}", STYLE),
            ("{{WIDTH}}", &options.width.to_string()),
            ("{{HEIGHT}}", &options.height.to_string()),
            ("{{LAST_FRAME}}", &last_frame.to_string()),
            ("{{AUDIO}}", &audio_element),
            ("{{DATA}}", &json),
            ("{{JS}}", SCRIPT),
        ],
    ))
}

/// Writes [`html_player`]'s page to `path` (atomically).
pub fn write_html_player(
    scene: Scene<'_>,
    audio: Option<&AudioClip>,
    options: &RenderOptions,
    path: &Path,
) -> Result<()> {
    let page = html_player(scene, audio, options)?;
    write_file(path, |file| {
        file.write_all(page.as_bytes())
            .map_err(|source| RenderError::io(path, source))
    })
}

/// `template` with each marker replaced, markers in the order they appear; text inserted for
/// one marker is never searched for the next.
fn fill(template: &str, replacements: &[(&str, &str)]) -> String {
    let mut page = String::with_capacity(
        template.len() + replacements.iter().map(|r| r.1.len()).sum::<usize>(),
    );
    let mut rest = template;
    for (marker, value) in replacements {
        if let Some((before, after)) = rest.split_once(marker) {
            page.push_str(before);
            page.push_str(value);
            rest = after;
        }
    }
    page.push_str(rest);
    page
}

fn base64_floats(values: impl IntoIterator<Item = f32>) -> String {
    let bytes: Vec<u8> = values.into_iter().flat_map(f32::to_le_bytes).collect();
    BASE64.encode(bytes)
}

fn hex([r, g, b]: [u8; 3]) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Figure;

    fn figure(name: &str) -> Figure {
        Figure::new(
            10.0,
            vec!["root".into(), name.into()],
            vec![None, Some(0)],
            vec![
                [0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
            ],
        )
        .unwrap()
    }

    /// The JSON block of a page, parsed.
    fn data_of(page: &str) -> serde_json::Value {
        let start = page.find(r#"class="choreo-data">"#).unwrap() + r#"class="choreo-data">"#.len();
        let end = start + page[start..].find("</script>").unwrap();
        serde_json::from_str(&page[start..end]).unwrap()
    }

    #[test]
    fn positions_decode_back_to_the_figure() {
        let figure = figure("head");
        let page = html_player(Scene::from(&figure), None, &RenderOptions::default()).unwrap();
        let data = data_of(&page);
        let encoded = data["figures"][0]["positions"].as_str().unwrap();
        let bytes = BASE64.decode(encoded).unwrap();
        let values: Vec<f32> = bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        assert_eq!(
            values,
            [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0]
        );
        assert_eq!(data["figures"][0]["parents"], serde_json::json!([null, 0]));
        assert!(!page.contains("<audio"));
        assert!(page.contains(r#"max="1""#), "two frames: slider 0..1");
    }

    #[test]
    fn a_name_cannot_close_the_script_block() {
        let figure = figure("</script><script>alert(1)</script>");
        let page = html_player(Scene::from(&figure), None, &RenderOptions::default()).unwrap();
        assert_eq!(page.matches("</script>").count(), 2);
        assert_eq!(
            data_of(&page)["figures"][0]["names"][1],
            "</script><script>alert(1)</script>"
        );
    }

    #[test]
    fn audio_is_embedded_with_its_start() {
        let figure = figure("head");
        let clip = AudioClip::from_samples(&[0.0; 100], 8000).unwrap();
        let page =
            html_player(Scene::from(&figure), Some(&clip), &RenderOptions::default()).unwrap();
        let expected = format!(
            "src=\"data:audio/wav;base64,{}\"",
            BASE64.encode(clip.bytes())
        );
        assert!(page.contains(&expected));
        assert_eq!(data_of(&page)["audioStart"], 0.0);
    }

    #[test]
    fn fill_does_not_search_inserted_text() {
        let page = fill("a{{X}}b{{Y}}c", &[("{{X}}", "{{Y}}"), ("{{Y}}", "y")]);
        assert_eq!(page, "a{{Y}}byc");
    }
}
