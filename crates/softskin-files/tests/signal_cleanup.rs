//! What a signal handler calls: every uncommitted temporary file of the
//! process removed (its own test binary: it removes them all).

use softskin_files::{remove_temp_files, OutputFile};

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-files-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_signal_handler_removes_pending_temporaries() {
    let d = dir("signal");
    let out = d.join("out.txt");
    let (o, _f) = OutputFile::create(&out).unwrap();
    let tmp = o.temp().to_path_buf();
    assert!(tmp.exists());
    assert!(remove_temp_files() >= 1);
    assert!(!tmp.exists());
    assert!(!out.exists());
}
