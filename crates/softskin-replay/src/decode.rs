//! A fast path for decoding the replay's input messages ([`SensorsMsg`],
//! [`PressuresMsg`], [`MarkersMsg`], [`TruthMsg`]) without serde's
//! per-field machinery.
//!
//! Each function accepts only JSON that `serde_json::from_slice` of the
//! derived `Deserialize` would accept too, and then gives the same value
//! (bit for bit in every `f64`): any key order, whitespace between tokens,
//! unknown keys (skipped, as the derive does: none of these structs denies
//! them), `null` where the field is an `Option`, numbers in any JSON form.
//! It returns `None` for everything else, and also for valid input it does
//! not handle (a key or string with a backslash escape, a struct written as
//! an array, unknown values nested deeper than 64, bytes that are not UTF-8
//! inside a skipped string): callers then fall back to serde_json, which
//! gives the result or the error message.
//!
//! Numbers are checked against JSON's grammar and then parsed by
//! `str::parse::<f64>` (correctly rounded, like serde_json with
//! `float_roundtrip`); a number that overflows to infinity is declined
//! (serde_json rejects it). The `u32`s of `timestamp` accept only plain
//! digits that fit, as serde_json does (`1.0`, `1e3`, `-0` are errors there).

use crate::schema::{MarkersMsg, PressuresMsg, SensorsMsg, StateMsg, Time, TruthMsg};

/// A `/skin/sensors` message, or `None` (not valid, or not handled here).
pub fn sensors(data: &[u8]) -> Option<SensorsMsg> {
    whole(data, |s| {
        let mut timestamp = None;
        let mut lengths = None;
        let mut valid: Option<Option<Vec<bool>>> = None;
        s.object(|s, key| match key {
            b"timestamp" => set(&mut timestamp, s.time()?),
            b"lengths" => {
                let mut v = Vec::with_capacity(8);
                s.array(|s| {
                    v.push(s.opt(Scanner::f64)?);
                    Some(())
                })?;
                set(&mut lengths, v)
            }
            b"valid" => {
                let v = s.opt(|s| {
                    let mut v = Vec::with_capacity(8);
                    s.array(|s| {
                        v.push(s.bool()?);
                        Some(())
                    })?;
                    Some(v)
                })?;
                set(&mut valid, v)
            }
            _ => s.skip_value(),
        })?;
        Some(SensorsMsg {
            timestamp: timestamp?,
            lengths: lengths?,
            valid: valid.flatten(),
        })
    })
}

/// A `/skin/pressures` message, or `None` (not valid, or not handled here).
pub fn pressures(data: &[u8]) -> Option<PressuresMsg> {
    whole(data, |s| {
        let mut timestamp = None;
        let mut pressures = None;
        s.object(|s, key| match key {
            b"timestamp" => set(&mut timestamp, s.time()?),
            b"pressures" => {
                let mut v = Vec::with_capacity(8);
                s.array(|s| {
                    v.push(s.f64()?);
                    Some(())
                })?;
                set(&mut pressures, v)
            }
            _ => s.skip_value(),
        })?;
        Some(PressuresMsg {
            timestamp: timestamp?,
            pressures: pressures?,
        })
    })
}

/// A `/mocap/markers` message, or `None` (not valid, or not handled here).
pub fn markers(data: &[u8]) -> Option<MarkersMsg> {
    whole(data, |s| {
        let mut timestamp = None;
        let mut frame_id = None;
        let mut reference = None;
        let mut positions = None;
        s.object(|s, key| match key {
            b"timestamp" => set(&mut timestamp, s.time()?),
            b"frame_id" => set(&mut frame_id, s.string()?.to_owned()),
            b"reference" => {
                let mut v = Vec::with_capacity(8);
                s.array(|s| {
                    v.push(s.fixed::<2>()?);
                    Some(())
                })?;
                set(&mut reference, v)
            }
            b"positions" => {
                let mut v = Vec::with_capacity(8);
                s.array(|s| {
                    v.push(s.opt(Scanner::fixed::<3>)?);
                    Some(())
                })?;
                set(&mut positions, v)
            }
            _ => s.skip_value(),
        })?;
        Some(MarkersMsg {
            timestamp: timestamp?,
            frame_id: frame_id?,
            reference: reference?,
            positions: positions?,
        })
    })
}

/// A `/truth/state` message, or `None` (not valid, or not handled here).
pub fn truth(data: &[u8]) -> Option<TruthMsg> {
    whole(data, |s| {
        let mut timestamp = None;
        let mut state = None;
        s.object(|s, key| match key {
            b"timestamp" => set(&mut timestamp, s.time()?),
            b"state" => set(&mut state, s.state()?),
            _ => s.skip_value(),
        })?;
        Some(TruthMsg {
            timestamp: timestamp?,
            state: state?,
        })
    })
}

/// Stores a field's value; `None` if the field came before (serde's
/// "duplicate field" error).
fn set<T>(slot: &mut Option<T>, value: T) -> Option<()> {
    if slot.is_some() {
        return None;
    }
    *slot = Some(value);
    Some(())
}

/// One value filling all of `data`, with only whitespace around it.
///
/// `data` must be UTF-8 as a whole: serde_json checks the keys and the
/// string values it keeps (not the strings it skips, which the fast path
/// then declines), and one check up front lets every piece be sliced out as
/// a `str` without checking again.
fn whole<'a, T>(data: &'a [u8], f: impl FnOnce(&mut Scanner<'a>) -> Option<T>) -> Option<T> {
    let text = std::str::from_utf8(data).ok()?;
    let mut s = Scanner {
        s: text,
        b: data,
        i: 0,
    };
    let v = f(&mut s)?;
    s.ws();
    (s.i == data.len()).then_some(v)
}

/// Deepest nesting of unknown values skipped (deeper: declined).
const MAX_SKIP_DEPTH: u32 = 64;

/// A cursor over JSON text. Every method skips the whitespace before its
/// token and returns `None` when the token is not what it wants.
struct Scanner<'a> {
    /// The whole input (valid UTF-8).
    s: &'a str,
    /// Its bytes.
    b: &'a [u8],
    /// The next byte.
    i: usize,
}

impl<'a> Scanner<'a> {
    /// Skips JSON whitespace (the four bytes serde_json skips).
    fn ws(&mut self) {
        while let Some(b' ' | b'\n' | b'\t' | b'\r') = self.b.get(self.i) {
            self.i += 1;
        }
    }

    /// The next byte after whitespace, not consumed.
    fn peek(&mut self) -> Option<u8> {
        self.ws();
        self.b.get(self.i).copied()
    }

    /// Consumes `c` (after whitespace).
    fn eat(&mut self, c: u8) -> Option<()> {
        if self.peek()? == c {
            self.i += 1;
            Some(())
        } else {
            None
        }
    }

    /// Consumes exactly the bytes `word` (no whitespace skipped).
    fn word(&mut self, word: &[u8]) -> Option<()> {
        let end = self.i.checked_add(word.len())?;
        if self.b.get(self.i..end)? == word {
            self.i = end;
            Some(())
        } else {
            None
        }
    }

    /// The text of a string after its opening quote, consuming the closing
    /// one; `None` on a backslash (escapes are not handled), a control
    /// character (serde_json rejects them) or the end of input.
    fn string_body(&mut self) -> Option<&'a str> {
        let start = self.i;
        loop {
            match *self.b.get(self.i)? {
                b'"' => {
                    // both ends are at ASCII quotes: char boundaries
                    let s = self.s.get(start..self.i)?;
                    self.i += 1;
                    return Some(s);
                }
                b'\\' | 0x00..=0x1f => return None,
                _ => self.i += 1,
            }
        }
    }

    /// A string value without escapes.
    fn string(&mut self) -> Option<&'a str> {
        self.eat(b'"')?;
        self.string_body()
    }

    /// An object key (without escapes) and its colon.
    fn key(&mut self) -> Option<&'a [u8]> {
        self.eat(b'"')?;
        let k = self.string_body()?;
        self.eat(b':')?;
        Some(k.as_bytes())
    }

    /// An object: `field` is called with each key, the scanner before its
    /// value, and must consume the value.
    fn object(&mut self, mut field: impl FnMut(&mut Self, &'a [u8]) -> Option<()>) -> Option<()> {
        self.eat(b'{')?;
        if self.peek()? == b'}' {
            self.i += 1;
            return Some(());
        }
        loop {
            let k = self.key()?;
            field(self, k)?;
            match self.peek()? {
                b',' => self.i += 1,
                b'}' => {
                    self.i += 1;
                    return Some(());
                }
                _ => return None,
            }
        }
    }

    /// An array: `item` is called before each element and must consume it.
    fn array(&mut self, mut item: impl FnMut(&mut Self) -> Option<()>) -> Option<()> {
        self.eat(b'[')?;
        if self.peek()? == b']' {
            self.i += 1;
            return Some(());
        }
        loop {
            item(self)?;
            match self.peek()? {
                b',' => self.i += 1,
                b']' => {
                    self.i += 1;
                    return Some(());
                }
                _ => return None,
            }
        }
    }

    /// `null` (`None`) or what `f` reads.
    fn opt<T>(&mut self, f: impl FnOnce(&mut Self) -> Option<T>) -> Option<Option<T>> {
        if self.peek()? == b'n' {
            self.i += 1;
            self.word(b"ull")?;
            Some(None)
        } else {
            f(self).map(Some)
        }
    }

    /// `true` or `false`.
    fn bool(&mut self) -> Option<bool> {
        match self.peek()? {
            b't' => {
                self.i += 1;
                self.word(b"rue")?;
                Some(true)
            }
            b'f' => {
                self.i += 1;
                self.word(b"alse")?;
                Some(false)
            }
            _ => None,
        }
    }

    /// The text of a number of JSON's grammar:
    /// `-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?`.
    fn number_text(&mut self) -> Option<&'a str> {
        self.ws();
        let b = self.b;
        let start = self.i;
        let mut i = start;
        let digits = |i: &mut usize| {
            let from = *i;
            while let Some(b'0'..=b'9') = b.get(*i) {
                *i += 1;
            }
            *i > from
        };
        if b.get(i) == Some(&b'-') {
            i += 1;
        }
        match b.get(i)? {
            b'0' => i += 1,
            b'1'..=b'9' => {
                digits(&mut i);
            }
            _ => return None,
        }
        if b.get(i) == Some(&b'.') {
            i += 1;
            if !digits(&mut i) {
                return None;
            }
        }
        if let Some(b'e' | b'E') = b.get(i) {
            i += 1;
            if let Some(b'+' | b'-') = b.get(i) {
                i += 1;
            }
            if !digits(&mut i) {
                return None;
            }
        }
        self.i = i;
        // ASCII from `start` to `i`: char boundaries
        self.s.get(start..i)
    }

    /// A finite `f64`, correctly rounded; `None` where serde_json would say
    /// "number out of range".
    fn f64(&mut self) -> Option<f64> {
        let v: f64 = self.number_text()?.parse().ok()?;
        v.is_finite().then_some(v)
    }

    /// A `u32` as serde_json reads one: digits only, no sign, fraction or
    /// exponent, at most `u32::MAX`.
    fn u32(&mut self) -> Option<u32> {
        let text = self.number_text()?;
        if text.len() > 10 {
            return None;
        }
        let mut v: u64 = 0;
        for &c in text.as_bytes() {
            if !c.is_ascii_digit() {
                return None;
            }
            v = v * 10 + u64::from(c - b'0');
        }
        u32::try_from(v).ok()
    }

    /// `[a, b, ...]` of exactly `N` numbers (serde's `[f64; N]`).
    fn fixed<const N: usize>(&mut self) -> Option<[f64; N]> {
        self.eat(b'[')?;
        let mut v = [0.0; N];
        for (k, x) in v.iter_mut().enumerate() {
            if k > 0 {
                self.eat(b',')?;
            }
            *x = self.f64()?;
        }
        self.eat(b']')?;
        Some(v)
    }

    /// A [`Time`] `{sec, nsec}`.
    fn time(&mut self) -> Option<Time> {
        let (mut sec, mut nsec) = (None, None);
        self.object(|s, key| match key {
            b"sec" => set(&mut sec, s.u32()?),
            b"nsec" => set(&mut nsec, s.u32()?),
            _ => s.skip_value(),
        })?;
        Some(Time {
            sec: sec?,
            nsec: nsec?,
        })
    }

    /// A [`StateMsg`] `{kx, ky, lambda, alpha_max}`.
    fn state(&mut self) -> Option<StateMsg> {
        let (mut kx, mut ky, mut lambda, mut alpha_max) = (None, None, None, None);
        self.object(|s, key| match key {
            b"kx" => set(&mut kx, s.f64()?),
            b"ky" => set(&mut ky, s.f64()?),
            b"lambda" => set(&mut lambda, s.f64()?),
            b"alpha_max" => set(&mut alpha_max, s.f64()?),
            _ => s.skip_value(),
        })?;
        Some(StateMsg {
            kx: kx?,
            ky: ky?,
            lambda: lambda?,
            alpha_max: alpha_max?,
        })
    }

    /// Skips one JSON value of any kind (an unknown field's), without
    /// recursion: a bit per open container (1: object), at most
    /// [`MAX_SKIP_DEPTH`] deep.
    fn skip_value(&mut self) -> Option<()> {
        let mut stack: u64 = 0;
        let mut depth: u32 = 0;
        loop {
            // one value, or the opening of a container
            match self.peek()? {
                open @ (b'[' | b'{') => {
                    if depth >= MAX_SKIP_DEPTH {
                        return None;
                    }
                    self.i += 1;
                    let obj = open == b'{';
                    stack = (stack << 1) | u64::from(obj);
                    depth += 1;
                    let close = if obj { b'}' } else { b']' };
                    if self.peek()? == close {
                        self.i += 1;
                        stack >>= 1;
                        depth -= 1;
                    } else {
                        if obj {
                            self.key()?;
                        }
                        continue;
                    }
                }
                b'n' => {
                    self.i += 1;
                    self.word(b"ull")?;
                }
                b't' | b'f' => {
                    self.bool()?;
                }
                b'-' | b'0'..=b'9' => {
                    self.number_text()?;
                }
                b'"' => {
                    self.string()?;
                }
                _ => return None,
            }
            // a value ended: the next element, or close containers
            loop {
                if depth == 0 {
                    return Some(());
                }
                let obj = stack & 1 == 1;
                match self.peek()? {
                    b',' => {
                        self.i += 1;
                        if obj {
                            self.key()?;
                        }
                        break;
                    }
                    b'}' if obj => self.i += 1,
                    b']' if !obj => self.i += 1,
                    _ => return None,
                }
                stack >>= 1;
                depth -= 1;
            }
        }
    }
}
