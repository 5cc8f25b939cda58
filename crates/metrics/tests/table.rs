//! The evaluation table: ratios against the ground truth, the swapped-song row, still and
//! missing dances, the slow/fast test, JSON without NaN, markdown and text (the report folder
//! with its plots is choreo-evaluation's, tested in its tests/report.rs).

use metrics::beats::{bas_bailando, bas_fact, clip_beats, kinematic_beats};
use metrics::features::{FeatureConfig, motion_features};
use metrics::fid::fid;
use metrics::table::{GROUND_TRUTH, SWAPPED_GROUND_TRUTH, music_scores};
use metrics::{EvalInput, EvalRow, EvalSong, EvalTable, MotionScores, PointMotion, evaluate};
use test_support::figures::{FPS, bouncing_figure, click, reference, row, songs, still};

fn table_of(songs: &[EvalSong], rows: &[EvalRow]) -> EvalTable {
    let reference = reference(songs);
    evaluate(&EvalInput {
        style: None,
        songs,
        rows,
        reference: &reference,
    })
}

/// Every number in a JSON value, with its path.
fn numbers(value: &serde_json::Value, path: String, out: &mut Vec<(String, f64)>) {
    match value {
        serde_json::Value::Number(n) => out.push((path, n.as_f64().unwrap())),
        serde_json::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                numbers(v, format!("{path}[{i}]"), out);
            }
        }
        serde_json::Value::Object(o) => {
            for (k, v) in o {
                numbers(v, format!("{path}.{k}"), out);
            }
        }
        _ => {}
    }
}

/// A row that copies the ground truth has every liveliness ratio and the music sensitivity
/// exactly 1, the same music scores, and the ground truth's FID equals the value computed
/// directly from the features.
#[test]
fn a_copy_of_the_ground_truth_scores_ratios_of_exactly_one() {
    let songs = songs();
    let copy = row("copy", songs.iter().map(|s| Some(s.real.clone())).collect());
    let table = table_of(&songs, &[copy]);
    let names: Vec<&str> = table.rows.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, [GROUND_TRUTH, "copy", SWAPPED_GROUND_TRUTH]);
    let truth = table.row(GROUND_TRUTH).unwrap();
    let copy = table.row("copy").unwrap();
    for r in [truth, copy] {
        assert_eq!(r.songs_available, 3);
        assert_eq!(r.mean.speed_ratio, Some(1.0), "{}", r.name);
        assert_eq!(r.mean.spread_ratio, Some(1.0), "{}", r.name);
        assert_eq!(r.mean.jerk_ratio, Some(1.0), "{}", r.name);
        assert_eq!(r.music_sensitivity, Some(1.0), "{}", r.name);
        for s in &r.per_song {
            assert_eq!(s.scores.speed_ratio, Some(1.0));
            assert_eq!(s.scores.spread_ratio, Some(1.0));
        }
    }
    assert_eq!(copy.mean, truth.mean);
    assert_eq!(copy.fid_k, truth.fid_k);
    assert_eq!(truth.per_style.len(), 2);
    assert_eq!(truth.per_style["waltz"].speed_ratio, Some(1.0));

    // FID of the ground-truth row, directly.
    let config = FeatureConfig::default();
    let features = |motions: Vec<&PointMotion>| {
        let mut w = Vec::new();
        let (mut k, mut g) = (Vec::new(), Vec::new());
        for m in motions {
            let f = motion_features(m, &config, &mut w).unwrap();
            k.extend(f.kinetic);
            g.extend(f.geometric);
        }
        (k, g)
    };
    let reference = reference(&songs);
    let (rk, rg) = features(reference.iter().collect());
    let (tk, tg) = features(songs.iter().map(|s| &s.real).collect());
    let mut w = Vec::new();
    let fid_k = fid(&rk, &tk, &mut w).unwrap().unwrap();
    let fid_g = fid(&rg, &tg, &mut w).unwrap().unwrap();
    assert_eq!(truth.fid_k, Some(fid_k));
    assert_eq!(truth.fid_g, Some(fid_g));
    assert_eq!(truth.feature_windows, tk.len());
    assert_eq!(table.reference_windows, rk.len());
    assert!(table.fid_halves_k.is_some() && table.fid_halves_g.is_some());
    assert!(truth.div_k.unwrap() > 0.0);
}

/// The swapped row scores each real dance with the next song's beats; its BAS (both forms)
/// and tempo equal the values computed directly, and equal the ground truth row's "swapped"
/// column. The own-song values equal [`MotionScores::compute`].
#[test]
fn the_swapped_row_scores_the_real_dance_against_the_next_song() {
    let songs = songs();
    let table = table_of(&songs, &[]);
    let truth = table.row(GROUND_TRUTH).unwrap();
    let swapped = table.row(SWAPPED_GROUND_TRUTH).unwrap();
    let n = songs.len();
    for i in 0..n {
        let real = &songs[i].real;
        let next = &songs[(i + 1) % n];
        let mut w = Vec::new();
        let k = kinematic_beats(real, &mut w).unwrap();
        let beats = clip_beats(&next.music_beats, real.duration());
        let bas = bas_bailando(&k, &beats, &mut w);
        let fact = bas_fact(&k, &beats, &mut w);
        let direct = MotionScores::compute(real, &next.music_beats);
        assert!(bas.is_some());
        let s = &swapped.per_song[i];
        assert_eq!(s.own_music.as_deref(), Some(next.name.as_str()));
        assert_eq!(
            s.swapped_music.as_deref(),
            Some(songs[(i + 2) % n].name.as_str())
        );
        assert_eq!(s.scores.bas_bailando.own, bas, "song {i}");
        assert_eq!(s.scores.bas_fact.own, fact, "song {i}");
        assert_eq!(s.scores.tempo_ratio.own, direct.tempo_ratio, "song {i}");
        let t = &truth.per_song[i].scores;
        assert_eq!(t.bas_bailando.swapped, bas, "song {i}");
        assert_eq!(t.bas_fact.swapped, fact, "song {i}");
        let own = MotionScores::compute(real, &songs[i].music_beats);
        assert_eq!(t.bas_bailando.own, own.bas_bailando);
        assert_eq!(t.bas_fact.own, own.bas_fact);
        assert_eq!(t.tempo_ratio.own, own.tempo_ratio);
        assert_eq!(t.tempo_distance_to_whole.own, own.tempo_distance_to_whole);
        assert_eq!(
            t.bas_bailando.gap,
            Some(own.bas_bailando.unwrap() - bas.unwrap())
        );
    }
    // The bouncing figures dance on their own beats: they score higher there.
    for i in 0..2 {
        let t = &truth.per_song[i].scores;
        assert!(t.bas_bailando.gap.unwrap() > 0.1, "song {i}: {t:?}");
        assert_eq!(t.tempo_within_5pct.own, Some(1.0), "song {i}: {t:?}");
    }
    // Its motions are the real dances: liveliness ratios of 1.
    assert_eq!(swapped.mean.speed_ratio, Some(1.0));
}

/// `music_scores` against the own beats equals `MotionScores` (the table relies on it).
#[test]
fn music_scores_match_motion_scores() {
    let songs = songs();
    for song in &songs {
        let scores = MotionScores::compute(&song.real, &song.music_beats);
        let k = kinematic_beats(&song.real, &mut Vec::new());
        let m = music_scores(
            k.as_deref(),
            scores.tempo_period_s,
            song.real.duration(),
            &song.music_beats,
            &mut Vec::new(),
        );
        assert_eq!(m.bas_bailando, scores.bas_bailando);
        assert_eq!(m.bas_fact, scores.bas_fact);
        assert_eq!(m.tempo_ratio, scores.tempo_ratio);
    }
}

/// A still figure (the mean-pose control) has speed ratio 0, no tempo (with a warning), no
/// BAS, and nothing panics or gives NaN.
#[test]
fn a_still_row_gives_zero_speed_and_null_tempo_with_a_warning() {
    let songs = songs();
    let mean_pose = row(
        "mean pose",
        songs.iter().map(|s| Some(still(&s.real))).collect(),
    );
    let table = table_of(&songs, &[mean_pose]);
    let r = table.row("mean pose").unwrap();
    assert_eq!(r.mean.speed_ratio, Some(0.0));
    // The mean pose is summed and divided: 0 up to rounding.
    assert!(r.mean.spread_ratio.unwrap() < 1e-9);
    assert_eq!(r.mean.tempo_ratio.own, None);
    assert_eq!(r.mean.tempo_within_5pct.own, None);
    assert_eq!(r.mean.bas_bailando.own, None);
    assert_eq!(r.music_sensitivity.map(|s| s > 0.0), Some(true));
    for s in &r.per_song {
        assert!(s.available);
        assert_eq!(s.scores.speed_ratio, Some(0.0));
        assert!(
            s.warnings.iter().any(|w| w.contains("dominant period")),
            "{:?}",
            s.warnings
        );
    }
    let json = serde_json::to_string(&table).unwrap();
    assert!(!json.contains("NaN") && !json.contains("inf"));
    assert!(table.to_text().contains("mean pose"));
}

/// Every number of the JSON is finite, nulls stand for missing values, and the JSON has the
/// per-song and per-style breakdowns.
#[test]
fn json_has_no_nan_and_every_breakdown() {
    let songs = songs();
    let rows = [
        row(
            "mean pose",
            songs.iter().map(|s| Some(still(&s.real))).collect(),
        ),
        row("half", vec![Some(songs[0].real.clone()), None, None]),
    ];
    let table = table_of(&songs, &rows);
    let value = serde_json::to_value(&table).unwrap();
    let mut all = Vec::new();
    numbers(&value, String::new(), &mut all);
    assert!(all.len() > 100);
    for (path, v) in &all {
        assert!(v.is_finite(), "{path} = {v}");
    }
    let text = serde_json::to_string(&table).unwrap();
    assert!(!text.contains("NaN"));
    let row = &value["rows"][1];
    assert_eq!(row["name"], "mean pose");
    assert!(row["mean"]["tempo_ratio"]["own"].is_null());
    assert_eq!(row["per_song"].as_array().unwrap().len(), 3);
    assert!(row["per_style"]["waltz"]["speed_ratio"].is_number());
    assert!(row["per_song"][0]["bas_bailando"]["swapped"].is_null());
    let half = &value["rows"][2];
    assert_eq!(half["songs_available"], 1);
    assert_eq!(half["per_song"][1]["available"], false);
    assert!(half["music_sensitivity"].is_null());
}

/// One song, a missing dance, a one-frame dance, a row with too few motions, no reference,
/// no songs: no panic, nulls and warnings.
#[test]
fn edge_cases_do_not_panic() {
    let all = songs();
    let one = &all[..1];
    let short = PointMotion {
        frames: 1,
        positions: all[0].real.frame(0).to_vec(),
        root_yaw: vec![0.0],
        ..all[0].real.clone()
    };
    let rows = [
        row("missing", vec![None]),
        row("short", vec![Some(short)]),
        row("too few", vec![]),
    ];
    let table = table_of(one, &rows);
    let truth = table.row(GROUND_TRUTH).unwrap();
    assert_eq!(truth.mean.speed_ratio, Some(1.0));
    assert!(truth.mean.bas_bailando.own.is_some());
    assert_eq!(truth.mean.bas_bailando.swapped, None);
    assert!(
        truth.per_song[0]
            .warnings
            .iter()
            .any(|w| w.contains("swapped"))
    );
    assert_eq!(truth.music_sensitivity, None);
    let swapped = table.row(SWAPPED_GROUND_TRUTH).unwrap();
    assert_eq!(swapped.mean.bas_bailando.own, None);
    assert_eq!(table.row("missing").unwrap().songs_available, 0);
    assert_eq!(table.row("missing").unwrap().mean.speed_ratio, None);
    assert_eq!(table.row("short").unwrap().mean.speed_ratio, None);
    assert_eq!(table.row("short").unwrap().mean.spread_ratio, Some(0.0));
    assert!(
        table
            .row("too few")
            .unwrap()
            .warnings
            .iter()
            .any(|w| w.contains("0 motions for 1 songs"))
    );
    assert!(!serde_json::to_string(&table).unwrap().contains("NaN"));
    let _ = table.to_markdown();

    // No reference: FID is null with a warning.
    let empty = evaluate(&EvalInput {
        style: None,
        songs: one,
        rows: &[],
        reference: &[],
    });
    assert_eq!(empty.rows[0].fid_k, None);
    assert!(empty.rows[0].warnings.iter().any(|w| w.contains("FID")));
    assert_eq!(empty.fid_halves_k, None);

    // No songs at all.
    let nothing = evaluate(&EvalInput {
        style: None,
        songs: &[],
        rows: &rows,
        reference: &[],
    });
    assert_eq!(nothing.rows.len(), 5);
    // Its report folder: choreo-evaluation's tests/report.rs.
}

/// The slow/fast test: a figure that follows the stretched beats scales by 1/rate (within
/// 5 %); one that ignores the stretch (the same dance) scales by 1 and fails.
#[test]
fn slow_fast_test_measures_the_time_scale_against_one_over_rate() {
    let songs = songs();
    let frames = 500;
    let seconds = 30.0;
    let follow = |bpm: f64, rate: f64| {
        let beats = click(bpm * rate, seconds);
        bouncing_figure(FPS, (frames as f64 / rate) as usize, &beats)
    };
    let bpms = [86.0, 123.0, 110.0];
    let originals: Vec<Option<PointMotion>> = bpms.iter().map(|&b| Some(follow(b, 1.0))).collect();
    let following = EvalRow {
        name: "follows".into(),
        motions: originals.clone(),
        stretched: bpms
            .iter()
            .map(|&b| Some((follow(b, 0.8), follow(b, 1.25))))
            .collect(),
        asked_style: None,
    };
    let ignoring = EvalRow {
        name: "ignores".into(),
        motions: originals.clone(),
        stretched: originals
            .iter()
            .map(|m| m.clone().map(|m| (m.clone(), m)))
            .collect(),
        asked_style: None,
    };
    let table = table_of(&songs, &[following, ignoring]);
    let f = table.row("follows").unwrap();
    for s in &f.per_song {
        let test = s.slow_fast.as_ref().unwrap();
        assert!(
            (test.scale_slow.unwrap() - 1.25).abs() < 0.05 * 1.25,
            "{test:?}"
        );
        assert!(
            (test.scale_fast.unwrap() - 0.8).abs() < 0.05 * 0.8,
            "{test:?}"
        );
    }
    assert_eq!(f.mean.slow_fast_within_5pct, Some(1.0));
    assert!(f.mean.slow_fast_error.unwrap() < 0.05);
    let i = table.row("ignores").unwrap();
    assert_eq!(i.mean.slow_fast_within_5pct, Some(0.0));
    assert!(i.mean.slow_fast_error.unwrap() > 0.15);
    // Not run: null.
    let truth = table.row(GROUND_TRUTH).unwrap();
    assert_eq!(truth.mean.slow_fast_error, None);
    assert!(truth.per_song[0].slow_fast.is_none());
}

/// The markdown names every row and explains every column; the text table has a line per
/// row.
#[test]
fn markdown_and_text_name_every_row_and_column() {
    let songs = songs();
    let rows = [row(
        "mean pose",
        songs.iter().map(|s| Some(still(&s.real))).collect(),
    )];
    let table = table_of(&songs, &rows);
    let md = table.to_markdown();
    for name in [GROUND_TRUTH, "mean pose", SWAPPED_GROUND_TRUTH] {
        assert!(md.contains(&format!("| {name} |")), "{name}");
    }
    for header in [
        "speed ×GT",
        "BAS gap",
        "FID_k",
        "sensitivity",
        "tempo 5% own",
    ] {
        assert!(
            md.contains(&format!("- **{header}**")),
            "legend of {header}"
        );
    }
    for section in [
        "## Per style",
        "### waltz (1 songs)",
        "## Per song",
        "### cha-cha 2",
    ] {
        assert!(md.contains(section), "{section}");
    }
    let text = table.to_text();
    assert_eq!(text.lines().count(), 1 + table.rows.len() + 1, "{text}");
    assert!(text.lines().nth(2).unwrap().starts_with("mean pose"));
}
