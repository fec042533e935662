//! The glTF/GLB reader on arbitrary bytes (JSON text or a GLB container): Ok or Err, never a
//! panic, a hang or an allocation the bytes cannot justify. No external file is ever read: a
//! buffer URI other than `data:` is refused by the resolver given here.
#![no_main]

use libfuzzer_sys::fuzz_target;
use locoproof::io::gltf::read;

fuzz_target!(|data: &[u8]| {
    let _ = read(data, &|uri: &str, _max: u64| Err(format!("{uri}: no files in the fuzzer")));
});
