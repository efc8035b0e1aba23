//! bl-quality: the quality report of any stage's mesh (keys documented in
//! `src/quality/report.rs`).
//!
//! `bl-quality [INPUT] [--json FILE] [--fail-on-inverted] [-q]` prints a short table on stdout;
//! `--json FILE` writes the report (`--json -`: the JSON on stdout instead of the table);
//! `--fail-on-inverted` exits 1 when any cell is inverted, after writing the report.
//! Pictures (2D): `--png FILE` the mesh, whole or `--window X0 Y0 X1 Y1`, coloured by
//! `--color region|skewness`, `--width` pixels wide; `--hist FILE` the skewness histogram.
//! 3D: `--cut-plane X,Y,Z,NX,NY,NZ --png FILE` pictures the cut of the mesh by the plane through
//! (X, Y, Z) with normal (NX, NY, NZ), the same colours, `--window` in the picture's coordinates
//! (`blmesh::quality::cut_plane_picture`: measured from the plane's point, seen from the side the
//! normal points to).

mod common;

use blmesh::quality::{self, cut_plane_picture, picture};
use clap::Parser;
use common::{CommandError, InFile};
use std::path::PathBuf;
use std::process::ExitCode;

/// Quality report of any stage's mesh: a table on stdout, the full report as JSON.
#[derive(Parser, Debug)]
#[command(name = "bl-quality", version)]
struct Args {
    /// Input mesh; `-` or none reads the intermediate .vtu from stdin.
    input: Option<PathBuf>,
    /// Input format, overriding the extension (vtu, vtk, wrl, poly, dat, stl, obj, gltf, glb).
    #[arg(long, value_name = "FMT")]
    format: Option<String>,
    /// Write the report as JSON to FILE (`-` = stdout, replacing the table).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Write a PNG picture of the (2D) mesh, or of a 3D mesh's `--cut-plane`, to FILE.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    /// 3D: picture the cut by the plane through X,Y,Z with normal NX,NY,NZ (needs --png).
    #[arg(long, value_name = "X,Y,Z,NX,NY,NZ", value_delimiter = ',', allow_negative_numbers = true)]
    cut_plane: Option<Vec<f64>>,
    /// Picture only this window of the mesh (of the cut, in picture coordinates).
    #[arg(long, num_args = 4, value_names = ["X0", "Y0", "X1", "Y1"], allow_negative_numbers = true)]
    window: Option<Vec<f64>>,
    /// Colour the picture's cells by region or by equiangle skewness (inverted cells: magenta).
    #[arg(long, value_enum, default_value_t = ColorBy::from(picture::PictureOptions::default().coloring))]
    color: ColorBy,
    /// Picture width in pixels (the height follows the window's aspect ratio).
    #[arg(long, default_value_t = picture::PictureOptions::default().width)]
    width: u32,
    /// Write a PNG histogram of the skewness per cell type to FILE.
    #[arg(long, value_name = "FILE")]
    hist: Option<PathBuf>,
    /// Exit 1 when any cell is inverted.
    #[arg(long)]
    fail_on_inverted: bool,
    /// No notices on stderr.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum ColorBy {
    Region,
    Skewness,
}

impl From<ColorBy> for picture::Coloring {
    fn from(color: ColorBy) -> picture::Coloring {
        match color {
            ColorBy::Region => picture::Coloring::Region,
            ColorBy::Skewness => picture::Coloring::Skewness,
        }
    }
}

impl From<picture::Coloring> for ColorBy {
    fn from(coloring: picture::Coloring) -> ColorBy {
        match coloring {
            picture::Coloring::Region => ColorBy::Region,
            picture::Coloring::Skewness => ColorBy::Skewness,
        }
    }
}

/// Size of the skewness histogram picture, pixels.
const HISTOGRAM_SIZE: (u32, u32) = (900, 500);

fn main() -> ExitCode {
    common::run("bl-quality", |args: &Args| {
        let log = common::Log { program: "bl-quality", quiet: args.quiet };
        if let Some(w) = &args.window {
            if !(w[0] < w[2] && w[1] < w[3]) {
                return Err(CommandError::usage(format!("--window {w:?}: needs X0 < X1 and Y0 < Y1")));
            }
            if args.png.is_none() {
                return Err(CommandError::usage("--window applies to --png"));
            }
        }
        let cut_plane = match &args.cut_plane {
            Some(c) if c.len() != 6 => {
                return Err(CommandError::usage(format!("--cut-plane {c:?}: needs X,Y,Z,NX,NY,NZ (six numbers)")));
            }
            Some(_) if args.png.is_none() => return Err(CommandError::usage("--cut-plane applies to --png")),
            Some(c) => Some(cut_plane_picture::CutPlane { point: [c[0], c[1], c[2]], normal: [c[3], c[4], c[5]] }),
            None => None,
        };
        let inputs: Vec<PathBuf> = args.input.iter().cloned().collect();
        let input = common::read_single(&inputs, args.format.as_deref())?;
        if args.png.is_some() && cut_plane.is_none() && input.mesh.dimension == 3 {
            return Err(CommandError::usage(format!(
                "{}: a 3D mesh is pictured by a plane cut: add --cut-plane X,Y,Z,NX,NY,NZ",
                input.name
            )));
        }
        let report = quality::measure(&input.mesh).in_file(&input.name)?;

        let json_to_stdout = args.json.as_ref().is_some_and(|p| p.as_os_str() == "-");
        match &args.json {
            Some(_) if json_to_stdout => println!("{}", report.to_json()),
            Some(path) => {
                common::write_atomically(path, format!("{}\n", report.to_json()).as_bytes())?;
                log.info(format!("report written to {}", path.display()));
            }
            None => {}
        }
        if let Some(path) = &args.png {
            let options = picture::PictureOptions {
                width: args.width,
                window: args.window.as_ref().map(|w| [w[0], w[1], w[2], w[3]]),
                coloring: args.color.into(),
            };
            let png = match &cut_plane {
                Some(plane) => cut_plane_picture::cut_plane_png(&input.mesh, plane, &options),
                None => picture::mesh_png(&input.mesh, &options),
            }
            .in_file(&input.name)?;
            common::write_atomically(path, &png)?;
            log.info(format!("picture written to {}", path.display()));
        }
        if let Some(path) = &args.hist {
            let (width, height) = HISTOGRAM_SIZE;
            let png = quality::histogram::skewness_histogram_png(&report, width, height).in_file(&input.name)?;
            common::write_atomically(path, &png)?;
            log.info(format!("histogram written to {}", path.display()));
        }
        if !json_to_stdout {
            print!("{}", report.table());
        }
        if args.fail_on_inverted && report.has_inverted() {
            return Err(CommandError::failed_on(
                &input.name,
                format!(
                    "{} inverted cells (first: {:?})",
                    report.inverted.total, report.inverted.first_cells
                ),
            ));
        }
        Ok(())
    })
}
