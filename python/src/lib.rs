//! `fcgrasp._fcgrasp`: the extension module of the Python package in `python/fcgrasp/`.
//!
//! Everything here is a thin layer over the `fcgrasp` crate and the command line's own
//! parsers (`fcgrasp-cli`'s library): keyword arguments become the command's flags
//! (`time_limit=10` is `--time-limit=10`) and go through the same clap parser, so a Python
//! call takes exactly the values the command takes, refuses the others with the command's
//! message (as `ValueError`), and returns dicts with the keys of the command's JSON.
//!
//! The bindings are behind the `python` feature, which maturin turns on (`pip install
//! ./python`); without it this crate is empty, so `cargo test --workspace` needs no Python.
//!
//! Architecture invariant: no algorithm and no option handling of its own; threads are
//! released (`Python::detach`) around every call that can take long.

#[cfg(feature = "python")]
mod bindings;
