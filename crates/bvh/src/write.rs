//! Writing BVH text in the standard layout that Blender's importer and three.js's `BVHLoader`
//! read: tab indentation, `End Site` blocks, one frame per line.

use std::io::Write;
use std::path::Path;

use rotations::DVec3;

use crate::error::{BvhError, BvhErrorKind};
use crate::fixed::push_fixed;
use crate::limits::{MAX_DEPTH, MAX_FRAME_TIME, MAX_JOINTS, MAX_PRECISION, MIN_FRAME_TIME};
use crate::{Bvh, Skeleton};

/// How [`Bvh::write`] formats numbers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WriteOptions {
    /// Decimals of every `OFFSET` and channel value (default 6, at most [`MAX_PRECISION`]).
    /// The frame time is always written with as many digits as it needs to read back exactly.
    pub precision: usize,
}

impl Default for WriteOptions {
    fn default() -> WriteOptions {
        WriteOptions { precision: 6 }
    }
}

/// Text is handed to the writer in pieces of about this size.
const CHUNK_BYTES: usize = 1 << 16;

impl Bvh {
    /// Writes the file as BVH text to `writer`, in pieces of 64 KiB: a [`File`](std::fs::File)
    /// needs no `BufWriter`.
    ///
    /// # Errors
    /// [`BvhErrorKind::Io`] from the writer, and before anything is written, a precision above
    /// [`MAX_PRECISION`] ([`BvhErrorKind::PrecisionTooLarge`]) and data no reader could read
    /// back: a motion that does not fit the skeleton ([`BvhErrorKind::InconsistentMotion`]), a
    /// non-finite value or offset, a frame time that is not positive or is outside the range
    /// [`Bvh::parse`] reads, a parent that does not come before its child, a joint name that is
    /// empty, repeated or holds a line break or brace, joints nested deeper than [`MAX_DEPTH`]
    /// or more than [`MAX_JOINTS`] joints.
    pub fn write(&self, mut writer: impl Write, options: &WriteOptions) -> Result<(), BvhError> {
        check_precision(options)?;
        let order = self.check_writable()?;
        let mut text = Vec::with_capacity(CHUNK_BYTES + 4096);
        self.push_hierarchy(&mut text, &order, options.precision);
        let channel_order = written_channel_order(&self.skeleton, &order);
        for frame in self.motion.frames().take(self.motion.frame_count()) {
            push_frame(
                &mut text,
                frame,
                channel_order.as_deref(),
                options.precision,
            );
            if text.len() >= CHUNK_BYTES {
                writer.write_all(&text)?;
                text.clear();
            }
        }
        writer.write_all(&text)?;
        writer.flush()?;
        Ok(())
    }

    /// The file as BVH text, see [`Bvh::write`].
    ///
    /// # Errors
    /// As [`Bvh::write`], less the I/O errors.
    pub fn to_bvh_string(&self, options: &WriteOptions) -> Result<String, BvhError> {
        let mut bytes = Vec::new();
        self.write(&mut bytes, options)?;
        // Joint names are `str` and everything else is ASCII, so the lossy case never happens.
        Ok(String::from_utf8(bytes)
            .unwrap_or_else(|error| String::from_utf8_lossy(error.as_bytes()).into_owned()))
    }

    /// Writes the file to `path` atomically: into a temporary file in the same directory,
    /// which then replaces `path`, so a reader never sees half a file.
    ///
    /// # Errors
    /// As [`Bvh::write`]; the error names `path`.
    pub fn save(&self, path: impl AsRef<Path>, options: &WriteOptions) -> Result<(), BvhError> {
        let path = path.as_ref();
        self.save_atomically(path, options)
            .map_err(|error| error.with_path(path))
    }

    fn save_atomically(&self, path: &Path, options: &WriteOptions) -> Result<(), BvhError> {
        self.check_writable()?;
        // The workspace's atomic write: fsynced, the replaced file's mode or the umask's, and
        // the temporary file removed on any error.
        let mut file = atomic_file::AtomicFile::create(path)?;
        self.write(file.writer(), options)?;
        file.commit()?;
        Ok(())
    }

    /// Checks that the file would read back, and returns the joints in the order they are
    /// written: depth first, children in index order.
    fn check_writable(&self) -> Result<Vec<usize>, BvhError> {
        let skeleton = &self.skeleton;
        let motion = &self.motion;
        let skeleton_channels = skeleton.channel_count();
        if motion.channels != skeleton_channels
            || (motion.channels == 0 && !motion.values.is_empty())
            || (motion.channels > 0 && !motion.values.len().is_multiple_of(motion.channels))
        {
            return Err(BvhError::new(BvhErrorKind::InconsistentMotion {
                skeleton_channels,
                motion_channels: motion.channels,
                values: motion.values.len(),
            }));
        }
        if let Some(index) = motion.values.iter().position(|value| !value.is_finite()) {
            return Err(BvhError::new(BvhErrorKind::NonFiniteValue {
                frame: index / motion.channels,
                channel: index % motion.channels,
                value: motion.values[index],
            }));
        }
        if !(motion.frame_time.is_finite() && motion.frame_time > 0.0) {
            return Err(BvhError::new(BvhErrorKind::InvalidFrameTime {
                frame_time: motion.frame_time,
            }));
        }
        if !(MIN_FRAME_TIME..=MAX_FRAME_TIME).contains(&motion.frame_time) {
            return Err(BvhError::new(BvhErrorKind::FrameTimeOutOfRange {
                frame_time: motion.frame_time,
                min: MIN_FRAME_TIME,
                max: MAX_FRAME_TIME,
            }));
        }
        if let Some(joint) = skeleton.joints.get(MAX_JOINTS) {
            return Err(BvhError::new(BvhErrorKind::TooManyJoints {
                joint: joint.name.clone(),
                count: MAX_JOINTS + 1,
                limit: MAX_JOINTS,
            }));
        }
        let mut names = std::collections::HashSet::new();
        // Depth of each joint, a root at 1; parents come first (checked below before use).
        let mut depths: Vec<usize> = Vec::with_capacity(skeleton.joints.len());
        for (index, joint) in skeleton.joints.iter().enumerate() {
            let name = &joint.name;
            if name.trim() != name
                || name.is_empty()
                || name.contains(['\n', '\r', '{', '}'])
                || !names.insert(name.as_str())
            {
                return Err(BvhError::new(BvhErrorKind::UnwritableJointName {
                    name: name.clone(),
                }));
            }
            let offsets = [Some(joint.offset), joint.end_site];
            if !offsets.iter().flatten().all(|offset| offset.is_finite()) {
                return Err(BvhError::new(BvhErrorKind::NonFiniteOffset {
                    joint: name.clone(),
                }));
            }
            if joint.parent.is_some_and(|parent| parent >= index) {
                return Err(BvhError::new(BvhErrorKind::ParentAfterChild {
                    joint: name.clone(),
                }));
            }
            let depth = joint.parent.map_or(1, |parent| depths[parent] + 1);
            if depth > MAX_DEPTH {
                return Err(BvhError::new(BvhErrorKind::TooDeep {
                    joint: name.clone(),
                    depth,
                    limit: MAX_DEPTH,
                }));
            }
            depths.push(depth);
        }
        Ok(depth_first_order(skeleton))
    }

    fn push_hierarchy(&self, out: &mut Vec<u8>, order: &[usize], precision: usize) {
        let joints = &self.skeleton.joints;
        // Parents come first (checked), so one pass finds every depth.
        let mut depths = vec![0; joints.len()];
        for (index, joint) in joints.iter().enumerate() {
            depths[index] = joint.parent.map_or(0, |parent| depths[parent] + 1);
        }
        out.extend_from_slice(b"HIERARCHY\n");
        // The depths of the joints whose `}` is still to come: a joint's brace closes once a
        // joint at the same or a smaller depth follows.
        let mut open_depths: Vec<usize> = Vec::new();
        for &index in order {
            let joint = &joints[index];
            let depth = depths[index];
            close_to(out, &mut open_depths, depth);
            let keyword = if joint.parent.is_some() {
                "JOINT"
            } else {
                "ROOT"
            };
            push_line(out, depth, &format!("{keyword} {}", joint.name));
            push_line(out, depth, "{");
            push_offset(out, depth + 1, joint.offset, precision);
            // Also `CHANNELS 0`: three.js's loader requires the line.
            let mut line = format!("CHANNELS {}", joint.channels.len());
            for channel in &joint.channels {
                line.push(' ');
                line.push_str(channel.name());
            }
            push_line(out, depth + 1, &line);
            if let Some(end_site) = joint.end_site {
                push_line(out, depth + 1, "End Site");
                push_line(out, depth + 1, "{");
                push_offset(out, depth + 2, end_site, precision);
                push_line(out, depth + 1, "}");
            }
            open_depths.push(depth);
        }
        close_to(out, &mut open_depths, 0);
        // Writing to a Vec cannot fail. `Display` prints the shortest text that reads back as
        // the same f64.
        let _ = write!(
            out,
            "MOTION\nFrames: {}\nFrame Time: {}\n",
            self.motion.frame_count(),
            self.motion.frame_time
        );
    }
}

/// Closes the braces of every open joint at `depth` or deeper.
fn close_to(out: &mut Vec<u8>, open_depths: &mut Vec<usize>, depth: usize) {
    while open_depths.last().is_some_and(|&open| open >= depth) {
        let open = open_depths.pop().unwrap_or_default();
        push_line(out, open, "}");
    }
}

/// Refuses a precision the writer does not support, before anything is written.
fn check_precision(options: &WriteOptions) -> Result<(), BvhError> {
    if options.precision > MAX_PRECISION {
        return Err(BvhError::new(BvhErrorKind::PrecisionTooLarge {
            precision: options.precision,
            limit: MAX_PRECISION,
        }));
    }
    Ok(())
}

/// Appends `line` indented by `depth` tabs. The writable depth is bounded ([`MAX_DEPTH`]), so a
/// line has at most `MAX_DEPTH + 1` tabs and the hierarchy's text is linear in its joints.
fn push_line(out: &mut Vec<u8>, depth: usize, line: &str) {
    out.resize(out.len() + depth, b'\t');
    out.extend_from_slice(line.as_bytes());
    out.push(b'\n');
}

fn push_offset(out: &mut Vec<u8>, depth: usize, offset: DVec3, precision: usize) {
    out.resize(out.len() + depth, b'\t');
    out.extend_from_slice(b"OFFSET");
    for value in offset.to_array() {
        out.push(b' ');
        push_fixed(out, value, precision);
    }
    out.push(b'\n');
}

fn push_frame(out: &mut Vec<u8>, frame: &[f64], channel_order: Option<&[usize]>, precision: usize) {
    let mut push = |value: f64| {
        push_fixed(out, value, precision);
        out.push(b' ');
    };
    match channel_order {
        None => frame.iter().for_each(|&value| push(value)),
        Some(order) => order.iter().for_each(|&channel| push(frame[channel])),
    }
    // The line ends in a newline instead of the last separator.
    match out.last_mut() {
        Some(last @ b' ') => *last = b'\n',
        _ => out.push(b'\n'),
    }
}

/// Joint indices depth first (a parent, then each child's subtree in index order). For a
/// skeleton in file order this is `0..n`.
fn depth_first_order(skeleton: &Skeleton) -> Vec<usize> {
    let joints = &skeleton.joints;
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); joints.len()];
    for (index, joint) in joints.iter().enumerate() {
        if let Some(parent) = joint.parent {
            children[parent].push(index);
        }
    }
    let mut order = Vec::with_capacity(joints.len());
    let mut stack: Vec<usize> = (0..joints.len())
        .rev()
        .filter(|&index| joints[index].parent.is_none())
        .collect();
    while let Some(index) = stack.pop() {
        order.push(index);
        stack.extend(children[index].iter().rev());
    }
    order
}

/// For each written value, its channel index in a frame; `None` when joints are written in
/// index order, so frames are written as they are.
fn written_channel_order(skeleton: &Skeleton, order: &[usize]) -> Option<Vec<usize>> {
    if order.iter().copied().eq(0..order.len()) {
        return None;
    }
    let starts = skeleton.channel_starts();
    Some(
        order
            .iter()
            .flat_map(|&joint| starts[joint]..starts[joint] + skeleton.joints[joint].channels.len())
            .collect(),
    )
}
