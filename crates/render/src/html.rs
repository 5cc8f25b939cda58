//! The HTML player: one self-contained page (no network) that draws the dance on a `<canvas>`,
//! with play/pause, a time slider, a frame counter and the song.
//!
//! The page's script and style are `assets/player.js` and `assets/player.css`, compiled in;
//! the camera and its path are fitted here (the same as for GIF and MP4) and handed to the
//! script with the figures (base64 of little-endian `f32` positions), the body measured around
//! them (limb radii, head, joints) and the shading constants, so that the page draws what the
//! PNG, GIF and MP4 show.

use crate::atomic::write_file;
use crate::audio::AudioClip;
use crate::body::SHADOW_LEAST;
use crate::body::SHADOW_MARGIN;
use crate::draw::{
    BACKGROUND, FrameRenderer, GRID, HEAD_HIGHLIGHT, HEAD_STOPS, JOINT_DOT, LIMB_STOPS,
    RenderOptions, SHADOW_ALPHA, Shades, TOWARDS_LIGHT,
};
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
    /// Per-frame camera targets (x, y, z) of a camera that follows the dancer, base64 `f32`;
    /// empty for a fixed camera.
    camera_targets: String,
    camera_frames_per_second: f64,
    /// The floor's height at each frame time (at `camera_frames_per_second`), base64 `f32`.
    floors: String,
    outline_width: f32,
    shading: Shading,
    grid: String,
    background: String,
    grid_colour: String,
    line_width: f32,
    audio_start: f64,
    figures: Vec<FigureData<'a>>,
    /// Where a live page's frames come from; `None` for a player of a whole dance.
    live: Option<LiveData<'a>>,
}

/// A live page's source of frames: a WebSocket at `socket` (a path on the page's own host)
/// that sends each frame as the figure's points, little-endian `f32` x, y, z.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct LiveData<'a> {
    socket: &'a str,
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
    shades: ShadesData,
    positions: String,
    /// The figure's size (typical height), world units.
    size: f32,
    /// `[from, to, from_radius, to_radius]` per limb.
    limbs: Vec<(usize, usize, f32, f32)>,
    joints: &'a [usize],
    head: Option<HeadData>,
    framed: &'a [usize],
    dot_radius: Option<f32>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct HeadData {
    base: usize,
    top: Option<usize>,
    radius: f32,
    neck: Option<usize>,
}

#[derive(Serialize)]
struct ShadesData {
    light: String,
    base: String,
    dark: String,
    outline: String,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Shading {
    towards_light: [f32; 2],
    head_highlight: f32,
    joint_dot: f32,
    limb_stops: [f32; 3],
    head_stops: [f32; 3],
    shadow_alpha: [f32; 3],
    shadow_margin: f32,
    shadow_least: f32,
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
    page_of(scene, audio, options, None)
}

/// The page of a dance that arrives as it is made: the player's figure, body and shading,
/// measured on `scene` (a pose or a stretch of the dancer's motion), drawing each frame the
/// WebSocket at `socket` (a path on the page's own host, e.g. `/frames`) sends, as the
/// scene's points in little-endian `f32` x, y, z; the camera follows the dancer. The page
/// keeps its figures in `window.choreoLive` (frames drawn, the longest gap between two, ms,
/// and whether the stream has ended) for whoever drives it.
///
/// ```
/// use choreo_render::{Figure, RenderOptions, Scene, live_player_page};
///
/// let figure = Figure::new(30.0, vec!["hip".into(), "head".into()], vec![None, Some(0)],
///     vec![[0.0, 1.0, 0.0], [0.0, 1.8, 0.0]])?;
/// let page = live_player_page(Scene::from(&figure), &RenderOptions::default(), "/frames")?;
/// assert!(page.contains(r#""live":{"socket":"/frames"}"#));
/// # Ok::<(), choreo_render::RenderError>(())
/// ```
pub fn live_player_page(scene: Scene<'_>, options: &RenderOptions, socket: &str) -> Result<String> {
    page_of(scene, None, options, Some(LiveData { socket }))
}

fn page_of(
    scene: Scene<'_>,
    audio: Option<&AudioClip>,
    options: &RenderOptions,
    live: Option<LiveData<'_>>,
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
        .zip(renderer.bodies())
        .enumerate()
        .map(|(index, (figure, body))| {
            let colour = FIGURE_COLOURS[index % FIGURE_COLOURS.len()];
            let shades = Shades::of(colour);
            FigureData {
                frames_per_second: figure.frames_per_second(),
                frames: figure.frame_count(),
                points: figure.point_count(),
                names: figure.names(),
                parents: figure.parents(),
                colour: hex(colour),
                shades: ShadesData {
                    light: hex(shades.light),
                    base: hex(shades.base),
                    dark: hex(shades.dark),
                    outline: hex(shades.outline),
                },
                positions: base64_floats(figure.positions().iter().flatten().copied()),
                size: body.size,
                limbs: body
                    .limbs
                    .iter()
                    .map(|limb| (limb.from, limb.to, limb.from_radius, limb.to_radius))
                    .collect(),
                joints: &body.joints,
                head: body.head.map(|head| HeadData {
                    base: head.base,
                    top: head.top,
                    radius: head.radius,
                    neck: head.neck,
                }),
                framed: &body.framed,
                dot_radius: body.dot_radius,
            }
        })
        .collect();
    let path = renderer.camera_path();
    let data = PlayerData {
        width: options.width,
        height: options.height,
        frames_per_second: scene.frames_per_second(),
        duration: scene.duration(),
        camera: *renderer.camera(),
        camera_targets: base64_floats(path.targets().iter().flatten().copied()),
        camera_frames_per_second: path.frames_per_second(),
        floors: base64_floats(renderer.floors().iter().copied()),
        outline_width: renderer.outline_width(),
        shading: Shading {
            towards_light: TOWARDS_LIGHT,
            head_highlight: HEAD_HIGHLIGHT,
            joint_dot: JOINT_DOT,
            limb_stops: LIMB_STOPS,
            head_stops: HEAD_STOPS,
            shadow_alpha: SHADOW_ALPHA,
            shadow_margin: SHADOW_MARGIN,
            shadow_least: SHADOW_LEAST,
        },
        grid: base64_floats(grid),
        background: hex(BACKGROUND),
        grid_colour: hex(GRID),
        line_width: renderer.line_width(),
        audio_start: audio.map_or(0.0, AudioClip::start_seconds),
        figures,
        live,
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
    write_page(&page, path)
}

/// Sample rate of the song in a [`player_page`], in Hz: plenty for a preview, and half the size
/// of CD rate.
pub const PLAYER_SAMPLE_RATE: u32 = 22_050;

/// The player page of `scene` with the song at `song` when given, its second `song_start`
/// playing with the first frame: the one page that `choreo render -o dance.html --audio SONG`
/// writes and Python's `Motion.to_html` / `Motion.show` give.
///
/// The page holds only the part of the song that plays with the dance (from `song_start`, as
/// long as the scene, or less where the song ends first), decoded and re-encoded as a mono
/// WAV at [`PLAYER_SAMPLE_RATE`] ([`AudioClip::segment_of_song`]), rather than the whole song
/// file: a page stays small (a 10-second dance to a 4-minute MP3 would otherwise carry all 4
/// minutes), and every browser plays WAV, whatever format the song was decoded from.
///
/// ```
/// use choreo_render::{Figure, RenderOptions, Scene, player_page};
///
/// let figure = Figure::new(30.0, vec!["hip".into(), "head".into()], vec![None, Some(0)],
///     vec![[0.0, 1.0, 0.0], [0.0, 1.8, 0.0]])?;
/// let page = player_page(Scene::from(&figure), None, 0.0, &RenderOptions::default())?;
/// assert!(page.starts_with("<!DOCTYPE html>") && !page.contains("<audio"));
/// # Ok::<(), choreo_render::RenderError>(())
/// ```
pub fn player_page(
    scene: Scene<'_>,
    song: Option<&Path>,
    song_start: f64,
    options: &RenderOptions,
) -> Result<String> {
    let clip = song
        .map(|song| {
            AudioClip::segment_of_song(song, song_start, scene.duration(), PLAYER_SAMPLE_RATE)
        })
        .transpose()?;
    html_player(scene, clip.as_ref(), options)
}

/// Writes [`player_page`]'s page to `path` (atomically).
pub fn write_player_page(
    scene: Scene<'_>,
    song: Option<&Path>,
    song_start: f64,
    options: &RenderOptions,
    path: &Path,
) -> Result<()> {
    let page = player_page(scene, song, song_start, options)?;
    write_page(&page, path)
}

/// Writes `page` to `path` (atomically).
fn write_page(page: &str, path: &Path) -> Result<()> {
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
    fn a_following_camera_path_is_embedded_frame_by_frame() {
        // Two points walking 10 units along X in 5 s: the camera follows.
        let positions = (0..50)
            .flat_map(|f| [[f as f32 * 0.2, 1.0, 0.0], [f as f32 * 0.2, 2.0, 0.0]])
            .collect();
        let figure = Figure::new(
            10.0,
            vec!["hip".into(), "head".into()],
            vec![None, Some(0)],
            positions,
        )
        .unwrap();
        let scene = Scene::from(&figure);
        let options = RenderOptions::default();
        let data = data_of(&html_player(scene, None, &options).unwrap());
        let decode = |key: &str| -> Vec<f32> {
            BASE64
                .decode(data[key].as_str().unwrap())
                .unwrap()
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .collect()
        };
        let renderer = FrameRenderer::new(scene, &options).unwrap();
        let path = renderer.camera_path();
        assert!(path.follows());
        let targets: Vec<f32> = path.targets().iter().flatten().copied().collect();
        assert_eq!(decode("cameraTargets"), targets);
        assert_eq!(targets.len(), 3 * 50);
        assert_eq!(decode("floors"), renderer.floors());
        assert_eq!(data["cameraFramesPerSecond"], 10.0);
        // The body the page draws: one limb (hip to head, the neck), a head disc.
        assert_eq!(data["figures"][0]["limbs"].as_array().unwrap().len(), 1);
        assert_eq!(data["figures"][0]["head"]["base"], 1);
    }

    #[test]
    fn fill_does_not_search_inserted_text() {
        let page = fill("a{{X}}b{{Y}}c", &[("{{X}}", "{{Y}}"), ("{{Y}}", "y")]);
        assert_eq!(page, "a{{Y}}byc");
    }
}
