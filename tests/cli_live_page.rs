//! `choreo live --serve` end to end: headless Chromium (crates/render/tests/js/live_page.mjs,
//! through playwright-core) watches the page for 20 s while a generated song plays in real
//! time, and the server, asked by hand over TCP, answers its page and its WebSocket only and
//! caps its clients.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use audio_features::synthetic::{Groove, SongSpec, synthesize};
use test_support::drawing::{figure_box, read_png};
use test_support::{have_program, in_ci};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");
const SCRIPTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/crates/render/tests/js");

/// A backbeat at 116 bpm, `seconds` long, as a WAV in `dir`.
fn backbeat(dir: &Path, seconds: f64) -> std::path::PathBuf {
    let song = dir.join("backbeat.wav");
    let synthetic = synthesize(&SongSpec::steady(Groove::Backbeat, 116.0, seconds), 22_050);
    test_support::write_wav_f32(&song, synthetic.sample_rate, 1, &synthetic.samples);
    song
}

/// `choreo live SONG --simulate --serve` on a free loopback port with `extra` arguments, and
/// the address it says it serves at.
fn serve(song: &Path, extra: &[&str]) -> (Child, String) {
    let mut child = Command::new(CHOREO)
        .args(["live", "--simulate", "--serve", "--listen", "127.0.0.1:0"])
        .args(extra)
        .arg(song)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    stderr.read_line(&mut line).unwrap();
    let address = line
        .trim()
        .strip_prefix("serving the live dance at http://")
        .and_then(|rest| rest.strip_suffix('/'))
        .unwrap_or_else(|| panic!("no address in {line:?}"))
        .to_string();
    // The rest of its standard error is read as it comes, so that the pipe never fills.
    std::thread::spawn(move || std::io::copy(&mut stderr, &mut std::io::sink()));
    (child, address)
}

/// One HTTP/1.1 request to `address`, and the answer's status code.
fn status_of(address: &str, request: &str) -> u16 {
    let mut stream = TcpStream::connect(address).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    stream.write_all(request.as_bytes()).unwrap();
    let mut head = [0u8; 12];
    stream.read_exact(&mut head).unwrap();
    let text = String::from_utf8_lossy(&head);
    text[9..12].parse().unwrap_or_else(|_| panic!("{text:?}"))
}

/// A WebSocket handshake for the frames, kept open while the stream lives.
fn open_socket(address: &str) -> (u16, TcpStream) {
    let mut stream = TcpStream::connect(address).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    write!(
        stream,
        "GET /frames HTTP/1.1\r\nHost: {address}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"
    )
    .unwrap();
    let mut head = [0u8; 12];
    stream.read_exact(&mut head).unwrap();
    let status = String::from_utf8_lossy(&head)[9..12].parse().unwrap();
    (status, stream)
}

#[test]
fn the_server_answers_its_page_and_socket_only_and_caps_its_clients() {
    let dir = tempfile::tempdir().unwrap();
    let song = backbeat(dir.path(), 30.0);
    let (mut child, address) = serve(&song, &["--max-clients", "1"]);
    let get = |path: &str| {
        status_of(
            &address,
            &format!("GET {path} HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\n\r\n"),
        )
    };
    assert_eq!(get("/"), 200);
    // Nothing but the page: no file of the machine, however the path is spelt.
    for path in [
        "/../../etc/passwd",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/index.html",
        "//etc/passwd",
    ] {
        assert_eq!(get(path), 404, "{path}");
    }
    // The frames' path is a WebSocket, not a page.
    assert_eq!(get("/frames"), 400);
    // One client at most here: the second is turned away while the first watches.
    let (first, _kept) = open_socket(&address);
    assert_eq!(first, 101);
    let (second, _) = open_socket(&address);
    assert_eq!(second, 503);
    // Garbage that is not HTTP gets an error, and the server goes on.
    assert_eq!(status_of(&address, "\u{1}\u{2} nonsense\r\n\r\n"), 400);
    assert_eq!(get("/"), 200);
    child.kill().unwrap();
    child.wait().unwrap();
}

#[test]
fn a_browser_sees_the_live_dancer_at_the_frame_rate() {
    let test = "a_browser_sees_the_live_dancer_at_the_frame_rate";
    if !have_program("node", test) || !have_program("chromium", test) {
        return;
    }
    if !Path::new(SCRIPTS)
        .join("node_modules/playwright-core")
        .is_dir()
    {
        assert!(!in_ci(), "{test}: run `npm ci` in {SCRIPTS}");
        eprintln!("skipped: {test}: playwright-core is not installed (run `npm ci` in {SCRIPTS})");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // Long enough for the page to open, watch 20 s and take its picture while it plays.
    let song = backbeat(dir.path(), 45.0);
    let (mut child, address) = serve(&song, &[]);
    let output = Command::new("node")
        .arg(Path::new(SCRIPTS).join("live_page.mjs"))
        .arg(format!("http://{address}/"))
        .arg("20")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "live_page.mjs failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(report["errors"], serde_json::json!([]), "console errors");
    let seconds = report["seconds"].as_f64().unwrap();
    let frames = report["frames"].as_f64().unwrap();
    assert!(seconds >= 20.0, "{report}");
    assert!(frames / seconds >= 25.0, "{frames} frames in {seconds} s");
    assert!(
        report["longestGapMs"].as_f64().unwrap() <= 200.0,
        "{report}"
    );
    assert_eq!(report["ended"], false, "{report}");
    // A second page saw frames too and left; garbage from a client changed nothing for it
    // (it kept its socket and its frames).
    assert!(report["secondFrames"].as_u64().unwrap() > 0, "{report}");
    assert!(
        report["garbage"]["received"].as_u64().unwrap() > 10,
        "{report}"
    );
    assert_eq!(report["garbage"]["openAfterGarbage"], true, "{report}");

    let picture = read_png(&dir.path().join("live.png"));
    let (x0, y0, x1, y1) =
        figure_box(picture.width(), picture.data()).expect("the figure is drawn");
    // A whole figure, upright, inside the canvas.
    let (width, height) = (x1 - x0, y1 - y0);
    assert!(
        height > picture.height() / 4 && height > width / 2,
        "{width}x{height}"
    );
    assert!(y1 < picture.height() - 2 && y0 > 2, "{y0}..{y1}");
    child.kill().unwrap();
    child.wait().unwrap();
}
