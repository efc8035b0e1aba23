//! Fuzz target: the .glb reader, then the checks of blmesh_fuzz::check_bytes (never a panic).
#![no_main]

use blmesh_formats::Format;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| blmesh_fuzz::check_bytes(data, Format::Glb));
