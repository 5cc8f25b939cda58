//! The words of BVH text: a cursor over whitespace-separated words, numbers read with the
//! error that says why a word is not one, and line numbers, computed only for errors.

use crate::error::{BvhError, BvhErrorKind};

/// A whitespace-separated word and the byte offset where it starts.
#[derive(Clone, Copy)]
pub(crate) struct Word<'a> {
    pub(crate) text: &'a str,
    pub(crate) start: usize,
}

/// Walks the hierarchy and the `MOTION` header word by word.
pub(crate) struct Cursor<'a> {
    pub(crate) text: &'a str,
    pub(crate) pos: usize,
}

impl<'a> Cursor<'a> {
    pub(crate) fn peek(&self) -> Option<Word<'a>> {
        let bytes = self.text.as_bytes();
        let start = self.pos + count_while(&bytes[self.pos..], |b| b.is_ascii_whitespace());
        let end = start + count_while(&bytes[start..], |b| !b.is_ascii_whitespace());
        (end > start).then(|| Word {
            text: &self.text[start..end],
            start,
        })
    }

    pub(crate) fn next(&mut self) -> Option<Word<'a>> {
        let word = self.peek()?;
        self.pos = word.start + word.text.len();
        Some(word)
    }

    /// The next word, which must be `keyword` (ignoring case).
    pub(crate) fn expect(
        &mut self,
        keyword: &'static str,
        expected: &'static str,
    ) -> Result<(), BvhError> {
        match self.next() {
            Some(word) if word.text.eq_ignore_ascii_case(keyword) => Ok(()),
            found => Err(self.unexpected(found, expected)),
        }
    }

    /// The rest of the current line up to a `{`, trimmed, and whether a `{` ended it (and was
    /// consumed): the name after `ROOT`/`JOINT`, which may hold spaces. A lone `\r` ends the
    /// line too, and a `}` ends the name, so that every name read is one the writer writes
    /// (and other readers, which split lines at `\r`, read back).
    pub(crate) fn name_on_line(&mut self) -> (&'a str, bool) {
        let rest = &self.text[self.pos..];
        let end = rest.find(['\n', '\r', '{', '}']).unwrap_or(rest.len());
        let brace = rest[end..].starts_with('{');
        self.pos += end + usize::from(brace);
        (rest[..end].trim(), brace)
    }

    /// The next word, which must be a finite number.
    pub(crate) fn number(&mut self, expected: &'static str) -> Result<(f64, Word<'a>), BvhError> {
        match self.next() {
            Some(word) => Ok((parse_number(self.text, word, expected)?, word)),
            None => Err(self.error_at_end(BvhErrorKind::UnexpectedEof { expected })),
        }
    }

    /// The next word, which must be a count (a whole number, 0 or more).
    pub(crate) fn count(&mut self, expected: &'static str) -> Result<(usize, Word<'a>), BvhError> {
        match self.next() {
            Some(word) => match word.text.parse::<usize>() {
                Ok(count) => Ok((count, word)),
                Err(_) => {
                    let found = quote(word.text);
                    Err(self.error(word, BvhErrorKind::InvalidNumber { expected, found }))
                }
            },
            None => Err(self.error_at_end(BvhErrorKind::UnexpectedEof { expected })),
        }
    }

    pub(crate) fn line(&self, offset: usize) -> usize {
        line_at(self.text.as_bytes(), offset)
    }

    pub(crate) fn error(&self, word: Word<'_>, kind: BvhErrorKind) -> BvhError {
        BvhError::at_line(self.line(word.start), kind)
    }

    /// An error at the last line that holds text.
    pub(crate) fn error_at_end(&self, kind: BvhErrorKind) -> BvhError {
        BvhError::at_line(last_line(self.text), kind)
    }

    pub(crate) fn unexpected(&self, found: Option<Word<'_>>, expected: &'static str) -> BvhError {
        match found {
            Some(word) => self.error(
                word,
                BvhErrorKind::Unexpected {
                    expected,
                    found: quote(word.text),
                },
            ),
            None => self.error_at_end(BvhErrorKind::UnexpectedEof { expected }),
        }
    }
}

/// A finite number, or the error that says why `word` is not one.
pub(crate) fn parse_number(
    text: &str,
    word: Word<'_>,
    expected: &'static str,
) -> Result<f64, BvhError> {
    let kind = match word.text.parse::<f64>() {
        Ok(value) if value.is_finite() => return Ok(value),
        Ok(_) => BvhErrorKind::NonFiniteNumber {
            found: quote(word.text),
        },
        // A number cut short by the end of the file becomes valid with one more digit.
        Err(_)
            if word.start + word.text.len() == text.len()
                && format!("{}0", word.text).parse::<f64>().is_ok() =>
        {
            BvhErrorKind::TruncatedNumber {
                found: quote(word.text),
            }
        }
        Err(_) => BvhErrorKind::InvalidNumber {
            expected,
            found: quote(word.text),
        },
    };
    Err(BvhError::at_line(
        line_at(text.as_bytes(), word.start),
        kind,
    ))
}

pub(crate) fn count_while(bytes: &[u8], predicate: impl Fn(u8) -> bool) -> usize {
    bytes.iter().take_while(|&&b| predicate(b)).count()
}

/// The 1-based line of byte `offset`.
pub(crate) fn line_at(bytes: &[u8], offset: usize) -> usize {
    1 + bytes[..offset].iter().filter(|&&b| b == b'\n').count()
}

/// The line of the last character that is not whitespace.
pub(crate) fn last_line(text: &str) -> usize {
    line_at(text.as_bytes(), text.trim_end().len().saturating_sub(1))
}

/// A word as an error shows it: quoted, escaped, and cut to a readable length.
pub(crate) fn quote(word: &str) -> String {
    const MAX_CHARS: usize = 40;
    match word.char_indices().nth(MAX_CHARS) {
        Some((cut, _)) => format!("{:?}...", &word[..cut]),
        None => format!("{word:?}"),
    }
}
