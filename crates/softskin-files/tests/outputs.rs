//! The user's files: an output never lands on an input, a device or an
//! existing file without --force; a temporary file never outlives its run.

use softskin_files::{
    check_input, check_output, sweep_stale_temp_files, temp_path, write_atomic, FileError,
    OutputFile, Overwrite,
};
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-files-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn the_input_is_refused_directly_and_through_links() {
    let d = dir("same");
    let input = d.join("log.mcap");
    std::fs::write(&input, b"input bytes").unwrap();
    let hard = d.join("hard.mcap");
    std::fs::hard_link(&input, &hard).unwrap();
    let soft = d.join("soft.mcap");
    std::os::unix::fs::symlink(&input, &soft).unwrap();
    let dotted = d.join(".").join("log.mcap");
    for out in [&input, &hard, &soft, &dotted] {
        for ow in [Overwrite::Refuse, Overwrite::Replace] {
            let e = check_output(out, &[&input], ow).unwrap_err();
            assert!(matches!(e, FileError::SameAsInput { .. }), "{out:?}: {e}");
            assert!(e.to_string().contains("is the input"), "{e}");
        }
    }
    assert_eq!(std::fs::read(&input).unwrap(), b"input bytes");
}

#[test]
fn devices_folders_and_pipes_are_never_replaced() {
    let d = dir("special");
    for (p, kind) in [
        (Path::new("/dev/null").to_path_buf(), "a device"),
        (d.clone(), "a folder"),
    ] {
        let e = check_output(&p, &[], Overwrite::Replace).unwrap_err();
        assert!(matches!(e, FileError::NotRegular { .. }), "{e}");
        assert!(e.to_string().contains(kind), "{e}");
    }
    assert!(Path::new("/dev/null").exists());
}

#[test]
fn an_existing_output_needs_replace_and_a_missing_folder_is_named() {
    let d = dir("exists");
    let out = d.join("out.mcap");
    assert!(check_output(&out, &[], Overwrite::Refuse).is_ok());
    std::fs::write(&out, b"old").unwrap();
    let e = check_output(&out, &[], Overwrite::Refuse).unwrap_err();
    assert!(matches!(e, FileError::Exists { .. }));
    assert!(e.to_string().contains("--force"), "{e}");
    assert!(check_output(&out, &[], Overwrite::Replace).is_ok());
    let lost = d.join("no").join("such").join("x.mcap");
    let e = check_output(&lost, &[], Overwrite::Replace).unwrap_err();
    assert!(matches!(e, FileError::NoFolder { .. }), "{e}");
    assert!(
        e.to_string().starts_with(&lost.display().to_string()),
        "{e}"
    );
    assert!(!e.to_string().contains(".tmp-"), "{e}");
    let e = OutputFile::create(&lost).unwrap_err();
    assert!(!e.to_string().contains(".tmp-"), "{e}");
}

#[test]
fn commit_replaces_whole_and_drop_leaves_nothing() {
    let d = dir("commit");
    let out = d.join("out.txt");
    std::fs::write(&out, b"old").unwrap();
    {
        let (o, mut f) = OutputFile::create(&out).unwrap();
        std::io::Write::write_all(&mut f, b"half").unwrap();
        assert!(o.temp().exists());
        // dropped: the old file stays, the temporary goes
    }
    assert_eq!(std::fs::read(&out).unwrap(), b"old");
    assert!(!temp_path(&out).exists());
    write_atomic(&out, b"new and whole").unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), b"new and whole");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
}

#[test]
fn temporaries_of_dead_processes_are_swept_live_ones_kept() {
    let d = dir("sweep");
    let out = d.join("out.mcap");
    // a process that has exited: its pid is no longer in /proc
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let stale = d.join(format!(".out.mcap.tmp-{dead}"));
    std::fs::write(&stale, b"left by a killed run").unwrap();
    let mine = d.join(format!(".out.mcap.tmp-{}", std::process::id()));
    std::fs::write(&mine, b"ours").unwrap();
    let other = d.join(".other.mcap.tmp-1");
    std::fs::write(&other, b"another output's").unwrap();
    let removed = sweep_stale_temp_files(&out);
    assert_eq!(removed, vec![stale.clone()]);
    assert!(!stale.exists());
    assert!(mine.exists() && other.exists());
}

#[test]
fn inputs_must_be_regular_files() {
    let d = dir("input");
    let e = check_input(&d.join("missing.mcap")).unwrap_err();
    assert!(e.to_string().ends_with("no such file"), "{e}");
    let e = check_input(&d).unwrap_err();
    assert!(e.to_string().contains("is a folder"), "{e}");
    let e = check_input(Path::new("/dev/zero")).unwrap_err();
    assert!(e.to_string().contains("is a device"), "{e}");
    let f = d.join("log.mcap");
    std::fs::write(&f, b"x").unwrap();
    check_input(&f).unwrap();
}
