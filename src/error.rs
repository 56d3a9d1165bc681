//! The one error type of colorsmooth.
//!
//! Every bad input becomes a value of [`Error`] whose message names the
//! problem and, for files, where it is (line or byte offset). Nothing in the
//! core panics on user input: in wasm a panic would kill the instance.

/// Everything that can go wrong in colorsmooth.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file does not start with the `ply` magic line.
    #[error("not a PLY file: the first line must be `ply` (found {found:?})")]
    BadMagic {
        /// The first bytes of the file, lossily decoded.
        found: String,
    },
    /// The `format` line names an unknown format or version.
    #[error(
        "PLY header line {line}: unknown format {format:?} (expected ascii, binary_little_endian or binary_big_endian, version 1.0)"
    )]
    UnknownFormat {
        /// Header line number (1-based).
        line: usize,
        /// The format as written.
        format: String,
    },
    /// A property declares a scalar type PLY does not know.
    #[error("PLY header line {line}: unknown property type {type_name:?}")]
    UnknownPropertyType {
        /// Header line number (1-based).
        line: usize,
        /// The type as written.
        type_name: String,
    },
    /// Any other malformed header line (or a header without `end_header`).
    #[error("PLY header line {line}: {message}")]
    BadHeader {
        /// Header line number (1-based).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The vertex element lacks one of x, y, z.
    #[error("PLY vertex element has no `{axis}` property (x, y and z are required)")]
    MissingPosition {
        /// The missing axis name.
        axis: &'static str,
    },
    /// The vertex element has no complete color triple.
    #[error(
        "PLY vertex element has no colors: expected red/green/blue, diffuse_red/diffuse_green/diffuse_blue or r/g/b"
    )]
    MissingColor,
    /// A position or color property has a type colorsmooth cannot use.
    #[error("PLY vertex property `{property}` has type {type_name}, expected {expected}")]
    UnsupportedPropertyType {
        /// Property name.
        property: String,
        /// Its declared type.
        type_name: &'static str,
        /// The types accepted for it.
        expected: &'static str,
    },
    /// The vertex element holds a list property.
    #[error(
        "PLY vertex element has list property `{property}`: lists are only allowed in other elements"
    )]
    ListInVertex {
        /// Property name.
        property: String,
    },
    /// There is no `element vertex` at all.
    #[error("PLY header declares no `vertex` element")]
    MissingVertexElement,
    /// An ascii body token that is not a number of the declared type.
    #[error(
        "PLY ascii body line {line}: {token:?} is not a valid {type_name} (element `{element}`, property `{property}`)"
    )]
    BadAsciiToken {
        /// Line number in the file (1-based, header included).
        line: usize,
        /// The token as written.
        token: String,
        /// The declared type.
        type_name: &'static str,
        /// Element name.
        element: String,
        /// Property name.
        property: String,
    },
    /// The body ends before every declared element has been read.
    #[error(
        "PLY body truncated at byte offset {offset}: element `{element}` needs more data than the file holds"
    )]
    Truncated {
        /// Byte offset from the start of the file where data ran out.
        offset: usize,
        /// Element being read.
        element: String,
    },
    /// The header declares more data than the file could possibly hold.
    #[error(
        "PLY body truncated at byte offset {offset}: the header declares {declared} `{element}` records (with what precedes them, at least {needed} bytes) but the body holds only {available} bytes"
    )]
    DeclaredTooLarge {
        /// Byte offset where the file ends.
        offset: usize,
        /// Element name.
        element: String,
        /// Declared record count.
        declared: u64,
        /// Minimum bytes the declaration needs.
        needed: u64,
        /// Bytes present after the header.
        available: u64,
    },
    /// A list whose count is negative.
    #[error("PLY element `{element}` property `{property}` at {location}: negative list count")]
    BadListCount {
        /// Element name.
        element: String,
        /// Property name.
        property: String,
        /// Where (line or byte offset).
        location: String,
    },
    /// Bytes remain after the last declared element.
    #[error("PLY file has trailing data at byte offset {offset} after the last element")]
    TrailingData {
        /// Byte offset of the first unexpected byte.
        offset: usize,
    },
    /// A float or double color that is NaN.
    #[error("PLY vertex {vertex}: color `{property}` is NaN")]
    NanColor {
        /// Vertex index (0-based).
        vertex: usize,
        /// Property name.
        property: String,
    },
    /// The first bytes match no format colorsmooth reads.
    #[error(
        "not a point cloud file colorsmooth reads: expected PLY (`ply`), LAS/LAZ (`LASF`) or PCD (`# .PCD`, `VERSION` or `FIELDS`) at the start, found {found:?}"
    )]
    UnknownFileFormat {
        /// The first bytes of the file, lossily decoded.
        found: String,
    },
    /// A file without colors the filters can use.
    #[error("{format} file has no colors: expected {expected}")]
    NoColors {
        /// The container ("PCD", "LAS").
        format: &'static str,
        /// What would have been colors.
        expected: &'static str,
    },
    /// A malformed PCD file.
    #[error("PCD {location}: {message}")]
    BadPcd {
        /// Where (header line, data line or byte offset).
        location: String,
        /// What is wrong.
        message: String,
    },
    /// A malformed LAS or LAZ file.
    #[error("LAS file: {message}")]
    BadLas {
        /// What is wrong (with its byte offset where there is one).
        message: String,
    },
    /// An output encoding the input's container cannot be written in.
    #[error("{container} files are written as {expected}; `{encoding}` is not one of them")]
    WrongEncoding {
        /// The input's container.
        container: &'static str,
        /// The encoding asked for.
        encoding: &'static str,
        /// The encodings allowed.
        expected: &'static str,
    },
    /// An allocation whose size came from a file failed.
    #[error("out of memory: could not allocate {what}")]
    OutOfMemory {
        /// What was being allocated.
        what: String,
    },
    /// A run within a memory budget (SPEC §10) that the budget cannot hold.
    #[error("memory budget: {message}")]
    OverBudget {
        /// What does not fit, with the figures.
        message: String,
    },
    /// A file a run within a memory budget cannot stream.
    #[error(
        "{container} files are read whole, not streamed within a memory budget (LAS, LAZ, COPC, binary PLY and binary PCD are): {reason}"
    )]
    NotStreamable {
        /// "ascii PLY", "ascii PCD" or "binary_compressed PCD".
        container: &'static str,
        /// What to do instead.
        reason: &'static str,
    },
    /// A run whose estimated work exceeds the budget (SPEC §9).
    #[error("{}", too_much_work(*.estimate, *.max_pairs, *.radius, *.points, "max_pairs"))]
    TooMuchWork {
        /// The estimated pairs (as f64 for the message's notation).
        estimate: f64,
        /// The budget.
        max_pairs: f64,
        /// The query radius.
        radius: f64,
        /// Valid points.
        points: usize,
    },
    /// A parameter out of its allowed range (SPEC §1, §6).
    #[error("{}", invalid_parameter(name, value, reason))]
    InvalidParameter {
        /// Parameter name as the user knows it.
        name: &'static str,
        /// The value given, formatted.
        value: String,
        /// What values are allowed.
        reason: &'static str,
    },
    /// Positions and colors (or other per-point arrays) disagree in length.
    #[error("length mismatch: {what}")]
    LengthMismatch {
        /// Which arrays and their lengths.
        what: String,
    },
    /// A metric needs at least two points valid in both clouds.
    #[error("UQI needs at least 2 points valid in both clouds, found {valid}")]
    TooFewPoints {
        /// Number of points valid in both.
        valid: usize,
    },
    /// The windowed UQI needs an organized cloud with at least one complete window.
    #[error("the windowed UQI needs {needs}")]
    NoWindows {
        /// What was missing.
        needs: String,
    },
    /// An unknown name (filter, method, scene, noise kind, format…).
    #[error("unknown {what} {name:?}; expected one of {expected}")]
    UnknownName {
        /// What kind of name.
        what: &'static str,
        /// The name given.
        name: String,
        /// The accepted names.
        expected: String,
    },
    /// An options object has a key the call does not take.
    #[error("unknown {what} key {key:?}; expected one of {expected}")]
    UnknownOptionKey {
        /// Which options object ("option", "noise option", …).
        what: &'static str,
        /// The key given.
        key: String,
        /// The keys accepted.
        expected: String,
    },
    /// An option's value has the wrong type.
    #[error("{option} must be {expected}, got {got}")]
    OptionType {
        /// The object and key ("option radius").
        option: String,
        /// The type wanted.
        expected: &'static str,
        /// The value given, described.
        got: String,
    },
    /// A required option is absent.
    #[error("{option} is required: {expected}")]
    MissingOption {
        /// The object and key ("noise option kind").
        option: String,
        /// What it may be.
        expected: &'static str,
    },
    /// A three.js color attribute whose layout does not describe colors.
    #[error("the color attribute {message}")]
    BadColorAttribute {
        /// What is wrong with it.
        message: String,
    },
    /// Files given as one set (SPEC §11) that do not make one cloud.
    #[error("a set of files: {message}")]
    NotOneSet {
        /// Which files, and what differs.
        message: String,
    },
    /// What is wrong with one file of a set, naming it.
    #[error("{file}: {error}")]
    InFile {
        /// The file, as its input names it.
        file: String,
        /// What is wrong with it.
        error: Box<Error>,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The path involved.
        path: String,
        /// The system's message.
        message: String,
    },
}

/// `Result` with colorsmooth's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// The error of an I/O call on `path`: `.map_err(Error::io(&path))`.
    pub fn io(path: &std::path::Path) -> impl Fn(std::io::Error) -> Error + '_ {
        move |e| Error::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }

    pub(crate) fn invalid(
        name: &'static str,
        value: impl std::fmt::Display,
        reason: &'static str,
    ) -> Self {
        Error::InvalidParameter {
            name,
            value: value.to_string(),
            reason,
        }
    }
}

pub(crate) fn invalid_parameter(name: &str, value: &str, reason: &str) -> String {
    format!("invalid parameter {name} = {value}: {reason}")
}

pub(crate) fn too_much_work(
    estimate: f64,
    max_pairs: f64,
    radius: f64,
    points: usize,
    budget: &str,
) -> String {
    format!(
        "this run would visit about {estimate:.2e} neighbour pairs (radius {radius} m over {points} valid points), above the work budget {budget} = {max_pairs:.2e}: use a smaller radius, or raise {budget}"
    )
}
