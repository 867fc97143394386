//! Arbitrary request bodies through the real router: parsing, schema validation, model
//! validation, the engines (small limits) and rendering of `POST /modes`, `/response`, `/sweep`.
//!
//! Input layout: byte 0 picks the route (bits 0-1), the representation (bits 2-3) and the mode
//! (bit 4): raw (the rest of the input is the body, as bytes) or patch (the rest drives edits of
//! a built-in example through `arbitrary`: replace a value, delete a key, duplicate or drop an
//! array element). `FUZZ_DUMP=1` prints the body. The oracle is `bridge_dynamics_fuzz::check_answer`: no panic (libFuzzer aborts
//! on one), no 5xx, every 4xx a problem+json, every 200 free of NaN/inf/null numbers.

#![no_main]

use bridge_dynamics_fuzz::{Route, run_case};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&head, rest)) = data.split_first() else {
        return;
    };
    let route = Route::from_bits(head);
    let body = if head & 0x10 != 0 {
        match bridge_dynamics_fuzz::patched_example(route, rest) {
            Some(b) => b,
            None => return,
        }
    } else {
        rest.to_vec()
    };
    if std::env::var_os("FUZZ_DUMP").is_some() {
        eprintln!(
            "route {} format {}: {}",
            route.path(),
            (head >> 2) & 3,
            String::from_utf8_lossy(&body)
        );
    }
    run_case(route, (head >> 2) & 3, &body);
});
