//! Interrupted runs (issue 7): a stage killed (SIGKILL) at any moment while writing with `-o`
//! leaves the previous file intact or the complete new one, never a partial file. Outputs go to a
//! temporary file beside the target and are renamed (bin/common/mod.rs `write_atomically`).
//!
//! bl-iterate and bl-fill run on IMR into a directory that holds a previous result; each is killed
//! after a delay spread over its whole measured run time, densest near the end where the write
//! happens. After each kill the output must be byte-identical to the old file or to a complete run.

mod support_random;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;
use support_random::*;

struct Outcome {
    kept_old: usize,
    complete_new: usize,
    leftover_temp_files: usize,
}

/// Kills `stage args -o OUT` at delays over its run time; checks OUT after each kill.
fn kill_at_many_points(bin: &str, args: &[&str], previous: &[u8], dir: &Path) -> Outcome {
    let out = dir.join("result.vtu");
    let run = |out: &Path| Command::new(bin).args(args).arg("-q").arg("-o").arg(out).stderr(Stdio::null()).spawn().unwrap();
    // A complete run: its duration and its file.
    let complete = dir.join("complete.vtu");
    let start = Instant::now();
    assert!(run(&complete).wait().unwrap().success(), "{bin} {args:?} failed");
    let duration = start.elapsed();
    let new = std::fs::read(&complete).unwrap();
    assert_ne!(new, previous, "the old and the new file must differ for the test to mean something");
    read_mesh(&complete);

    let fractions = [0.05, 0.2, 0.4, 0.6, 0.8, 0.9, 0.95, 0.97, 0.98, 0.99, 1.0, 1.01, 1.03, 1.1];
    let mut outcome = Outcome { kept_old: 0, complete_new: 0, leftover_temp_files: 0 };
    for f in fractions {
        std::fs::write(&out, previous).unwrap();
        let mut child = run(&out);
        std::thread::sleep(duration.mul_f64(f));
        let _ = child.kill(); // SIGKILL; an error means it had already exited
        child.wait().unwrap();
        let now = std::fs::read(&out).expect("the output file vanished");
        if now == previous {
            outcome.kept_old += 1;
        } else if now == new {
            outcome.complete_new += 1;
            read_mesh(&out);
        } else {
            panic!("{bin} killed at {f} × {duration:?}: {} holds {} bytes, neither the old ({}) nor the complete new ({}) file", out.display(), now.len(), previous.len(), new.len());
        }
        // Temporary files a SIGKILL left (nothing can remove them): counted, then cleared.
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.file_name().unwrap().to_string_lossy().starts_with(".blmesh-") {
                outcome.leftover_temp_files += 1;
                std::fs::remove_file(path).unwrap();
            }
        }
    }
    eprintln!(
        "{bin}: run {duration:?}; {} kills kept the old file, {} found the complete new one, {} left a temporary file",
        outcome.kept_old, outcome.complete_new, outcome.leftover_temp_files
    );
    outcome
}

/// IMR up to bl-retain, once.
fn imr_stages(dir: &Path) -> Vec<PathBuf> {
    let input = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/2d/IMR.wrl");
    let p = ChainParams { first_height: 0.01, growth: 1.15, layers: 29, max_iterations: 40, threads: None };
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
    let it = kill_at_many_points(env!("CARGO_BIN_EXE_bl-iterate"), &[&airmesh, "--max-iterations", "40"], &old, work.path());
    assert!(it.kept_old > 0, "no kill landed before the write");

    // bl-fill: the previous result is the retained mesh.
    let work = tempfile::tempdir().unwrap();
    let old = std::fs::read(file("retained.vtu")).unwrap();
    let retained = file("retained.vtu");
    let fill = kill_at_many_points(env!("CARGO_BIN_EXE_bl-fill"), &[&retained], &old, work.path());
    assert!(fill.kept_old + fill.complete_new == 14);
}
