//! Session files (hand labels beside a trial): parsing never panics, and a session that
//! parses is written (`to_json`) and parsed again to the same labels.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use locoproof::session;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(s) = session::parse(Path::new("fuzz.locoproof.json"), text) {
        let json = s.to_json().expect("a parsed session serialises");
        let again = session::parse(Path::new("again.json"), &json).expect("a written session parses");
        assert_eq!(again.sorted_labels(), s.sorted_labels());
    }
});
