use super::{write_all, write_atomic};

/// A write that fails, at staging (a parent that is a file) or at the
/// rename (a folder in the way), leaves every file that was there as
/// it was, and no staged file behind.
#[test]
fn a_failed_write_keeps_what_was_there() {
    let dir = tempfile::tempdir().unwrap();
    let keep = dir.path().join("keep.png");
    std::fs::write(&keep, b"before").unwrap();
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, b"x").unwrap();
    let e = write_all(&[
        (keep.clone(), b"after".to_vec()),
        (blocker.join("out.pfm"), b"never".to_vec()),
    ])
    .unwrap_err();
    assert_eq!(e.0, blocker.join("out.pfm"));
    assert_eq!(std::fs::read(&keep).unwrap(), b"before");
    std::fs::create_dir(dir.path().join("folder")).unwrap();
    assert!(write_atomic(&dir.path().join("folder"), b"x").is_err());
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    write_all(&[(keep.clone(), b"after".to_vec())]).unwrap();
    assert_eq!(std::fs::read(&keep).unwrap(), b"after");
}
