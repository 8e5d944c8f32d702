//! `trp teleop` in a real pseudo-terminal: quitting by key or by signal restores the terminal
//! and saves the recording (issue 14, rows 3 and 4).

use crate::support::root;
use portable_pty::{native_pty_system, CommandBuilder, PtySize};
use std::io::{Read, Write};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const WORLD: &str = "examples/worlds/cluttered.yaml";
/// Show the cursor; leave the alternate screen: what a restored terminal receives last.
const SHOW_CURSOR: &str = "\x1b[?25h";
const LEAVE_ALTERNATE_SCREEN: &str = "\x1b[?1049l";

struct Teleop {
    child: Box<dyn portable_pty::Child + Send + Sync>,
    writer: Box<dyn Write + Send>,
    screen: mpsc::Receiver<Vec<u8>>,
    seen: Vec<u8>,
}

impl Teleop {
    fn start(out: &std::path::Path, rows: u16, cols: u16) -> Teleop {
        let pair = native_pty_system()
            .openpty(PtySize {
                rows,
                cols,
                pixel_width: 0,
                pixel_height: 0,
            })
            .expect("open a pty");
        let mut cmd = CommandBuilder::new(env!("CARGO_BIN_EXE_trp"));
        cmd.args(["teleop", "--world", WORLD, "--seed", "3", "-o"]);
        cmd.arg(out);
        cmd.cwd(root());
        cmd.env("TERM", "xterm-256color");
        let child = pair.slave.spawn_command(cmd).expect("spawn trp teleop");
        drop(pair.slave);
        let mut reader = pair.master.try_clone_reader().expect("pty reader");
        let writer = pair.master.take_writer().expect("pty writer");
        let (tx, screen) = mpsc::channel();
        std::thread::spawn(move || {
            let _master = pair.master;
            let mut buf = [0u8; 8192];
            while let Ok(n) = reader.read(&mut buf) {
                if n == 0 || tx.send(buf[..n].to_vec()).is_err() {
                    break;
                }
            }
        });
        Teleop {
            child,
            writer,
            screen,
            seen: Vec::new(),
        }
    }

    /// Read the screen until `needle` appears (or fail after 60 s).
    fn wait_for(&mut self, needle: &str) {
        let deadline = Instant::now() + Duration::from_secs(60);
        while !String::from_utf8_lossy(&self.seen).contains(needle) {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.screen.recv_timeout(left) {
                Ok(bytes) => self.seen.extend(bytes),
                Err(_) => panic!(
                    "{needle:?} never appeared; the screen so far ends:\n{}",
                    tail(&self.seen)
                ),
            }
        }
    }

    /// Wait for the process to end and return its exit code and everything it drew.
    fn finish(mut self) -> (u32, String) {
        let status = self.child.wait().expect("wait for trp teleop");
        while let Ok(bytes) = self.screen.recv_timeout(Duration::from_millis(500)) {
            self.seen.extend(bytes);
        }
        (
            status.exit_code(),
            String::from_utf8_lossy(&self.seen).into_owned(),
        )
    }
}

/// The last bytes drawn, for failure messages (a whole session is megabytes of escapes).
fn tail(screen: &[u8]) -> String {
    String::from_utf8_lossy(&screen[screen.len().saturating_sub(600)..]).into_owned()
}

/// Wait until the recording in `dir` (the temporary file beside `-o`) holds a tick.
fn wait_for_a_tick(dir: &std::path::Path) {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let recorded = std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .any(|e| std::fs::read_to_string(e.path()).is_ok_and(|t| t.contains('\n')));
        if recorded {
            return;
        }
        assert!(Instant::now() < deadline, "no tick recorded in 60 s");
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn lines(path: &std::path::Path) -> usize {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{} not written: {e}", path.display()))
        .lines()
        .count()
}

fn assert_restored(screen: &str) {
    let after = |needle: &str| screen.rfind(needle);
    assert!(
        after(SHOW_CURSOR).is_some() && after(LEAVE_ALTERNATE_SCREEN).is_some(),
        "the terminal was not restored:\n{}",
        tail(screen.as_bytes())
    );
}

#[test]
fn sigterm_restores_the_terminal_and_saves_the_trace() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo.jsonl");
    let mut teleop = Teleop::start(&out, 30, 100);
    teleop.wait_for("teleop");
    // A tick in, then a kill as a service manager would send it.
    wait_for_a_tick(dir.path());
    let pid = teleop.child.process_id().expect("a pid") as i32;
    let kill = std::process::Command::new("kill")
        .args(["-TERM", &pid.to_string()])
        .status()
        .expect("run kill");
    assert!(kill.success());
    let (code, screen) = teleop.finish();
    assert_eq!(
        code,
        128 + 15,
        "exit code for SIGTERM; screen:\n{}",
        tail(screen.as_bytes())
    );
    assert_restored(&screen);
    assert!(lines(&out) >= 1, "the ticks recorded are saved to -o");
    assert!(
        screen.contains("interrupted by SIGTERM: the recording is saved"),
        "{}",
        tail(screen.as_bytes())
    );
    // Nothing left behind in the output's folder but the trace itself.
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(left.len(), 1, "{left:?}");
}

#[test]
fn ctrl_c_quits_and_saves_like_q() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo.jsonl");
    let mut teleop = Teleop::start(&out, 30, 100);
    teleop.wait_for("teleop");
    wait_for_a_tick(dir.path());
    teleop.writer.write_all(b"\x03").unwrap();
    teleop.writer.flush().unwrap();
    let (code, screen) = teleop.finish();
    assert_eq!(code, 0, "{}", tail(screen.as_bytes()));
    assert_restored(&screen);
    assert!(lines(&out) >= 1);
}

#[test]
fn q_is_answered_on_a_huge_terminal() {
    // 3000 columns by 1000 rows: the view is capped, so the first frame is drawn and the key
    // read without the seconds-long frames of an uncapped canvas.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo.jsonl");
    let mut teleop = Teleop::start(&out, 1000, 3000);
    teleop.wait_for("teleop");
    wait_for_a_tick(dir.path());
    teleop.writer.write_all(b"q").unwrap();
    teleop.writer.flush().unwrap();
    let (code, screen) = teleop.finish();
    assert_eq!(code, 0, "{}", tail(screen.as_bytes()));
    assert!(lines(&out) >= 1);
}
