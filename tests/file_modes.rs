//! Output files follow the umask as any Unix tool's do (0666 less the umask), whichever stage
//! writes them and whatever the format.
#![cfg(unix)]

use std::os::unix::fs::PermissionsExt;
use std::process::Command;

const NACA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/2d/naca2412.dat");

/// Runs `bl-normals NACA -o out` under `umask` in a shell and returns the output's mode bits.
fn mode_of_output(umask: &str, name: &str) -> u32 {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(name);
    let status = Command::new("sh")
        .arg("-c")
        .arg(format!("umask {umask} && exec \"$0\" -q \"$1\" -o \"$2\""))
        .arg(env!("CARGO_BIN_EXE_bl-normals"))
        .arg(NACA)
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    std::fs::metadata(&out).unwrap().permissions().mode() & 0o777
}

#[test]
fn outputs_are_created_with_the_umask_mode() {
    assert_eq!(mode_of_output("022", "front.vtu"), 0o644);
    assert_eq!(mode_of_output("002", "front.vtk"), 0o664);
    assert_eq!(mode_of_output("077", "front.vtu"), 0o600);
}
