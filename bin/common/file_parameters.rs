//! Layer parameters (α, γ, β, N) taken from the command line or from the input file's parameters,
//! for the stages that read them (bl-initial, bl-target), each including this file with
//! `#[path = "common/file_parameters.rs"] mod file_parameters;`.

use crate::common::Log;
use blmesh::formats::Mesh;

/// Takes a parameter from the command line if given (saying on stderr when it overrides the
/// file's value), else from the file's parameters; records the result in the mesh.
pub fn resolve_parameter(log: Log, mesh: &mut Mesh, key: &str, flag: Option<f64>) -> Option<f64> {
    let from_file = mesh.parameters.get(key).copied();
    let value = match (flag, from_file) {
        (Some(v), Some(old)) if v != old => {
            log.info(format!("--{} {v} overrides the file's {old}", key.replace('_', "-")));
            Some(v)
        }
        (Some(v), _) => Some(v),
        (None, old) => old,
    };
    if let Some(v) = value {
        mesh.parameters.insert(key.to_string(), v);
    }
    value
}
