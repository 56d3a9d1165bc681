//! A reference file beside a streamed run: the input and the output
//! scored against a file of the same points (the clean cloud a noisy one
//! was made from), over every point valid in both — UQI, MSE and PSNR from
//! exact sums, as the whole run's `quality` gives them, without holding
//! either cloud. The reference's colors (and whether each point is valid
//! there) are copied once into the scratch space, four bytes a point, and
//! read beside the write pass in file order.

use std::io::{BufReader, BufWriter, Read, Write};

use super::budget::Pass;
use super::storage::{Scratch, ScratchFile};
use crate::cloud::is_valid_position;
use crate::error::{Error, Result};
use crate::io::Input;
use crate::io::stream::{Decoding, PointStream};
use crate::metric::{Quality, QualitySums};

/// The reference's colors in the scratch space.
pub(crate) const REFERENCE_COLORS: &str = "reference.bin";

/// Bytes a point takes there: r, g, b and 1 if its position is valid.
pub(crate) const REFERENCE_ENTRY: u64 = 4;

/// The input and the output scored against a reference file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgainstReference {
    /// The input against the reference.
    pub input: Quality,
    /// The output against the reference.
    pub output: Quality,
}

/// Copies `reference`'s colors into `scratch` for a run over `points`
/// points: a file of the same points, in any format the run streams (its
/// own whole-file decisions made by a scan). A count that differs is
/// refused by name.
pub(crate) fn keep_reference(
    reference: Input,
    points: u64,
    scratch: &dyn Scratch,
    progress: &(dyn Fn(Pass, u64, u64) + Sync),
) -> Result<()> {
    let name = reference.name().to_string();
    let stream = PointStream::open(reference, &mut |_, _| {}, Decoding::EachPass)?;
    if stream.points() != points {
        return Err(Error::LengthMismatch {
            what: format!(
                "the reference {name} has {} points and the input {points}: a reference must match it point for point",
                stream.points()
            ),
        });
    }
    let mut file = BufWriter::with_capacity(1 << 20, scratch.create(REFERENCE_COLORS)?);
    let length = stream.record_length();
    let failed = |e| scratch.error(REFERENCE_COLORS, e);
    stream.for_each_batch(&mut |first, records| {
        for (i, record) in records.chunks_exact(length).enumerate() {
            let [r, g, b] = stream.color(record, first + i as u64)?;
            let valid = is_valid_position(&stream.position(record));
            (file.write_all(&[r, g, b, valid as u8])).map_err(failed)?;
        }
        progress(
            Pass::ReadingReference,
            first + (records.len() / length) as u64,
            points,
        );
        Ok(())
    })?;
    let mut file = file.into_inner().map_err(|e| failed(e.into_error()))?;
    file.flush().map_err(failed)
}

/// The kept reference read beside a pass over the input, a batch at a
/// time, its sums added up.
pub(crate) struct ReferenceScore<'a> {
    colors: BufReader<Box<dyn ScratchFile + 'a>>,
    place: String,
    batch: Vec<u8>,
    input: QualitySums,
    output: QualitySums,
}

impl<'a> ReferenceScore<'a> {
    /// Reads the reference kept in `scratch` from its first point.
    pub(crate) fn open(scratch: &'a dyn Scratch) -> Result<Self> {
        Ok(ReferenceScore {
            colors: BufReader::with_capacity(1 << 20, scratch.open(REFERENCE_COLORS)?),
            place: scratch.locate(REFERENCE_COLORS),
            batch: Vec::new(),
            input: QualitySums::default(),
            output: QualitySums::default(),
        })
    }

    /// Reads the reference's entries for the next `count` points.
    pub(crate) fn next_batch(&mut self, count: usize) -> Result<()> {
        self.batch.resize(count * REFERENCE_ENTRY as usize, 0);
        (self.colors.read_exact(&mut self.batch)).map_err(|e| Error::Io {
            path: self.place.clone(),
            message: e.to_string(),
        })
    }

    /// Adds point `i` of the batch, valid in the input, with its colors
    /// before and after (skipped where the reference's position is not valid).
    pub(crate) fn add(&mut self, i: usize, before: [u8; 3], after: [u8; 3]) {
        let e = &self.batch[i * REFERENCE_ENTRY as usize..][..REFERENCE_ENTRY as usize];
        if e[3] == 1 {
            let reference = [e[0], e[1], e[2]];
            self.input.add(reference, before);
            self.output.add(reference, after);
        }
    }

    /// The scores, if at least two points are valid in both.
    pub(crate) fn scores(&self) -> Option<AgainstReference> {
        Some(AgainstReference {
            input: self.input.quality().ok()?,
            output: self.output.quality().ok()?,
        })
    }
}
