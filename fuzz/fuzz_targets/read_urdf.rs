//! Any text given to `chain_from_urdf` gives a chain or an error, never a panic (issue 11,
//! "Bad input"). Run: `cargo +nightly fuzz run read_urdf` (add `../tests/data` and
//! `../tests/data/invalid/urdf` as seed corpus directories). The stable twin is the
//! proptest fuzz in crates/pushgrasp-urdf/tests/urdf.rs.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    for tip in ["tool0", "base_link", "flange"] {
        let _ = pushgrasp_json::chain_from_urdf(&text, tip, "fuzz.urdf");
    }
});
