//! Untrusted sizes (issue 13): MCAP files crafted byte by byte whose
//! strings, maps and byte arrays claim more bytes than their record holds.
//! mcap 0.26 reserves a string's claimed length before reading it, so each
//! of these used to abort the process (`memory allocation of 4294967295
//! bytes failed`) where memory is capped; the reader must instead report
//! the record (naming the field), deliver everything before it, and go on.
//!
//! This test binary's allocator refuses any single request over 1 GiB (as
//! `prlimit --as=1073741824` would): a reservation of a claimed size that
//! slipped through makes the binary abort and the test run fail.

use mcap::records::MessageHeader;
use proptest::prelude::*;
use softskin_replay::reader::{read_attachment, read_summary, Event, LogReader};
use softskin_replay::record_bounds::check_record;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};

/// The system allocator, refusing (null: an allocation failure) any request
/// over 1 GiB, and noting each thread's largest request.
struct Capped;

const CAP: usize = 1 << 30;

thread_local! {
    /// The largest single allocation of this thread since [`largest_since`]
    /// reset it (a const-initialised cell: reading it never allocates).
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

fn note(size: usize) {
    let _ = LARGEST.try_with(|c| c.set(c.get().max(size)));
}

/// The largest single allocation `f` makes on this thread.
fn largest_since(f: impl FnOnce()) -> usize {
    LARGEST.with(|c| c.set(0));
    f();
    LARGEST.with(|c| c.get())
}

// SAFETY: forwards to `System` unchanged; a refusal returns null, which
// `GlobalAlloc` allows.
unsafe impl GlobalAlloc for Capped {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if layout.size() > CAP {
            return std::ptr::null_mut();
        }
        note(layout.size());
        // SAFETY: the caller's contract, passed on
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if layout.size() > CAP {
            return std::ptr::null_mut();
        }
        note(layout.size());
        // SAFETY: the caller's contract, passed on
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract, passed on
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > CAP {
            return std::ptr::null_mut();
        }
        note(new_size);
        // SAFETY: the caller's contract, passed on
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Capped = Capped;

// ---- MCAP bytes (https://mcap.dev/spec) ----------------------------------

const MAGIC: &[u8] = b"\x89MCAP0\r\n";
const HUGE: u32 = 0xFFFF_FFFF;

/// A record: opcode, u64 length, body.
fn rec(op: u8, body: &[u8]) -> Vec<u8> {
    let mut v = vec![op];
    v.extend((body.len() as u64).to_le_bytes());
    v.extend(body);
    v
}

/// A String: u32 length, bytes.
fn s(x: &str) -> Vec<u8> {
    let mut v = (x.len() as u32).to_le_bytes().to_vec();
    v.extend(x.as_bytes());
    v
}

/// A string whose length claims `claim` bytes, followed by `tail`.
fn lie(claim: u32, tail: &[u8]) -> Vec<u8> {
    let mut v = claim.to_le_bytes().to_vec();
    v.extend(tail);
    v
}

fn cat(parts: &[&[u8]]) -> Vec<u8> {
    parts.concat()
}

fn header() -> Vec<u8> {
    cat(&[&s(""), &s("untrusted-sizes test")])
}

fn schema(id: u16, name: &str) -> Vec<u8> {
    cat(&[
        &id.to_le_bytes(),
        &s(name),
        &s("jsonschema"),
        &s("{}"), // u32-prefixed data, same layout as a string
    ])
}

fn string_map(entries: &[(&str, &str)]) -> Vec<u8> {
    let body: Vec<u8> = entries
        .iter()
        .flat_map(|(k, v)| cat(&[&s(k), &s(v)]))
        .collect();
    cat(&[&(body.len() as u32).to_le_bytes(), &body])
}

fn channel(id: u16, schema: u16, topic: &str) -> Vec<u8> {
    cat(&[
        &id.to_le_bytes(),
        &schema.to_le_bytes(),
        &s(topic),
        &s("json"),
        &string_map(&[]),
    ])
}

fn message(channel: u16, seq: u32, t: u64, data: &[u8]) -> Vec<u8> {
    cat(&[
        &channel.to_le_bytes(),
        &seq.to_le_bytes(),
        &t.to_le_bytes(),
        &t.to_le_bytes(),
        data,
    ])
}

/// An uncompressed chunk of `records` (CRC 0: not stored).
fn chunk_with(compression: &[u8], records: &[u8], t: (u64, u64)) -> Vec<u8> {
    cat(&[
        &t.0.to_le_bytes(),
        &t.1.to_le_bytes(),
        &(records.len() as u64).to_le_bytes(),
        &0u32.to_le_bytes(),
        compression,
        &(records.len() as u64).to_le_bytes(),
        records,
    ])
}

fn attachment(name: &[u8], data: &[u8]) -> Vec<u8> {
    cat(&[
        &5u64.to_le_bytes(),
        &5u64.to_le_bytes(),
        name,
        &s("text/plain"),
        &(data.len() as u64).to_le_bytes(),
        data,
        &0u32.to_le_bytes(),
    ])
}

fn metadata(name: &str, map: &[u8]) -> Vec<u8> {
    cat(&[&s(name), map])
}

fn attachment_index(offset: u64, length: u64, name: &[u8]) -> Vec<u8> {
    cat(&[
        &offset.to_le_bytes(),
        &length.to_le_bytes(),
        &5u64.to_le_bytes(),
        &5u64.to_le_bytes(),
        &4u64.to_le_bytes(),
        name,
        &s("text/plain"),
    ])
}

fn statistics(map: &[u8]) -> Vec<u8> {
    cat(&[
        &3u64.to_le_bytes(),
        &1u16.to_le_bytes(),
        &1u32.to_le_bytes(),
        &0u32.to_le_bytes(),
        &0u32.to_le_bytes(),
        &0u32.to_le_bytes(),
        &1u64.to_le_bytes(),
        &3u64.to_le_bytes(),
        map,
    ])
}

/// An MCAP file being built: records appended after the magic.
struct File(Vec<u8>);

impl File {
    fn new() -> Self {
        Self(MAGIC.to_vec())
    }
    /// Appends a record; its offset.
    fn push(&mut self, op: u8, body: &[u8]) -> u64 {
        let at = self.0.len() as u64;
        self.0.extend(rec(op, body));
        at
    }
    /// DataEnd, then `summary` records (none: no summary), footer, magic.
    fn finish(mut self, summary: &[(u8, Vec<u8>)]) -> Vec<u8> {
        self.push(0x0F, &0u32.to_le_bytes());
        let start = if summary.is_empty() {
            0
        } else {
            self.0.len() as u64
        };
        for (op, body) in summary {
            self.push(*op, body);
        }
        let footer = cat(&[
            &start.to_le_bytes(),
            &0u64.to_le_bytes(),
            &0u32.to_le_bytes(),
        ]);
        self.push(0x02, &footer);
        self.0.extend(MAGIC);
        self.0
    }
}

/// Header, schema 1, channel 1 on it, message 1 at t=1: what every crafted
/// file starts with, so that "records before the damage are delivered".
fn preamble() -> File {
    let mut f = File::new();
    f.push(0x01, &header());
    f.push(0x03, &schema(1, "softskin.Test"));
    f.push(0x04, &channel(1, 1, "/good"));
    f.push(0x05, &message(1, 1, 1, b"{\"a\":1}"));
    f
}

/// Every event of a whole read (the stream error, if any, as `Err` text).
fn events(bytes: &[u8]) -> Vec<Result<Event, String>> {
    LogReader::new(Cursor::new(bytes))
        .map(|e| e.map_err(|e| e.to_string()))
        .collect()
}

fn message_times(ev: &[Result<Event, String>]) -> Vec<u64> {
    ev.iter()
        .filter_map(|e| match e {
            Ok(Event::Message(m)) => Some(m.log_time),
            _ => None,
        })
        .collect()
}

fn bad_records(ev: &[Result<Event, String>]) -> Vec<String> {
    ev.iter()
        .filter_map(|e| match e {
            Ok(Event::BadRecord { error, .. }) => Some(error.clone()),
            _ => None,
        })
        .collect()
}

fn bad_chunks(ev: &[Result<Event, String>]) -> Vec<String> {
    ev.iter()
        .filter_map(|e| match e {
            Ok(Event::BadChunk { error, .. }) => Some(error.clone()),
            _ => None,
        })
        .collect()
}

/// The text of a summary error, with its source (mcap's `Parse` error
/// displays only "Record parse failed").
fn summary_error(bytes: &[u8]) -> String {
    match read_summary(&mut Cursor::new(bytes)) {
        Ok(s) => panic!("summary read: {:?}", s.map(|s| s.stats)),
        Err(e) => {
            let cause = std::error::Error::source(&e)
                .map(|c| c.to_string())
                .unwrap_or_default();
            format!("{e}: {cause}")
        }
    }
}

/// A data-section case: the damaged record between the preamble and a last
/// message at t=2; the reader reports one BadRecord naming `field`, keeps
/// both messages and reaches the end without a stream error.
fn data_case(op: u8, body: &[u8], field: &str) -> Vec<u8> {
    let mut f = preamble();
    let at = f.push(op, body);
    f.push(0x05, &message(1, 2, 2, b"{\"a\":2}"));
    let bytes = f.finish(&[]);
    let ev = events(&bytes);
    assert_eq!(message_times(&ev), [1, 2], "{ev:#?}");
    let bad = bad_records(&ev);
    assert_eq!(bad.len(), 1, "{ev:#?}");
    assert!(
        bad[0].contains(field) && bad[0].contains(&format!("byte {at}")),
        "{bad:?} names {field:?} at byte {at}"
    );
    assert!(ev.iter().all(|e| e.is_ok()), "{ev:#?}");
    // no summary: nothing for the summary reader to trip on
    assert!(read_summary(&mut Cursor::new(&bytes)).unwrap().is_none());
    bytes
}

#[test]
fn header_profile() {
    // the 75-byte file of the issue: a Header whose profile claims 4 GiB
    let mut f = File::new();
    f.push(0x01, &cat(&[&lie(HUGE, b"ab")]));
    let bytes = f.finish(&[]);
    let ev = events(&bytes);
    assert_eq!(
        bad_records(&ev),
        ["record at byte 8: Header record: profile claims 4294967295 bytes, 2 remain; skipped"]
    );
    // the same with records after it: they are all delivered
    let mut f = File::new();
    f.push(0x01, &cat(&[&s(""), &lie(HUGE, b"x")]));
    f.push(0x03, &schema(1, "softskin.Test"));
    f.push(0x04, &channel(1, 1, "/good"));
    f.push(0x05, &message(1, 1, 7, b"{}"));
    let ev = events(&f.finish(&[]));
    assert_eq!(message_times(&ev), [7]);
    assert_eq!(bad_records(&ev).len(), 1);
    assert!(bad_records(&ev)[0].contains("Header record: library claims 4294967295 bytes"));
}

#[test]
fn schema_name_in_the_data_section() {
    let body = cat(&[&2u16.to_le_bytes(), &lie(HUGE, b"abc")]);
    data_case(
        0x03,
        &body,
        "Schema record: name claims 4294967295 bytes, 3 remain",
    );
    // its data (u32-prefixed bytes) too
    let body = cat(&[&2u16.to_le_bytes(), &s("n"), &s("e"), &lie(1000, b"{}")]);
    data_case(
        0x03,
        &body,
        "Schema record: data claims 1000 bytes, 2 remain",
    );
}

#[test]
fn channel_topic() {
    let body = cat(&[&2u16.to_le_bytes(), &1u16.to_le_bytes(), &lie(HUGE, b"/t")]);
    data_case(
        0x04,
        &body,
        "Channel record: topic claims 4294967295 bytes, 2 remain",
    );
}

#[test]
fn channel_metadata_map() {
    // the map's byte length past the record
    let body = cat(&[
        &2u16.to_le_bytes(),
        &1u16.to_le_bytes(),
        &s("/t"),
        &s("json"),
        &lie(HUGE, b""),
    ]);
    data_case(
        0x04,
        &body,
        "Channel record: metadata map claims 4294967295 bytes, 0 remain",
    );
    // a key inside a well-framed map claims 4 GiB
    let entries = cat(&[&lie(HUGE, b"k"), &s("v")]);
    let map = cat(&[&(entries.len() as u32).to_le_bytes(), &entries]);
    let body = cat(&[
        &2u16.to_le_bytes(),
        &1u16.to_le_bytes(),
        &s("/t"),
        &s("json"),
        &map,
    ]);
    data_case(
        0x04,
        &body,
        "Channel record: metadata map key claims 4294967295 bytes, 6 remain in the map",
    );
}

#[test]
fn chunk_compression_string() {
    let records = rec(0x05, &message(1, 9, 9, b"{}"));
    let body = chunk_with(&lie(HUGE, b"zstd"), &records, (9, 9));
    data_case(
        0x06,
        &body,
        "Chunk record: compression claims 4294967295 bytes",
    );
    // and its records' length
    let body = cat(&[
        &[0u8; 8 + 8 + 8 + 4],
        &s(""),
        &u64::MAX.to_le_bytes(),
        &[0u8; 3],
    ]);
    data_case(
        0x06,
        &body,
        "Chunk record: records claims 18446744073709551615 bytes, 3 remain",
    );
}

#[test]
fn a_record_inside_an_uncompressed_chunk() {
    let mut f = preamble();
    // a good chunk: a channel and a message on it
    let good = cat(&[
        &rec(0x04, &channel(2, 1, "/chunked")),
        &rec(0x05, &message(2, 1, 3, b"{}")),
    ]);
    f.push(0x06, &chunk_with(&s(""), &good, (3, 3)));
    // a chunk whose channel's topic claims 4 GiB: framed (its record
    // lengths fit), so the chunk is skipped whole and reading goes on
    let bad_channel = cat(&[&3u16.to_le_bytes(), &1u16.to_le_bytes(), &lie(HUGE, b"/x")]);
    let bad = cat(&[
        &rec(0x05, &message(2, 2, 4, b"{}")),
        &rec(0x04, &bad_channel),
    ]);
    let at = f.push(0x06, &chunk_with(&s(""), &bad, (4, 4)));
    f.push(0x05, &message(1, 2, 5, b"{}"));
    let bytes = f.finish(&[]);
    let ev = events(&bytes);
    assert_eq!(message_times(&ev), [1, 3, 5], "{ev:#?}");
    let bad = bad_chunks(&ev);
    assert_eq!(
        bad,
        [format!(
            "record at byte {} of the chunk: Channel record: topic claims 4294967295 bytes, 2 remain",
            9 + 22 + 2 // the first record: opcode, length, message header, "{}"
        )],
        "{ev:#?}"
    );
    assert!(ev.iter().any(|e| matches!(
        e,
        Ok(Event::BadChunk { offset, start_time: 4, .. }) if *offset == at
    )));
    assert!(bad_records(&ev).is_empty());
}

#[test]
fn unknown_opcodes() {
    let mut f = preamble();
    // a chunk whose second message's opcode byte became 0x15: the first is
    // delivered, the damaged one reported with the chunk's offset
    let records = cat(&[
        &rec(0x05, &message(1, 2, 2, b"{}")),
        &rec(0x15, &message(1, 3, 3, b"{}")),
    ]);
    let chunk_at = f.push(0x06, &chunk_with(&s(""), &records, (2, 3)));
    // a top-level record with a reserved opcode: damage, reported
    let reserved_at = f.push(0x42, b"lost");
    // a private record (0x80-0xFF): legal, skipped without a word
    f.push(0x80, b"private");
    f.push(0x05, &message(1, 4, 4, b"{}"));
    let ev = events(&f.finish(&[]));
    assert_eq!(message_times(&ev), [1, 2, 4], "{ev:#?}");
    let bad = bad_records(&ev);
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert!(
        bad[0].contains("unknown opcode 0x15")
            && bad[0].contains(&format!("chunk at byte {chunk_at}")),
        "{bad:?}"
    );
    assert!(
        bad[1].contains("reserved opcode 0x42") && bad[1].contains(&format!("byte {reserved_at}")),
        "{bad:?}"
    );
    // a record the spec does not allow in a chunk is reported too
    let mut f = preamble();
    let records = rec(0x0C, &metadata("m", &string_map(&[])));
    f.push(0x06, &chunk_with(&s(""), &records, (2, 2)));
    let ev = events(&f.finish(&[]));
    let bad = bad_records(&ev);
    assert!(
        bad.len() == 1 && bad[0].contains("Metadata record in the chunk"),
        "{bad:?}"
    );
}

#[test]
fn attachment_name() {
    let body = attachment(&lie(HUGE, b"model.toml"), b"data");
    data_case(
        0x09,
        &body,
        "Attachment record: name claims 4294967295 bytes, 40 remain",
    );
    // data length past the record, and a record without room for its CRC
    // (mcap's parser would slice out of bounds on that one)
    let body = cat(&[
        &attachment(&s("a"), b"")[..16 + 5 + 14],
        &u64::MAX.to_le_bytes(),
    ]);
    data_case(
        0x09,
        &body,
        "Attachment record: data claims 18446744073709551615 bytes, 0 remain",
    );
    let body = cat(&[&attachment(&s("a"), b"xy")[..16 + 5 + 14 + 8 + 2]]);
    data_case(
        0x09,
        &body,
        "Attachment record: crc cut (needs 4 bytes, 0 remain)",
    );
}

#[test]
fn metadata_map() {
    let body = metadata("truth", &lie(HUGE, b"abcd"));
    data_case(
        0x0C,
        &body,
        "Metadata record: metadata map claims 4294967295 bytes, 4 remain",
    );
    let entries = cat(&[&s("model_toml"), &lie(HUGE, b"[x]")]);
    let map = cat(&[&(entries.len() as u32).to_le_bytes(), &entries]);
    data_case(
        0x0C,
        &metadata("truth", &map),
        "Metadata record: metadata map value claims 4294967295 bytes, 3 remain in the map",
    );
}

/// A summary-section case: a good data section, then `summary`; the summary
/// read fails naming `field` (no mcap parse of it), and the linear read
/// delivers every message and reports the bad summary record.
fn summary_case(summary: &[(u8, Vec<u8>)], field: &str) -> Vec<u8> {
    let mut f = preamble();
    f.push(0x05, &message(1, 2, 2, b"{}"));
    let bytes = f.finish(summary);
    let e = summary_error(&bytes);
    assert!(e.contains(field), "{e} names {field:?}");
    let ev = events(&bytes);
    assert_eq!(message_times(&ev), [1, 2], "{ev:#?}");
    let bad = bad_records(&ev);
    assert!(bad.iter().any(|b| b.contains(field)), "{bad:?}");
    bytes
}

#[test]
fn schema_name_in_the_summary_section() {
    let bad = cat(&[&1u16.to_le_bytes(), &lie(HUGE, b"n")]);
    summary_case(
        &[(0x04, channel(1, 1, "/good")), (0x03, bad)],
        "Schema record: name claims 4294967295 bytes, 1 remains",
    );
}

#[test]
fn attachment_index_name() {
    summary_case(
        &[(0x0A, attachment_index(8, 60, &lie(HUGE, b"model")))],
        "AttachmentIndex record: name claims 4294967295 bytes, 19 remain",
    );
}

#[test]
fn statistics_map() {
    summary_case(
        &[(0x0B, statistics(&lie(HUGE, &[0u8; 10])))],
        "Statistics record: channel_message_counts claims 4294967295 bytes, 10 remain",
    );
    // a good summary reads, so the failures above are the damage's
    let mut f = preamble();
    f.push(0x05, &message(1, 2, 2, b"{}"));
    let map = cat(&[
        &10u32.to_le_bytes(),
        &1u16.to_le_bytes(),
        &2u64.to_le_bytes(),
    ]);
    let bytes = f.finish(&[
        (0x03, schema(1, "softskin.Test")),
        (0x04, channel(1, 1, "/good")),
        (0x0B, statistics(&map)),
    ]);
    let sum = read_summary(&mut Cursor::new(&bytes)).unwrap().unwrap();
    assert_eq!(sum.stats.unwrap().channel_message_counts[&1], 2);
    assert_eq!(sum.channels[&1].topic, "/good");
    assert!(bad_records(&events(&bytes)).is_empty());
}

#[test]
fn summary_framing() {
    let mut f = preamble();
    f.push(0x05, &message(1, 2, 2, b"{}"));
    let good = f.finish(&[(0x04, channel(1, 1, "/good"))]);
    let footer_at = good.len() - 37; // footer record (29 bytes) and end magic
    let with_start = |start: u64| {
        let mut b = good.clone();
        b[footer_at + 9..footer_at + 17].copy_from_slice(&start.to_le_bytes());
        b
    };
    // summary_start past the footer, or inside the start magic
    let e = summary_error(&with_start(footer_at as u64 + 1));
    assert!(e.contains("summary_start"), "{e}");
    assert!(summary_error(&with_start(3)).contains("summary_start"));
    // a start that lands mid-record: the walk does not end at the footer
    let e = summary_error(&with_start(footer_at as u64 - 5));
    assert!(e.contains("cut by the footer"), "{e}");
    // a record that claims more than the section holds
    let mut b = good.clone();
    let start =
        u64::from_le_bytes(good[footer_at + 9..footer_at + 17].try_into().unwrap()) as usize;
    b[start + 1..start + 9].copy_from_slice(&u64::MAX.to_le_bytes());
    assert!(
        summary_error(&b).contains("before the footer"),
        "{}",
        summary_error(&b)
    );
    // a chunk in the summary section (mcap would decompress and parse it
    // unchecked)
    let mut f = preamble();
    f.push(0x05, &message(1, 2, 2, b"{}"));
    let chunk = chunk_with(&s(""), &rec(0x01, &lie(HUGE, b"")), (0, 0));
    let b = f.finish(&[(0x06, chunk)]);
    assert!(
        summary_error(&b).contains("does not belong there"),
        "{}",
        summary_error(&b)
    );
    // a footer whose length is not 20, a file too short for one
    let mut b = good.clone();
    b[footer_at + 1] = 21;
    assert!(summary_error(&b).contains("footer record claims 21 bytes"));
    assert!(read_summary(&mut Cursor::new(&good[..40])).is_err());
}

#[test]
fn read_attachment_checks_the_record() {
    // an attachment whose name lies, and an index that points at it
    let mut f = preamble();
    let body = attachment(&lie(HUGE, b"model.toml"), b"data");
    let at = f.push(0x09, &body);
    let len = 9 + body.len() as u64;
    let bytes = f.finish(&[(0x0A, attachment_index(at, len, &s("model.toml")))]);
    let sum = read_summary(&mut Cursor::new(&bytes)).unwrap().unwrap();
    let ix = &sum.attachment_indexes[0];
    let e = read_attachment(&mut Cursor::new(&bytes), ix).unwrap_err();
    let cause = std::error::Error::source(&e)
        .map(|c| c.to_string())
        .unwrap_or_default();
    assert!(
        cause.contains("Attachment record: name claims 4294967295 bytes"),
        "{e}: {cause}"
    );
    // a good one reads; an index one byte off does not
    let mut f = preamble();
    let body = attachment(&s("model.toml"), b"data");
    let at = f.push(0x09, &body);
    let len = 9 + body.len() as u64;
    let bytes = f.finish(&[(0x0A, attachment_index(at, len, &s("model.toml")))]);
    let sum = read_summary(&mut Cursor::new(&bytes)).unwrap().unwrap();
    let mut ix = sum.attachment_indexes[0].clone();
    assert_eq!(
        read_attachment(&mut Cursor::new(&bytes), &ix).unwrap(),
        b"data"
    );
    ix.length -= 1;
    assert!(read_attachment(&mut Cursor::new(&bytes), &ix).is_err());
    ix.length += 1;
    ix.offset += 1;
    assert!(read_attachment(&mut Cursor::new(&bytes), &ix).is_err());
    // an index claiming 200 MiB of a small file: refused before reserving
    ix.offset -= 1;
    ix.length = 200 << 20;
    let largest = largest_since(|| {
        assert!(read_attachment(&mut Cursor::new(&bytes), &ix).is_err());
    });
    assert!(largest < 1 << 20, "largest allocation {largest} bytes");
}

#[test]
fn a_compressed_chunk_claiming_a_gigabyte() {
    // 1 GiB uncompressed from a few zstd bytes: refused or reserved
    // fallibly, never an abort; the records after it are read
    let mut f = preamble();
    let z = zstd::bulk::compress(b"tiny", 3).unwrap();
    let body = cat(&[
        &0u64.to_le_bytes(),
        &0u64.to_le_bytes(),
        &(1u64 << 30).to_le_bytes(),
        &0u32.to_le_bytes(),
        &s("zstd"),
        &(z.len() as u64).to_le_bytes(),
        &z,
    ]);
    f.push(0x06, &body);
    f.push(0x05, &message(1, 2, 2, b"{}"));
    let ev = events(&f.finish(&[]));
    assert_eq!(message_times(&ev), [1, 2]);
    assert_eq!(bad_chunks(&ev).len(), 1, "{ev:#?}");
}

#[test]
fn lies_under_the_limits_cost_no_memory() {
    // sizes below the reader's limits (256 MiB a record or chunk) that the
    // file does not back: the memory used follows the bytes really there
    let mut f = preamble();
    let z = zstd::bulk::compress(&rec(0x05, &message(1, 9, 9, b"{}")), 3).unwrap();
    for (compression, data) in [("zstd", z), ("lz4", Vec::new())] {
        let body = cat(&[
            &0u64.to_le_bytes(),
            &0u64.to_le_bytes(),
            &(200u64 << 20).to_le_bytes(),
            &0u32.to_le_bytes(),
            &s(compression),
            &(data.len() as u64).to_le_bytes(),
            &data,
        ]);
        f.push(0x06, &body);
    }
    f.push(0x05, &message(1, 2, 2, b"{}"));
    // and a last record claiming 200 MiB, cut after 10 bytes (a file cut
    // short: no footer)
    let mut bytes = f.0;
    bytes.push(0x05);
    bytes.extend((200u64 << 20).to_le_bytes());
    bytes.extend([0u8; 10]);
    let mut ev = Vec::new();
    let largest = largest_since(|| ev = events(&bytes));
    assert_eq!(message_times(&ev), [1, 2], "{ev:#?}");
    let bad = bad_chunks(&ev);
    assert_eq!(bad.len(), 2, "{ev:#?}");
    assert!(
        bad[0].contains("declares 209715200 bytes uncompressed, holds 33"),
        "{bad:?}"
    );
    assert!(
        matches!(ev.last(), Some(Err(_))),
        "the cut record ends the stream"
    );
    assert!(largest < 4 << 20, "largest allocation {largest} bytes");
}

// ---- check_record on what mcap's own writer writes -------------------------

/// Top-level records of an MCAP file: (offset, opcode, body).
fn records(bytes: &[u8]) -> Vec<(usize, u8, &[u8])> {
    assert_eq!(&bytes[..8], MAGIC);
    let mut out = Vec::new();
    let mut at = 8;
    while at < bytes.len() - 8 {
        let op = bytes[at];
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        out.push((at, op, &bytes[at + 9..at + 9 + len]));
        at += 9 + len;
    }
    assert_eq!(&bytes[at..], MAGIC);
    out
}

/// Checks every record of a file, and every record inside its chunks; the
/// opcodes seen.
fn check_every_record(bytes: &[u8]) -> std::collections::BTreeSet<u8> {
    let mut seen = std::collections::BTreeSet::new();
    for (at, op, body) in records(bytes) {
        assert_eq!(check_record(op, body), Ok(()), "record {op:#04x} at {at}");
        seen.insert(op);
        if let mcap::records::Record::Chunk { header, data } = mcap::parse_record(op, body).unwrap()
        {
            let plain = softskin_replay::reader::chunk_records(&header, &data).unwrap();
            let mut i = 0;
            while i < plain.len() {
                let op = plain[i];
                let len = u64::from_le_bytes(plain[i + 1..i + 9].try_into().unwrap()) as usize;
                let body = &plain[i + 9..i + 9 + len];
                assert_eq!(
                    check_record(op, body),
                    Ok(()),
                    "chunk at {at}, record at {i}"
                );
                seen.insert(op);
                i += 9 + len;
            }
        }
    }
    seen
}

/// A file with every record type, written by mcap's own writer.
fn written_by_mcap(compression: Option<mcap::Compression>, chunked: bool) -> Vec<u8> {
    let mut out = Cursor::new(Vec::new());
    let mut w = mcap::WriteOptions::new()
        .compression(compression)
        .use_chunks(chunked)
        .chunk_size(Some(200))
        .profile("test")
        .create(&mut out)
        .unwrap();
    let schema = w.add_schema("softskin.Test", "jsonschema", b"{}").unwrap();
    let meta = BTreeMap::from([("k".to_string(), "v".to_string())]);
    let ch = w.add_channel(schema, "/a", "json", &meta).unwrap();
    let ch2 = w.add_channel(0, "/b", "json", &BTreeMap::new()).unwrap();
    for i in 0..40u32 {
        let header = MessageHeader {
            channel_id: if i % 2 == 0 { ch } else { ch2 },
            sequence: i,
            log_time: u64::from(i),
            publish_time: u64::from(i),
        };
        w.write_to_known_channel(&header, format!("{{\"i\":{i}}}").as_bytes())
            .unwrap();
    }
    w.attach(&mcap::Attachment {
        log_time: 1,
        create_time: 2,
        name: "model.toml".into(),
        media_type: "application/toml".into(),
        data: std::borrow::Cow::Borrowed(b"[segment]"),
    })
    .unwrap();
    w.write_metadata(&mcap::records::Metadata {
        name: "truth".into(),
        metadata: meta.clone(),
    })
    .unwrap();
    w.finish().unwrap();
    drop(w);
    out.into_inner()
}

#[test]
fn every_record_mcap_writes_passes() {
    let mut all = std::collections::BTreeSet::new();
    for (compression, chunked) in [
        (None, true),
        (Some(mcap::Compression::Zstd), true),
        (Some(mcap::Compression::Lz4), true),
        (None, false),
    ] {
        let bytes = written_by_mcap(compression, chunked);
        all.extend(check_every_record(&bytes));
        // and the reader reports nothing
        let ev = events(&bytes);
        assert_eq!(message_times(&ev).len(), 40);
        assert!(
            bad_records(&ev).is_empty() && bad_chunks(&ev).is_empty(),
            "{ev:#?}"
        );
        let sum = read_summary(&mut Cursor::new(&bytes)).unwrap().unwrap();
        assert_eq!(sum.stats.unwrap().message_count, 40);
        let ix = &sum.attachment_indexes[0];
        assert_eq!(
            read_attachment(&mut Cursor::new(&bytes), ix).unwrap(),
            b"[segment]"
        );
    }
    // every opcode of the spec, 0x01 Header ... 0x0F DataEnd
    assert_eq!(all, (0x01..=0x0F).collect(), "opcodes seen");
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/logs")
        .join(name)
}

#[test]
fn the_fixture_logs_pass() {
    for name in [
        "parallel-dragonskin10-spiral.mcap",
        "parallel-dragonskin10-sweep.mcap",
        "twisting-dragonskin10-sweep.mcap",
    ] {
        let bytes = std::fs::read(fixture(name)).unwrap();
        let seen = check_every_record(&bytes);
        for op in [
            0x01, 0x03, 0x04, 0x05, 0x06, 0x08, 0x09, 0x0A, 0x0B, 0x0F, 0x02,
        ] {
            assert!(seen.contains(&op), "{name}: opcode {op:#04x}");
        }
        let ev = events(&bytes);
        assert!(bad_records(&ev).is_empty() && bad_chunks(&ev).is_empty());
        assert!(read_summary(&mut Cursor::new(&bytes)).unwrap().is_some());
    }
}

// ---- no input panics the reader ------------------------------------------

/// Drains a reader over `bytes` and reads its summary (and any attachment
/// the summary indexes): none may panic; the counts must reconcile.
fn read_everything(bytes: &[u8]) {
    let mut n = 0usize;
    for e in LogReader::new(Cursor::new(bytes)) {
        n += 1;
        if e.is_err() {
            break;
        }
    }
    assert!(n <= bytes.len() + 1);
    if let Ok(Some(sum)) = read_summary(&mut Cursor::new(bytes)) {
        for ix in &sum.attachment_indexes {
            let _ = read_attachment(&mut Cursor::new(bytes), ix);
        }
    }
}

fn small_valid_file() -> Vec<u8> {
    written_by_mcap(None, true)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes_never_panic(tail in proptest::collection::vec(any::<u8>(), 0..600)) {
        read_everything(&tail);
        // after a valid magic, so that records are parsed
        read_everything(&cat(&[MAGIC, &tail]));
        // and with a valid end: footer + magic
        let mut f = cat(&[MAGIC, &tail]);
        let start = 8u64.min(f.len() as u64);
        f.extend(rec(0x02, &cat(&[&start.to_le_bytes(), &0u64.to_le_bytes(), &0u32.to_le_bytes()])));
        f.extend(MAGIC);
        read_everything(&f);
    }

    #[test]
    fn mutations_of_a_valid_file_never_panic(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        ones in proptest::collection::vec(any::<prop::sample::Index>(), 0..3),
        cut in proptest::option::of(any::<prop::sample::Index>()),
    ) {
        let mut bytes = small_valid_file();
        for (i, b) in &edits {
            let i = i.index(bytes.len());
            bytes[i] = *b;
        }
        // 0xFF runs make huge lengths wherever they land
        for i in &ones {
            let i = i.index(bytes.len() - 4);
            bytes[i..i + 4].copy_from_slice(&[0xFF; 4]);
        }
        if let Some(c) = cut {
            bytes.truncate(c.index(bytes.len()));
        }
        read_everything(&bytes);
    }

    #[test]
    fn mutations_of_the_fixture_never_panic(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..4),
    ) {
        let mut bytes = std::fs::read(fixture("parallel-dragonskin10-sweep.mcap")).unwrap();
        for (i, b) in &edits {
            let i = i.index(bytes.len());
            bytes[i] = *b;
        }
        read_everything(&bytes);
    }
}

#[test]
fn a_lying_string_at_every_length_field_of_a_valid_file() {
    // every 4-byte window of a small valid file set to 0xFFFFFFFF in turn:
    // whatever it hits (string, map, array or record length), no abort
    let bytes = small_valid_file();
    for i in 0..bytes.len() - 4 {
        let mut b = bytes.clone();
        b[i..i + 4].copy_from_slice(&HUGE.to_le_bytes());
        read_everything(&b);
    }
}
