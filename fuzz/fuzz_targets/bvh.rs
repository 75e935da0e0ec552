//! BVH build, refit and traversal from arbitrary triangle, instance and ray
//! data (NaN, Inf and huge values included): every call returns a result
//! or an error; nothing panics or hangs, and every built tree validates.
#![no_main]

#[path = "../../tests/fuzz_support/bvh.rs"]
mod body;

libfuzzer_sys::fuzz_target!(|data: &[u8]| body::exercise(data));
