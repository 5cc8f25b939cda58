//! The `HIERARCHY` section: joints, their offsets, channels and end sites.
//!
//! Joints nest with braces; open joints live on an explicit stack, so deeply nested files
//! cannot overflow the call stack, and a file may nest at most [`MAX_DEPTH`] joints and hold
//! at most [`MAX_JOINTS`], so that no later step (writing, above all) grows out of bounds.

use std::collections::HashMap;

use rotations::DVec3;

use crate::error::{BvhError, BvhErrorKind};
use crate::limits::{MAX_DEPTH, MAX_JOINTS};
use crate::words::{Cursor, Word, quote};
use crate::{Channel, Joint, Skeleton};

/// A joint whose `{` has been read and whose `}` has not.
struct OpenJoint {
    index: usize,
    keyword_offset: usize,
}

pub(crate) fn parse_hierarchy(cursor: &mut Cursor<'_>) -> Result<Skeleton, BvhError> {
    match cursor.next() {
        Some(word) if word.text.eq_ignore_ascii_case("HIERARCHY") => {}
        Some(word) => {
            let found = quote(word.text);
            return Err(cursor.error(word, BvhErrorKind::MissingHierarchy { found }));
        }
        None => return Err(BvhError::at_line(1, BvhErrorKind::Empty)),
    }
    let mut joints = Joints::default();
    let mut open: Vec<OpenJoint> = Vec::new();
    loop {
        let word = cursor.peek();
        let Some(parent) = open.last() else {
            // Between roots: another ROOT, or MOTION once there is a skeleton.
            match word {
                Some(root) if root.text.eq_ignore_ascii_case("ROOT") => {
                    cursor.next();
                    open.push(joints.open(cursor, root, "ROOT", None, 1)?);
                    continue;
                }
                _ if joints.list.is_empty() => return Err(cursor.unexpected(word, "ROOT")),
                Some(motion) if motion.text.eq_ignore_ascii_case("MOTION") => break,
                Some(brace) if brace.text == "}" => {
                    return Err(cursor.error(brace, BvhErrorKind::UnexpectedCloseBrace));
                }
                Some(other) => {
                    let found = quote(other.text);
                    return Err(cursor.error(other, BvhErrorKind::MissingMotion { found }));
                }
                None => {
                    let found = "end of file".to_string();
                    return Err(cursor.error_at_end(BvhErrorKind::MissingMotion { found }));
                }
            }
        };
        let current = parent.index;
        let Some(word) = word else {
            return Err(unclosed_brace(cursor, &joints.list[current], parent, None));
        };
        let keyword = word.text;
        if keyword.eq_ignore_ascii_case("OFFSET") {
            cursor.next();
            joints.list[current].offset = parse_vector(cursor)?;
        } else if keyword.eq_ignore_ascii_case("CHANNELS") {
            cursor.next();
            joints.list[current].channels = parse_channel_list(cursor)?;
        } else if keyword.eq_ignore_ascii_case("JOINT") {
            cursor.next();
            let depth = open.len() + 1;
            open.push(joints.open(cursor, word, "JOINT", Some(current), depth)?);
        } else if keyword.eq_ignore_ascii_case("End") {
            cursor.next();
            cursor.expect("Site", "Site after End")?;
            cursor.expect("{", "'{' opening the End Site")?;
            cursor.expect("OFFSET", "OFFSET of the End Site")?;
            joints.list[current].end_site = Some(parse_vector(cursor)?);
            cursor.expect("}", "'}' closing the End Site")?;
        } else if keyword == "}" {
            cursor.next();
            open.pop();
        } else if keyword.eq_ignore_ascii_case("MOTION") || keyword.eq_ignore_ascii_case("ROOT") {
            return Err(unclosed_brace(
                cursor,
                &joints.list[current],
                parent,
                Some(word),
            ));
        } else {
            return Err(cursor.unexpected(Some(word), "OFFSET, CHANNELS, JOINT, End Site or '}'"));
        }
    }
    Ok(Skeleton {
        joints: joints.list,
    })
}

/// The error for `found` (a word or the end of the file) where `open`'s `}` belongs.
fn unclosed_brace(
    cursor: &Cursor<'_>,
    joint: &Joint,
    open: &OpenJoint,
    found: Option<Word<'_>>,
) -> BvhError {
    let kind = BvhErrorKind::UnclosedBrace {
        joint: joint.name.clone(),
        opened_on_line: cursor.line(open.keyword_offset),
        found: found.map_or("end of file".into(), |word| quote(word.text)),
    };
    match found {
        Some(word) => cursor.error(word, kind),
        None => cursor.error_at_end(kind),
    }
}

/// The joints read so far, and where each name was first seen.
#[derive(Default)]
struct Joints {
    list: Vec<Joint>,
    offset_of_name: HashMap<String, usize>,
}

impl Joints {
    /// Reads the name and `{` after a `ROOT`/`JOINT` keyword and adds the joint, which is
    /// nested `depth` deep (a root at 1).
    fn open(
        &mut self,
        cursor: &mut Cursor<'_>,
        keyword_word: Word<'_>,
        keyword: &'static str,
        parent: Option<usize>,
        depth: usize,
    ) -> Result<OpenJoint, BvhError> {
        let (name, brace) = cursor.name_on_line();
        if name.is_empty() {
            let found = match (brace, cursor.peek()) {
                (true, _) => quote("{"),
                (false, Some(word)) => quote(word.text),
                (false, None) => "end of file".into(),
            };
            return Err(cursor.error(
                keyword_word,
                BvhErrorKind::MissingJointName { keyword, found },
            ));
        }
        if depth > MAX_DEPTH {
            let kind = BvhErrorKind::TooDeep {
                joint: name.to_string(),
                depth,
                limit: MAX_DEPTH,
            };
            return Err(cursor.error(keyword_word, kind));
        }
        if self.list.len() >= MAX_JOINTS {
            let kind = BvhErrorKind::TooManyJoints {
                joint: name.to_string(),
                count: self.list.len() + 1,
                limit: MAX_JOINTS,
            };
            return Err(cursor.error(keyword_word, kind));
        }
        if let Some(&first) = self.offset_of_name.get(name) {
            let kind = BvhErrorKind::DuplicateJointName {
                name: name.to_string(),
                first_line: cursor.line(first),
            };
            return Err(cursor.error(keyword_word, kind));
        }
        if !brace {
            cursor.expect("{", "'{' after the joint name")?;
        }
        self.offset_of_name
            .insert(name.to_string(), keyword_word.start);
        self.list.push(Joint {
            name: name.to_string(),
            parent,
            offset: DVec3::ZERO,
            channels: Vec::new(),
            end_site: None,
        });
        Ok(OpenJoint {
            index: self.list.len() - 1,
            keyword_offset: keyword_word.start,
        })
    }
}

fn parse_vector(cursor: &mut Cursor<'_>) -> Result<DVec3, BvhError> {
    let (x, _) = cursor.number("an OFFSET value")?;
    let (y, _) = cursor.number("an OFFSET value")?;
    let (z, _) = cursor.number("an OFFSET value")?;
    Ok(DVec3::new(x, y, z))
}

/// `n name name ...` after `CHANNELS`: the names run up to the next keyword.
fn parse_channel_list(cursor: &mut Cursor<'_>) -> Result<Vec<Channel>, BvhError> {
    let (declared, count_word) = cursor.count("the number of channels")?;
    let mut channels = Vec::with_capacity(declared.min(6));
    while let Some(word) = cursor.peek() {
        if let Some(channel) = Channel::from_name(word.text) {
            channels.push(channel);
            cursor.next();
        } else if is_hierarchy_keyword(word.text) {
            break;
        } else {
            let found = quote(word.text);
            return Err(cursor.error(word, BvhErrorKind::UnknownChannel { found }));
        }
    }
    if channels.len() != declared {
        let kind = BvhErrorKind::ChannelCountMismatch {
            declared,
            listed: channels.len(),
        };
        return Err(cursor.error(count_word, kind));
    }
    Ok(channels)
}

fn is_hierarchy_keyword(word: &str) -> bool {
    [
        "OFFSET", "CHANNELS", "JOINT", "End", "ROOT", "MOTION", "{", "}",
    ]
    .iter()
    .any(|keyword| word.eq_ignore_ascii_case(keyword))
}
