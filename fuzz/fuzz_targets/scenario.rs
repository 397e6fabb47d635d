//! The scenario parser and validation on arbitrary bytes: no panic, no hang; a scenario that
//! validates must survive a TOML round trip unchanged.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tractrix::scenario::Scenario;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(sc) = Scenario::from_toml(text, "fuzz") else {
        return;
    };
    let valid = sc.problem().is_ok();
    let again = Scenario::from_toml(&sc.to_toml(), "round trip")
        .expect("a parsed scenario must serialise to parseable TOML");
    if valid {
        // Every number of a valid scenario is finite, so equality is meaningful.
        assert_eq!(again, sc, "TOML round trip changed a valid scenario");
    }
});
