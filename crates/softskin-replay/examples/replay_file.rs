//! Replays one MCAP log from Rust, on a chosen number of threads, and
//! prints the summary and the throughput.
//!
//! `cargo run --release -p softskin-replay --example replay_file -- IN.mcap OUT.mcap [THREADS]`
//! (THREADS: 0 = one per core, the default).

use softskin_replay::replay::{replay, ReplaySettings};
use softskin_replay::Overwrite;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: replay_file IN.mcap OUT.mcap [THREADS]";
    let input = PathBuf::from(args.next().ok_or(usage)?);
    let output = PathBuf::from(args.next().ok_or(usage)?);
    let threads = match args.next() {
        Some(t) => t.parse()?,
        None => 0,
    };
    let opts = ReplaySettings {
        threads,
        overwrite: Overwrite::Replace,
        ..ReplaySettings::default()
    };
    let s = replay(&input, &output, &opts, &mut |_| {}, &mut |d| {
        eprintln!("{d}")
    })?;
    println!("{s}");
    println!(
        "{} samples in {:.3} s: {:.0} samples/s on {} threads",
        s.samples.input,
        s.wall_time,
        s.samples.input as f64 / s.wall_time,
        if threads == 0 {
            "all".to_string()
        } else {
            threads.to_string()
        }
    );
    Ok(())
}
