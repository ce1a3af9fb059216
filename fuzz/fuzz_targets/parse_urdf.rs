//! `tribo::urdf::parse_urdf` must return `Ok` or an input error for any text: never panic, never
//! hang, never abort.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    // The reader takes text; bytes that are not UTF-8 are the file reader's business
    // (`read_urdf`), so they are replaced here rather than skipped.
    let text = String::from_utf8_lossy(data);
    if let Err(e) = tribo::urdf::parse_urdf(&text, Path::new("fuzz.urdf")) {
        // Every error of the reader is bad input (exit code 2), and it formats.
        assert_eq!(e.exit_code(), 2, "{e}");
        let _ = e.to_string();
    }
});
