//! Usage errors of every stage binary are one line `bl-X: what is wrong` with exit 2 (clap's own
//! report spans several lines); --help and --version still work.

mod support;

use support::run;

const BINARIES: [(&str, &str); 8] = [
    ("bl-normals", env!("CARGO_BIN_EXE_bl-normals")),
    ("bl-initial", env!("CARGO_BIN_EXE_bl-initial")),
    ("bl-target", env!("CARGO_BIN_EXE_bl-target")),
    ("bl-airmesh", env!("CARGO_BIN_EXE_bl-airmesh")),
    ("bl-iterate", env!("CARGO_BIN_EXE_bl-iterate")),
    ("bl-retain", env!("CARGO_BIN_EXE_bl-retain")),
    ("bl-fill", env!("CARGO_BIN_EXE_bl-fill")),
    ("bl-quality", env!("CARGO_BIN_EXE_bl-quality")),
];

#[test]
fn an_unknown_flag_is_one_line_and_exit_2() {
    for (name, bin) in BINARIES {
        let out = run(bin, &["--no-such-flag"]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        assert!(err.starts_with(&format!("{name}: ")) && err.contains("--no-such-flag"), "{name}: {err}");
        assert!(out.stdout.is_empty(), "{name}");
    }
}

#[test]
fn an_unparsable_value_is_one_line_and_exit_2() {
    let out = run(env!("CARGO_BIN_EXE_bl-initial"), &["--layers=-3", "x.vtu"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("bl-initial: ") && err.contains("--layers"), "{err}");
}

#[test]
fn help_and_version_exit_0() {
    for (name, bin) in BINARIES {
        let help = run(bin, &["--help"]);
        assert_eq!(help.status.code(), Some(0), "{name}");
        assert!(String::from_utf8_lossy(&help.stdout).contains("Usage:"), "{name}");
        let version = run(bin, &["--version"]);
        assert_eq!(version.status.code(), Some(0), "{name}");
        assert!(String::from_utf8_lossy(&version.stdout).starts_with(name), "{name}");
    }
}
