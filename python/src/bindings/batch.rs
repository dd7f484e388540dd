//! What `python -m fcgrasp.ray` needs of `fcgrasp batch`: its session (manifest, locked
//! results file, resume) on the driver and its per-entry planning in the tasks, so that the
//! Ray runner writes the lines batch writes.

use std::path::PathBuf;

use pyo3::prelude::*;

use fcgrasp_cli::cmd::batch::{Entry, Session};

use super::object::FILES;
use super::to_py;

/// A batch run on the driver: `BatchSession(manifest, out, shard=None)` reads the
/// manifest, opens and locks the results file (cutting an unfinished last line), and
/// lists the shard's entries that have no result yet, exactly as `fcgrasp batch` does.
#[pyclass(module = "fcgrasp._fcgrasp", frozen)]
#[derive(Debug)]
pub struct BatchSession {
    session: Session,
}

#[pymethods]
impl BatchSession {
    #[new]
    #[pyo3(signature = (manifest, out, shard=None))]
    fn py_new(
        py: Python<'_>,
        manifest: PathBuf,
        out: PathBuf,
        shard: Option<(usize, usize)>,
    ) -> PyResult<Self> {
        if let Some((k, n)) = shard {
            if n == 0 || k >= n {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "shard: expected K/N with 0 <= K < N, got {k}/{n}"
                )));
            }
        }
        let session = py
            .detach(|| Session::open(&manifest, &out, shard))
            .map_err(|e| to_py(&e))?;
        Ok(BatchSession { session })
    }

    /// The entries still to plan, in manifest order, as `(line, text)` pairs.
    fn todo(&self) -> Vec<(usize, String)> {
        self.session
            .todo()
            .iter()
            .map(|e| (e.line(), e.text().to_owned()))
            .collect()
    }

    /// The manifest's entries, over all shards.
    #[getter]
    fn entries(&self) -> usize {
        self.session.entries()
    }

    /// The entries of this shard.
    #[getter]
    fn shard_entries(&self) -> usize {
        self.session.shard_entries()
    }

    /// What batch says about entries whose manifest line changed since their results were
    /// written, or None.
    fn stale_message(&self) -> Option<String> {
        self.session.stale_message()
    }

    /// Appends one result line, whole, and flushes it.
    fn write(&self, py: Python<'_>, line: &str) -> PyResult<()> {
        py.detach(|| self.session.write(line))
            .map_err(|e| to_py(&e))
    }
}

/// `result_line(line, text)`: plans manifest line `line` (its text `text`) as batch does
/// and returns `(planned, result_line)`: `planned` is False when the line is an error line.
/// Files are read through the process's cache, so a Ray worker reads each file once.
#[pyfunction]
pub(crate) fn result_line(py: Python<'_>, line: usize, text: &str) -> (bool, String) {
    let entry = Entry::parse(line, text);
    match py.detach(|| entry.result_line(&FILES)) {
        Ok(l) => (true, l),
        Err(l) => (false, l),
    }
}
