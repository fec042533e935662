//! Marker-set JSON (`--markerset`): parsing never panics, and a set that parses is written
//! and parsed again to the same set.
#![no_main]

use libfuzzer_sys::fuzz_target;
use locoproof::model::markerset::MarkerSet;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(set) = MarkerSet::parse(text, "fuzz.json") {
        let json = serde_json::to_string(&set).expect("a parsed set serialises");
        let again = MarkerSet::parse(&json, "again.json").expect("a written set parses");
        assert_eq!(
            serde_json::to_string(&again).unwrap(),
            json,
            "round trip changed the set"
        );
    }
});
