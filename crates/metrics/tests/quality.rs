//! Jerk, foot skating and PFC on motions whose answers are known.

use metrics::PointMotion;
use metrics::liveliness::{mean_joint_speed, mean_pose_distance};
use metrics::quality::{foot_skating, jerk, pfc};
use metrics::rotations::DVec3;
use metrics::sensitivity::mean_joint_distance;
use test_support::figures::dwm_skeleton;

/// The Dance-with-Melody rest pose, each point moved by `offset(point name, t)`.
fn figure(fps: f64, frames: usize, offset: impl Fn(&str, f64) -> DVec3) -> PointMotion {
    let (names, parents, rest) = dwm_skeleton();
    let positions = (0..frames)
        .flat_map(|f| {
            let t = f as f64 / fps;
            names
                .iter()
                .zip(&rest)
                .map(|(n, p)| *p + offset(n, t))
                .collect::<Vec<_>>()
        })
        .collect();
    PointMotion {
        fps,
        names,
        parents,
        frames,
        positions,
        root_yaw: vec![0.0; frames],
    }
}

/// Jerk of `x = t^3` is 6 cm/s^3 everywhere, of a straight line 0.
#[test]
fn jerk_of_a_cubic() {
    let mut warnings = Vec::new();
    let cubic = figure(25.0, 50, |_, t| DVec3::new(t * t * t, 0.0, 0.0));
    let value = jerk(&cubic, &mut warnings).unwrap();
    assert!((value - 6.0).abs() < 1e-6, "{value}");
    let line = figure(25.0, 50, |_, t| DVec3::new(7.0 * t, 0.0, 0.0));
    assert!(jerk(&line, &mut warnings).unwrap() < 1e-6);
}

/// Feet sliding 3 cm per frame on the floor skate in every step; feet sliding 2 cm per frame,
/// or sliding 3 cm while lifted above their contact height, do not. The figure walking with
/// planted feet has PFC 0, sliding feet under an accelerating root a positive PFC.
#[test]
fn skating_and_pfc() {
    let fps = 25.0;
    let mut warnings = Vec::new();
    let slide = |per_frame: f64| {
        figure(fps, 100, move |name, t| {
            let f = t * fps;
            let accelerate = DVec3::new(0.0, 0.0, 0.5 * (f * f) * 0.01);
            if name.contains("Foot") {
                DVec3::new(per_frame * f, 0.0, 0.0)
            } else {
                accelerate
            }
        })
    };
    let fast = foot_skating(&slide(3.0), &mut warnings).unwrap().unwrap();
    assert!((fast - 1.0).abs() < 1e-12, "{fast}");
    let slow = foot_skating(&slide(2.0), &mut warnings).unwrap().unwrap();
    assert_eq!(slow, 0.0);
    // Lifted: every foot point rises and falls by 30 cm, sliding only while up.
    let lifted = figure(fps, 100, |name, t| {
        let f = (t * fps).round() as usize;
        let up = f % 10 >= 5;
        if name.contains("Foot") {
            DVec3::new(
                if up { 3.0 * f as f64 } else { 0.0 },
                if up { 30.0 } else { 0.0 },
                0.0,
            )
        } else {
            DVec3::ZERO
        }
    });
    let share = foot_skating(&lifted, &mut warnings).unwrap().unwrap();
    assert_eq!(share, 0.0, "sliding only in the air");

    let planted = figure(fps, 100, |name, t| {
        if name.contains("Foot") {
            DVec3::ZERO
        } else {
            DVec3::new(0.0, 0.0, 20.0 * t * t)
        }
    });
    assert_eq!(pfc(&planted, &mut warnings).unwrap(), Some(0.0));
    let sliding = pfc(&slide(3.0), &mut warnings).unwrap().unwrap();
    // Both feet move 3 cm per frame at 25 fps: 0.025 m per 1/30 s each; the root's
    // acceleration is constant, so a / max a = 1: PFC = 1e4 * 0.025^2 = 6.25.
    assert!((sliding - 6.25).abs() < 1e-9, "{sliding}");
    assert!(warnings.is_empty(), "{warnings:?}");
}

/// On a floor that drifts up by 0.7 cm a second (as one shared capture does: 40 cm in 57 s),
/// a foot that is on the floor all the time and slides 3 cm a frame skates in every frame; a
/// floor fixed at the motion's 20th-percentile height would count only about half of them.
#[test]
fn skating_is_measured_against_a_local_floor() {
    let fps = 25.0;
    let frames = 250;
    let mut warnings = Vec::new();
    let drifting = figure(fps, frames, |name, t| {
        let rise = 0.7 * t;
        if name.contains("Foot") {
            DVec3::new(3.0 * t * fps, rise, 0.0)
        } else {
            DVec3::new(0.0, rise, 0.0)
        }
    });
    let share = foot_skating(&drifting, &mut warnings).unwrap().unwrap();
    assert!(share > 0.95, "{share}");
}

/// Liveliness and mean joint distance on motions with known answers: every point moving 2 cm
/// per frame along Y at 25 fps has speed 50 cm/s; two poses 4 cm apart are 4 cm apart;
/// horizontal travel of the whole figure counts for neither.
#[test]
fn liveliness_and_distance() {
    let mut warnings = Vec::new();
    let rising = figure(25.0, 50, |_, t| DVec3::new(300.0 * t, 2.0 * 25.0 * t, 0.0));
    let speed = mean_joint_speed(&rising, &mut warnings).unwrap();
    assert!((speed - 50.0).abs() < 1e-9, "{speed}");
    // Heights 0, 2, ..., 98 cm: mean distance from the mean height is 25 cm.
    let spread = mean_pose_distance(&rising, &mut warnings).unwrap();
    assert!((spread - 25.0).abs() < 1e-9, "{spread}");
    let a = figure(25.0, 30, |_, t| DVec3::new(100.0 * t, 0.0, 0.0));
    let b = figure(25.0, 40, |name, _| {
        DVec3::new(0.0, if name == "Hips" { 0.0 } else { 4.0 }, 0.0)
    });
    let d = mean_joint_distance(&a, &b, &mut warnings).unwrap().unwrap();
    assert!((d - 4.0 * 21.0 / 22.0).abs() < 1e-9, "{d}");
}
