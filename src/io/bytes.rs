//! Helpers the codecs share for bytes taken from a file: fixed-size reads,
//! packed colors, counts from headers, and allocations that fail as errors.

use std::path::Path;

use crate::error::{Error, Result};

/// A file's bytes, or an error naming the file.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    use std::io::Read;
    let mut file = std::fs::File::open(path).map_err(Error::io(path))?;
    let len = file.metadata().map_err(Error::io(path))?.len();
    let mut bytes = Vec::new();
    reserve(&mut bytes, usize::try_from(len).unwrap_or(usize::MAX))?;
    file.read_to_end(&mut bytes).map_err(Error::io(path))?;
    Ok(bytes)
}

/// The start of a file for an error message: its first line within 16 bytes.
pub(crate) fn first_line(bytes: &[u8]) -> String {
    let head = &bytes[..bytes.len().min(16)];
    let head = head.split(|&b| b == b'\n').next().unwrap_or(head);
    String::from_utf8_lossy(head).into_owned()
}

/// The first N bytes of `bytes` (the caller knows there are enough).
#[inline]
pub(crate) fn array<const N: usize>(bytes: &[u8]) -> [u8; N] {
    let mut a = [0u8; N];
    a.copy_from_slice(&bytes[..N]);
    a
}

/// r, g, b of a packed 0xAARRGGBB value.
pub(crate) fn unpack(packed: u32) -> [u8; 3] {
    [(packed >> 16) as u8, (packed >> 8) as u8, packed as u8]
}

/// `packed` with its r, g, b replaced by `c`, its top (alpha) byte kept.
pub(crate) fn repack(packed: u32, c: [u8; 3]) -> u32 {
    (packed & 0xff00_0000) | (c[0] as u32) << 16 | (c[1] as u32) << 8 | c[2] as u32
}

/// New colors and their flags must cover the file's points.
pub(crate) fn check_color_update(
    points: usize,
    colors: &[[u8; 3]],
    rewrite: &[bool],
) -> Result<()> {
    if colors.len() != points || rewrite.len() != points {
        return Err(Error::LengthMismatch {
            what: format!(
                "{} colors and {} flags for a file of {points} points",
                colors.len(),
                rewrite.len()
            ),
        });
    }
    Ok(())
}

/// Room for `n` more items, or [`Error::OutOfMemory`] instead of an abort:
/// what readers and front ends use before copying a cloud of a size taken
/// from a file or a caller.
pub fn reserve<T>(v: &mut Vec<T>, n: usize) -> Result<()> {
    v.try_reserve_exact(n).map_err(|_| Error::OutOfMemory {
        what: format!("{n} × {} bytes", std::mem::size_of::<T>()),
    })
}

/// A count or size from a header: `Err` with what is wrong with `text` —
/// not a non-negative integer, or more than this build can address (on
/// wasm, 2³² − 1: a count the CLI reads can be too large for the page).
pub(crate) fn parse_count(text: &str) -> std::result::Result<usize, String> {
    let too_large = || {
        format!(
            "{text:?} is more than this build can address ({})",
            usize::MAX
        )
    };
    match text.parse::<u64>() {
        Ok(n) => usize::try_from(n).map_err(|_| too_large()),
        Err(e) if *e.kind() == std::num::IntErrorKind::PosOverflow => Err(too_large()),
        Err(_) => Err(format!("{text:?} is not a non-negative integer")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_count_is_a_non_negative_integer_this_build_can_address() {
        assert_eq!(parse_count("4096"), Ok(4096));
        assert_eq!(parse_count("0"), Ok(0));
        for bad in ["-1", "1.5", "", "12a"] {
            assert_eq!(
                parse_count(bad),
                Err(format!("{bad:?} is not a non-negative integer"))
            );
        }
        let huge = "99999999999999999999";
        assert_eq!(
            parse_count(huge),
            Err(format!(
                "{huge:?} is more than this build can address ({})",
                usize::MAX
            ))
        );
    }
}
