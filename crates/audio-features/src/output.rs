//! Writing results: features as a NumPy `.npy` file (`numpy.load` returns a `(frames, dim)`
//! float32 array) and audio as a 32-bit float WAV. Both are written atomically: a temporary
//! file in the same folder, then a rename.

use crate::error::AudioError;
use crate::features::Features;
use crate::load::Audio;
use npyz::WriterBuilder;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Values converted to bytes at a time when writing a `.npy`.
const NPY_BLOCK_VALUES: usize = 16_384;

impl Features {
    /// Writes the matrix to `path` as a `(frames, dim)` little-endian `float32` `.npy`.
    ///
    /// # Errors
    /// [`AudioError::Write`] if the file cannot be created, written or renamed into place.
    pub fn write_npy(&self, path: &Path) -> Result<(), AudioError> {
        write_atomically(path, |writer| {
            npyz::WriteOptions::<f32>::new()
                .default_dtype()
                .shape(&[self.frames as u64, self.dim as u64])
                .writer(&mut *writer)
                .write_header_only()?;
            // The data as the header's dtype `<f4` says, in large blocks (npyz's writer
            // serialises one value per call, which costs more than computing them).
            let mut bytes = Vec::with_capacity(NPY_BLOCK_VALUES * 4);
            for block in self.data.chunks(NPY_BLOCK_VALUES) {
                bytes.clear();
                bytes.extend(block.iter().flat_map(|value| value.to_le_bytes()));
                writer.write_all(&bytes)?;
            }
            Ok(())
        })
    }
}

impl Audio {
    /// Writes the signal to `path` as a mono 32-bit float WAV.
    ///
    /// # Errors
    /// [`AudioError::Write`] if the file cannot be created, written or renamed into place.
    pub fn write_wav(&self, path: &Path) -> Result<(), AudioError> {
        let spec = hound::WavSpec {
            channels: 1,
            sample_rate: self.sample_rate,
            bits_per_sample: 32,
            sample_format: hound::SampleFormat::Float,
        };
        write_atomically(path, |writer| {
            let mut wav = hound::WavWriter::new(writer, spec).map_err(std::io::Error::other)?;
            for &sample in &self.samples {
                wav.write_sample(sample).map_err(std::io::Error::other)?;
            }
            wav.finalize().map_err(std::io::Error::other)
        })
    }
}

/// Runs `write` on a buffered temporary file next to `path`, then renames it to `path` (the
/// workspace's `atomic_file`: fsynced, the replaced file's mode or the umask's, removed on any
/// error).
pub(crate) fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), AudioError> {
    atomic_file::write_atomic_with(path, write).map_err(|source| AudioError::Write {
        path: path.to_owned(),
        source,
    })
}
