//! The module's classes and functions, and how Rust errors become Python exceptions.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use fcgrasp_cli::exit;

mod batch;
mod object;

/// A Rust error as a Python exception: bad input (what the command exits 2 for) is a
/// `ValueError` with the command's one-line message, anything else a `RuntimeError`.
pub(crate) fn to_py(e: &anyhow::Error) -> PyErr {
    let message = exit::one_line(e);
    if exit::code_of(e) == exit::BAD_INPUT {
        PyValueError::new_err(message)
    } else {
        PyRuntimeError::new_err(message)
    }
}

/// Keyword arguments as the command's flags (`fcgrasp_cli::cmd::batch::flag_words`): each
/// value goes through JSON, so `True` is a switch, `None` and `False` leave the flag out, a
/// list is comma-joined.
pub(crate) fn kwarg_words(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let Some(kwargs) = kwargs else {
        return Ok(Vec::new());
    };
    let mut fields = Vec::with_capacity(kwargs.len());
    for (k, v) in kwargs.iter() {
        let key: String = k.extract()?;
        // JSON has no infinity or NaN (they would become null, leaving the flag out).
        if let Ok(x) = v.cast::<pyo3::types::PyFloat>() {
            let x = x.value();
            if !x.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "{key}: {x} is not a finite number"
                )));
            }
        }
        let value: serde_json::Value = pythonize::depythonize(&v)
            .map_err(|e| PyValueError::new_err(format!("{key}: not a setting value ({e})")))?;
        fields.push((key, value));
    }
    fcgrasp_cli::cmd::batch::flag_words(fields.iter().map(|(k, v)| (k, v)))
        .map_err(PyValueError::new_err)
}

/// A clap parse error as the `ValueError` the command's first line would say.
pub(crate) fn usage_error(e: &clap::Error) -> PyErr {
    PyValueError::new_err(fcgrasp_cli::cmd::batch::usage_message(e))
}

/// The extension module.
#[pymodule]
fn _fcgrasp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<object::Object>()?;
    m.add_function(wrap_pyfunction!(object::load, m)?)?;
    m.add_function(wrap_pyfunction!(object::builtin, m)?)?;
    m.add_class::<batch::BatchSession>()?;
    m.add_function(wrap_pyfunction!(batch::result_line, m)?)?;
    Ok(())
}
