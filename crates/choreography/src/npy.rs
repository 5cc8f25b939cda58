//! The library's NumPy files (`.npy`): written by npyz, read here after checking everything
//! the header says against the file and against what the library expects.
//!
//! A library folder is shared and downloaded, so its files are untrusted input. npyz reads a
//! header by first allocating the length the header declares (a version-3 header declaring
//! 0xFFFFFFFF bytes aborted the process: `memory allocation of 4294967295 bytes failed`), and
//! reads a Fortran-order array as C order without a word. Here the header must fit in the
//! file and in [`MAX_HEADER_BYTES`]; its dtype, order and shape must be the expected ones; and
//! the data must be exactly the bytes the shape needs. So no allocation is larger than the
//! file itself, whose size the reader bounds
//! ([`MAX_MODEL_FILE_BYTES`](thesis_files::MAX_MODEL_FILE_BYTES)).

use std::path::Path;

use npyz::WriterBuilder;
use py_literal::Value;

use crate::error::{ChoreographyError, Result};

/// The largest header read. numpy writes 128 bytes for these arrays, and itself refuses
/// headers over 10 000 bytes unless told otherwise (`max_header_size`).
pub(crate) const MAX_HEADER_BYTES: usize = 10_000;

/// The deepest nesting of brackets a header may have: the header's dict holds a tuple (2);
/// the Python-literal parser recurses once per level.
const MAX_NESTING: usize = 4;

/// The element types of the library's arrays.
pub(crate) trait Element: Copy + npyz::Serialize + npyz::AutoSerialize {
    /// numpy's `descr` of the type, little-endian.
    const DESCR: &'static str;
    /// Bytes per element.
    const SIZE: usize;
    /// The element from its `SIZE` little-endian bytes.
    fn from_le(bytes: &[u8]) -> Self;
}

impl Element for i16 {
    const DESCR: &'static str = "<i2";
    const SIZE: usize = 2;
    fn from_le(bytes: &[u8]) -> i16 {
        i16::from_le_bytes([bytes[0], bytes[1]])
    }
}

impl Element for f32 {
    const DESCR: &'static str = "<f4";
    const SIZE: usize = 4;
    fn from_le(bytes: &[u8]) -> f32 {
        f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]])
    }
}

/// `values` as the bytes of a C-order `.npy` file of `shape`.
pub(crate) fn write<T: Element>(values: &[T], shape: &[u64]) -> Result<Vec<u8>> {
    let failed = |e| ChoreographyError::io(Path::new("<npy>"), e);
    let mut bytes = Vec::new();
    let mut writer = npyz::WriteOptions::<T>::new()
        .default_dtype()
        .shape(shape)
        .writer(&mut bytes)
        .begin_nd()
        .map_err(failed)?;
    writer.extend(values.iter().copied()).map_err(failed)?;
    writer.finish().map_err(failed)?;
    Ok(bytes)
}

/// The elements of the `.npy` file `bytes` (read from `path`, which errors name), which must
/// hold a C-order array of `T` of exactly `shape`.
pub(crate) fn read<T: Element>(path: &Path, bytes: &[u8], shape: &[u64]) -> Result<Vec<T>> {
    let bad = |message: String| ChoreographyError::format(path, message);
    let (header, data) = split_header(bytes).map_err(bad)?;
    check_header::<T>(header, shape).map_err(bad)?;
    let needed = shape
        .iter()
        .try_fold(T::SIZE as u64, |bytes, &n| bytes.checked_mul(n));
    if needed != Some(data.len() as u64) {
        return Err(bad(format!(
            "{} bytes of data, not what the shape {shape:?} of {} needs",
            data.len(),
            T::DESCR
        )));
    }
    Ok(data.chunks_exact(T::SIZE).map(T::from_le).collect())
}

/// The header text and the data of an `.npy` file: magic, version 1.0, 2.0 or 3.0, and a
/// declared header length within [`MAX_HEADER_BYTES`] and within the file.
fn split_header(bytes: &[u8]) -> std::result::Result<(&str, &[u8]), String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err("not a NumPy .npy file (no \\x93NUMPY magic)".into());
    }
    let (prefix, declared) = match (bytes[6], bytes[7]) {
        (1, 0) => (10, usize::from(u16::from_le_bytes([bytes[8], bytes[9]]))),
        (2 | 3, 0) if bytes.len() >= 12 => {
            let length = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
            (12, usize::try_from(length).unwrap_or(usize::MAX))
        }
        (major, minor) => {
            return Err(format!(
                "NumPy format version {major}.{minor}, expected 1.0, 2.0 or 3.0"
            ));
        }
    };
    if declared > MAX_HEADER_BYTES {
        return Err(format!(
            "the header declares {declared} bytes, more than the {MAX_HEADER_BYTES} a header may have"
        ));
    }
    let Some(header) = bytes.get(prefix..prefix + declared) else {
        return Err(format!(
            "the header declares {declared} bytes, but the file ends after {}",
            bytes.len() - prefix
        ));
    };
    let text = std::str::from_utf8(header).map_err(|_| "the header is not UTF-8 text")?;
    Ok((text, &bytes[prefix + declared..]))
}

/// The header's dict is `{'descr': T::DESCR, 'fortran_order': False, 'shape': shape}`.
fn check_header<T: Element>(text: &str, shape: &[u64]) -> std::result::Result<(), String> {
    let nesting = text
        .bytes()
        .scan(0usize, |depth, b| {
            match b {
                b'(' | b'[' | b'{' => *depth += 1,
                b')' | b']' | b'}' => *depth = depth.saturating_sub(1),
                _ => {}
            }
            Some(*depth)
        })
        .max()
        .unwrap_or(0);
    if nesting > MAX_NESTING {
        return Err(format!("the header nests {nesting} brackets deep"));
    }
    let value: Value = text
        .trim_end()
        .parse()
        .map_err(|_| "the header is not a Python dict literal")?;
    let Value::Dict(entries) = value else {
        return Err("the header is not a Python dict literal".into());
    };
    let mut keys: Vec<&str> = Vec::new();
    for (key, value) in &entries {
        let key = key.as_string().ok_or("a header key is not a string")?;
        keys.push(key);
        match key.as_str() {
            "descr" => check_descr::<T>(value)?,
            "fortran_order" => check_order(value)?,
            "shape" => check_shape(value, shape)?,
            other => return Err(format!("unknown header key {other:?}")),
        }
    }
    keys.sort_unstable();
    if keys != ["descr", "fortran_order", "shape"] {
        return Err(format!(
            "header keys {keys:?}, expected 'descr', 'fortran_order' and 'shape' once each"
        ));
    }
    Ok(())
}

fn check_descr<T: Element>(value: &Value) -> std::result::Result<(), String> {
    match value.as_string() {
        Some(descr) if descr == T::DESCR => Ok(()),
        _ => Err(format!("dtype {}, expected {:?}", short(value), T::DESCR)),
    }
}

fn check_order(value: &Value) -> std::result::Result<(), String> {
    match value {
        Value::Boolean(false) => Ok(()),
        Value::Boolean(true) => Err(
            "a Fortran-order (column-major) array: the library is read in C order only \
             (numpy: np.ascontiguousarray before np.save)"
                .into(),
        ),
        other => Err(format!("fortran_order {}, expected False", short(other))),
    }
}

fn check_shape(value: &Value, shape: &[u64]) -> std::result::Result<(), String> {
    let dimensions = match value {
        Value::Tuple(items) | Value::List(items) => items,
        other => return Err(format!("shape {}, expected a tuple", short(other))),
    };
    let found: Option<Vec<u64>> = dimensions
        .iter()
        .map(|item| match item {
            // Python integers are unbounded: through text, bounded by the header's length.
            Value::Integer(n) => n.to_string().parse().ok(),
            _ => None,
        })
        .collect();
    match found {
        Some(found) if found == shape => Ok(()),
        Some(found) => Err(format!("shape {found:?}, expected {shape:?}")),
        None => Err(format!("shape {}, expected {shape:?}", short(value))),
    }
}

/// A header value as Python writes it, cut short: a header may hold anything.
fn short(value: &Value) -> String {
    let text = value.format_ascii().unwrap_or_else(|_| "?".into());
    match text.char_indices().nth(40) {
        Some((end, _)) => format!("{}...", &text[..end]),
        None => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header_file(version: u8, header: &str, data: &[u8]) -> Vec<u8> {
        let mut bytes = b"\x93NUMPY".to_vec();
        bytes.extend([version, 0]);
        if version == 1 {
            bytes.extend((header.len() as u16).to_le_bytes());
        } else {
            bytes.extend((header.len() as u32).to_le_bytes());
        }
        bytes.extend(header.as_bytes());
        bytes.extend(data);
        bytes
    }

    fn error(bytes: &[u8], shape: &[u64]) -> String {
        read::<i16>(Path::new("r.npy"), bytes, shape)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn what_npyz_writes_reads_back() {
        let values: Vec<i16> = (0..12).map(|v| v * 1000 - 5000).collect();
        let bytes = write(&values, &[2, 2, 3]).unwrap();
        assert_eq!(
            read::<i16>(Path::new("r.npy"), &bytes, &[2, 2, 3]).unwrap(),
            values
        );
        let floats = [1.5f32, -2.25, 3e-9];
        let bytes = write(&floats, &[1, 3]).unwrap();
        assert_eq!(
            read::<f32>(Path::new("f.npy"), &bytes, &[1, 3]).unwrap(),
            floats
        );
        // Another dtype than expected.
        assert!(error(&bytes, &[1, 3]).contains("'<f4', expected \"<i2\""));
    }

    #[test]
    fn a_header_longer_than_the_bound_or_the_file_is_refused_before_reading_it() {
        let mut bytes = b"\x93NUMPY\x03\x00".to_vec();
        bytes.extend(u32::MAX.to_le_bytes());
        bytes.extend(b"{'descr': '<i2'");
        let message = error(&bytes, &[1]);
        assert!(
            message.starts_with("r.npy: ") && message.contains("4294967295"),
            "{message}"
        );
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend(500u16.to_le_bytes());
        bytes.extend(b"{'descr': '<i2'");
        assert!(error(&bytes, &[1]).contains("the file ends"));
        assert!(error(b"\x93NUMPY\x09\x00\x10\x00", &[1]).contains("version 9.0"));
        assert!(error(b"PK\x03\x04", &[1]).contains("magic"));
    }

    #[test]
    fn fortran_order_and_wrong_shapes_or_sizes_are_refused() {
        let c = "{'descr': '<i2', 'fortran_order': False, 'shape': (2, 3), }";
        let f = "{'descr': '<i2', 'fortran_order': True, 'shape': (2, 3), }";
        let data = [0u8; 12];
        assert_eq!(
            read::<i16>(Path::new("r.npy"), &header_file(1, c, &data), &[2, 3]).unwrap(),
            [0; 6]
        );
        assert!(error(&header_file(2, f, &data), &[2, 3]).contains("Fortran-order"));
        assert!(error(&header_file(1, c, &data), &[3, 2]).contains("shape [2, 3]"));
        assert!(error(&header_file(1, c, &data[..11]), &[2, 3]).contains("11 bytes of data"));
        let huge =
            "{'descr': '<i2', 'fortran_order': False, 'shape': (99999999999999999999999, 3)}";
        assert!(error(&header_file(3, huge, &data), &[2, 3]).contains("shape"));
        let overflow = format!(
            "{{'descr': '<i2', 'fortran_order': False, 'shape': ({}, {})}}",
            u64::MAX,
            u64::MAX
        );
        let message = error(&header_file(1, &overflow, &data), &[u64::MAX, u64::MAX]);
        assert!(message.contains("bytes of data"), "{message}");
        let extra = "{'descr': '<i2', 'fortran_order': False, 'shape': (2, 3), 'x': 1}";
        assert!(error(&header_file(1, extra, &data), &[2, 3]).contains("unknown header key"));
        let missing = "{'descr': '<i2', 'shape': (2, 3)}";
        assert!(error(&header_file(1, missing, &data), &[2, 3]).contains("once each"));
        let deep = format!("{}{}", "[".repeat(5000), "]".repeat(5000));
        assert!(error(&header_file(1, &deep, &data), &[2, 3]).contains("nests"));
    }
}
