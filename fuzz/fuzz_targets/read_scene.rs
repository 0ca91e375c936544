//! Any bytes given to `read_scene` give a scene or an error, never a panic (FORMATS.md:
//! "No input, however malformed, makes it panic"). Run: `cargo +nightly fuzz run read_scene` (add
//! `../tests/data/scenes ../tests/data/invalid` as seed corpus directories).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // The bytes as given (non-UTF-8 is an error of its own) and as lossy text, so that
    // mutations of a valid scene that break one byte still reach the JSON reader.
    let _ = pushgrasp_json::read_scene_bytes(data);
    if std::str::from_utf8(data).is_err() {
        let _ = pushgrasp_json::read_scene(&String::from_utf8_lossy(data));
    }
});
