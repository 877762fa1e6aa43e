//! Any bytes as an MCAP file, through the damage-tolerant streaming reader
//! (`LogReader`, drained), the summary reader (`read_summary`, with its
//! pre-scan of every summary record) and every attachment the summary
//! indexes (`read_attachment`). Nothing may panic or abort: bad input is an
//! `Event::BadRecord` / `Event::BadChunk`, a stream `Err`, or an `Err`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use softskin_replay::reader::{read_attachment, read_summary, Event, LogReader};
use std::io::Cursor;

fuzz_target!(|data: &[u8]| {
    for e in LogReader::new(Cursor::new(data)) {
        match e {
            // a message's bytes come from the file (a chunk cannot
            // decompress to more than it declares, nor past the limits)
            Ok(Event::Message(m)) => assert!(m.data.len() <= 256 << 20),
            Ok(_) => {}
            Err(_) => break,
        }
    }
    if let Ok(Some(summary)) = read_summary(&mut Cursor::new(data)) {
        for ix in &summary.attachment_indexes {
            if let Ok(bytes) = read_attachment(&mut Cursor::new(data), ix) {
                assert!(bytes.len() <= data.len());
            }
        }
    }
});
