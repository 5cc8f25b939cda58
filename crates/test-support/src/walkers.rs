//! The synthetic dances of the choreography tests (feature `walkers`): a figure whose root
//! walks along +Z and whose head nods once per beat of a click track, upright exactly on the
//! beats, and the click tracks themselves. Their relation to the music is known by
//! construction, so a generator trained on them can be checked against it.

use bvh::Bvh;

/// The click tracks' sample rate.
pub const SAMPLE_RATE: u32 = 22_050;
/// The walkers' frame rate.
pub const FPS: f64 = 25.0;

/// The sound of one click.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Click {
    /// A 600-sample decaying sine burst.
    Sine,
    /// A 2000-sample decaying burst of alternating sign.
    Alternating,
}

/// Clicks at `period`, `period * 2`, ... for `seconds`.
pub fn clicks(period: f64, seconds: f64, click: Click) -> Vec<f32> {
    two_tempo_clicks(period, period, seconds, seconds, click)
}

/// Clicks every `first` seconds until `change_s`, then every `second`, for `seconds`.
pub fn two_tempo_clicks(
    first: f64,
    second: f64,
    change_s: f64,
    seconds: f64,
    click: Click,
) -> Vec<f32> {
    let rate = f64::from(SAMPLE_RATE);
    let mut signal = vec![0.0f32; (seconds * rate) as usize];
    let mut t = first;
    while t < seconds {
        let start = (t * rate) as usize;
        match click {
            Click::Sine => {
                for (n, sample) in signal.iter_mut().skip(start).take(600).enumerate() {
                    *sample = 0.8 * (n as f32 * 0.35).sin() * (-(n as f32) / 120.0).exp();
                }
            }
            Click::Alternating => {
                for (i, sample) in signal.iter_mut().skip(start).take(2000).enumerate() {
                    let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                    *sample = 0.8 * (-(i as f32) / 300.0).exp() * sign;
                }
            }
        }
        t += if t < change_s { first } else { second };
    }
    signal
}

/// A root that walks along +Z at `walk` cm/s and a head (50 cm above it, 20 cm long) that nods
/// forward and back `nod` degrees once per `period` seconds, upright (angle 0) exactly on the
/// beats, with `head(t)` (degrees, Z X Y) added to its rotation; `seconds` long at [`FPS`].
pub fn nodding_walk(
    period: f64,
    seconds: f64,
    nod: f64,
    walk: f64,
    head: impl Fn(f64) -> [f64; 3],
) -> Bvh {
    let frames = (seconds * FPS) as usize;
    let mut text = String::from(
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT Head\n  {\n    OFFSET 0 50 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 20 0\n    }\n  }\n}\nMOTION\n",
    );
    text.push_str(&format!("Frames: {frames}\nFrame Time: {}\n", 1.0 / FPS));
    for f in 0..frames {
        let t = f as f64 / FPS;
        let angle = nod * (std::f64::consts::PI * t / period).sin().abs();
        let [z, x, y] = head(t);
        text.push_str(&format!(
            "0 90 {:.4} 0 0 0 {z:.4} {:.4} {y:.4}\n",
            walk * t,
            x + angle
        ));
    }
    Bvh::parse(&text).expect("the walker's BVH parses")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_head_is_upright_on_the_beats_and_the_root_walks() {
        let walker = nodding_walk(0.5, 2.0, 40.0, 30.0, |_| [0.0; 3]);
        assert_eq!(walker.motion.frame_count(), 50);
        // Frame 25 is t = 1 s, a beat: no nod, 30 cm walked.
        let frame = walker.motion.frame(25);
        assert!(
            (frame[2] - 30.0).abs() < 1e-9 && frame[7].abs() < 1e-3,
            "{frame:?}"
        );
        // Half a beat later the nod is full.
        assert!(
            (walker.motion.frame(31)[7] - 40.0 * (std::f64::consts::PI * 1.24 / 0.5).sin().abs())
                .abs()
                < 1e-3
        );
    }

    #[test]
    fn clicks_start_on_each_beat_and_the_tempo_changes_where_asked() {
        let onsets = |signal: &[f32]| -> Vec<usize> {
            (0..signal.len())
                .filter(|&n| signal[n] != 0.0 && (n == 0 || signal[n - 1] == 0.0))
                .collect()
        };
        let steady = clicks(0.5, 2.0, Click::Alternating);
        assert_eq!(onsets(&steady), [11_025, 22_050, 33_075]);
        let change = two_tempo_clicks(0.5, 0.25, 1.0, 2.0, Click::Sine);
        // The sine burst starts at 0 (sin 0): its first sample is silent.
        let starts: Vec<usize> = onsets(&change).iter().map(|n| n - 1).collect();
        assert_eq!(starts, [11_025, 22_050, 27_562, 33_075, 38_587]);
    }
}
