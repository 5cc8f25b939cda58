//! What a user asks of a dance beyond the song (issue 24): which style, how lively, where on
//! the floor and which poses at which moments. [`Direction::default`] asks nothing and gives
//! the dance [`crate::dance`] makes.

use serde::Serialize;

/// How a dance is directed. Every field's default leaves the generator's own choice.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Direction {
    /// The style to dance (a style of the library's clips, e.g. `waltz`, `cha-cha`, `rumba`,
    /// `tango`); `None`: the one the song's metre and tempo choose.
    pub style: Option<String>,
    /// Dance `style` even where its metre does not fit the song's, on a beat grid of the
    /// style's own metre.
    pub force_style: bool,
    /// How lively, from 0 (calm) to 1 (lively); `None` keeps the default dance.
    pub energy: Option<f64>,
    /// The floor rectangle the dancer's root stays inside in every frame.
    pub area: Option<Area>,
    /// Poses the dance passes through at given times.
    pub keys: Vec<KeyPose>,
}

impl Direction {
    /// Whether it asks anything of the dance.
    pub fn is_default(&self) -> bool {
        *self == Direction::default()
    }
}

/// A floor rectangle, in the units of the library's skeleton (centimetres for the built-in
/// one), centred where the dance starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Area {
    /// Extent along x.
    pub width: f64,
    /// Extent along z.
    pub depth: f64,
}

/// A pose the dance passes through at `time_s`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyPose {
    /// Seconds into the song.
    pub time_s: f64,
    /// The pose: one rotation per joint of the library's skeleton, as the library's clips hold
    /// them (quaternions `[w, x, y, z]` in the joint order of the library's skeleton).
    pub rotations: Vec<[f64; 4]>,
    /// Where the root should be on the floor (x, z), if asked.
    pub position: Option<[f64; 2]>,
    /// Which way the dancer should face (radians about the up axis), if asked.
    pub heading: Option<f64>,
}
