//! The text of OpenFOAM's files: the FoamFile header, banner and separators as OpenFOAM v1912
//! writes them in ascii, the polyMesh lists, and the case skeleton's dictionaries.

use super::poly_mesh::{PatchType, PolyMesh};
use super::CaseFile;
use std::fmt::Write as _;

const BANNER: &str = r"/*--------------------------------*- C++ -*----------------------------------*\
| =========                 |                                                 |
| \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox           |
|  \\    /   O peration     | Version:  v1912                                 |
|   \\  /    A nd           | Website:  www.openfoam.com                      |
|    \\/     M anipulation  |                                                 |
\*---------------------------------------------------------------------------*/
";
const SEPARATOR: &str = "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n";
const END: &str = "// ************************************************************************* //\n";

/// Banner, FoamFile dictionary and separator of one file.
fn header(class: &str, location: &str, object: &str, note: Option<&str>) -> String {
    let mut s = String::from(BANNER);
    s.push_str("FoamFile\n{\n    version     2.0;\n    format      ascii;\n");
    let _ = writeln!(s, "    class       {class};");
    if let Some(note) = note {
        let _ = writeln!(s, "    note        \"{note}\";");
    }
    let _ = writeln!(s, "    location    \"{location}\";");
    let _ = writeln!(s, "    object      {object};");
    s.push_str("}\n");
    s.push_str(SEPARATOR);
    s
}

/// A list file: header, count, one entry per line in parentheses, end line.
fn list_file(class: &str, object: &'static str, note: Option<&str>, entries: impl ExactSizeIterator<Item = String>) -> CaseFile {
    let mut s = header(class, "constant/polyMesh", object, note);
    let _ = write!(s, "\n\n{}\n(\n", entries.len());
    for entry in entries {
        s.push_str(&entry);
        s.push('\n');
    }
    s.push_str(")\n\n\n");
    s.push_str(END);
    CaseFile { name: object, bytes: s.into_bytes() }
}

/// The shortest decimal that reads back to the same f64 (OpenFOAM reads exponents), without a
/// trailing ".0".
fn number(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// `points`, `faces`, `owner`, `neighbour` and `boundary` of a polyMesh.
pub(super) fn poly_mesh_files(mesh: &PolyMesh) -> Vec<CaseFile> {
    let note = format!(
        "nPoints:{}  nCells:{}  nFaces:{}  nInternalFaces:{}",
        mesh.points.len(),
        mesh.cell_count(),
        mesh.faces.len(),
        mesh.internal_face_count()
    );
    let points = mesh.points.iter().map(|p| format!("({} {} {})", number(p[0]), number(p[1]), number(p[2])));
    let faces = mesh.faces.iter().map(|f| {
        let labels: Vec<String> = f.iter().map(usize::to_string).collect();
        format!("{}({})", f.len(), labels.join(" "))
    });
    vec![
        list_file("vectorField", "points", None, points),
        list_file("faceList", "faces", None, faces),
        list_file("labelList", "owner", Some(&note), mesh.owner.iter().map(usize::to_string)),
        list_file("labelList", "neighbour", Some(&note), mesh.neighbour.iter().map(usize::to_string)),
        boundary_file(mesh),
    ]
}

fn boundary_file(mesh: &PolyMesh) -> CaseFile {
    let mut s = header("polyBoundaryMesh", "constant/polyMesh", "boundary", None);
    let _ = write!(s, "\n{}\n(\n", mesh.patches.len());
    for patch in &mesh.patches {
        let kind = patch.kind.name();
        let _ = write!(s, "    {}\n    {{\n        type            {kind};\n", patch.name);
        // OpenFOAM lists constraint types and walls in the group of their type.
        if patch.kind != PatchType::Patch {
            let _ = writeln!(s, "        inGroups        1({kind});");
        }
        let _ = write!(
            s,
            "        nFaces          {};\n        startFace       {};\n    }}\n",
            patch.face_count, patch.start_face
        );
    }
    s.push_str(")\n\n");
    s.push_str(END);
    CaseFile { name: "boundary", bytes: s.into_bytes() }
}

const CONTROL_DICT: &str = "
application     simpleFoam;

startFrom       latestTime;

startTime       0;

stopAt          endTime;

endTime         1000;

deltaT          1;

writeControl    timeStep;

writeInterval   100;

purgeWrite      0;

writeFormat     ascii;

writePrecision  12;

writeCompression off;

timeFormat      general;

timePrecision   6;

runTimeModifiable true;

";

const FV_SCHEMES: &str = "
ddtSchemes
{
    default         steadyState;
}

gradSchemes
{
    default         Gauss linear;
}

divSchemes
{
    default         none;
    div(phi,U)      bounded Gauss linearUpwind grad(U);
    div((nuEff*dev2(T(grad(U))))) Gauss linear;
}

laplacianSchemes
{
    default         Gauss linear corrected;
}

interpolationSchemes
{
    default         linear;
}

snGradSchemes
{
    default         corrected;
}

wallDist
{
    method          meshWave;
}

";

const FV_SOLUTION: &str = "
solvers
{
    p
    {
        solver          GAMG;
        smoother        GaussSeidel;
        tolerance       1e-6;
        relTol          0.1;
    }

    U
    {
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-6;
        relTol          0.1;
    }
}

SIMPLE
{
    nNonOrthogonalCorrectors 0;
    consistent      yes;
}

relaxationFactors
{
    equations
    {
        U               0.9;
        \".*\"            0.9;
    }
}

";

/// `controlDict`, `fvSchemes` and `fvSolution` of `system/`: a steady incompressible setup
/// (simpleFoam, second-order schemes) that lets checkMesh and the solvers start; a starting point
/// to edit, not a tuned case.
pub fn case_skeleton() -> Vec<CaseFile> {
    [("controlDict", CONTROL_DICT), ("fvSchemes", FV_SCHEMES), ("fvSolution", FV_SOLUTION)]
        .into_iter()
        .map(|(name, body)| {
            let mut s = header("dictionary", "system", name, None);
            s.push_str(body);
            s.push_str(END);
            CaseFile { name, bytes: s.into_bytes() }
        })
        .collect()
}
