//! What every fuzz target checks (issue 7), shared by the cargo-fuzz targets (fuzz_targets/) and
//! the stable smoke harness (tests/fuzz_smoke.rs of the main crate includes this file).
//!
//! For any bytes: `blmesh_formats::read` returns Ok or Err, never panics. When it returns a mesh,
//! `Mesh::validate` and (for wall inputs) `orient::orient_walls` must not panic either, and a mesh
//! that validates must survive a round trip through the intermediate format: written as .vtu and
//! read back, it has the same points and cells.
//!
//! `mutate` is the smoke harness's deterministic stand-in for libFuzzer's mutations: bit flips,
//! byte overwrites with interesting values, truncations, insertions, chunk duplication and splices
//! with another corpus file, driven by a SplitMix64 stream.

use blmesh_formats::{orient, read, write, Format, Mesh};

/// Reads `data` as `format` and checks what follows; panics only on a bug.
pub fn check_bytes(data: &[u8], format: Format) {
    let Ok(mesh) = read(data, format) else { return };
    check_mesh(&mesh);
    if is_wall_input(format) || matches!(format, Format::Vtu | Format::Vtk) {
        let mut walls = mesh.clone();
        if orient::orient_walls(&mut walls).is_ok() {
            check_mesh(&walls);
        }
    }
}

fn is_wall_input(format: Format) -> bool {
    matches!(format, Format::Wrl | Format::Poly | Format::Dat | Format::Stl | Format::Obj | Format::Gltf | Format::Glb)
}

/// A mesh that validates round-trips through .vtu; one that does not must still not panic.
fn check_mesh(mesh: &Mesh) {
    if mesh.validate().is_err() {
        return;
    }
    let bytes = write(mesh, Format::Vtu).unwrap_or_else(|e| panic!("a valid mesh cannot be written as .vtu: {e}"));
    let back = read(&bytes, Format::Vtu).unwrap_or_else(|e| panic!("a written .vtu cannot be read back: {e}"));
    assert_eq!(back.points.len(), mesh.points.len(), "round trip changed the point count");
    assert_eq!(back.cell_count(), mesh.cell_count(), "round trip changed the cell count");
    assert_eq!(back.cell_types, mesh.cell_types, "round trip changed the cell types");
}

/// SplitMix64 (Steele, Lea & Flood 2014).
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

/// Byte strings that often break parsers: numbers at the edges, separators, keywords.
const TOKENS: &[&[u8]] = &[
    b"0", b"-1", b"4294967295", b"18446744073709551616", b"1e308", b"-1e-320", b"nan", b"inf", b"-0",
    b" ", b"\n", b"{", b"}", b"[", b"]", b",", b"#", b"\"", b"<", b">", b"/>", b"=\"", b"\x00", b"\xff",
    b"facet normal", b"endloop", b"vertex", b"f ", b"v ", b"POINTS", b"CELLS", b"CELL_TYPES", b"double",
    b"NumberOfPoints=\"", b"format=\"binary\"", b"format=\"ascii\"", b"Coordinate3", b"IndexedFaceSet",
];

/// One mutation of `input` (with `other` for splices).
pub fn mutate(input: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut v = input.to_vec();
    let rounds = 1 + rng.below(4);
    for _ in 0..rounds {
        let len = v.len();
        match rng.below(8) {
            0 if len > 0 => {
                let i = rng.below(len);
                v[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                v[i] = [0u8, 0xff, 0x7f, 0x80, b'0', b'9', b'-', b'.', b'e'][rng.below(9)];
            }
            2 => v.truncate(rng.below(len + 1)),
            3 => {
                let t = TOKENS[rng.below(TOKENS.len())];
                let i = rng.below(len + 1);
                v.splice(i..i, t.iter().copied());
            }
            4 if len > 0 => {
                // replace a number-like run by a token
                let i = rng.below(len);
                let end = (i + 1 + rng.below(8)).min(len);
                let t = TOKENS[rng.below(TOKENS.len())];
                v.splice(i..end, t.iter().copied());
            }
            5 if len > 1 => {
                let a = rng.below(len);
                let b = (a + 1 + rng.below(64)).min(len);
                let chunk = v[a..b].to_vec();
                let at = rng.below(v.len() + 1);
                v.splice(at..at, chunk);
            }
            6 if !other.is_empty() => {
                let cut = rng.below(len + 1);
                let from = rng.below(other.len());
                v.truncate(cut);
                v.extend_from_slice(&other[from..]);
            }
            7 if len > 0 => {
                let a = rng.below(len);
                let b = (a + 1 + rng.below(32)).min(len);
                v.drain(a..b);
            }
            _ => {}
        }
    }
    v
}
