//! The recorder's reader (`declutter replay`'s summary) on any bytes — seeded with real
//! recordings, which the fuzzer truncates and corrupts: it returns a summary or an error,
//! never panics or allocates without bound.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = declutter_record::summarize_bytes(data);
});
