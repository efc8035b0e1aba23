//! Numeric payloads of VTK arrays: the scalar types VTK writes, decoding from bytes and ASCII, and
//! the conversion to blmesh's two array kinds (integers → `Array::Int` i32, floats → `Array::Float`).

use crate::{Array, FormatError};

/// A VTK scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scalar {
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Float32,
    Float64,
}

impl Scalar {
    /// The `type` attribute of an XML DataArray.
    pub fn from_xml_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "Int8" | "Char" => Scalar::Int8,
            "UInt8" | "UnsignedChar" => Scalar::UInt8,
            "Int16" => Scalar::Int16,
            "UInt16" => Scalar::UInt16,
            "Int32" => Scalar::Int32,
            "UInt32" => Scalar::UInt32,
            "Int64" | "IdType" => Scalar::Int64,
            "UInt64" => Scalar::UInt64,
            "Float32" => Scalar::Float32,
            "Float64" => Scalar::Float64,
            _ => return None,
        })
    }
    /// A data type word of the legacy format.
    pub fn from_legacy_name(name: &str) -> Option<Scalar> {
        Some(match name.to_ascii_lowercase().as_str() {
            "char" | "signed_char" => Scalar::Int8,
            "unsigned_char" => Scalar::UInt8,
            "short" => Scalar::Int16,
            "unsigned_short" => Scalar::UInt16,
            "int" => Scalar::Int32,
            "unsigned_int" => Scalar::UInt32,
            "long" | "vtktypeint64" | "vtkidtype" => Scalar::Int64,
            "unsigned_long" | "vtktypeuint64" => Scalar::UInt64,
            "float" => Scalar::Float32,
            "double" => Scalar::Float64,
            _ => return None,
        })
    }
    pub fn size(self) -> usize {
        match self {
            Scalar::Int8 | Scalar::UInt8 => 1,
            Scalar::Int16 | Scalar::UInt16 => 2,
            Scalar::Int32 | Scalar::UInt32 | Scalar::Float32 => 4,
            Scalar::Int64 | Scalar::UInt64 | Scalar::Float64 => 8,
        }
    }
    pub fn is_float(self) -> bool {
        matches!(self, Scalar::Float32 | Scalar::Float64)
    }
}

/// Decoded values: every integer type widens to i64, every float type to f64.
#[derive(Clone, Debug, PartialEq)]
pub enum Numbers {
    Int(Vec<i64>),
    Float(Vec<f64>),
}

impl Numbers {
    pub fn len(&self) -> usize {
        match self {
            Numbers::Int(v) => v.len(),
            Numbers::Float(v) => v.len(),
        }
    }
    /// As floats (point coordinates may come as any numeric type).
    pub fn into_f64(self) -> Vec<f64> {
        match self {
            Numbers::Int(v) => v.into_iter().map(|x| x as f64).collect(),
            Numbers::Float(v) => v,
        }
    }
    /// As non-negative integers (connectivity, offsets, cell types); `what` names them in errors.
    pub fn into_indices(self, what: &str) -> Result<Vec<usize>, FormatError> {
        let Numbers::Int(v) = self else {
            return Err(FormatError::new(format!(
                "{what} must be integers, found floating-point values"
            )));
        };
        v.into_iter()
            .map(|x| {
                usize::try_from(x)
                    .map_err(|_| FormatError::new(format!("{what} has a negative value {x}")))
            })
            .collect()
    }
    /// As a blmesh array with `components` per tuple: integers must fit Int32.
    pub fn into_array(self, name: &str, components: usize) -> Result<Array, FormatError> {
        Ok(match self {
            Numbers::Float(values) => Array::Float { components, values },
            Numbers::Int(v) => {
                let mut values = Vec::with_capacity(v.len());
                for x in v {
                    match i32::try_from(x) {
                        Ok(x) => values.push(x),
                        Err(_) => crate::bail!("array '{name}' holds {x}, outside the Int32 range"),
                    }
                }
                Array::Int { components, values }
            }
        })
    }
}

/// `a × b` values, or an error when a count in the file is absurd.
pub fn product(a: usize, b: usize) -> Result<usize, FormatError> {
    a.checked_mul(b)
        .ok_or_else(|| FormatError::new(format!("array of {a} × {b} values is out of range")))
}

/// Decodes `bytes` (a whole number of values) as `scalar` in the given byte order.
pub fn from_bytes(
    bytes: &[u8],
    scalar: Scalar,
    little_endian: bool,
) -> Result<Numbers, FormatError> {
    let size = scalar.size();
    if bytes.len() % size != 0 {
        crate::bail!(
            "binary data of {} bytes is not a whole number of {}-byte values",
            bytes.len(),
            size
        );
    }
    macro_rules! decode {
        ($t:ty, $variant:ident, $wide:ty) => {
            Numbers::$variant(
                bytes
                    .chunks_exact(size)
                    .map(|c| {
                        let a: [u8; std::mem::size_of::<$t>()] = c.try_into().expect("chunk size");
                        (if little_endian {
                            <$t>::from_le_bytes(a)
                        } else {
                            <$t>::from_be_bytes(a)
                        }) as $wide
                    })
                    .collect(),
            )
        };
    }
    Ok(match scalar {
        Scalar::Int8 => decode!(i8, Int, i64),
        Scalar::UInt8 => decode!(u8, Int, i64),
        Scalar::Int16 => decode!(i16, Int, i64),
        Scalar::UInt16 => decode!(u16, Int, i64),
        Scalar::Int32 => decode!(i32, Int, i64),
        Scalar::UInt32 => decode!(u32, Int, i64),
        Scalar::Int64 => decode!(i64, Int, i64),
        Scalar::UInt64 => {
            let mut out = Vec::with_capacity(bytes.len() / 8);
            for c in bytes.chunks_exact(8) {
                let a: [u8; 8] = c.try_into().expect("chunk size");
                let x = if little_endian {
                    u64::from_le_bytes(a)
                } else {
                    u64::from_be_bytes(a)
                };
                out.push(
                    i64::try_from(x)
                        .map_err(|_| FormatError::new(format!("UInt64 value {x} is too large")))?,
                );
            }
            Numbers::Int(out)
        }
        Scalar::Float32 => decode!(f32, Float, f64),
        Scalar::Float64 => decode!(f64, Float, f64),
    })
}

/// Parses `count` whitespace-separated values of type `scalar` from `tokens`.
pub fn parse_ascii<'a>(
    tokens: &mut impl Iterator<Item = &'a [u8]>,
    scalar: Scalar,
    count: usize,
) -> Result<Numbers, FormatError> {
    let mut next = |i: usize| -> Result<&'a str, FormatError> {
        let t = tokens
            .next()
            .ok_or_else(|| FormatError::new(format!("expected {count} values, found {i}")))?;
        std::str::from_utf8(t).map_err(|_| FormatError::new("a value is not ASCII text"))
    };
    // Cap the pre-allocation: `count` comes from the file and may be a lie.
    let cap = count.min(1 << 20);
    if scalar.is_float() {
        let mut v = Vec::with_capacity(cap);
        for i in 0..count {
            let t = next(i)?;
            v.push(
                t.parse::<f64>()
                    .map_err(|_| FormatError::new(format!("'{}' is not a number", clip(t))))?,
            );
        }
        Ok(Numbers::Float(v))
    } else {
        let mut v = Vec::with_capacity(cap);
        for i in 0..count {
            let t = next(i)?;
            v.push(
                t.parse::<i64>()
                    .map_err(|_| FormatError::new(format!("'{}' is not an integer", clip(t))))?,
            );
        }
        Ok(Numbers::Int(v))
    }
}

/// Parses every whitespace-separated value of `text`.
pub fn parse_ascii_all(text: &[u8], scalar: Scalar) -> Result<Numbers, FormatError> {
    let count = text
        .split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
        .count();
    let mut tokens = text
        .split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty());
    parse_ascii(&mut tokens, scalar, count)
}

/// A token shortened for an error message.
pub fn clip(s: &str) -> String {
    if s.chars().count() > 24 {
        format!("{}...", s.chars().take(24).collect::<String>())
    } else {
        s.to_string()
    }
}
