//! LZF, the compression of PCD's `binary_compressed` data (liblzf's format:
//! literal runs of up to 32 bytes and back-references of 3..=264 bytes at
//! distances up to 8 KiB). Our own, small, safe implementation.

/// Longest literal run.
const MAX_LITERAL: usize = 32;
/// Longest back-reference distance.
const MAX_OFFSET: usize = 1 << 13;
/// Longest back-reference.
const MAX_MATCH: usize = 264;
const HASH_BITS: u32 = 14;

/// Decompresses `input` into exactly `expected` bytes; `None` when the stream
/// is corrupt or does not hold that many.
pub(crate) fn decompress(input: &[u8], expected: usize) -> Option<Vec<u8>> {
    let mut out: Vec<u8> = Vec::new();
    out.try_reserve_exact(expected).ok()?;
    let mut i = 0;
    while i < input.len() {
        let ctrl = input[i] as usize;
        i += 1;
        if ctrl < 32 {
            let run = input.get(i..i + ctrl + 1)?;
            if out.len() + run.len() > expected {
                return None;
            }
            out.extend_from_slice(run);
            i += ctrl + 1;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += *input.get(i)? as usize;
                i += 1;
            }
            len += 2;
            let back = ((ctrl & 0x1f) << 8) + *input.get(i)? as usize + 1;
            i += 1;
            let start = out.len().checked_sub(back)?;
            if out.len() + len > expected {
                return None;
            }
            // Byte by byte: a reference may overlap what it produces.
            for k in 0..len {
                out.push(out[start + k]);
            }
        }
    }
    (out.len() == expected).then_some(out)
}

/// Compresses `input` into a stream [`decompress`] (and liblzf) reads back.
pub(crate) fn compress(input: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(input.len() / 2 + 16);
    let mut table = vec![usize::MAX; 1 << HASH_BITS];
    let hash = |at: usize| {
        let v = u32::from_le_bytes([input[at], input[at + 1], input[at + 2], 0]);
        (v.wrapping_mul(2_654_435_761) >> (32 - HASH_BITS)) as usize
    };
    let mut literal_start = 0;
    let mut i = 0;
    while i + 2 < input.len() {
        let h = hash(i);
        let candidate = table[h];
        table[h] = i;
        if candidate != usize::MAX
            && i - candidate <= MAX_OFFSET
            && input[candidate..candidate + 3] == input[i..i + 3]
        {
            let limit = (input.len() - i).min(MAX_MATCH);
            let mut len = 3;
            while len < limit && input[candidate + len] == input[i + len] {
                len += 1;
            }
            flush_literals(&mut out, &input[literal_start..i]);
            let back = i - candidate - 1;
            let code = len - 2;
            if code < 7 {
                out.push(((code << 5) | (back >> 8)) as u8);
            } else {
                out.push(((7 << 5) | (back >> 8)) as u8);
                out.push((code - 7) as u8);
            }
            out.push(back as u8);
            i += len;
            literal_start = i;
        } else {
            i += 1;
        }
    }
    flush_literals(&mut out, &input[literal_start..]);
    out
}

fn flush_literals(out: &mut Vec<u8>, mut literals: &[u8]) {
    while !literals.is_empty() {
        let run = literals.len().min(MAX_LITERAL);
        out.push((run - 1) as u8);
        out.extend_from_slice(&literals[..run]);
        literals = &literals[run..];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_runs_repeats_and_noise() {
        let mut noise = 0x1234_5678u32;
        let mut data: Vec<u8> = (0..5000)
            .map(|_| {
                noise ^= noise << 13;
                noise ^= noise >> 17;
                noise ^= noise << 5;
                noise as u8
            })
            .collect();
        data.extend(std::iter::repeat_n(7u8, 3000));
        data.extend((0..4000u32).map(|i| (i % 251) as u8));
        let packed = compress(&data);
        assert!(packed.len() < data.len());
        assert_eq!(decompress(&packed, data.len()).unwrap(), data);
        assert_eq!(decompress(&compress(&[]), 0).unwrap(), Vec::<u8>::new());
        assert_eq!(decompress(&compress(b"ab"), 2).unwrap(), b"ab");
    }

    #[test]
    fn corrupt_streams_are_refused() {
        let packed = compress(&[1, 2, 3, 1, 2, 3, 1, 2, 3, 1, 2, 3]);
        assert_eq!(decompress(&packed, 11), None); // more than expected
        assert_eq!(decompress(&packed, 13), None); // fewer
        assert_eq!(decompress(&[0x20, 0x05], 3), None); // reference before the start
        assert_eq!(decompress(&[0x03, 1, 2], 4), None); // literal run cut short
    }
}
