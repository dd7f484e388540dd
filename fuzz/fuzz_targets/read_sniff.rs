//! Format sniffing and then the sniffed reader on arbitrary bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    fcgrasp_fuzz::read(data, None);
});
