//! Arbitrary structured bridges (1-4 spans, with or without cable and towers, values near the
//! Innoshima proportions or far from them, special values included) through model validation
//! and the free-vibration engine (1-6 modes), with `check_spectrum` as the oracle. A validated
//! bridge is also sent through `POST /modes` to check that the service agrees.
//! `FUZZ_DUMP=1` prints the case as a `/modes` body (for a regression test).

#![no_main]

use arbitrary::Unstructured;
use bridge_dynamics::model::Bridge;
use bridge_dynamics_fuzz::{Route, arbitrary_bridge, check_spectrum, modes_body, run_case};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let Ok((input, theory, k)) = arbitrary_bridge(&mut u) else {
        return;
    };
    let body = modes_body(&input, theory, k);
    if std::env::var_os("FUZZ_DUMP").is_some() {
        eprintln!("{body}");
    }
    let Ok(bridge) = Bridge::new(input) else {
        return;
    };
    check_spectrum(&bridge, theory, k);
    if u.arbitrary::<bool>().unwrap_or(false) {
        run_case(Route::Modes, 0, &serde_json::to_vec(&body).expect("JSON"));
    }
});
