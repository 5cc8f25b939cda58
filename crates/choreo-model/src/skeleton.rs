//! The skeleton a model was trained for, kept as the BVH header of its training data.

/// The `HIERARCHY` part of a BVH file. The model predicts one quaternion per joint of it, in
/// the order the joints appear (`ROOT` and `JOINT` entries; `End Site`s carry no rotation).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SkeletonHeader {
    text: String,
}

impl SkeletonHeader {
    /// Wraps BVH header text (everything before `MOTION`; a whole BVH file is cut there).
    pub fn new(text: impl Into<String>) -> Self {
        let mut text: String = text.into();
        if let Some(motion) = text.find("\nMOTION") {
            text.truncate(motion + 1);
        }
        Self { text }
    }

    /// The header text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Number of `ROOT` and `JOINT` entries.
    pub fn joint_count(&self) -> usize {
        self.text
            .lines()
            .filter(|line| {
                let keyword = line.split_whitespace().next().unwrap_or("");
                keyword == "ROOT" || keyword == "JOINT"
            })
            .count()
    }

    /// Joint names in file order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.text
            .lines()
            .filter_map(|line| {
                let mut words = line.split_whitespace();
                match words.next() {
                    Some("ROOT" | "JOINT") => words.next(),
                    _ => None,
                }
            })
            .collect()
    }
}
