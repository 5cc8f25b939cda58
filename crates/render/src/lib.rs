//! Pictures of dances: a figure drawn from joint positions with volume (shaded tapered limbs, a
//! head, joints, a soft shadow on the floor), as a self-contained HTML player (with the song),
//! an animated GIF, an MP4 (through `ffmpeg`), or PNG stills and contact sheets.
//!
//! A [`Figure`] is world positions of points per frame and the bone from each point to its
//! parent ([`Figure::from_bvh`] makes one from a BVH file). A [`Scene`] is one figure or several
//! overlaid in different colours. Every output fits one camera path ([`CameraPath`]) to all
//! frames of the scene: a fixed camera for a dance in place, one that slides smoothly along
//! with a dancer who travels far ([`Framing`]); either way the whole figure stays in view in
//! every frame, and the pictures of one scene agree.
//!
//! ```
//! use choreo_render::{ContactSheet, Figure, RenderOptions, Scene, html_player, write_gif};
//!
//! // A one-bone figure that swings its tip from left to right over a second.
//! let positions = (0..30)
//!     .flat_map(|frame| {
//!         let angle = (frame as f32 / 29.0 - 0.5) * 1.2;
//!         [[0.0, 0.0, 0.0], [angle.sin(), angle.cos(), 0.0]]
//!     })
//!     .collect();
//! let figure = Figure::new(30.0, vec!["hip".into(), "head".into()], vec![None, Some(0)], positions)?;
//! let scene = Scene::from(&figure);
//! let options = RenderOptions { width: 160, height: 120, ..RenderOptions::default() };
//!
//! let folder = tempfile::tempdir()?;
//! write_gif(scene, &options, &folder.path().join("swing.gif"))?;
//! ContactSheet { frames: 4, columns: 4 }.write(scene, &options, &folder.path().join("sheet.png"))?;
//! let page = html_player(scene, None, &options)?;
//! assert!(page.contains("<canvas"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

mod atomic;
mod audio;
mod body;
mod camera;
mod draw;
mod error;
mod figure;
mod gif_file;
mod html;
mod plot;
mod rhythm_plot;
mod scene;
mod sheet;
mod video;

pub use audio::AudioClip;
pub use body::{BodyShape, HeadShape, LimbShape};
pub use camera::{
    Camera, CameraMode, CameraPath, FOLLOW_SMOOTHING_SECONDS, FOLLOW_WHEN_LARGER, Framing,
    ORBIT_SECONDS_PER_TURN, View, ground_grid,
};
pub use draw::{BACKGROUND, FramePlan, FrameRenderer, GRID, RenderOptions, Shadow, Shape};
pub use error::{RenderError, Result};
pub use figure::Figure;
pub use gif_file::{GIF_MAX_FRAMES_PER_SECOND, delay_hundredths, gif_frame_rate, write_gif};
pub use html::{
    PLAYER_SAMPLE_RATE, html_player, live_player_page, player_page, write_html_player,
    write_player_page,
};
pub use plot::{LinePlot, MarkerStyle, Markers, Series};
pub use rhythm_plot::{ReferenceBeats, rhythm_plot, write_rhythm_plot};
pub use scene::{Bounds, FIGURE_COLOURS, Scene, frame_times};
pub use sheet::{ContactSheet, MAX_SHEET_PIXELS, write_frame_png};
pub use tiny_skia;
pub use video::write_mp4;
