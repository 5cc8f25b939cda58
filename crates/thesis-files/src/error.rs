//! The errors of the model directory's text files. Each keeps its cause: the TOML or JSON
//! parser's own error, or the rule of ours the file broke.

use std::path::PathBuf;

/// The longest message shown for one error: parsers quote the offending line or value, and a
/// planted file's line can be as long as the file.
const MAX_MESSAGE_CHARS: usize = 400;

/// A configuration value that is unknown, of the wrong type or out of its range; the message
/// names the key (with its line, for TOML text) and the accepted values.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", bounded(.0))]
pub struct ConfigError(pub String);

/// Why the text of a model directory's file was refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FormatError {
    /// The TOML parser's error, with line and column (shown without the parser's picture of
    /// the line, which quotes it whole; the full error is this one's `source`).
    #[error("{}", toml_summary(.0))]
    Toml(#[from] toml::de::Error),
    /// A configuration could not be written as TOML.
    #[error("{0}")]
    TomlWrite(#[from] toml::ser::Error),
    /// The JSON parser's error, with line and column (a value it quotes is shortened).
    #[error("{}", json_summary(.0))]
    Json(#[from] serde_json::Error),
    /// A configuration value is unknown or out of range.
    #[error("{0}")]
    Config(#[from] ConfigError),
    /// The file parses but breaks a rule of its own (a manifest naming a file a snapshot does
    /// not hold, a pointer naming a path, a zero deviation in a normaliser, ...).
    #[error("{}", bounded(.0))]
    Invalid(String),
}

/// A file of a model directory could not be read or is malformed; both name the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FileError {
    /// The file could not be read (missing, not a regular file, too large, not UTF-8).
    #[error("{path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The operating-system error, or why the file was not opened.
        source: std::io::Error,
    },
    /// The file's text is malformed.
    #[error("{path}: {source}")]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong with it.
        source: FormatError,
    },
}

/// `text`, cut to [`MAX_MESSAGE_CHARS`] characters.
pub(crate) fn bounded(text: &str) -> String {
    match text.char_indices().nth(MAX_MESSAGE_CHARS) {
        Some((end, _)) => format!("{}... (cut)", &text[..end]),
        None => text.to_string(),
    }
}

/// toml's error on one line: its place ("TOML parse error at line 2, column 9", the first
/// line of its own message) and what is wrong, without the quoted line.
pub(crate) fn toml_summary(error: &toml::de::Error) -> String {
    let full = error.to_string();
    let place = full.lines().next().unwrap_or_default();
    let what = error
        .message()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    if place.contains("line") {
        bounded(&format!("{place}: {what}"))
    } else {
        bounded(&what)
    }
}

/// serde_json's error with the value it quotes shortened and its place kept.
fn json_summary(error: &serde_json::Error) -> String {
    let full = error.to_string();
    let place = format!(" at line {} column {}", error.line(), error.column());
    match full.strip_suffix(&place) {
        Some(what) => format!("{}{place}", bounded(what)),
        None => bounded(&full),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_quote_at_most_a_short_token_and_keep_their_place() {
        let long = "8".repeat(100_000);
        let toml_error = toml::from_str::<toml::Table>(&format!("a = '{long}\n")).unwrap_err();
        let message = FormatError::from(toml_error).to_string();
        assert!(message.len() < 600, "{}", message.len());
        assert!(
            message
                .starts_with("TOML parse error at line 1, column 100006: invalid literal string"),
            "{message}"
        );
        let json_error = serde_json::from_str::<usize>(&format!("\"{long}\"")).unwrap_err();
        let message = FormatError::from(json_error).to_string();
        assert!(message.len() < 600, "{}", message.len());
        assert!(
            message.starts_with("invalid type: string \"888"),
            "{message}"
        );
        assert!(
            message.ends_with("(cut) at line 1 column 100002"),
            "{message}"
        );
        assert_eq!(ConfigError("short".into()).to_string(), "short");
        assert!(ConfigError(long.clone()).to_string().len() < 600);
    }
}
