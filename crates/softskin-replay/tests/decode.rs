//! The replay's fast JSON path (`softskin_replay::decode`) against
//! serde_json: on valid messages printed every which way it gives serde's
//! value bit for bit, and it never accepts what serde rejects (truncations,
//! mutations, a list of malformed cases); the bundled fixture takes it
//! everywhere.

use proptest::prelude::*;
use serde::de::DeserializeOwned;
use softskin_replay::decode;
use softskin_replay::reader::{Event, LogReader};
use softskin_replay::schema::*;
use std::fs::File;
use std::io::BufReader;

// ---------------------------------------------------------------- canonical form

/// A message flattened to tokens, every `f64` as its bits (so `-0.0 != 0.0`).
#[derive(Clone, Debug, PartialEq)]
enum Tok {
    U(u64),
    F(u64),
    B(bool),
    S(String),
    Len(usize),
    None,
    Some,
}

trait Canon {
    fn canon(&self) -> Vec<Tok>;
}

fn time_toks(t: &Time, v: &mut Vec<Tok>) {
    v.push(Tok::U(t.sec.into()));
    v.push(Tok::U(t.nsec.into()));
}

fn f(x: f64) -> Tok {
    Tok::F(x.to_bits())
}

impl Canon for SensorsMsg {
    fn canon(&self) -> Vec<Tok> {
        let mut v = Vec::new();
        time_toks(&self.timestamp, &mut v);
        v.push(Tok::Len(self.lengths.len()));
        for l in &self.lengths {
            match l {
                Some(x) => v.extend([Tok::Some, f(*x)]),
                None => v.push(Tok::None),
            }
        }
        match &self.valid {
            Some(b) => {
                v.extend([Tok::Some, Tok::Len(b.len())]);
                v.extend(b.iter().map(|b| Tok::B(*b)));
            }
            None => v.push(Tok::None),
        }
        v
    }
}

impl Canon for PressuresMsg {
    fn canon(&self) -> Vec<Tok> {
        let mut v = Vec::new();
        time_toks(&self.timestamp, &mut v);
        v.push(Tok::Len(self.pressures.len()));
        v.extend(self.pressures.iter().map(|x| f(*x)));
        v
    }
}

impl Canon for MarkersMsg {
    fn canon(&self) -> Vec<Tok> {
        let mut v = Vec::new();
        time_toks(&self.timestamp, &mut v);
        v.push(Tok::S(self.frame_id.clone()));
        v.push(Tok::Len(self.reference.len()));
        for r in &self.reference {
            v.extend(r.iter().map(|x| f(*x)));
        }
        v.push(Tok::Len(self.positions.len()));
        for p in &self.positions {
            match p {
                Some(p) => {
                    v.push(Tok::Some);
                    v.extend(p.iter().map(|x| f(*x)));
                }
                None => v.push(Tok::None),
            }
        }
        v
    }
}

impl Canon for TruthMsg {
    fn canon(&self) -> Vec<Tok> {
        let mut v = Vec::new();
        time_toks(&self.timestamp, &mut v);
        let q = &self.state;
        v.extend([f(q.kx), f(q.ky), f(q.lambda), f(q.alpha_max)]);
        v
    }
}

/// The fast path must not accept what serde rejects, nor differ from it.
fn sound<T: DeserializeOwned + Canon>(fast: fn(&[u8]) -> Option<T>, data: &[u8]) {
    if let Some(v) = fast(data) {
        match serde_json::from_slice::<T>(data) {
            Ok(w) => assert_eq!(
                v.canon(),
                w.canon(),
                "fast path differs from serde on {:?}",
                String::from_utf8_lossy(data)
            ),
            Err(e) => panic!(
                "fast path accepted what serde rejects ({e}): {:?}",
                String::from_utf8_lossy(data)
            ),
        }
    }
}

/// The fast path takes `data` and gives serde's value, which is `expected`.
fn takes<T: DeserializeOwned + Canon>(fast: fn(&[u8]) -> Option<T>, data: &[u8], expected: &T) {
    let text = String::from_utf8_lossy(data);
    let theirs = serde_json::from_slice::<T>(data)
        .unwrap_or_else(|e| panic!("serde rejects the test's own message ({e}): {text:?}"));
    let ours = fast(data).unwrap_or_else(|| panic!("fast path declined {text:?}"));
    assert_eq!(
        ours.canon(),
        theirs.canon(),
        "fast path differs from serde on {text:?}"
    );
    assert_eq!(ours.canon(), expected.canon(), "wrong value from {text:?}");
}

/// Both reject.
fn rejected<T: DeserializeOwned + Canon>(fast: fn(&[u8]) -> Option<T>, data: &str) {
    assert!(
        serde_json::from_str::<T>(data).is_err(),
        "serde accepts the malformed case {data:?}"
    );
    assert!(
        fast(data.as_bytes()).is_none(),
        "fast path accepts {data:?}"
    );
}

// ---------------------------------------------------------------- printer

/// SplitMix64: the printer's choices, from a seed proptest draws.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn percent(&mut self, p: u64) -> bool {
        self.next() % 100 < p
    }
}

/// A JSON value to print.
#[derive(Clone, Debug)]
enum J {
    Null,
    Bool(bool),
    /// A finite number, printed in one of many exact forms.
    Num(f64),
    /// An integer printed as plain digits (the `u32`s of `timestamp`).
    Int(u64),
    Str(String),
    Arr(Vec<J>),
    Obj(Vec<(String, J)>),
}

/// Keys that are no field of any input message (unknown to serde's derive).
const UNKNOWN_KEYS: &[&str] = &[
    "extra",
    "Timestamp",
    "length",
    "lengths_",
    "",
    "valid ",
    "ключ",
    "x",
    "_",
    "positions2",
    "frame",
    "STATE",
    "Kx",
    "sec\u{e9}",
    "\u{1F600}",
];

/// Every field name (fine as keys inside unknown values).
const FIELD_KEYS: &[&str] = &[
    "timestamp",
    "sec",
    "nsec",
    "lengths",
    "valid",
    "pressures",
    "frame_id",
    "reference",
    "positions",
    "state",
    "kx",
    "ky",
    "lambda",
    "alpha_max",
];

/// What the printer varies.
#[derive(Clone, Copy, Debug)]
struct Style {
    whitespace: bool,
    shuffle: bool,
    extras: bool,
}

const ALL: Style = Style {
    whitespace: true,
    shuffle: true,
    extras: true,
};

struct Printer {
    rng: Rng,
    out: String,
    style: Style,
}

/// `v`'s text, exactly `v`, in one of several forms.
fn number_text(v: f64, rng: &mut Rng) -> String {
    let e = format!("{v:e}");
    match rng.below(9) {
        0 => serde_json::to_string(&v).unwrap(),
        1 => e,
        2 => format!("{v:E}"),
        3 => format!("{v}"),
        4 => format!("{v:?}"),
        5 => match e.split_once('e') {
            Some((m, x)) if !x.starts_with('-') => format!("{m}e+{x}"),
            _ => e,
        },
        6 => match e.split_once('e') {
            Some((m, x)) => match x.strip_prefix('-') {
                Some(x) => format!("{m}E-000{x}"),
                None => format!("{m}e00{x}"),
            },
            None => e,
        },
        7 => match e.split_once('e') {
            // trailing zeros in the fraction
            Some((m, x)) if m.contains('.') => format!("{m}000e{x}"),
            Some((m, x)) => format!("{m}.000e{x}"),
            None => e,
        },
        _ => {
            // the value scaled: digits moved into the exponent
            match e.split_once('e') {
                Some((m, x)) => {
                    let x: i64 = x.parse().unwrap();
                    let (sign, m) = match m.strip_prefix('-') {
                        Some(m) => ("-", m),
                        None => ("", m),
                    };
                    let digits: String = m.chars().filter(|c| *c != '.').collect();
                    // m = d.ddd, so digits * 10^(x - (len - 1))
                    format!("{sign}{digits}e{}", x - (digits.len() as i64 - 1))
                }
                None => e,
            }
        }
    }
}

impl Printer {
    fn new(seed: u64, style: Style) -> Self {
        Printer {
            rng: Rng(seed),
            out: String::new(),
            style,
        }
    }

    fn ws(&mut self) {
        if self.style.whitespace && self.rng.percent(30) {
            let w = [" ", "\n", "\t", "\r", "  ", " \r\n\t "];
            let k = self.rng.below(w.len());
            self.out.push_str(w[k]);
        }
    }

    /// A random value for an unknown key.
    fn junk(&mut self, depth: u32) -> J {
        let k = self.rng.below(if depth >= 3 { 6 } else { 8 });
        match k {
            0 => J::Null,
            1 => J::Bool(self.rng.percent(50)),
            2 => J::Num(finite_or(f64::from_bits(self.rng.next()), 1.5)),
            3 => J::Int(self.rng.next()),
            4 => J::Num(-(self.rng.below(1000) as f64) / 8.0),
            5 => J::Str(
                ["", "a b", "softskin/mount", "\u{e9}\u{1F600}", "[{,:}]"][self.rng.below(5)]
                    .into(),
            ),
            6 => J::Arr(
                (0..self.rng.below(4))
                    .map(|_| self.junk(depth + 1))
                    .collect(),
            ),
            _ => J::Obj(
                (0..self.rng.below(4))
                    .map(|_| {
                        let pool = if self.rng.percent(50) {
                            UNKNOWN_KEYS
                        } else {
                            FIELD_KEYS
                        };
                        let key = pool[self.rng.below(pool.len())].to_string();
                        (key, self.junk(depth + 1))
                    })
                    .collect(),
            ),
        }
    }

    fn value(&mut self, j: &J) {
        self.ws();
        match j {
            J::Null => self.out.push_str("null"),
            J::Bool(b) => self.out.push_str(if *b { "true" } else { "false" }),
            J::Num(v) => {
                let t = number_text(*v, &mut self.rng);
                self.out.push_str(&t);
            }
            J::Int(i) => self.out.push_str(&i.to_string()),
            J::Str(s) => {
                self.out.push('"');
                self.out.push_str(s);
                self.out.push('"');
            }
            J::Arr(items) => {
                self.out.push('[');
                for (k, item) in items.iter().enumerate() {
                    if k > 0 {
                        self.ws();
                        self.out.push(',');
                    }
                    self.value(item);
                    self.ws();
                }
                if items.is_empty() {
                    self.ws();
                }
                self.out.push(']');
            }
            J::Obj(entries) => {
                let mut entries = entries.clone();
                if self.style.extras {
                    for _ in 0..self.rng.below(3) {
                        let key = UNKNOWN_KEYS[self.rng.below(UNKNOWN_KEYS.len())].to_string();
                        let value = self.junk(0);
                        let at = self.rng.below(entries.len() + 1);
                        entries.insert(at, (key, value));
                    }
                }
                if self.style.shuffle {
                    for k in (1..entries.len()).rev() {
                        let r = self.rng.below(k + 1);
                        entries.swap(k, r);
                    }
                }
                self.out.push('{');
                for (k, (key, value)) in entries.iter().enumerate() {
                    if k > 0 {
                        self.ws();
                        self.out.push(',');
                    }
                    self.ws();
                    self.out.push('"');
                    self.out.push_str(key);
                    self.out.push('"');
                    self.ws();
                    self.out.push(':');
                    self.value(value);
                    self.ws();
                }
                if entries.is_empty() {
                    self.ws();
                }
                self.out.push('}');
            }
        }
    }

    fn print(seed: u64, style: Style, j: &J) -> Vec<u8> {
        let mut p = Printer::new(seed, style);
        p.value(j);
        p.ws();
        p.out.into_bytes()
    }
}

fn finite_or(v: f64, x: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        x
    }
}

fn obj(entries: Vec<(&str, J)>) -> J {
    J::Obj(
        entries
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
    )
}

fn time_j(t: Time) -> J {
    obj(vec![
        ("sec", J::Int(t.sec.into())),
        ("nsec", J::Int(t.nsec.into())),
    ])
}

/// `valid_null`: an absent `valid` written as `"valid": null`.
fn sensors_j(m: &SensorsMsg, valid_null: bool) -> J {
    let mut e = vec![
        ("timestamp", time_j(m.timestamp)),
        (
            "lengths",
            J::Arr(
                m.lengths
                    .iter()
                    .map(|l| l.map_or(J::Null, J::Num))
                    .collect(),
            ),
        ),
    ];
    match &m.valid {
        Some(v) => e.push(("valid", J::Arr(v.iter().map(|b| J::Bool(*b)).collect()))),
        None if valid_null => e.push(("valid", J::Null)),
        None => {}
    }
    obj(e)
}

fn pressures_j(m: &PressuresMsg) -> J {
    obj(vec![
        ("timestamp", time_j(m.timestamp)),
        (
            "pressures",
            J::Arr(m.pressures.iter().map(|x| J::Num(*x)).collect()),
        ),
    ])
}

fn markers_j(m: &MarkersMsg) -> J {
    obj(vec![
        ("timestamp", time_j(m.timestamp)),
        ("frame_id", J::Str(m.frame_id.clone())),
        (
            "reference",
            J::Arr(
                m.reference
                    .iter()
                    .map(|r| J::Arr(r.iter().map(|x| J::Num(*x)).collect()))
                    .collect(),
            ),
        ),
        (
            "positions",
            J::Arr(
                m.positions
                    .iter()
                    .map(|p| p.map_or(J::Null, |p| J::Arr(p.iter().map(|x| J::Num(*x)).collect())))
                    .collect(),
            ),
        ),
    ])
}

fn truth_j(m: &TruthMsg) -> J {
    let q = &m.state;
    obj(vec![
        ("timestamp", time_j(m.timestamp)),
        (
            "state",
            obj(vec![
                ("kx", J::Num(q.kx)),
                ("ky", J::Num(q.ky)),
                ("lambda", J::Num(q.lambda)),
                ("alpha_max", J::Num(q.alpha_max)),
            ]),
        ),
    ])
}

// ---------------------------------------------------------------- strategies

/// Finite doubles: any bit pattern, subnormals, extremes, signed zeros,
/// everyday values and integers.
fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => any::<u64>()
            .prop_map(f64::from_bits)
            .prop_filter("finite", |v| v.is_finite()),
        1 => (1u64..(1u64 << 52), any::<bool>()).prop_map(|(m, neg)| {
            let v = f64::from_bits(m);
            if neg { -v } else { v }
        }),
        1 => prop::sample::select(vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            5e-324,
            -5e-324,
            1.0,
            0.1,
            1e21,
            1e22,
            1e23,
            9007199254740992.0,
            9007199254740994.0,
            18446744073709551616.0,
            // the largest subnormal, the next double after 1
            f64::from_bits((1u64 << 52) - 1),
            f64::from_bits(1.0f64.to_bits() + 1),
        ]),
        2 => 0.05f64..0.2,
        1 => -1e6f64..1e6,
        1 => any::<i64>().prop_map(|i| i as f64),
    ]
}

fn time() -> impl Strategy<Value = Time> {
    prop_oneof![
        (any::<u32>(), any::<u32>()).prop_map(|(sec, nsec)| Time { sec, nsec }),
        (0u32..100, 0u32..1_000_000_000).prop_map(|(sec, nsec)| Time { sec, nsec }),
        prop::sample::select(vec![0u32, 1, 9, 10, 4_294_967_295])
            .prop_map(|sec| Time { sec, nsec: sec }),
    ]
}

fn sensors_msg() -> impl Strategy<Value = SensorsMsg> {
    (
        time(),
        prop::collection::vec(prop::option::weighted(0.8, finite()), 0..12),
        prop::option::of(prop::collection::vec(any::<bool>(), 0..12)),
    )
        .prop_map(|(timestamp, lengths, valid)| SensorsMsg {
            timestamp,
            lengths,
            valid,
        })
}

fn pressures_msg() -> impl Strategy<Value = PressuresMsg> {
    (time(), prop::collection::vec(finite(), 0..8)).prop_map(|(timestamp, pressures)| {
        PressuresMsg {
            timestamp,
            pressures,
        }
    })
}

fn markers_msg() -> impl Strategy<Value = MarkersMsg> {
    (
        time(),
        prop_oneof![
            Just(FRAME_MOUNT.to_string()),
            "[a-zA-Z0-9_/ .,:{}\\[\\]\u{e9}\u{20ac}\u{1F600}-]{0,16}"
        ],
        prop::collection::vec(prop::array::uniform2(finite()), 0..6),
        prop::collection::vec(
            prop::option::weighted(0.8, prop::array::uniform3(finite())),
            0..6,
        ),
    )
        .prop_map(|(timestamp, frame_id, reference, positions)| MarkersMsg {
            timestamp,
            frame_id,
            reference,
            positions,
        })
}

fn truth_msg() -> impl Strategy<Value = TruthMsg> {
    (time(), finite(), finite(), finite(), finite()).prop_map(
        |(timestamp, kx, ky, lambda, alpha_max)| TruthMsg {
            timestamp,
            state: StateMsg {
                kx,
                ky,
                lambda,
                alpha_max,
            },
        },
    )
}

/// Bytes that make interesting mutations.
const MUTATIONS: &[u8] = b" \t\n,:[]{}\"\\-+.0159eEnulltrfasN\x00\x1f\x7f\xff";

/// `data` with one byte replaced, inserted or deleted at `at`.
fn mutate(data: &[u8], at: usize, op: u8, byte: u8) -> Vec<u8> {
    let mut v = data.to_vec();
    if v.is_empty() {
        return vec![byte];
    }
    let at = at % (v.len() + 1);
    match op % 3 {
        0 if at < v.len() => v[at] = byte,
        1 if at < v.len() => {
            v.remove(at);
        }
        _ => v.insert(at, byte),
    }
    v
}

/// Every proper prefix (of a message up to 3000 bytes: the cost is quadratic).
fn every_truncation<T: DeserializeOwned + Canon>(fast: fn(&[u8]) -> Option<T>, data: &[u8]) {
    if data.len() > 3000 {
        return;
    }
    for k in 0..data.len() {
        sound(fast, &data[..k]);
    }
}

// ---------------------------------------------------------------- properties

proptest! {
    // 256 cases unless PROPTEST_CASES says otherwise
    #![proptest_config(ProptestConfig::default())]

    #[test]
    fn sensors_printed_any_way_decode_as_serde(
        m in sensors_msg(),
        valid_null in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let plain = serde_json::to_vec(&m).unwrap();
        takes(decode::sensors, &plain, &m);
        let j = sensors_j(&m, valid_null);
        takes(decode::sensors, &Printer::print(seed, ALL, &j), &m);
    }

    #[test]
    fn pressures_printed_any_way_decode_as_serde(m in pressures_msg(), seed in any::<u64>()) {
        takes(decode::pressures, &serde_json::to_vec(&m).unwrap(), &m);
        takes(decode::pressures, &Printer::print(seed, ALL, &pressures_j(&m)), &m);
    }

    #[test]
    fn markers_printed_any_way_decode_as_serde(m in markers_msg(), seed in any::<u64>()) {
        takes(decode::markers, &serde_json::to_vec(&m).unwrap(), &m);
        takes(decode::markers, &Printer::print(seed, ALL, &markers_j(&m)), &m);
    }

    #[test]
    fn truth_printed_any_way_decode_as_serde(m in truth_msg(), seed in any::<u64>()) {
        takes(decode::truth, &serde_json::to_vec(&m).unwrap(), &m);
        takes(decode::truth, &Printer::print(seed, ALL, &truth_j(&m)), &m);
    }

    #[test]
    fn truncated_messages_are_never_accepted_wrongly(
        s in sensors_msg(),
        p in pressures_msg(),
        mk in markers_msg(),
        q in truth_msg(),
        seed in any::<u64>(),
    ) {
        every_truncation(decode::sensors, &serde_json::to_vec(&s).unwrap());
        every_truncation(decode::pressures, &serde_json::to_vec(&p).unwrap());
        every_truncation(decode::markers, &serde_json::to_vec(&mk).unwrap());
        every_truncation(decode::truth, &serde_json::to_vec(&q).unwrap());
        every_truncation(decode::sensors, &Printer::print(seed, ALL, &sensors_j(&s, false)));
        every_truncation(decode::pressures, &Printer::print(seed, ALL, &pressures_j(&p)));
        every_truncation(decode::markers, &Printer::print(seed, ALL, &markers_j(&mk)));
        every_truncation(decode::truth, &Printer::print(seed, ALL, &truth_j(&q)));
    }

    #[test]
    fn mutated_messages_are_never_accepted_wrongly(
        s in sensors_msg(),
        p in pressures_msg(),
        mk in markers_msg(),
        q in truth_msg(),
        seed in any::<u64>(),
        edits in prop::collection::vec((any::<usize>(), any::<u8>(), prop::sample::select(MUTATIONS)), 1..4),
    ) {
        let apply = |mut d: Vec<u8>| {
            for &(at, op, byte) in &edits {
                d = mutate(&d, at, op, byte);
            }
            d
        };
        sound(decode::sensors, &apply(Printer::print(seed, ALL, &sensors_j(&s, true))));
        sound(decode::pressures, &apply(Printer::print(seed, ALL, &pressures_j(&p))));
        sound(decode::markers, &apply(Printer::print(seed, ALL, &markers_j(&mk))));
        sound(decode::truth, &apply(Printer::print(seed, ALL, &truth_j(&q))));
    }

    #[test]
    fn arbitrary_bytes_are_never_accepted_wrongly(data in prop::collection::vec(prop::sample::select(MUTATIONS), 0..64)) {
        sound(decode::sensors, &data);
        sound(decode::pressures, &data);
        sound(decode::markers, &data);
        sound(decode::truth, &data);
    }
}

// ---------------------------------------------------------------- fixed cases

const TS: &str = r#""timestamp":{"sec":1,"nsec":2}"#;

fn sensors_with(lengths: &str) -> String {
    format!(r#"{{{TS},"lengths":{lengths}}}"#)
}

#[test]
fn malformed_numbers_are_rejected() {
    for n in [
        "1.",
        ".5",
        "01",
        "-01",
        "+1",
        "1e",
        "1e+",
        "1E-",
        "-",
        "--1",
        "0x10",
        "1.e5",
        "1e5.0",
        "NaN",
        "-NaN",
        "Infinity",
        "-Infinity",
        "inf",
        "1e400",
        "-1e400",
        "1e99999999999",
        "123456789e2147483647",
        "1_000",
        "0.5f",
        "1 5",
        "\u{ff11}",
        "true",
        "\"1\"",
        "[1]",
        "{}",
        "nul",
        "nulll",
    ] {
        rejected(decode::sensors, &sensors_with(&format!("[0.1, {n}]")));
        rejected(decode::pressures, &format!(r#"{{{TS},"pressures":[{n}]}}"#));
        rejected(
            decode::truth,
            &format!(r#"{{{TS},"state":{{"kx":{n},"ky":0,"lambda":1,"alpha_max":0}}}}"#),
        );
    }
}

#[test]
fn timestamps_follow_serdes_u32_rules() {
    for bad in [
        "-1",
        "-0",
        "1.0",
        "1e3",
        "0.5",
        "4294967296",
        "18446744073709551616",
        "99999999999",
        "01",
        "null",
        "\"1\"",
        "true",
    ] {
        for ts in [
            format!(r#"{{"sec":{bad},"nsec":0}}"#),
            format!(r#"{{"sec":0,"nsec":{bad}}}"#),
        ] {
            rejected(
                decode::sensors,
                &format!(r#"{{"timestamp":{ts},"lengths":[]}}"#),
            );
        }
    }
    for (good, v) in [
        ("0", 0u32),
        ("4294967295", u32::MAX),
        ("1000000000", 1_000_000_000),
    ] {
        let text = format!(r#"{{"timestamp":{{"sec":{good},"nsec":{good}}},"lengths":[]}}"#);
        let m = SensorsMsg {
            timestamp: Time { sec: v, nsec: v },
            lengths: vec![],
            valid: None,
        };
        takes(decode::sensors, text.as_bytes(), &m);
    }
}

#[test]
fn malformed_messages_are_rejected() {
    let cases = [
        // structure
        String::new(),
        "   ".into(),
        "null".into(),
        "[]".into(),
        "{}".into(),
        format!("{{{TS}}}"),
        r#"{"lengths":[0.1]}"#.into(),
        format!(r#"{{{TS},"lengths":[0.1]}} x"#),
        format!(r#"{{{TS},"lengths":[0.1]}}}}"#),
        format!(r#"{{{TS},"lengths":[0.1]}}{{}}"#),
        format!(r#"{{{TS},"lengths":[0.1],}}"#),
        format!(r#"{{{TS},"lengths":[0.1,]}}"#),
        format!(r#"{{{TS} "lengths":[0.1]}}"#),
        format!(r#"{{{TS},"lengths" [0.1]}}"#),
        format!(r#"{{{TS},"lengths":[0.1 0.2]}}"#),
        format!(r#"{{{TS},lengths:[0.1]}}"#),
        format!(r#"{{{TS},'lengths':[0.1]}}"#),
        format!("\u{feff}{{{TS},\"lengths\":[0.1]}}"),
        format!(r#"{{{TS},"lengths":[0.1]}} // c"#),
        format!("{{{TS},\"lengths\":[0.1]}}\u{a0}"),
        format!("{{{TS},\"lengths\":[0.1]}}\x0c"),
        // wrong types
        format!(r#"{{{TS},"lengths":null}}"#),
        format!(r#"{{{TS},"lengths":0.1}}"#),
        format!(r#"{{{TS},"lengths":{{}}}}"#),
        format!(r#"{{{TS},"lengths":[true]}}"#),
        format!(r#"{{{TS},"lengths":["0.1"]}}"#),
        format!(r#"{{{TS},"lengths":[[0.1]]}}"#),
        format!(r#"{{{TS},"lengths":[0.1],"valid":[1]}}"#),
        format!(r#"{{{TS},"lengths":[0.1],"valid":true}}"#),
        format!(r#"{{{TS},"lengths":[0.1],"valid":[null]}}"#),
        format!(r#"{{{TS},"lengths":[0.1],"valid":[True]}}"#),
        format!(r#"{{{TS},"lengths":[0.1],"valid":[tru]}}"#),
        r#"{"timestamp":null,"lengths":[]}"#.into(),
        r#"{"timestamp":5,"lengths":[]}"#.into(),
        r#"{"timestamp":{"sec":1},"lengths":[]}"#.into(),
        r#"{"timestamp":{"nsec":1},"lengths":[]}"#.into(),
        r#"{"timestamp":{"sec":1,"nsec":2,"sec":3},"lengths":[]}"#.into(),
        // duplicates
        format!(r#"{{{TS},{TS},"lengths":[]}}"#),
        format!(r#"{{{TS},"lengths":[],"lengths":[]}}"#),
        format!(r#"{{{TS},"lengths":[],"valid":null,"valid":null}}"#),
        format!(r#"{{{TS},"lengths":[],"valid":[],"valid":[]}}"#),
        // unknown values must still be JSON
        format!(r#"{{{TS},"lengths":[],"x":}}"#),
        format!(r#"{{{TS},"lengths":[],"x":[1,]}}"#),
        format!(r#"{{{TS},"lengths":[],"x":{{"a"}}}}"#),
        format!(r#"{{{TS},"lengths":[],"x":{{"a":1,}}}}"#),
        format!(r#"{{{TS},"lengths":[],"x":{{1:1}}}}"#),
        format!(r#"{{{TS},"lengths":[],"x":[}}"#),
        format!(r#"{{{TS},"lengths":[],"x":[1}}"#),
        format!(r#"{{{TS},"lengths":[],"x":{{"a":1]}}"#),
        format!(r#"{{{TS},"lengths":[],"x":NaN}}"#),
        format!(r#"{{{TS},"lengths":[],"x":01}}"#),
        format!(r#"{{{TS},"lengths":[],"x":"a"#),
        format!("{{{TS},\"lengths\":[],\"x\":\"a\x01\"}}"),
        format!("{{{TS},\"lengths\":[],\"x\x09\":1}}"),
    ];
    for c in &cases {
        rejected(decode::sensors, c);
    }
    // invalid UTF-8 in a key (serde checks keys) and in frame_id
    let mut bad_key = format!(r#"{{{TS},"lengths":[],"x"#).into_bytes();
    bad_key.extend_from_slice(b"\xff\":1}");
    assert!(serde_json::from_slice::<SensorsMsg>(&bad_key).is_err());
    assert!(decode::sensors(&bad_key).is_none());
    let bad_frame = [
        format!(r#"{{{TS},"frame_id":""#).into_bytes(),
        b"\xc3\x28".to_vec(),
        br#"","reference":[],"positions":[]}"#.to_vec(),
    ]
    .concat();
    assert!(serde_json::from_slice::<MarkersMsg>(&bad_frame).is_err());
    assert!(decode::markers(&bad_frame).is_none());

    let m = |rest: &str| format!(r#"{{{TS},"frame_id":"softskin/mount",{rest}}}"#);
    for c in [
        m(r#""reference":[[1]],"positions":[]"#),
        m(r#""reference":[[1,2,3]],"positions":[]"#),
        m(r#""reference":[null],"positions":[]"#),
        m(r#""reference":[],"positions":[[1,2]]"#),
        m(r#""reference":[],"positions":[[1,2,3,4]]"#),
        m(r#""reference":[],"positions":[[1,null,3]]"#),
        m(r#""reference":[],"positions":null"#),
        m(r#""reference":[]"#),
        m(r#""reference":[],"positions":[],"frame_id":"a""#),
        format!(r#"{{{TS},"frame_id":null,"reference":[],"positions":[]}}"#),
        format!(r#"{{{TS},"frame_id":1,"reference":[],"positions":[]}}"#),
        format!("{{{TS},\"frame_id\":\"a\nb\",\"reference\":[],\"positions\":[]}}"),
        format!(r#"{{{TS},"frame_id":"a,"reference":[],"positions":[]}}"#),
    ] {
        rejected(decode::markers, &c);
    }
    for c in [
        format!(r#"{{{TS},"state":{{"kx":0,"ky":0,"lambda":1}}}}"#),
        format!(r#"{{{TS},"state":{{"kx":0,"ky":0,"lambda":1,"alpha_max":0,"kx":1}}}}"#),
        format!(r#"{{{TS},"state":null}}"#),
        format!(r#"{{{TS},"state":{{"kx":0,"ky":0,"lambda":1,"alpha_max":null}}}}"#),
        format!(r#"{{{TS}}}"#),
    ] {
        rejected(decode::truth, &c);
    }
    for c in [
        format!(r#"{{{TS},"pressures":[null]}}"#),
        format!(r#"{{{TS},"pressures":[1,2]"#),
        r#"{"pressures":[1,2]}"#.to_string(),
    ] {
        rejected(decode::pressures, &c);
    }
}

#[test]
fn valid_edge_cases_decode_as_serde() {
    let s = |ts: Time, lengths: Vec<Option<f64>>, valid: Option<Vec<bool>>| SensorsMsg {
        timestamp: ts,
        lengths,
        valid,
    };
    let t12 = Time { sec: 1, nsec: 2 };
    let cases: Vec<(String, SensorsMsg)> = vec![
        (sensors_with("[-0]"), s(t12, vec![Some(-0.0)], None)),
        (sensors_with("[-0.0e-5]"), s(t12, vec![Some(-0.0)], None)),
        (sensors_with("[0e99999999999]"), s(t12, vec![Some(0.0)], None)),
        (sensors_with("[-0e99999999999]"), s(t12, vec![Some(-0.0)], None)),
        (sensors_with("[1e-400]"), s(t12, vec![Some(0.0)], None)),
        (sensors_with("[-1e-99999999999]"), s(t12, vec![Some(-0.0)], None)),
        (sensors_with("[1e0000000000000000000001]"), s(t12, vec![Some(10.0)], None)),
        (sensors_with("[4.9e-324, 2e-324, 3e-324]"), s(t12, vec![Some(5e-324), Some(0.0), Some(5e-324)], None)),
        (sensors_with("[1.7976931348623158e308]"), s(t12, vec![Some(f64::MAX)], None)),
        (
            sensors_with("[123456789012345678901234567890, -9223372036854775809, 18446744073709551615]"),
            s(
                t12,
                vec![
                    Some("123456789012345678901234567890".parse().unwrap()),
                    Some(-9223372036854775808.0),
                    Some(18446744073709551615u64 as f64),
                ],
                None,
            ),
        ),
        (
            sensors_with("[9007199254740993, 0.1000000000000000055511151231257827021181583404541015625]"),
            s(t12, vec![Some(9007199254740992.0), Some(0.1)], None),
        ),
        (sensors_with("[null,null]"), s(t12, vec![None, None], None)),
        (
            format!(r#"{{"valid":null,{TS},"lengths":[]}}"#),
            s(t12, vec![], None),
        ),
        (
            format!(r#"{{"valid":[],{TS},"lengths":[]}}"#),
            s(t12, vec![], Some(vec![])),
        ),
        (
            " \r\n\t{ \"lengths\" : [ 0.1 , null ] , \"x\" : {\"a\":[1,{\"b\":[[[]]]},\"}\"],\"lengths\":0} , \
             \"timestamp\":{\"nsec\":2,\"x\":[true,false,null,-1.5e-3],\"sec\":1},\"valid\":[true, false] } \n"
                .to_string(),
            s(t12, vec![Some(0.1), None], Some(vec![true, false])),
        ),
        // unknown values nested 64 deep are skipped
        (
            format!(r#"{{{TS},"lengths":[],"x":{}1{}}}"#, "[".repeat(64), "]".repeat(64)),
            s(t12, vec![], None),
        ),
        // non-ASCII in unknown keys and values
        (
            format!("{{{TS},\"lengths\":[],\"\u{e9}\u{1F600}\":\"\u{e9}\u{1F600}\"}}"),
            s(t12, vec![], None),
        ),
    ];
    for (text, m) in &cases {
        takes(decode::sensors, text.as_bytes(), m);
    }
}

#[test]
fn valid_input_it_does_not_handle_is_declined() {
    let cases = [
        // escapes, in keys and in frame_id
        format!(r#"{{{TS},"frame_id":"softskin\/mount","reference":[],"positions":[]}}"#),
        format!(r#"{{{TS},"frame_\u0069d":"softskin/mount","reference":[],"positions":[]}}"#),
        format!(r#"{{{TS},"frame_id":"softskin/mount","reference":[],"positions":[],"x":"\n"}}"#),
        // a struct as an array (serde's derive takes it)
        r#"[{"sec":1,"nsec":2},"softskin/mount",[],[]]"#.into(),
        r#"{"timestamp":[1,2],"frame_id":"softskin/mount","reference":[],"positions":[]}"#.into(),
        // unknown values nested deeper than the fast path goes
        format!(
            r#"{{{TS},"frame_id":"softskin/mount","reference":[],"positions":[],"x":{}{}}}"#,
            "[".repeat(65),
            "]".repeat(65)
        ),
    ];
    for c in &cases {
        assert!(
            serde_json::from_str::<MarkersMsg>(c).is_ok(),
            "serde rejects {c:?}"
        );
        assert!(
            decode::markers(c.as_bytes()).is_none(),
            "fast path takes {c:?}"
        );
    }
}

// ---------------------------------------------------------------- the fixture

fn fixture() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/logs/parallel-dragonskin10-spiral.mcap")
}

fn fast_path_of(topic: &str, data: &[u8]) -> bool {
    fn same<T: DeserializeOwned + Canon>(fast: fn(&[u8]) -> Option<T>, data: &[u8]) -> bool {
        let theirs: T = serde_json::from_slice(data).unwrap();
        match fast(data) {
            Some(ours) => {
                assert_eq!(ours.canon(), theirs.canon());
                true
            }
            None => false,
        }
    }
    match topic {
        TOPIC_SENSORS => same(decode::sensors, data),
        TOPIC_PRESSURES => same(decode::pressures, data),
        TOPIC_MARKERS => same(decode::markers, data),
        TOPIC_TRUTH => same(decode::truth, data),
        _ => panic!("unexpected topic {topic}"),
    }
}

#[test]
fn every_fixture_message_takes_the_fast_path() {
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    for e in LogReader::new(BufReader::new(File::open(fixture()).unwrap())) {
        if let Event::Message(m) = e.unwrap() {
            assert!(
                fast_path_of(&m.channel.topic, &m.data),
                "declined on {}: {}",
                m.channel.topic,
                String::from_utf8_lossy(&m.data)
            );
            *counts.entry(m.channel.topic.clone()).or_default() += 1;
        }
    }
    assert!(
        counts.get(TOPIC_SENSORS).is_some_and(|n| *n > 0),
        "{counts:?}"
    );
    assert!(
        counts.get(TOPIC_PRESSURES).is_some_and(|n| *n > 0),
        "{counts:?}"
    );
    eprintln!("fixture messages, all on the fast path: {counts:?}");
}

/// A rough timing, not a benchmark: run with
/// `cargo test --release -p softskin-replay --test decode -- --ignored --nocapture`.
#[test]
#[ignore = "timing only"]
fn time_fast_path_against_serde() {
    let mut sensors = None;
    for e in LogReader::new(BufReader::new(File::open(fixture()).unwrap())) {
        if let Event::Message(m) = e.unwrap() {
            if m.channel.topic == TOPIC_SENSORS {
                sensors = Some(m.data);
                break;
            }
        }
    }
    let data = sensors.unwrap();
    eprintln!("message: {}", String::from_utf8_lossy(&data));
    let n = 1_000_000u32;
    let t = std::time::Instant::now();
    let mut k = 0usize;
    for _ in 0..n {
        k += decode::sensors(std::hint::black_box(&data)).map_or(0, |m| m.lengths.len());
    }
    let fast = t.elapsed();
    let t = std::time::Instant::now();
    for _ in 0..n {
        k += serde_json::from_slice::<SensorsMsg>(std::hint::black_box(&data))
            .map_or(0, |m| m.lengths.len());
    }
    let serde = t.elapsed();
    eprintln!(
        "{n} x: fast path {:.0} ns/message, serde_json {:.0} ns/message ({k})",
        fast.as_nanos() as f64 / f64::from(n),
        serde.as_nanos() as f64 / f64::from(n),
    );
}
