//! Fuzzes the STL parser and, when it accepts the input, the connectivity check.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use plateau::io::{self, Format};

fuzz_target!(|data: &[u8]| {
    if let Ok(buffers) = io::parse_bytes(data, Format::Stl, Path::new("fuzz")) {
        let _ = io::build(buffers, Path::new("fuzz"));
    }
});
