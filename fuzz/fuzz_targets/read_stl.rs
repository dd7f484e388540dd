//! The stl reader on arbitrary bytes: a typed error or a valid mesh, never a panic.
#![no_main]

use fcgrasp::geometry::Format;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    fcgrasp_fuzz::read(data, Some(Format::Stl));
});
