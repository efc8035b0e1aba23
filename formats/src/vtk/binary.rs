//! The binary encodings of VTK XML data arrays: inline base64, appended raw or base64, each
//! uncompressed (`[size][bytes]`) or zlib-compressed (`[nb][nu][np][nc_1..nc_nb][blocks]`), with
//! UInt32 or UInt64 headers. See "VTK File Formats", section "XML File Formats" (vtk.org).
//!
//! VTK encodes the header and the payload of inline data as two separate base64 streams (the
//! header ends in padding); vtkio encodes both as one stream. Both are read.

use crate::FormatError;
use base64::engine::{DecodePaddingMode, GeneralPurpose, GeneralPurposeConfig};
use base64::Engine as _;
use std::io::Read;

const BASE64: GeneralPurpose = GeneralPurpose::new(
    &base64::alphabet::STANDARD,
    GeneralPurposeConfig::new()
        .with_decode_padding_mode(DecodePaddingMode::Indifferent)
        .with_decode_allow_trailing_bits(true),
);

/// How the binary data of one file is laid out (attributes of `<VTKFile>`).
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    pub little_endian: bool,
    /// `header_type="UInt64"` (else UInt32).
    pub header64: bool,
    /// `compressor="vtkZLibDataCompressor"`.
    pub zlib: bool,
}

impl Layout {
    fn header_size(self) -> usize {
        if self.header64 {
            8
        } else {
            4
        }
    }
    fn header_number(self, bytes: &[u8], index: usize) -> Result<usize, FormatError> {
        let h = self.header_size();
        let b = bytes
            .get(index * h..(index + 1) * h)
            .ok_or_else(|| FormatError::new("binary data array header is truncated"))?;
        let n = match (self.header64, self.little_endian) {
            (true, true) => u64::from_le_bytes(b.try_into().expect("8 bytes")),
            (true, false) => u64::from_be_bytes(b.try_into().expect("8 bytes")),
            (false, true) => u32::from_le_bytes(b.try_into().expect("4 bytes")) as u64,
            (false, false) => u32::from_be_bytes(b.try_into().expect("4 bytes")) as u64,
        };
        usize::try_from(n).map_err(|_| FormatError::new("binary data array header is out of range"))
    }
    /// Bytes of the header: uncompressed one number; compressed 3 + number of blocks.
    fn header_len(self, bytes: &[u8]) -> Result<usize, FormatError> {
        if !self.zlib {
            return Ok(self.header_size());
        }
        let blocks = self.header_number(bytes, 0)?;
        blocks
            .checked_add(3)
            .and_then(|n| n.checked_mul(self.header_size()))
            .ok_or_else(|| FormatError::new("binary data array header is out of range"))
    }
}

/// Number of base64 characters that encode `bytes` bytes (with padding). Saturating: a header
/// announcing an absurd length must fail the length checks that follow, not overflow (found by
/// fuzzing).
fn base64_len(bytes: usize) -> usize {
    bytes.div_ceil(3).saturating_mul(4)
}

fn decode_base64(text: &[u8]) -> Result<Vec<u8>, FormatError> {
    BASE64
        .decode(text)
        .map_err(|e| FormatError::new(format!("invalid base64 data ({e})")))
}

/// Decodes one inline `format="binary"` array (base64 text, whitespace allowed) into its payload
/// bytes, which must be exactly `expected` long.
pub fn decode_inline(text: &[u8], layout: Layout, expected: usize) -> Result<Vec<u8>, FormatError> {
    let text: Vec<u8> = text
        .iter()
        .copied()
        .filter(|b| !b.is_ascii_whitespace())
        .collect();
    if text.is_empty() {
        if expected == 0 {
            return Ok(Vec::new());
        }
        crate::bail!("binary data array is empty, expected {expected} bytes");
    }
    // The first header number tells how long the header is; its first base64 quantum decodes it.
    let first = base64_len(layout.header_size());
    let prefix = decode_base64(
        text.get(..first)
            .ok_or_else(|| FormatError::new("binary data array is truncated"))?,
    )?;
    let header_len = layout.header_len(&prefix)?;
    let header_chars = base64_len(header_len);
    let separate =
        text.len() >= header_chars && (header_len % 3 == 0 || text[header_chars - 1] == b'=');
    let bytes = if separate {
        let mut bytes = decode_base64(&text[..header_chars])?;
        bytes.extend(decode_base64(&text[header_chars..])?);
        bytes
    } else {
        decode_base64(&text)?
    };
    payload(&bytes, layout, expected)
}

/// Decodes the array at `offset` of a raw `<AppendedData>` block.
pub fn decode_appended_raw(
    data: &[u8],
    offset: usize,
    layout: Layout,
    expected: usize,
) -> Result<Vec<u8>, FormatError> {
    let bytes = data.get(offset..).ok_or_else(|| {
        FormatError::new(format!("appended data offset {offset} is past its end"))
    })?;
    payload(bytes, layout, expected)
}

/// Decodes the array at `offset` (in characters) of a base64 `<AppendedData>` block, where VTK
/// encodes header and payload as separate base64 streams.
pub fn decode_appended_base64(
    text: &[u8],
    offset: usize,
    layout: Layout,
    expected: usize,
) -> Result<Vec<u8>, FormatError> {
    let text = text.get(offset..).ok_or_else(|| {
        FormatError::new(format!("appended data offset {offset} is past its end"))
    })?;
    let truncated = || FormatError::new("appended data is truncated");
    let first = base64_len(layout.header_size());
    let prefix = decode_base64(text.get(..first).ok_or_else(truncated)?)?;
    let header_len = layout.header_len(&prefix)?;
    let header_chars = base64_len(header_len);
    let mut bytes = decode_base64(text.get(..header_chars).ok_or_else(truncated)?)?;
    let stored = stored_len(&bytes, layout)?;
    let data_chars = base64_len(stored);
    bytes.extend(decode_base64(
        header_chars
            .checked_add(data_chars)
            .and_then(|end| text.get(header_chars..end))
            .ok_or_else(truncated)?,
    )?);
    payload(&bytes, layout, expected)
}

/// Bytes stored after the header (compressed size when compressed).
fn stored_len(bytes: &[u8], layout: Layout) -> Result<usize, FormatError> {
    if !layout.zlib {
        return layout.header_number(bytes, 0);
    }
    let blocks = layout.header_number(bytes, 0)?;
    let mut total = 0usize;
    for i in 0..blocks {
        total = total
            .checked_add(layout.header_number(bytes, 3 + i)?)
            .ok_or_else(|| FormatError::new("binary data array header is out of range"))?;
    }
    Ok(total)
}

/// Extracts the payload from `[header][data...]` (the slice may run on past the array's end).
fn payload(bytes: &[u8], layout: Layout, expected: usize) -> Result<Vec<u8>, FormatError> {
    let header_len = layout.header_len(bytes)?;
    if bytes.len() < header_len {
        crate::bail!("binary data array header is truncated");
    }
    if !layout.zlib {
        let n = layout.header_number(bytes, 0)?;
        if n != expected {
            crate::bail!("binary data array holds {n} bytes, expected {expected}");
        }
        return bytes
            .get(header_len..header_len.saturating_add(n))
            .map(<[u8]>::to_vec)
            .ok_or_else(|| {
                FormatError::new(format!(
                    "binary data array is truncated (expected {n} bytes)"
                ))
            });
    }
    let blocks = layout.header_number(bytes, 0)?;
    let block_size = layout.header_number(bytes, 1)?;
    let last_size = layout.header_number(bytes, 2)?;
    // vtkio 0.7 writes an empty extra block with np = 0 when the size is a multiple of the block
    // size (VTK reads np = 0 as "the last block is full"); accept both readings.
    let empty_last =
        blocks > 0 && last_size == 0 && (blocks - 1).checked_mul(block_size) == Some(expected);
    let total = match blocks {
        0 => 0,
        _ if empty_last => expected,
        _ => {
            let last = if last_size == 0 {
                block_size
            } else {
                last_size
            };
            (blocks - 1)
                .checked_mul(block_size)
                .and_then(|n| n.checked_add(last))
                .ok_or_else(|| FormatError::new("compressed data array header is out of range"))?
        }
    };
    if total != expected {
        crate::bail!("compressed data array holds {total} bytes, expected {expected}");
    }
    let mut out = Vec::with_capacity(total);
    let mut at = header_len;
    for i in 0..blocks {
        let compressed = layout.header_number(bytes, 3 + i)?;
        let block = at
            .checked_add(compressed)
            .and_then(|end| bytes.get(at..end))
            .ok_or_else(|| FormatError::new("compressed data array is truncated"))?;
        at += compressed;
        let size = match (i + 1 == blocks, empty_last) {
            (true, true) => 0,
            (true, false) if last_size != 0 => last_size,
            _ => block_size,
        };
        let before = out.len();
        flate2::read::ZlibDecoder::new(block)
            .take(size as u64)
            .read_to_end(&mut out)
            .map_err(|e| FormatError::new(format!("corrupt zlib block ({e})")))?;
        if out.len() - before != size {
            crate::bail!(
                "zlib block {i} holds {} bytes, expected {size}",
                out.len() - before
            );
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAYOUT: Layout = Layout {
        little_endian: true,
        header64: false,
        zlib: true,
    };

    #[test]
    fn reads_vtk_inline_compressed_with_separate_header_stream() {
        // Written by VTK 9.7 (pyvista): Float64 1.5 and Int32 3, zlib, UInt32 header.
        let f = decode_inline(b"AQAAAACAAAAIAAAADQAAAA==eF5jYACBH/YAAjcBOA==", LAYOUT, 8).unwrap();
        assert_eq!(f64::from_le_bytes(f.try_into().unwrap()), 1.5);
        let i = decode_inline(b"AQAAAACAAAAEAAAADAAAAA==eF5jZmBgAAAAEAAE", LAYOUT, 4).unwrap();
        assert_eq!(i32::from_le_bytes(i.try_into().unwrap()), 3);
    }

    #[test]
    fn reads_single_stream_uncompressed() {
        let layout = Layout {
            little_endian: false,
            header64: true,
            zlib: false,
        };
        // vtkio's doc example: UInt64 offsets [3], big endian, one stream.
        let b = decode_inline(b"AAAAAAAAAAgAAAAAAAAAAw==", layout, 8).unwrap();
        assert_eq!(u64::from_be_bytes(b.try_into().unwrap()), 3);
    }

    #[test]
    fn refuses_wrong_size_and_garbage() {
        assert!(
            decode_inline(b"AQAAAACAAAAIAAAADQAAAA==eF5jYACBH/YAAjcBOA==", LAYOUT, 16).is_err()
        );
        assert!(decode_inline(b"AQAAAACAAAAIAAAADQAAAA==eF5jYAC", LAYOUT, 8).is_err());
        assert!(decode_inline(b"!!!!", LAYOUT, 8).is_err());
        assert!(decode_inline(b"", LAYOUT, 8).is_err());
        // A header claiming 2^32-1 blocks must not allocate or panic.
        assert!(decode_inline(b"/////wCAAAAIAAAADQAAAA==", LAYOUT, 8).is_err());
    }
}
