//! A model directory and what it holds: a choreography library (`choreography/library.json`),
//! a thesis network (its `MODEL` pointer to a snapshot), or both. The front ends ask here
//! instead of looking for those files themselves.

use std::path::{Path, PathBuf};

use choreography::Library;

use crate::error::{ModelError, Result};
use crate::generator::{Choreographer, Method};

/// The thesis network's pointer file in a model directory.
const THESIS_POINTER: &str = "MODEL";

/// A model directory that holds at least one trained generator.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelDir {
    path: PathBuf,
    methods: Vec<Method>,
}

impl ModelDir {
    /// Opens the model directory `path`. [`ModelError::NoModel`] naming it when it does not
    /// exist, is not a folder, or holds neither a choreography library nor a thesis network.
    pub fn open(path: impl AsRef<Path>) -> Result<ModelDir> {
        let path = path.as_ref();
        let no_model = |reason: &str| ModelError::NoModel {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        };
        match std::fs::metadata(path) {
            Err(error) if error.kind() == std::io::ErrorKind::NotFound => {
                return Err(no_model("the folder does not exist"));
            }
            Err(error) => return Err(ModelError::io(path, error)),
            Ok(metadata) if !metadata.is_dir() => {
                return Err(no_model("it is not a folder, and a model directory is one"));
            }
            Ok(_) => {}
        }
        let methods: Vec<Method> = [Method::Choreography, Method::Thesis]
            .into_iter()
            .filter(|&method| ModelDir::trained_marker(path, method).is_file())
            .collect();
        if methods.is_empty() {
            return Err(no_model(
                "neither a choreography library (choreography/library.json) nor a thesis \
                 network (a MODEL file); train one with `choreo train DATA -o DIR`",
            ));
        }
        Ok(ModelDir {
            path: path.to_path_buf(),
            methods,
        })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The generators it holds, the choreography library first: never empty.
    pub fn methods(&self) -> &[Method] {
        &self.methods
    }

    /// Whether it holds a trained `method`.
    pub fn holds(&self, method: Method) -> bool {
        self.methods.contains(&method)
    }

    /// The model of `method`; with `None`, the first it holds (the choreography library when
    /// it has one).
    pub fn load(&self, method: Option<Method>) -> Result<Choreographer> {
        Choreographer::load(&self.path, Some(method.unwrap_or(self.methods[0])))
    }

    /// The file whose presence says the folder `dir` holds a trained `method`: what a new
    /// training into `dir` must not replace unasked.
    pub fn trained_marker(dir: impl AsRef<Path>, method: Method) -> PathBuf {
        let dir = dir.as_ref();
        match method {
            Method::Choreography => Library::file_in(choreography::library_dir(dir)),
            Method::Thesis => dir.join(THESIS_POINTER),
        }
    }
}

/// The generators the model directory `dir` holds ([`ModelDir::open`], then
/// [`ModelDir::methods`]).
pub fn methods_in(dir: impl AsRef<Path>) -> Result<Vec<Method>> {
    Ok(ModelDir::open(dir)?.methods)
}
