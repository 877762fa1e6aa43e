//! Any bytes as a replay input message, through the hand-written JSON fast
//! path (`softskin_replay::decode`). Its contract (decode.rs): it accepts
//! only what `serde_json::from_slice` of the derived `Deserialize` accepts,
//! and then gives the same value, bit for bit. So, for each of the four
//! message types: no panic, and a `Some` must equal serde_json's `Ok` value
//! (compared through their JSON serialisation, which distinguishes -0.0).
#![no_main]

use libfuzzer_sys::fuzz_target;
use softskin_replay::decode;
use softskin_replay::schema::{MarkersMsg, PressuresMsg, SensorsMsg, TruthMsg};

fn agrees<T>(data: &[u8], fast: Option<T>)
where
    T: serde::de::DeserializeOwned + serde::Serialize + std::fmt::Debug + PartialEq,
{
    let Some(fast) = fast else { return };
    let slow: T = match serde_json::from_slice(data) {
        Ok(v) => v,
        Err(e) => panic!(
            "decode accepted what serde_json rejects ({e}): {:?} -> {fast:?}",
            String::from_utf8_lossy(data)
        ),
    };
    let (a, b) = (
        serde_json::to_string(&fast).unwrap_or_default(),
        serde_json::to_string(&slow).unwrap_or_default(),
    );
    assert!(
        fast == slow && a == b,
        "decode and serde_json differ on {:?}: {a} vs {b}",
        String::from_utf8_lossy(data)
    );
}

fuzz_target!(|data: &[u8]| {
    agrees::<SensorsMsg>(data, decode::sensors(data));
    agrees::<PressuresMsg>(data, decode::pressures(data));
    agrees::<MarkersMsg>(data, decode::markers(data));
    agrees::<TruthMsg>(data, decode::truth(data));
});
