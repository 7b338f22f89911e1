//! A reader of MAT v5 files (MATLAB's `-v7` and older format): the variables of the file,
//! each a named numeric array (any numeric class, read as f64), a text, or a kind idim does
//! not use. Damaged, truncated and oversized files are errors that say so; nothing here
//! panics on any input, and no more is inflated than [`MAX_INFLATED`] bytes.
//!
//! Format: a 128-byte header (text, subsystem offset, version, endian indicator `IM`), then
//! data elements, each an 8-byte tag (type, byte count; or the small form with both in the
//! first 4 bytes) and its data padded to 8 bytes. A variable is an `miMATRIX` element
//! (sub-elements: array flags, dimensions, name, real part), possibly inside an
//! `miCOMPRESSED` (zlib) element. Reference: MathWorks, *MAT-File Format*, R2024a, ch. 1.

use std::io::Read;

use rayon::prelude::*;

/// Most bytes all the compressed variables of one file may inflate to (five columns of
/// the largest data set idim reads, with room for extra variables).
pub const MAX_INFLATED: usize = 512 * 1024 * 1024;

/// What a variable holds.
#[derive(Debug, Clone, PartialEq)]
pub enum Contents {
    /// A numeric array, in MATLAB's column-major order, converted to f64.
    Numbers(Vec<f64>),
    /// A character array.
    Text(String),
    /// A class idim does not read (cell, struct, sparse, object, complex numbers).
    Other(&'static str),
}

/// One variable of a MAT file.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub dims: Vec<usize>,
    pub contents: Contents,
}

const MI_INT8: u32 = 1;
const MI_UINT8: u32 = 2;
const MI_INT16: u32 = 3;
const MI_UINT16: u32 = 4;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_SINGLE: u32 = 7;
const MI_DOUBLE: u32 = 9;
const MI_INT64: u32 = 12;
const MI_UINT64: u32 = 13;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;
const MI_UTF8: u32 = 16;
const MI_UTF16: u32 = 17;

/// Bytes read in one byte order.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
    big_endian: bool,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|e| *e <= self.bytes.len())
            .ok_or_else(|| {
                format!(
                    "not a readable MAT v5 file: truncated or damaged ({n} bytes needed at byte {}, {} left)",
                    self.at,
                    self.bytes.len() - self.at
                )
            })?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    fn u32(&mut self) -> Result<u32, String> {
        let b: [u8; 4] = self.take(4)?.try_into().expect("four bytes");
        Ok(if self.big_endian {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        })
    }

    fn done(&self) -> bool {
        self.at >= self.bytes.len()
    }

    /// One data element: (type, data).
    fn element(&mut self) -> Result<(u32, &'a [u8]), String> {
        let first = self.u32()?;
        if first >> 16 != 0 {
            // Small data element: type and size in the first four bytes, data in the next four.
            let (kind, size) = (first & 0xffff, (first >> 16) as usize);
            let data = self.take(4)?;
            return Ok((kind, &data[..size.min(4)]));
        }
        let size = self.u32()? as usize;
        let data = self.take(size)?;
        if first != MI_COMPRESSED {
            let pad = (8 - size % 8) % 8;
            let pad = pad.min(self.bytes.len() - self.at);
            self.take(pad)?;
        }
        Ok((first, data))
    }
}

/// Reads every variable of a MAT v5 file.
pub fn read(bytes: &[u8]) -> Result<Vec<Variable>, String> {
    if bytes.len() < 128 {
        return Err(format!(
            "not a readable MAT v5 file: {} bytes, shorter than its 128-byte header",
            bytes.len()
        ));
    }
    let text = String::from_utf8_lossy(&bytes[..116]);
    if text.contains("MATLAB 7.3") {
        return Err("MAT v7.3 is HDF5, which idim does not read: save with -v7 (save(f, '-v7')), or export CSV".into());
    }
    let big_endian = match &bytes[126..128] {
        b"IM" => false,
        b"MI" => true,
        _ => return Err(
            "not a MAT v5 file (no endian indicator in the header; save with -v7, or export CSV)"
                .into(),
        ),
    };
    let mut cursor = Cursor {
        bytes: &bytes[128..],
        at: 0,
        big_endian,
    };
    let mut elements = Vec::new();
    while !cursor.done() {
        let (kind, data) = cursor.element()?;
        match kind {
            MI_MATRIX => elements.push(Element::Matrix(data)),
            MI_COMPRESSED => elements.push(Element::Compressed(Opened::new(data)?)),
            _ => {} // other top-level elements carry no variable
        }
    }
    let rooms = inflate_rooms(&elements, big_endian).ok_or_else(too_large)?;
    // Each element is read on its own (a compressed one inflated): side by side, in order.
    let read: Vec<Result<Vec<Variable>, String>> = elements
        .into_par_iter()
        .zip(rooms)
        .map(|(element, room)| match element {
            Element::Matrix(data) => matrix(data, big_endian).map(|v| vec![v]),
            Element::Compressed(opened) => compressed_variables(opened, room, big_endian),
        })
        .collect();
    let mut variables = Vec::new();
    for r in read {
        variables.extend(r?);
    }
    Ok(variables)
}

/// A top-level element that holds variables.
enum Element<'a> {
    Matrix(&'a [u8]),
    Compressed(Opened<'a>),
}

/// A compressed element whose first 8 inflated bytes, the tag of the element inside (which
/// declares its size), have been read.
struct Opened<'a> {
    data: &'a [u8],
    decoder: flate2::read::ZlibDecoder<&'a [u8]>,
    tag: Vec<u8>,
}

impl<'a> Opened<'a> {
    fn new(data: &'a [u8]) -> Result<Self, String> {
        let mut decoder = flate2::read::ZlibDecoder::new(data);
        let mut tag = Vec::with_capacity(8);
        (&mut decoder)
            .take(8)
            .read_to_end(&mut tag)
            .map_err(damaged)?;
        Ok(Opened { data, decoder, tag })
    }

    /// The bytes the element declares it inflates to: its tag and data, padded to the
    /// 8-byte boundary (what there is, for a stream too short to hold a tag).
    fn declared(&self, big_endian: bool) -> usize {
        if self.tag.len() < 8 {
            return self.tag.len();
        }
        let size: [u8; 4] = self.tag[4..8].try_into().expect("four bytes");
        let declared = if big_endian {
            u32::from_be_bytes(size)
        } else {
            u32::from_le_bytes(size)
        } as usize;
        8 + declared.div_ceil(8) * 8
    }
}

/// The variables of one compressed element, inflating at most `room` bytes.
fn compressed_variables(
    opened: Opened<'_>,
    room: usize,
    big_endian: bool,
) -> Result<Vec<Variable>, String> {
    let plain = inflate(opened, room, big_endian)?;
    let mut inner = Cursor {
        bytes: &plain,
        at: 0,
        big_endian,
    };
    let mut variables = Vec::new();
    while !inner.done() {
        let (k, d) = inner.element()?;
        if k == MI_MATRIX {
            variables.push(matrix(d, big_endian)?);
        }
    }
    Ok(variables)
}

/// What each element may inflate, so that all of them together stay within
/// [`MAX_INFLATED`]: the sizes the compressed elements declare are summed and refused past
/// the cap (None) before anything else is inflated, and each element may take the cap less
/// what the others declare (0 for an uncompressed one).
fn inflate_rooms(elements: &[Element<'_>], big_endian: bool) -> Option<Vec<usize>> {
    let declared: Vec<usize> = elements
        .iter()
        .map(|e| match e {
            Element::Compressed(opened) => opened.declared(big_endian),
            Element::Matrix(_) => 0,
        })
        .collect();
    let total = declared.iter().try_fold(0usize, |sum, d| {
        sum.checked_add(*d).filter(|s| *s <= MAX_INFLATED)
    })?;
    Some(
        declared
            .iter()
            .map(|d| MAX_INFLATED - (total - d))
            .collect(),
    )
}

fn damaged(e: std::io::Error) -> String {
    format!("a compressed variable is damaged ({e})")
}

/// Inflates one compressed element without ever holding more than `room`, nor growing a
/// buffer past twice what the element is. The element inside declares its size in its tag
/// (the first 8 inflated bytes): a size past the room is refused before anything else is
/// inflated, and the buffer is allocated once at that size. A stream that runs on past its
/// declared size (which MATLAB never writes) is measured first, inflated into nothing, and
/// then inflated again into a buffer of exactly its size.
fn inflate(opened: Opened<'_>, room: usize, big_endian: bool) -> Result<Vec<u8>, String> {
    let expected = opened.declared(big_endian);
    let Opened {
        data,
        mut decoder,
        tag: mut out,
    } = opened;
    if out.len() == 8 {
        if expected > room {
            return Err(too_large());
        }
        out.reserve_exact(expected - 8);
        (&mut decoder)
            .take((expected - 8) as u64)
            .read_to_end(&mut out)
            .map_err(damaged)?;
        let mut probe = [0u8; 1];
        if decoder.read(&mut probe).map_err(damaged)? > 0 {
            return inflate_measured(data, room);
        }
    }
    Ok(out)
}

fn too_large() -> String {
    format!(
        "the compressed variables expand beyond {} MB: not a data set of idim's size",
        MAX_INFLATED / (1024 * 1024)
    )
}

/// The whole inflated stream, measured before it is held: refused past `room` bytes.
fn inflate_measured(data: &[u8], room: usize) -> Result<Vec<u8>, String> {
    let size = std::io::copy(
        &mut flate2::read::ZlibDecoder::new(data).take(room as u64 + 1),
        &mut std::io::sink(),
    )
    .map_err(damaged)? as usize;
    if size > room {
        return Err(too_large());
    }
    let mut out = Vec::with_capacity(size);
    flate2::read::ZlibDecoder::new(data)
        .take(size as u64)
        .read_to_end(&mut out)
        .map_err(damaged)?;
    Ok(out)
}

/// An `miMATRIX` element's variable.
fn matrix(data: &[u8], big_endian: bool) -> Result<Variable, String> {
    let mut c = Cursor {
        bytes: data,
        at: 0,
        big_endian,
    };
    let (_, flags) = c.element()?;
    let flags = numbers(MI_UINT32, flags, big_endian)?;
    let word = *flags.first().ok_or("array flags missing")? as u32;
    let (class, complex) = (word & 0xff, word & 0x0800 != 0);
    let (_, dims) = c.element()?;
    let dims: Vec<usize> = numbers(MI_INT32, dims, big_endian)?
        .iter()
        .map(|d| d.max(0.0) as usize)
        .collect();
    let (_, name) = c.element()?;
    let name = printable_name(String::from_utf8_lossy(name).trim_end_matches('\0'));
    let contents = match class {
        _ if complex => Contents::Other("complex numbers"),
        4 => {
            let (kind, text) = c.element()?;
            Contents::Text(characters(kind, text, big_endian)?)
        }
        6..=15 => {
            let (kind, real) = c.element()?;
            Contents::Numbers(numbers(kind, real, big_endian)?)
        }
        1 => Contents::Other("a cell array"),
        2 => Contents::Other("a struct"),
        3 => Contents::Other("an object"),
        5 => Contents::Other("a sparse matrix"),
        _ => Contents::Other("an unknown class"),
    };
    if let Contents::Numbers(v) = &contents {
        let expected = dims.iter().try_fold(1usize, |a, d| a.checked_mul(*d));
        if expected != Some(v.len()) {
            return Err(format!(
                "variable `{name}`: {} values for dimensions {dims:?}",
                v.len()
            ));
        }
    }
    Ok(Variable {
        name,
        dims,
        contents,
    })
}

/// The numbers of a numeric data element, as f64.
fn numbers(kind: u32, data: &[u8], big_endian: bool) -> Result<Vec<f64>, String> {
    macro_rules! read {
        ($t:ty, $n:expr) => {
            data.chunks_exact($n)
                .map(|b| {
                    let b = b.try_into().expect("chunk size");
                    (if big_endian {
                        <$t>::from_be_bytes(b)
                    } else {
                        <$t>::from_le_bytes(b)
                    }) as f64
                })
                .collect()
        };
    }
    Ok(match kind {
        MI_INT8 => data.iter().map(|b| f64::from(*b as i8)).collect(),
        MI_UINT8 => data.iter().map(|b| f64::from(*b)).collect(),
        MI_INT16 => read!(i16, 2),
        MI_UINT16 => read!(u16, 2),
        MI_INT32 => read!(i32, 4),
        MI_UINT32 => read!(u32, 4),
        MI_SINGLE => read!(f32, 4),
        MI_DOUBLE => read!(f64, 8),
        MI_INT64 => read!(i64, 8),
        MI_UINT64 => read!(u64, 8),
        other => {
            return Err(format!(
                "data element of type {other} where numbers were expected"
            ));
        }
    })
}

fn characters(kind: u32, data: &[u8], big_endian: bool) -> Result<String, String> {
    Ok(match kind {
        MI_UTF8 | MI_INT8 | MI_UINT8 => String::from_utf8_lossy(data).into_owned(),
        MI_UTF16 | MI_UINT16 => {
            let units: Vec<u16> = numbers(MI_UINT16, data, big_endian)?
                .iter()
                .map(|u| *u as u16)
                .collect();
            String::from_utf16_lossy(&units)
        }
        other => return Err(format!("text of element type {other}")),
    })
}

/// A variable's name as an error may quote it: control characters escaped (a corrupt
/// name's newline split an error over several lines) and at most 64 characters (MATLAB's
/// names have 63). A real name is unchanged.
fn printable_name(raw: &str) -> String {
    let escaped = crate::error::control_escaped(raw);
    match escaped.chars().count() {
        n if n > 64 => escaped.chars().take(63).chain(['…']).collect(),
        _ => escaped,
    }
}

#[cfg(test)]
mod printable_name_tests {
    use super::printable_name;

    #[test]
    fn a_corrupt_name_stays_on_one_line() {
        assert_eq!(printable_name("qm"), "qm");
        assert_eq!(printable_name("pulses_N"), "pulses_N");
        assert_eq!(printable_name("t\n\u{1}x"), "t\\n\\u{1}x");
        let long = printable_name(&"\n".repeat(100));
        assert_eq!(long.chars().count(), 64);
        assert!(!long.contains('\n'));
    }
}
