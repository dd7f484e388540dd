//! The argument-to-plan path: bytes as `--flag value` pairs, a tiny object, tight budgets.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    fcgrasp_fuzz::plan_args(data);
});
