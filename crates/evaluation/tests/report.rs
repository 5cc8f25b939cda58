//! The report folder of `choreo eval --report` (moved here from metrics' tests/table.rs with
//! the report, which metrics no longer draws): report.md, table.json and decodable plots, for
//! synthetic songs, no songs at all and real captures.

use choreo_evaluation::report::write_report;
use metrics::table::GROUND_TRUTH;
use metrics::{EvalInput, EvalSong, PointMotion, evaluate};
use test_support::figures::{
    FPS, bandai_namco, click, irregular_figure, reference, row, songs, still,
};

/// No songs at all: the report folder is still written.
#[test]
fn a_report_of_no_songs_is_written() {
    let rows = [row("missing", vec![None]), row("too few", vec![])];
    let input = EvalInput {
        style: None,
        songs: &[],
        rows: &rows,
        reference: &[],
    };
    let nothing = evaluate(&input);
    let dir = tempfile::tempdir().unwrap();
    write_report(dir.path(), &nothing, &input, None, "").unwrap();
    assert!(dir.path().join("report.md").is_file());
}

/// The report folder: report.md with every row name and the plots, table.json that parses,
/// PNGs that decode, no temporary file left.
#[test]
fn write_report_writes_markdown_json_and_decodable_plots() {
    let songs = songs();
    let rows = [
        row(
            "jitter",
            songs
                .iter()
                .map(|s| Some(irregular_figure(FPS, s.real.frames, 3)))
                .collect(),
        ),
        row(
            "mean pose",
            songs.iter().map(|s| Some(still(&s.real))).collect(),
        ),
    ];
    let reference = reference(&songs);
    let input = EvalInput {
        style: None,
        songs: &songs,
        rows: &rows,
        reference: &reference,
    };
    let table = evaluate(&input);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    write_report(&out, &table, &input, None, "").unwrap();
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for r in &table.rows {
        assert!(md.contains(&r.name), "{}", r.name);
    }
    for png in ["beats.png", "speed.png"] {
        assert!(md.contains(&format!("]({png})")), "{png}");
        let bytes = std::fs::read(out.join(png)).unwrap();
        let image = render::tiny_skia::Pixmap::decode_png(&bytes).expect("a PNG that decodes");
        assert!(image.width() > 100 && image.height() > 100);
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("table.json")).unwrap()).unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), 4);
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["beats.png", "report.md", "speed.png", "table.json"]);
    // Writing again replaces the files.
    write_report(&out, &table, &input, None, "").unwrap();
}

/// Two real captures as songs (with click beats; the music is not in the shared data), a
/// mean-pose row and a row that dances the other song's capture: the table and the report
/// are complete and plausible.
#[test]
fn real_captures_give_a_complete_table_and_report() {
    let (Some(a), Some(b)) = (
        bandai_namco("dataset-1_dance-short_normal_001.bvh"),
        bandai_namco("dataset-1_guide_feminine_001.bvh"),
    ) else {
        return;
    };
    let song = |name: &str, bpm: f64, real: &PointMotion| EvalSong {
        name: name.into(),
        style: "bandai".into(),
        music_beats: click(bpm, real.duration()),
        real: real.clone(),
    };
    let songs = [song("dance-short", 120.0, &a), song("guide", 100.0, &b)];
    let rows = [
        row("mean pose", vec![Some(still(&a)), Some(still(&b))]),
        row("other capture", vec![Some(b.clone()), Some(a.clone())]),
    ];
    let reference = [a.clone(), b.clone()];
    let input = EvalInput {
        style: None,
        songs: &songs,
        rows: &rows,
        reference: &reference,
    };
    let table = evaluate(&input);
    eprintln!("{}", table.to_text());
    let truth = table.row(GROUND_TRUTH).unwrap();
    assert_eq!(truth.mean.speed_ratio, Some(1.0));
    assert!(truth.mean.bas_bailando.own.is_some());
    assert!(truth.mean.bas_bailando.swapped.is_some());
    assert!(truth.mean.pfc.is_some(), "{:?}", truth.per_song[0].warnings);
    assert_eq!(table.row("mean pose").unwrap().mean.speed_ratio, Some(0.0));
    let other = table.row("other capture").unwrap();
    // Swapping the dances between the songs: the pair distance is the real one.
    let s = other.music_sensitivity.unwrap();
    assert!((s - 1.0).abs() < 1e-9, "{s}");
    assert!(other.mean.speed_ratio.unwrap() > 0.0);
    let dir = tempfile::tempdir().unwrap();
    write_report(dir.path(), &table, &input, None, "").unwrap();
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("other capture") && md.contains("beats.png"));
}
