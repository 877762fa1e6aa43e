//! Every length a record claims, checked against what remains of it,
//! before mcap parses the record.
//!
//! mcap 0.26 parses a length-prefixed string (a `u32` length, then that
//! many bytes) by reserving the claimed length first: a record of a few
//! bytes whose string claims 0xFFFFFFFF bytes makes it reserve 4 GiB, which
//! aborts the process under an address-space cap (`ulimit -v`, a small
//! robot computer). [`check_record`] walks the body of a record of any
//! opcode the MCAP spec defines, field by field, and refuses any string,
//! byte array, map or array whose claimed length does not fit in what
//! remains of the record (and of the map or array that holds it), so that
//! `mcap::parse_record` only ever sees lengths it can satisfy.
//!
//! The layouts are those of the MCAP specification
//! (<https://mcap.dev/spec>, "Records" and "Serialization"):
//!
//! - integers are little-endian;
//! - `String`: `u32` byte length, then that many UTF-8 bytes;
//! - `Bytes` (where the spec gives a length prefix): a `u32` or `u64` byte
//!   length, then the bytes; without a prefix, the rest of the record;
//! - `Map<K, V>` and `Array<T>`: a `u32` length *in bytes* of the entries
//!   that follow, then the entries back to back;
//! - a record may hold more bytes after its last field (fields a later
//!   version of the spec appends): they are not checked.
//!
//! The walk never allocates, never indexes a slice (only checked `get`),
//! and never panics; unknown opcodes (reserved or private) are accepted, as
//! mcap keeps their bodies as plain bytes.

use core::fmt;

/// The record name the MCAP spec gives an opcode (`"Header"` for 0x01 ...
/// `"DataEnd"` for 0x0F), `None` for any other opcode. Source: MCAP spec,
/// "Opcodes".
pub fn record_name(opcode: u8) -> Option<&'static str> {
    Some(match opcode {
        0x01 => "Header",
        0x02 => "Footer",
        0x03 => "Schema",
        0x04 => "Channel",
        0x05 => "Message",
        0x06 => "Chunk",
        0x07 => "MessageIndex",
        0x08 => "ChunkIndex",
        0x09 => "Attachment",
        0x0A => "AttachmentIndex",
        0x0B => "Statistics",
        0x0C => "Metadata",
        0x0D => "MetadataIndex",
        0x0E => "SummaryOffset",
        0x0F => "DataEnd",
        _ => return None,
    })
}

/// Checks that every length the body of a record of `opcode` claims fits in
/// what remains of the record (and of the map or array around it), walking
/// the record's MCAP layout (module docs; MCAP spec, "Records").
///
/// `Ok` for a body whose every field fits, and for any opcode the spec does
/// not define. `Err` names the record, the field, the claimed length and
/// what remains, e.g. `Header record: profile claims 4294967295 bytes, 2
/// remain`; a fixed-size field that is cut short is named the same way.
///
/// What is checked is the framing only: a string that is not UTF-8, a
/// duplicate map key or a bad CRC are left for mcap to report.
pub fn check_record(opcode: u8, body: &[u8]) -> Result<(), String> {
    let Some(name) = record_name(opcode) else {
        return Ok(());
    };
    let mut f = Fields::new(name, body);
    match opcode {
        // Header (0x01): profile String, library String.
        0x01 => {
            f.string("profile")?;
            f.string("library")?;
        }
        // Footer (0x02): summary_start u64, summary_offset_start u64,
        // summary_crc u32.
        0x02 => {
            f.fixed("summary_start", 8)?;
            f.fixed("summary_offset_start", 8)?;
            f.fixed("summary_crc", 4)?;
        }
        // Schema (0x03): id u16, name String, encoding String,
        // data Bytes with a u32 length prefix.
        0x03 => {
            f.fixed("id", 2)?;
            f.string("name")?;
            f.string("encoding")?;
            f.bytes32("data")?;
        }
        // Channel (0x04): id u16, schema_id u16, topic String,
        // message_encoding String, metadata Map<String, String>.
        0x04 => {
            f.fixed("id", 2)?;
            f.fixed("schema_id", 2)?;
            f.string("topic")?;
            f.string("message_encoding")?;
            f.string_map("metadata")?;
        }
        // Message (0x05): channel_id u16, sequence u32, log_time u64,
        // publish_time u64, data Bytes (the rest of the record).
        0x05 => {
            f.fixed("channel_id", 2)?;
            f.fixed("sequence", 4)?;
            f.fixed("log_time", 8)?;
            f.fixed("publish_time", 8)?;
        }
        // Chunk (0x06): message_start_time u64, message_end_time u64,
        // uncompressed_size u64, uncompressed_crc u32, compression String,
        // records Bytes with a u64 length prefix.
        0x06 => {
            f.fixed("message_start_time", 8)?;
            f.fixed("message_end_time", 8)?;
            f.fixed("uncompressed_size", 8)?;
            f.fixed("uncompressed_crc", 4)?;
            f.string("compression")?;
            f.bytes64("records")?;
        }
        // Message Index (0x07): channel_id u16,
        // records Array<Tuple<log_time u64, offset u64>>.
        0x07 => {
            f.fixed("channel_id", 2)?;
            f.array("records", 16)?;
        }
        // Chunk Index (0x08): message_start_time u64, message_end_time u64,
        // chunk_start_offset u64, chunk_length u64,
        // message_index_offsets Map<u16, u64>, message_index_length u64,
        // compression String, compressed_size u64, uncompressed_size u64.
        0x08 => {
            f.fixed("message_start_time", 8)?;
            f.fixed("message_end_time", 8)?;
            f.fixed("chunk_start_offset", 8)?;
            f.fixed("chunk_length", 8)?;
            f.array("message_index_offsets", 2 + 8)?;
            f.fixed("message_index_length", 8)?;
            f.string("compression")?;
            f.fixed("compressed_size", 8)?;
            f.fixed("uncompressed_size", 8)?;
        }
        // Attachment (0x09): log_time u64, create_time u64, name String,
        // media_type String, data Bytes with a u64 length prefix, crc u32.
        0x09 => {
            f.fixed("log_time", 8)?;
            f.fixed("create_time", 8)?;
            f.string("name")?;
            f.string("media_type")?;
            f.bytes64("data")?;
            f.fixed("crc", 4)?;
        }
        // Attachment Index (0x0A): offset u64, length u64, log_time u64,
        // create_time u64, data_size u64, name String, media_type String.
        0x0A => {
            f.fixed("offset", 8)?;
            f.fixed("length", 8)?;
            f.fixed("log_time", 8)?;
            f.fixed("create_time", 8)?;
            f.fixed("data_size", 8)?;
            f.string("name")?;
            f.string("media_type")?;
        }
        // Statistics (0x0B): message_count u64, schema_count u16,
        // channel_count u32, attachment_count u32, metadata_count u32,
        // chunk_count u32, message_start_time u64, message_end_time u64,
        // channel_message_counts Map<u16, u64>.
        0x0B => {
            f.fixed("message_count", 8)?;
            f.fixed("schema_count", 2)?;
            f.fixed("channel_count", 4)?;
            f.fixed("attachment_count", 4)?;
            f.fixed("metadata_count", 4)?;
            f.fixed("chunk_count", 4)?;
            f.fixed("message_start_time", 8)?;
            f.fixed("message_end_time", 8)?;
            f.array("channel_message_counts", 2 + 8)?;
        }
        // Metadata (0x0C): name String, metadata Map<String, String>.
        0x0C => {
            f.string("name")?;
            f.string_map("metadata")?;
        }
        // Metadata Index (0x0D): offset u64, length u64, name String.
        0x0D => {
            f.fixed("offset", 8)?;
            f.fixed("length", 8)?;
            f.string("name")?;
        }
        // Summary Offset (0x0E): group_opcode u8, group_start u64,
        // group_length u64.
        0x0E => {
            f.fixed("group_opcode", 1)?;
            f.fixed("group_start", 8)?;
            f.fixed("group_length", 8)?;
        }
        // Data End (0x0F): data_section_crc u32.
        0x0F => {
            f.fixed("data_section_crc", 4)?;
        }
        _ => {}
    }
    Ok(())
}

/// A cursor over what remains of a record body, or of one map inside it
/// (`map`: its field name), that names what does not fit.
struct Fields<'a> {
    record: &'static str,
    map: Option<&'static str>,
    rest: &'a [u8],
}

/// `n` bytes, or `s` for `n == 1` ("1 remains", "2 remain").
struct Remain(usize);

impl fmt::Display for Remain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0 == 1 {
            write!(f, "1 remains")
        } else {
            write!(f, "{} remain", self.0)
        }
    }
}

impl<'a> Fields<'a> {
    fn new(record: &'static str, body: &'a [u8]) -> Self {
        Self {
            record,
            map: None,
            rest: body,
        }
    }

    /// "Channel record: topic" or "Channel record: metadata map key".
    fn name(&self, field: &str) -> String {
        match self.map {
            None => format!("{} record: {field}", self.record),
            Some(m) => format!("{} record: {m} map {field}", self.record),
        }
    }

    /// " in the map" when inside one.
    fn scope(&self) -> &'static str {
        if self.map.is_some() {
            " in the map"
        } else {
            ""
        }
    }

    /// Takes a fixed-size field of `n` bytes.
    fn fixed(&mut self, field: &str, n: usize) -> Result<&'a [u8], String> {
        match (self.rest.get(..n), self.rest.get(n..)) {
            (Some(v), Some(rest)) => {
                self.rest = rest;
                Ok(v)
            }
            _ => Err(format!(
                "{} cut (needs {n} bytes, {}{})",
                self.name(field),
                Remain(self.rest.len()),
                self.scope()
            )),
        }
    }

    /// A little-endian `u32` (a length prefix).
    fn u32(&mut self, field: &str) -> Result<u64, String> {
        let b = self.fixed(field, 4)?;
        let b = <[u8; 4]>::try_from(b).map_err(|_| self.name(field))?;
        Ok(u64::from(u32::from_le_bytes(b)))
    }

    /// A little-endian `u64` (a length prefix).
    fn u64(&mut self, field: &str) -> Result<u64, String> {
        let b = self.fixed(field, 8)?;
        let b = <[u8; 8]>::try_from(b).map_err(|_| self.name(field))?;
        Ok(u64::from_le_bytes(b))
    }

    /// Skips `len` claimed bytes of `field`, when they fit.
    fn claimed(&mut self, field: &str, len: u64) -> Result<&'a [u8], String> {
        let fits = usize::try_from(len)
            .ok()
            .and_then(|n| Some((self.rest.get(..n)?, self.rest.get(n..)?)));
        match fits {
            Some((v, rest)) => {
                self.rest = rest;
                Ok(v)
            }
            None => Err(format!(
                "{} claims {len} bytes, {}{}",
                self.name(field),
                Remain(self.rest.len()),
                self.scope()
            )),
        }
    }

    /// A `String`: `u32` length, then the bytes.
    fn string(&mut self, field: &str) -> Result<(), String> {
        let len = self.u32(&format!("{field} length"))?;
        self.claimed(field, len).map(|_| ())
    }

    /// `Bytes` with a `u32` length prefix.
    fn bytes32(&mut self, field: &str) -> Result<(), String> {
        let len = self.u32(&format!("{field} length"))?;
        self.claimed(field, len).map(|_| ())
    }

    /// `Bytes` with a `u64` length prefix.
    fn bytes64(&mut self, field: &str) -> Result<(), String> {
        let len = self.u64(&format!("{field} length"))?;
        self.claimed(field, len).map(|_| ())
    }

    /// A `Map<String, String>`: `u32` byte length, then key and value
    /// strings, each of which must fit in the map.
    fn string_map(&mut self, field: &'static str) -> Result<(), String> {
        let len = self.u32(&format!("{field} map length"))?;
        let entries = self.claimed(&format!("{field} map"), len)?;
        let mut m = Fields {
            record: self.record,
            map: Some(field),
            rest: entries,
        };
        while !m.rest.is_empty() {
            m.string("key")?;
            m.string("value")?;
        }
        Ok(())
    }

    /// An `Array` of fixed-size entries, or a `Map` of fixed-size keys and
    /// values (`entry` bytes each): `u32` byte length, then whole entries.
    fn array(&mut self, field: &str, entry: usize) -> Result<(), String> {
        let len = self.u32(&format!("{field} length"))?;
        let entries = self.claimed(field, len)?;
        if entry == 0 || entries.len() % entry != 0 {
            return Err(format!(
                "{} holds {} bytes, not a whole number of {entry}-byte entries",
                self.name(field),
                entries.len()
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn string(s: &[u8]) -> Vec<u8> {
        let mut v = (s.len() as u32).to_le_bytes().to_vec();
        v.extend_from_slice(s);
        v
    }

    #[test]
    fn header_profile_overclaim_is_named() {
        let mut body = 0xFFFF_FFFFu32.to_le_bytes().to_vec();
        body.extend_from_slice(b"ab");
        assert_eq!(
            check_record(0x01, &body).unwrap_err(),
            "Header record: profile claims 4294967295 bytes, 2 remain"
        );
        let mut good = string(b"ros2");
        good.extend(string(b"lib"));
        assert_eq!(check_record(0x01, &good), Ok(()));
        // a later field cut short
        assert_eq!(
            check_record(0x01, &good[..good.len() - 1]).unwrap_err(),
            "Header record: library claims 3 bytes, 2 remain"
        );
        assert_eq!(
            check_record(0x01, &good[..9]).unwrap_err(),
            "Header record: library length cut (needs 4 bytes, 1 remains)"
        );
    }

    #[test]
    fn map_entries_must_fit_in_the_map() {
        // Metadata: name, map of one entry whose value overruns the map
        // (but not the record: a trailing field would hide it otherwise)
        let mut entries = string(b"k");
        entries.extend(string(b"v"));
        let mut body = string(b"m");
        body.extend((entries.len() as u32 - 1).to_le_bytes());
        body.extend(&entries);
        assert_eq!(
            check_record(0x0C, &body).unwrap_err(),
            "Metadata record: metadata map value claims 1 bytes, 0 remain in the map"
        );
        let mut body = string(b"m");
        body.extend((entries.len() as u32).to_le_bytes());
        body.extend(&entries);
        assert_eq!(check_record(0x0C, &body), Ok(()));
        // the map's own length past the record
        let mut body = string(b"m");
        body.extend(1000u32.to_le_bytes());
        assert_eq!(
            check_record(0x0C, &body).unwrap_err(),
            "Metadata record: metadata map claims 1000 bytes, 0 remain"
        );
    }

    #[test]
    fn fixed_size_entries_must_be_whole() {
        let mut body = vec![0u8; 8 + 2 + 4 * 4 + 8 + 8];
        body.extend(15u32.to_le_bytes());
        body.extend([0u8; 15]);
        assert_eq!(
            check_record(0x0B, &body).unwrap_err(),
            "Statistics record: channel_message_counts holds 15 bytes, not a whole number of 10-byte entries"
        );
    }

    #[test]
    fn attachment_needs_room_for_its_crc() {
        // mcap's parser slices `body[header..len - 4]`: a body without the
        // CRC after the data would make it panic
        let mut body = vec![0u8; 16];
        body.extend(string(b"a"));
        body.extend(string(b"b"));
        body.extend(2u64.to_le_bytes());
        body.extend(b"xy");
        assert_eq!(
            check_record(0x09, &body).unwrap_err(),
            "Attachment record: crc cut (needs 4 bytes, 0 remain)"
        );
        body.extend(0u32.to_le_bytes());
        assert_eq!(check_record(0x09, &body), Ok(()));
    }

    #[test]
    fn unknown_opcodes_and_empty_bodies() {
        assert_eq!(check_record(0x00, &[]), Ok(()));
        assert_eq!(check_record(0x10, &[1, 2, 3]), Ok(()));
        assert_eq!(check_record(0x80, &[]), Ok(()));
        for op in 0x01..=0x0F {
            assert!(check_record(op, &[]).is_err(), "opcode {op:#04x}");
        }
        assert_eq!(record_name(0x0F), Some("DataEnd"));
        assert_eq!(record_name(0x10), None);
    }
}
