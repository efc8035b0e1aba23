//! Interrupted runs (issue 7): a stage killed (SIGKILL) at any moment while writing with `-o`
//! leaves the previous file intact or the complete new one, never a partial file. Outputs go to a
//! temporary file beside the target and are renamed (bin/common/mod.rs `write_atomically`).
//!
//! bl-iterate and bl-fill run on IMR into a directory that holds a previous result; each is killed
//! after delays spread over its measured run time, and six times the moment its temporary output
//! file appears (mid-write). After each kill the output must be byte-identical to the old file or
//! to a complete run. A SIGKILL cannot clean up the temporary file (`.blmesh-*.tmp` beside the
//! output): the test counts those and reports them, it does not fail on them.

mod support_random;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;
use support_random::*;

#[derive(Default)]
struct Outcome {
    kept_old: usize,
    complete_new: usize,
    /// Kills that came while the temporary output file existed (mid-write or before the rename).
    during_write: usize,
    leftover_temp_files: usize,
}

fn temp_files(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with(".blmesh-"))
        .collect()
}

/// Kills `stage args -o OUT` (OUT holding `previous`) at delays over its run time, and — the
/// moment that matters — as soon as its temporary output file appears; checks OUT after each.
fn kill_at_many_points(bin: &str, args: &[&str], previous: &[u8], dir: &Path) -> Outcome {
    let out = dir.join("result.vtu");
    let spawn = |out: &Path| Command::new(bin).args(args).arg("-q").arg("-o").arg(out).stderr(Stdio::null()).spawn().unwrap();
    // A complete run: its duration and its file.
    let complete_dir = tempfile::tempdir().unwrap();
    let complete = complete_dir.path().join("complete.vtu");
    let start = Instant::now();
    assert!(spawn(&complete).wait().unwrap().success(), "{bin} {args:?} failed");
    let duration = start.elapsed();
    let new = std::fs::read(&complete).unwrap();
    assert_ne!(new, previous, "the old and the new file must differ for the test to mean something");
    read_mesh(&complete);

    let mut outcome = Outcome::default();
    let check = |outcome: &mut Outcome, when: &str| {
        let now = std::fs::read(&out).expect("the output file vanished");
        if now == previous {
            outcome.kept_old += 1;
        } else if now == new {
            outcome.complete_new += 1;
            read_mesh(&out);
        } else {
            panic!("{bin} killed {when}: {} holds {} bytes, neither the old ({}) nor the complete new ({}) file", out.display(), now.len(), previous.len(), new.len());
        }
        // Temporary files a SIGKILL left (nothing can remove them): counted, then cleared.
        for t in temp_files(dir) {
            outcome.leftover_temp_files += 1;
            std::fs::remove_file(t).unwrap();
        }
    };
    // Kills spread over the run (before, around and after the write).
    for f in [0.1, 0.5, 0.9, 1.0] {
        std::fs::write(&out, previous).unwrap();
        let mut child = spawn(&out);
        std::thread::sleep(duration.mul_f64(f));
        let _ = child.kill(); // SIGKILL; an error means it had already exited
        child.wait().unwrap();
        check(&mut outcome, &format!("at {f} × {duration:?}"));
    }
    // Kills while the temporary file exists: poll for it, kill at once.
    for attempt in 0..6 {
        std::fs::write(&out, previous).unwrap();
        let mut child = spawn(&out);
        loop {
            if !temp_files(dir).is_empty() {
                let _ = child.kill();
                outcome.during_write += 1;
                break;
            }
            if child.try_wait().unwrap().is_some() {
                break; // the write and rename happened between two polls
            }
            std::thread::yield_now();
        }
        child.wait().unwrap();
        check(&mut outcome, &format!("while writing (attempt {attempt})"));
    }
    eprintln!(
        "{bin}: run {duration:?}; 10 kills: {} kept the old file, {} found the complete new one; {} came while the temporary file existed, {} left it behind",
        outcome.kept_old, outcome.complete_new, outcome.during_write, outcome.leftover_temp_files
    );
    outcome
}

/// IMR up to bl-retain, once.
fn imr_stages(dir: &Path) -> Vec<PathBuf> {
    let input = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/2d/IMR.wrl");
    let p = ChainParams { first_height: 0.01, growth: 1.15, layers: 29, max_iterations: 10, threads: None };
    run_chain(&input, dir, &p).unwrap_or_else(|e| panic!("IMR: {e}"))
}

#[test]
fn killed_stages_leave_the_old_or_the_complete_file() {
    let stages_dir = tempfile::tempdir().unwrap();
    let files = imr_stages(stages_dir.path());
    let file = |name: &str| files.iter().find(|f| f.ends_with(name)).unwrap().to_str().unwrap().to_string();

    // bl-iterate: the previous result is an older iterate output (fewer iterations).
    let work = tempfile::tempdir().unwrap();
    let old = std::fs::read(file("airmesh.vtu")).unwrap();
    let airmesh = file("airmesh.vtu");
    let it = kill_at_many_points(env!("CARGO_BIN_EXE_bl-iterate"), &[&airmesh, "--max-iterations", "10"], &old, work.path());
    assert!(it.kept_old > 0, "no kill landed before the write");
    assert!(it.during_write > 0, "no kill landed while the temporary file existed");

    // bl-fill: the previous result is the retained mesh.
    let work = tempfile::tempdir().unwrap();
    let old = std::fs::read(file("retained.vtu")).unwrap();
    let retained = file("retained.vtu");
    let fill = kill_at_many_points(env!("CARGO_BIN_EXE_bl-fill"), &[&retained], &old, work.path());
    assert_eq!(fill.kept_old + fill.complete_new, 10);
}
