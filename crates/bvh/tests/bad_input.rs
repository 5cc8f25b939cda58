//! Broken files: each must fail with the right error kind on the right line, never panic.

use bvh::{Bvh, BvhError, BvhErrorKind};

/// A small valid file: two joints with 6 + 3 channels, two frames. Line numbers matter below.
const VALID: &str = "\
HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Spine
\t{
\t\tOFFSET 0 10 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 5 0
\t\t}
\t}
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 4 5 6 7 8 9
-1 -2 -3 -4 -5 -6 -7 -8 -9
";

/// `VALID` with line `line` (1-based) replaced by `replacement` (which may hold several lines
/// or none).
fn with_line(line: usize, replacement: &str) -> String {
    let mut lines: Vec<&str> = VALID.lines().collect();
    lines[line - 1] = replacement;
    let mut text = lines.join("\n");
    text.push('\n');
    text
}

fn parse_error(text: &str) -> BvhError {
    match Bvh::parse(text) {
        Ok(bvh) => panic!("expected an error, parsed {bvh:?}"),
        Err(error) => error,
    }
}

#[test]
fn the_valid_base_file_parses() {
    let bvh = Bvh::parse(VALID).unwrap();
    assert_eq!(bvh.skeleton.joints.len(), 2);
    assert_eq!(bvh.motion.frame_count(), 2);
    assert_eq!(bvh.motion.frame(1)[8], -9.0);
}

#[test]
fn empty_file() {
    for text in ["", "  \n\t\r\n"] {
        let error = parse_error(text);
        assert!(matches!(error.kind(), BvhErrorKind::Empty), "{error}");
        assert_eq!(error.line(), Some(1));
    }
}

#[test]
fn missing_hierarchy() {
    let error = parse_error(&with_line(1, "\nHIERARCY"));
    assert!(
        matches!(error.kind(), BvhErrorKind::MissingHierarchy { found } if found == "\"HIERARCY\""),
        "{error}"
    );
    assert_eq!(error.line(), Some(2));
}

#[test]
fn missing_motion() {
    let error = parse_error(&with_line(16, ""));
    assert!(
        matches!(error.kind(), BvhErrorKind::MissingMotion { found } if found == "\"Frames:\""),
        "{error}"
    );
    assert_eq!(error.line(), Some(17));

    let hierarchy_only = VALID.split("MOTION").next().unwrap();
    let error = parse_error(hierarchy_only);
    assert!(
        matches!(error.kind(), BvhErrorKind::MissingMotion { found } if found == "end of file"),
        "{error}"
    );
    assert_eq!(error.line(), Some(15));
}

#[test]
fn unclosed_brace() {
    // The root's `}` is missing: MOTION arrives while Hips is open.
    let error = parse_error(&with_line(15, ""));
    assert!(
        matches!(
            error.kind(),
            BvhErrorKind::UnclosedBrace { joint, opened_on_line: 2, found }
                if joint == "Hips" && found == "\"MOTION\""
        ),
        "{error}"
    );
    assert_eq!(error.line(), Some(16));
}

#[test]
fn unclosed_brace_at_end_of_file() {
    let truncated: String = VALID.lines().take(9).collect::<Vec<_>>().join("\n");
    let error = parse_error(&truncated);
    assert!(
        matches!(error.kind(), BvhErrorKind::UnclosedBrace { joint, opened_on_line: 6, found }
            if joint == "Spine" && found == "end of file"),
        "{error}"
    );
    assert_eq!(error.line(), Some(9));
}

#[test]
fn extra_closing_brace() {
    let error = parse_error(&with_line(15, "}\n}"));
    assert!(
        matches!(error.kind(), BvhErrorKind::UnexpectedCloseBrace),
        "{error}"
    );
    assert_eq!(error.line(), Some(16));
}

#[test]
fn unknown_channel_name() {
    let error = parse_error(&with_line(9, "\t\tCHANNELS 3 Zrotation Xrot Yrotation"));
    assert!(
        matches!(error.kind(), BvhErrorKind::UnknownChannel { found } if found == "\"Xrot\""),
        "{error}"
    );
    assert_eq!(error.line(), Some(9));
    assert_eq!(
        error.to_string(),
        "line 9: expected a channel name (Xposition..Zrotation), found \"Xrot\""
    );
}

#[test]
fn channel_count_not_matching_the_list() {
    let cases = [
        ("\t\tCHANNELS 3 Zrotation Xrotation", 3, 2),
        ("\t\tCHANNELS 2 Zrotation Xrotation Yrotation", 2, 3),
    ];
    for (line, expected_declared, expected_listed) in cases {
        let error = parse_error(&with_line(9, line));
        assert!(
            matches!(error.kind(), BvhErrorKind::ChannelCountMismatch { declared, listed }
                if *declared == expected_declared && *listed == expected_listed),
            "{error}"
        );
        assert_eq!(error.line(), Some(9));
    }
}

#[test]
fn channel_count_that_is_no_number() {
    let error = parse_error(&with_line(
        9,
        "\t\tCHANNELS three Zrotation Xrotation Yrotation",
    ));
    assert!(
        matches!(error.kind(), BvhErrorKind::InvalidNumber { found, .. } if found == "\"three\""),
        "{error}"
    );
    assert_eq!(error.line(), Some(9));
}

/// Frame data of `VALID` with `values` values in total, 9 per line.
fn with_values(frames: usize, values: usize) -> String {
    let header: String = VALID
        .lines()
        .take(16)
        .map(|line| format!("{line}\n"))
        .collect();
    let mut text = format!("{header}Frames: {frames}\nFrame Time: 0.0333333\n");
    for index in 0..values {
        text.push_str(&format!("{}.5", index));
        text.push(if index % 9 == 8 { '\n' } else { ' ' });
    }
    text
}

#[test]
fn with_values_builds_a_valid_file_for_matching_counts() {
    let bvh = Bvh::parse(&with_values(3, 27)).unwrap();
    assert_eq!(bvh.motion.values[26], 26.5);
}

#[test]
fn too_few_values_for_the_frame_count() {
    // 2 frames need 18 values; 17 end on line 20 (values 9..17).
    let error = parse_error(&with_values(2, 17));
    assert!(
        matches!(
            error.kind(),
            BvhErrorKind::FrameCountMismatch {
                frames: 2,
                frames_line: 17,
                channels: 9,
                values: 17
            }
        ),
        "{error}"
    );
    assert_eq!(error.line(), Some(20));

    // A whole frame missing.
    let error = parse_error(&with_values(3, 18));
    assert!(
        matches!(
            error.kind(),
            BvhErrorKind::FrameCountMismatch {
                frames: 3,
                values: 18,
                ..
            }
        ),
        "{error}"
    );
    assert_eq!(error.line(), Some(20));
}

#[test]
fn too_many_values_for_the_frame_count() {
    // 2 frames declared, 3 present: the surplus starts on line 21.
    let error = parse_error(&with_values(2, 27));
    assert!(
        matches!(
            error.kind(),
            BvhErrorKind::FrameCountMismatch {
                frames: 2,
                frames_line: 17,
                channels: 9,
                values: 27
            }
        ),
        "{error}"
    );
    assert_eq!(error.line(), Some(21));

    // A single value too many, at the end of the last frame's line.
    let mut text = with_values(2, 18);
    text.pop();
    text.push_str(" 99\n");
    let error = parse_error(&text);
    assert!(
        matches!(
            error.kind(),
            BvhErrorKind::FrameCountMismatch { values: 19, .. }
        ),
        "{error}"
    );
    assert_eq!(error.line(), Some(20));
}

#[test]
fn frame_count_that_is_no_number() {
    for count in ["-2", "2.0", "two"] {
        let error = parse_error(&with_line(17, &format!("Frames: {count}")));
        assert!(
            matches!(error.kind(), BvhErrorKind::InvalidNumber { found, .. } if *found == format!("{count:?}")),
            "{error}"
        );
        assert_eq!(error.line(), Some(17));
    }
}

#[test]
fn non_numeric_value() {
    let error = parse_error(&with_line(20, "-1 -2 -3 -4 abc -6 -7 -8 -9"));
    assert!(
        matches!(error.kind(), BvhErrorKind::InvalidNumber { expected: "a channel value", found }
            if found == "\"abc\""),
        "{error}"
    );
    assert_eq!(error.line(), Some(20));

    // Two numbers glued together, and a comma decimal separator.
    for glued in ["1.5.2", "1,5", "1e5e5", "--1"] {
        let error = parse_error(&with_line(19, &format!("1 2 3 4 5 6 7 {glued} 9")));
        assert!(
            matches!(error.kind(), BvhErrorKind::InvalidNumber { .. }),
            "{error}"
        );
        assert_eq!(error.line(), Some(19));
    }
}

#[test]
fn non_numeric_offset() {
    let error = parse_error(&with_line(8, "\t\tOFFSET 0 1O 0"));
    assert!(
        matches!(error.kind(), BvhErrorKind::InvalidNumber { expected: "an OFFSET value", found }
            if found == "\"1O\""),
        "{error}"
    );
    assert_eq!(error.line(), Some(8));
}

#[test]
fn nan_and_infinite_values() {
    for word in ["nan", "NaN", "inf", "-inf", "infinity", "1e999"] {
        let error = parse_error(&with_line(19, &format!("1 2 3 {word} 5 6 7 8 9")));
        assert!(
            matches!(error.kind(), BvhErrorKind::NonFiniteNumber { found } if *found == format!("{word:?}")),
            "{word}: {error}"
        );
        assert_eq!(error.line(), Some(19));
    }
    let error = parse_error(&with_line(12, "\t\t\tOFFSET 0 NaN 0"));
    assert!(
        matches!(error.kind(), BvhErrorKind::NonFiniteNumber { .. }),
        "{error}"
    );
    assert_eq!(error.line(), Some(12));
}

#[test]
fn zero_or_negative_frame_time() {
    for time in ["0", "-0.0333", "0.0"] {
        let error = parse_error(&with_line(18, &format!("Frame Time: {time}")));
        assert!(
            matches!(error.kind(), BvhErrorKind::InvalidFrameTime { frame_time }
                if *frame_time == time.parse::<f64>().unwrap()),
            "{error}"
        );
        assert_eq!(error.line(), Some(18));
    }
    let error = parse_error(&with_line(18, "Frame Time: nan"));
    assert!(
        matches!(error.kind(), BvhErrorKind::NonFiniteNumber { .. }),
        "{error}"
    );
    assert_eq!(error.line(), Some(18));
}

#[test]
fn joint_without_name() {
    let error = parse_error(&with_line(6, "\tJOINT"));
    assert!(
        matches!(error.kind(), BvhErrorKind::MissingJointName { keyword: "JOINT", found }
            if found == "\"{\""),
        "{error}"
    );
    assert_eq!(error.line(), Some(6));

    let error = parse_error(&with_line(2, "ROOT   {"));
    assert!(
        matches!(
            error.kind(),
            BvhErrorKind::MissingJointName {
                keyword: "ROOT",
                ..
            }
        ),
        "{error}"
    );
    assert_eq!(error.line(), Some(2));
}

#[test]
fn duplicate_joint_names() {
    let error = parse_error(&with_line(6, "\tJOINT Hips"));
    assert!(
        matches!(error.kind(), BvhErrorKind::DuplicateJointName { name, first_line: 2 }
            if name == "Hips"),
        "{error}"
    );
    assert_eq!(error.line(), Some(6));
}

#[test]
fn truncated_in_the_middle_of_a_number() {
    // Cut after "-8" of the last frame, inside "-8", and inside an exponent: the value count
    // comes up short, or the last word is half a number.
    let cut_at = |suffix: &str| {
        let mut text = VALID.trim_end().rsplit_once(' ').unwrap().0.to_string();
        text.push(' ');
        text.push_str(suffix);
        text
    };
    for partial in ["-", "1.5e", "1.5e-", "+"] {
        let error = parse_error(&cut_at(partial));
        assert!(
            matches!(error.kind(), BvhErrorKind::TruncatedNumber { found } if *found == format!("{partial:?}")),
            "{partial}: {error}"
        );
        assert_eq!(error.line(), Some(20));
    }
    // "-9" cut to "-" is a truncated number; "-9" cut after "-8" lacks one value.
    let short = VALID.trim_end().strip_suffix(" -9").unwrap();
    let error = parse_error(short);
    assert!(
        matches!(
            error.kind(),
            BvhErrorKind::FrameCountMismatch { values: 17, .. }
        ),
        "{error}"
    );
    assert_eq!(error.line(), Some(20));
}

#[test]
fn truncated_in_the_hierarchy() {
    let text: String = VALID.lines().take(8).collect::<Vec<_>>().join("\n") + "\n\t\tOFFSET 0 1";
    let error = parse_error(&text);
    assert!(
        matches!(error.kind(), BvhErrorKind::UnexpectedEof { .. }),
        "{error}"
    );
    assert_eq!(error.line(), Some(9));
}

#[test]
fn truncated_motion_header() {
    let text: String = VALID.lines().take(17).collect::<Vec<_>>().join("\n");
    let error = parse_error(&text);
    assert!(
        matches!(error.kind(), BvhErrorKind::UnexpectedEof { .. }),
        "{error}"
    );
    assert_eq!(error.line(), Some(17));
}

#[test]
fn misplaced_keywords() {
    let error = parse_error(&with_line(
        5,
        "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation {",
    ));
    assert!(
        matches!(error.kind(), BvhErrorKind::Unexpected { found, .. } if found == "\"{\""),
        "{error}"
    );
    assert_eq!(error.line(), Some(5));

    let error = parse_error(&with_line(2, "JOINT Hips"));
    assert!(
        matches!(error.kind(), BvhErrorKind::Unexpected { expected: "ROOT", found } if found == "\"JOINT\""),
        "{error}"
    );
    assert_eq!(error.line(), Some(2));

    let error = parse_error(&with_line(10, "\t\tEnd Sight"));
    assert!(
        matches!(error.kind(), BvhErrorKind::Unexpected { found, .. } if found == "\"Sight\""),
        "{error}"
    );
    assert_eq!(error.line(), Some(10));
}

#[test]
fn not_utf8() {
    let mut bytes = with_line(6, "\tJOINT Sp\u{e9}ne").into_bytes();
    // Turn the two-byte UTF-8 "é" into Latin-1.
    let at = bytes.iter().position(|&b| b == 0xc3).unwrap();
    bytes.splice(at..at + 2, [0xe9]);
    let error = Bvh::from_reader(bytes.as_slice()).unwrap_err();
    assert!(matches!(error.kind(), BvhErrorKind::NotUtf8), "{error}");
    assert_eq!(error.line(), Some(6));
}

#[test]
fn errors_name_the_file() {
    let directory = std::env::temp_dir().join(format!("bvh-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let path = directory.join("dance.bvh");
    std::fs::write(
        &path,
        with_line(9, "\t\tCHANNELS 3 Zrotation Xrot Yrotation"),
    )
    .unwrap();
    let error = Bvh::from_path(&path).unwrap_err();
    assert_eq!(error.path(), Some(path.as_path()));
    assert_eq!(
        error.to_string(),
        format!(
            "{}:9: expected a channel name (Xposition..Zrotation), found \"Xrot\"",
            path.display()
        )
    );

    let missing = directory.join("missing.bvh");
    let error = Bvh::from_path(&missing).unwrap_err();
    assert!(
        matches!(error.kind(), BvhErrorKind::Io(io) if io.kind() == std::io::ErrorKind::NotFound)
    );
    assert_eq!(error.line(), None);
    assert!(
        error
            .to_string()
            .starts_with(&format!("{}: ", missing.display())),
        "{error}"
    );
    std::fs::remove_dir_all(&directory).unwrap();
}

#[test]
fn messages_are_one_line() {
    let broken = [
        String::new(),
        with_line(15, ""),
        with_line(9, "\t\tCHANNELS 3 Zrotation Xrotation"),
        with_values(2, 17),
        with_line(19, &format!("1 2 3 {} 5 6 7 8 9", "x".repeat(500))),
        with_line(6, "\tJOINT Hips"),
    ];
    for text in &broken {
        let message = parse_error(text).to_string();
        assert!(!message.contains('\n') && message.len() < 200, "{message}");
    }
}
