//! The guarantees of `atomic_file`: modes, clean-up on every error path, concurrent writers.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use atomic_file::{AtomicDir, AtomicFile, write_atomic, write_atomic_with};
use test_support::entries;

#[cfg(unix)]
fn mode(path: &Path) -> u32 {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path).unwrap().permissions().mode() & 0o777
}

#[cfg(unix)]
fn set_mode(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

const CHILD_FILE: &str = "ATOMIC_FILE_TEST_CHILD_FILE";
const CHILD_DIR: &str = "ATOMIC_FILE_TEST_CHILD_DIR";

/// Runs [`child_writes_what_it_is_told`] in a child process under `umask` (the umask is the
/// whole process's, so the multi-threaded harness must not change its own).
#[cfg(unix)]
fn write_in_child(umask: &str, file: Option<&Path>, dir: Option<&Path>) {
    let exe = std::env::current_exe().unwrap();
    let mut command = std::process::Command::new("sh");
    command
        .arg("-c")
        .arg(format!(
            "umask {umask} && exec \"$0\" --exact child_writes_what_it_is_told --ignored --quiet"
        ))
        .arg(exe);
    if let Some(file) = file {
        command.env(CHILD_FILE, file);
    }
    if let Some(dir) = dir {
        command.env(CHILD_DIR, dir);
    }
    let output = command.output().unwrap();
    assert!(
        output.status.success(),
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("1 passed"),
        "the child ran no test: {stdout}"
    );
}

/// Not a test of its own: the body of the umask tests, run in a child by [`write_in_child`].
#[test]
#[ignore = "run in a child process by the umask tests"]
fn child_writes_what_it_is_told() {
    if let Some(file) = std::env::var_os(CHILD_FILE) {
        write_atomic(file, b"written by the child").unwrap();
    }
    if let Some(dir) = std::env::var_os(CHILD_DIR) {
        let folder = AtomicDir::create(dir).unwrap();
        folder
            .write_file("inner/file.txt", b"in the folder")
            .unwrap();
        folder.commit().unwrap();
    }
}

#[cfg(unix)]
#[test]
fn a_new_file_gets_0666_less_the_umask() {
    let dir = tempfile::tempdir().unwrap();
    let open = dir.path().join("open.npy");
    write_in_child("022", Some(&open), None);
    assert_eq!(mode(&open), 0o644);
    let private = dir.path().join("private.npy");
    write_in_child("077", Some(&private), None);
    assert_eq!(mode(&private), 0o600);
    assert_eq!(std::fs::read(&private).unwrap(), b"written by the child");
    assert_eq!(entries(dir.path()), ["open.npy", "private.npy"]);
}

#[cfg(unix)]
#[test]
fn a_replaced_file_keeps_its_mode_whatever_the_umask() {
    let dir = tempfile::tempdir().unwrap();
    let open = dir.path().join("open.wav");
    std::fs::write(&open, b"old").unwrap();
    set_mode(&open, 0o644);
    write_in_child("077", Some(&open), None);
    assert_eq!(mode(&open), 0o644);
    assert_eq!(std::fs::read(&open).unwrap(), b"written by the child");

    let private = dir.path().join("private.wav");
    std::fs::write(&private, b"old").unwrap();
    set_mode(&private, 0o600);
    write_in_child("022", Some(&private), None);
    assert_eq!(mode(&private), 0o600);

    // In this process too, and through a writer closure.
    let odd = dir.path().join("odd.bvh");
    std::fs::write(&odd, b"old").unwrap();
    set_mode(&odd, 0o640);
    write_atomic_with(&odd, |writer| writer.write_all(b"new")).unwrap();
    assert_eq!(mode(&odd), 0o640);
    assert_eq!(std::fs::read(&odd).unwrap(), b"new");
    assert_eq!(entries(dir.path()), ["odd.bvh", "open.wav", "private.wav"]);
}

#[cfg(unix)]
#[test]
fn a_new_folder_follows_the_umask_and_a_replaced_one_keeps_its_mode() {
    let dir = tempfile::tempdir().unwrap();
    let new = dir.path().join("new");
    write_in_child("077", None, Some(&new));
    assert_eq!(mode(&new), 0o700);
    assert_eq!(mode(&new.join("inner/file.txt")), 0o600);

    let old = dir.path().join("old");
    std::fs::create_dir(&old).unwrap();
    std::fs::write(old.join("stale.txt"), b"stale").unwrap();
    set_mode(&old, 0o750);
    write_in_child("022", None, Some(&old));
    assert_eq!(mode(&old), 0o750);
    assert_eq!(mode(&old.join("inner/file.txt")), 0o644);
    assert_eq!(entries(&old), ["inner"]);
    assert_eq!(entries(dir.path()), ["new", "old"]);
}

#[test]
fn a_failing_writer_leaves_the_target_and_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.bvh");
    std::fs::write(&target, b"old contents").unwrap();
    let error = write_atomic_with(&target, |writer| {
        writer.write_all(&[b'x'; 100_000])?;
        Err(io::Error::other("the writer failed"))
    })
    .unwrap_err();
    assert_eq!(error.to_string(), "the writer failed");
    assert_eq!(std::fs::read(&target).unwrap(), b"old contents");
    assert_eq!(entries(dir.path()), ["out.bvh"]);

    // No target at all before: still none after.
    let missing = dir.path().join("missing.npy");
    write_atomic_with(&missing, |_| Err(io::Error::other("no"))).unwrap_err();
    assert_eq!(entries(dir.path()), ["out.bvh"]);
}

#[test]
fn a_panicking_writer_leaves_the_target_and_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.png");
    std::fs::write(&target, b"old contents").unwrap();
    let panicked = std::panic::catch_unwind(|| {
        write_atomic_with(&target, |writer| {
            writer.write_all(b"half a file")?;
            panic!("the writer panicked");
        })
    });
    assert!(panicked.is_err());
    assert_eq!(std::fs::read(&target).unwrap(), b"old contents");
    assert_eq!(entries(dir.path()), ["out.png"]);

    let folder = dir.path().join("folder");
    let panicked = std::panic::catch_unwind(|| {
        let temp = AtomicDir::create(&folder).unwrap();
        temp.write_file("a.txt", b"a").unwrap();
        panic!("the folder writer panicked");
    });
    assert!(panicked.is_err());
    assert_eq!(entries(dir.path()), ["out.png"]);
}

#[test]
fn a_failed_rename_or_create_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    // A file cannot replace a folder that holds something.
    let target = dir.path().join("taken");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("keep.txt"), b"kept").unwrap();
    write_atomic(&target, b"new").unwrap_err();
    assert_eq!(entries(dir.path()), ["taken"]);
    assert_eq!(std::fs::read(target.join("keep.txt")).unwrap(), b"kept");
    // A folder that does not exist holds no temporary file either.
    let error = write_atomic(dir.path().join("no/such/folder.bvh"), b"new").unwrap_err();
    assert_eq!(error.kind(), io::ErrorKind::NotFound);
    assert_eq!(entries(dir.path()), ["taken"]);
    // A path without a file name is refused.
    let error = write_atomic("/", b"new").unwrap_err();
    assert_eq!(error.kind(), io::ErrorKind::InvalidInput);
}

#[test]
fn an_uncommitted_file_is_removed_when_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.gif");
    let mut file = AtomicFile::create(&target).unwrap();
    file.write_all(b"never committed").unwrap();
    file.flush().unwrap();
    assert!(file.temp_path().exists());
    drop(file);
    assert!(entries(dir.path()).is_empty());
}

#[test]
fn temporary_names_are_hidden_unique_and_beside_the_target() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.mp4");
    let files: Vec<AtomicFile> = (0..20)
        .map(|_| AtomicFile::create(&target).unwrap())
        .collect();
    let names: Vec<String> = files
        .iter()
        .map(|file| {
            assert_eq!(file.temp_path().parent(), Some(dir.path()));
            assert_eq!(file.target(), target);
            file.temp_path()
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let pid = std::process::id();
    for name in &names {
        assert!(name.starts_with(&format!(".out.mp4.{pid}.")), "{name}");
        assert!(name.ends_with(".tmp"), "{name}");
    }
    let mut unique = names.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), names.len());
    assert_eq!(entries(dir.path()).len(), names.len());

    let keeping = AtomicFile::create_keeping_extension(&target).unwrap();
    let name = keeping.temp_path().file_name().unwrap().to_string_lossy();
    assert!(
        name.starts_with(".out.mp4.") && name.ends_with(".tmp.mp4"),
        "{name}"
    );
    drop(keeping);
    drop(files);
    assert!(entries(dir.path()).is_empty());
}

#[test]
fn another_program_can_write_the_temporary_path() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("video.mp4");
    std::fs::write(&target, b"old").unwrap();
    let file = AtomicFile::create_keeping_extension(&target).unwrap();
    // As ffmpeg -y does: open the path, truncate, write.
    std::fs::write(file.temp_path(), b"written by another program").unwrap();
    file.commit().unwrap();
    assert_eq!(
        std::fs::read(&target).unwrap(),
        b"written by another program"
    );
    assert_eq!(entries(dir.path()), ["video.mp4"]);
}

#[test]
fn concurrent_writers_to_one_target_leave_one_whole_content() {
    const BYTES: usize = 1 << 20;
    const ROUNDS: usize = 20;
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("shared.npy");
    write_atomic(&target, vec![b'0'; BYTES]).unwrap();
    let done = std::sync::atomic::AtomicBool::new(false);
    std::thread::scope(|scope| {
        let writers: Vec<_> = [b'a', b'b']
            .into_iter()
            .map(|byte| {
                let target = &target;
                scope.spawn(move || {
                    for round in 0..ROUNDS {
                        // Alternately in one piece and streamed in small ones.
                        if round % 2 == 0 {
                            write_atomic(target, vec![byte; BYTES]).unwrap();
                        } else {
                            write_atomic_with(target, |writer| {
                                for _ in 0..BYTES / 1000 {
                                    writer.write_all(&[byte; 1000])?;
                                }
                                writer.write_all(&vec![byte; BYTES % 1000])
                            })
                            .unwrap();
                        }
                    }
                })
            })
            .collect();
        let reader = scope.spawn(|| {
            let mut reads = 0;
            while !done.load(std::sync::atomic::Ordering::Relaxed) {
                let bytes = std::fs::read(&target).unwrap();
                assert_eq!(bytes.len(), BYTES, "a torn file");
                assert!(bytes.iter().all(|&b| b == bytes[0]), "a mixed file");
                reads += 1;
            }
            reads
        });
        for writer in writers {
            writer.join().unwrap();
        }
        done.store(true, std::sync::atomic::Ordering::Relaxed);
        assert!(reader.join().unwrap() > 0);
    });
    let bytes = std::fs::read(&target).unwrap();
    assert_eq!(bytes.len(), BYTES);
    assert!(bytes == vec![b'a'; BYTES] || bytes == vec![b'b'; BYTES]);
    assert_eq!(entries(dir.path()), ["shared.npy"]);
}

#[test]
fn a_folder_is_replaced_whole() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("library");
    // New.
    let folder = AtomicDir::create(&target).unwrap();
    assert!(
        folder
            .path()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .starts_with(".library.")
    );
    folder.write_file("library.json", b"{}").unwrap();
    folder
        .write_file("snapshots/one/weights.bpk", b"w1")
        .unwrap();
    // Written by a library that only takes a path.
    std::fs::write(folder.path().join("by-path.bin"), b"p").unwrap();
    folder.commit().unwrap();
    assert_eq!(
        entries(&target),
        ["by-path.bin", "library.json", "snapshots"]
    );
    assert_eq!(entries(dir.path()), ["library"]);

    // Replaced: nothing of the old folder is left, inside or beside it.
    let folder = AtomicDir::create(&target).unwrap();
    let mut file = folder.create_file("root.npy").unwrap();
    file.write_all(b"streamed").unwrap();
    drop(file);
    folder.commit().unwrap();
    assert_eq!(entries(&target), ["root.npy"]);
    assert_eq!(std::fs::read(target.join("root.npy")).unwrap(), b"streamed");
    assert_eq!(entries(dir.path()), ["library"]);

    // A file in the way is replaced too.
    let file_target = dir.path().join("was-a-file");
    std::fs::write(&file_target, b"file").unwrap();
    let folder = AtomicDir::create(&file_target).unwrap();
    folder.write_file("x", b"x").unwrap();
    folder.commit().unwrap();
    assert_eq!(entries(&file_target), ["x"]);
    assert_eq!(entries(dir.path()), ["library", "was-a-file"]);
}

#[test]
fn commit_new_refuses_an_existing_folder_and_cleans_up() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("step-1");
    let folder = AtomicDir::create(&target).unwrap();
    folder.write_file("a.txt", b"first").unwrap();
    folder.commit_new().unwrap();

    let folder = AtomicDir::create(&target).unwrap();
    folder.write_file("a.txt", b"second").unwrap();
    let error = folder.commit_new().unwrap_err();
    assert_eq!(error.kind(), io::ErrorKind::AlreadyExists);
    assert_eq!(std::fs::read(target.join("a.txt")).unwrap(), b"first");
    assert_eq!(entries(dir.path()), ["step-1"]);
}

#[test]
fn a_folder_refuses_paths_outside_it_and_existing_files() {
    let dir = tempfile::tempdir().unwrap();
    let folder = AtomicDir::create(dir.path().join("f")).unwrap();
    for outside in ["../escape", "/abs", "", "a/../../b"] {
        let error = folder.write_file(outside, b"x").unwrap_err();
        assert_eq!(error.kind(), io::ErrorKind::InvalidInput, "{outside}");
    }
    folder.write_file("once", b"x").unwrap();
    let error = folder.write_file("once", b"y").unwrap_err();
    assert_eq!(error.kind(), io::ErrorKind::AlreadyExists);
    let temp: PathBuf = folder.path().to_path_buf();
    drop(folder);
    assert!(!temp.exists());
    assert!(entries(dir.path()).is_empty());
}

#[test]
fn the_sync_helpers_name_missing_paths() {
    let dir = tempfile::tempdir().unwrap();
    atomic_file::sync_dir(dir.path()).unwrap();
    let file = dir.path().join("f");
    std::fs::write(&file, b"x").unwrap();
    atomic_file::sync_file(&file).unwrap();
    let error = atomic_file::sync_file(dir.path().join("missing")).unwrap_err();
    assert_eq!(error.kind(), io::ErrorKind::NotFound);
}

/// A FIFO made with `mkfifo` in `dir`.
#[cfg(unix)]
fn fifo(dir: &Path, name: &str) -> PathBuf {
    let path = dir.join(name);
    let status = std::process::Command::new("mkfifo")
        .arg(&path)
        .status()
        .unwrap();
    assert!(status.success());
    path
}

#[cfg(unix)]
fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(path)
        .unwrap()
        .file_type()
        .is_fifo()
}

/// Reads the FIFO `path` to its end on a thread of its own (it waits for a writer).
#[cfg(unix)]
fn read_fifo(path: &Path) -> std::thread::JoinHandle<Vec<u8>> {
    let path = path.to_path_buf();
    std::thread::spawn(move || std::fs::read(path).unwrap())
}

#[cfg(unix)]
#[test]
fn a_fifo_is_written_into_and_stays_a_fifo() {
    let dir = tempfile::tempdir().unwrap();
    let pipe = fifo(dir.path(), "out.bvh");
    let reader = read_fifo(&pipe);
    write_atomic_with(&pipe, |writer| writer.write_all(b"streamed")).unwrap();
    // Checked before waiting for the reader: a FIFO replaced by a file would keep it waiting.
    assert!(is_fifo(&pipe), "the FIFO was replaced");
    assert_eq!(reader.join().unwrap(), b"streamed");
    assert_eq!(entries(dir.path()), ["out.bvh"]);
}

#[cfg(unix)]
#[test]
fn a_program_writing_the_temporary_path_of_a_fifo_target_is_staged_and_copied() {
    let dir = tempfile::tempdir().unwrap();
    let pipe = fifo(dir.path(), "video.mp4");
    let reader = read_fifo(&pipe);
    let file = AtomicFile::create_keeping_extension(&pipe).unwrap();
    assert!(file.is_stream());
    let staged = file.temp_path().to_path_buf();
    assert_eq!(staged.parent(), Some(std::env::temp_dir().as_path()));
    assert!(staged.to_string_lossy().ends_with(".tmp.mp4"), "{staged:?}");
    // As ffmpeg does: it seeks in a regular file, then the bytes go into the stream.
    std::fs::write(&staged, b"written by another program").unwrap();
    file.commit().unwrap();
    assert!(is_fifo(&pipe));
    assert_eq!(reader.join().unwrap(), b"written by another program");
    assert!(!staged.exists());
    assert_eq!(entries(dir.path()), ["video.mp4"]);
}

#[cfg(unix)]
#[test]
fn a_character_device_is_written_into_never_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    // A null device of our own (`mknod NAME c 1 3`, as /dev/null), which needs root.
    let device = dir.path().join("null");
    let made = std::process::Command::new("mknod")
        .arg(&device)
        .args(["c", "1", "3"])
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|status| status.success());
    if !made {
        eprintln!("skipped: mknod needs root (run as root to test a device node)");
        return;
    }
    write_atomic(&device, b"into the void").unwrap();
    let kind = std::fs::symlink_metadata(&device).unwrap().file_type();
    assert!(kind.is_char_device(), "the device became {kind:?}");
    assert_eq!(std::fs::read(&device).unwrap(), b"");
    assert_eq!(entries(dir.path()), ["null"]);
}

const CHILD_STDOUT: &str = "ATOMIC_FILE_TEST_CHILD_STDOUT";

/// Not a test of its own: writes to the file its parent names (a name of its standard output).
#[test]
#[ignore = "run in a child process by the standard output test"]
fn child_writes_its_standard_output() {
    if let Some(path) = std::env::var_os(CHILD_STDOUT) {
        assert!(atomic_file::is_standard_output(&path));
        write_atomic(&path, b"<<through the descriptor>>").unwrap();
    }
}

#[cfg(unix)]
#[test]
fn names_of_the_standard_output_are_written_through_it() {
    for name in ["/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"] {
        if !Path::new(name).exists() {
            eprintln!("skipped {name}: this system has no such name");
            continue;
        }
        let output = std::process::Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "child_writes_its_standard_output", "--ignored"])
            .args(["--quiet", "--test-threads=1"])
            .env(CHILD_STDOUT, name)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(output.status.success(), "{name}: {stdout}");
        assert!(
            stdout.contains("<<through the descriptor>>"),
            "{name}: {stdout}"
        );
        assert!(
            stdout.contains("1 passed"),
            "{name}: the child ran no test: {stdout}"
        );
    }
}

#[test]
fn a_folder_or_a_socket_is_refused_saying_what_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("empty");
    std::fs::create_dir(&folder).unwrap();
    let error = write_atomic(&folder, b"x").unwrap_err();
    assert!(error.to_string().contains("a folder"), "{error}");
    assert!(folder.is_dir());
    #[cfg(unix)]
    {
        let socket = dir.path().join("socket");
        let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
        let error = write_atomic(&socket, b"x").unwrap_err();
        assert!(error.to_string().contains("a socket"), "{error}");
        use std::os::unix::fs::FileTypeExt;
        assert!(
            std::fs::symlink_metadata(&socket)
                .unwrap()
                .file_type()
                .is_socket()
        );
    }
    assert_eq!(entries(dir.path()).len(), if cfg!(unix) { 2 } else { 1 });
}

/// The id of a process that has ended.
#[cfg(unix)]
fn ended_process() -> u32 {
    let mut child = std::process::Command::new("true").spawn().unwrap();
    child.wait().unwrap();
    child.id()
}

#[cfg(unix)]
#[test]
fn temporary_files_of_killed_writers_are_removed_by_the_next_write() {
    use std::os::fd::AsRawFd;
    let dir = tempfile::tempdir().unwrap();
    let dead = ended_process();
    let stale = [
        format!(".o.gif.{dead}.0.1f2e3d4c.tmp"),
        format!(".o.gif.{dead}.3.0badf00d.tmp.gif"),
    ];
    for name in &stale {
        std::fs::write(dir.path().join(name), b"26 MB of a killed render").unwrap();
    }
    // Kept: a live writer's (this process's, another running process's), one whose lock is
    // held (a writer in another PID namespace), and names that are not temporary files of
    // `o.gif`.
    let mut running = std::process::Command::new("sleep")
        .arg("60")
        .spawn()
        .unwrap();
    let kept = [
        format!(".o.gif.{}.0.1f2e3d4c.tmp", std::process::id()),
        format!(".o.gif.{}.0.1f2e3d4c.tmp", running.id()),
        format!(".o.gif.{dead}.1.00000000.tmp"),
        format!(".o.gif.{dead}.0.1f2e3d4c.old"),
        format!(".other.gif.{dead}.0.1f2e3d4c.tmp"),
        "o.gif.keep".to_string(),
    ];
    for name in &kept {
        std::fs::write(dir.path().join(name), b"kept").unwrap();
    }
    let locked = std::fs::File::open(dir.path().join(&kept[2])).unwrap();
    // SAFETY: flock only reads the descriptor, which `locked` keeps open.
    assert_eq!(
        unsafe { libc::flock(locked.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) },
        0
    );
    write_atomic(dir.path().join("o.gif"), b"new").unwrap();
    running.kill().unwrap();
    running.wait().unwrap();
    let mut expected: Vec<String> = kept.to_vec();
    expected.push("o.gif".into());
    expected.sort();
    assert_eq!(entries(dir.path()), expected);
    drop(locked);
}

#[test]
fn a_locked_folder_refuses_a_second_lock_until_released() {
    let dir = tempfile::tempdir().unwrap();
    let first = atomic_file::FolderLock::try_lock(dir.path()).unwrap();
    if cfg!(unix) {
        let error = atomic_file::FolderLock::try_lock(dir.path()).unwrap_err();
        assert_eq!(error.kind(), io::ErrorKind::WouldBlock);
        assert!(error.to_string().contains("another process"), "{error}");
    }
    drop(first);
    let _again = atomic_file::FolderLock::try_lock(dir.path()).unwrap();
    // Nothing is written into the folder.
    assert!(entries(dir.path()).is_empty());
    let file = dir.path().join("file");
    std::fs::write(&file, b"x").unwrap();
    let error = atomic_file::FolderLock::try_lock(&file).unwrap_err();
    assert_eq!(error.kind(), io::ErrorKind::NotADirectory);
}
