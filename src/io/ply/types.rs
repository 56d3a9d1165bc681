//! PLY's scalar types and property declarations.

use crate::io::bytes::array;
use crate::options::named_enum;

named_enum!(
    /// PLY body encodings (SPEC §9).
    Format, "PLY format", {
    /// Whitespace-separated text.
    Ascii => "ascii",
    /// Little-endian binary.
    BinaryLittleEndian => "binary_little_endian",
    /// Big-endian binary.
    BinaryBigEndian => "binary_big_endian",
});

/// The eight PLY scalar types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarType {
    /// int8
    Char,
    /// uint8
    UChar,
    /// int16
    Short,
    /// uint16
    UShort,
    /// int32
    Int,
    /// uint32
    UInt,
    /// float32
    Float,
    /// float64
    Double,
}

impl ScalarType {
    /// Both spellings PLY writers use (`uchar` and `uint8`, …).
    pub fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => ScalarType::Char,
            "uchar" | "uint8" => ScalarType::UChar,
            "short" | "int16" => ScalarType::Short,
            "ushort" | "uint16" => ScalarType::UShort,
            "int" | "int32" => ScalarType::Int,
            "uint" | "uint32" => ScalarType::UInt,
            "float" | "float32" => ScalarType::Float,
            "double" | "float64" => ScalarType::Double,
            _ => return None,
        })
    }

    /// The classic name.
    pub fn name(self) -> &'static str {
        match self {
            ScalarType::Char => "char",
            ScalarType::UChar => "uchar",
            ScalarType::Short => "short",
            ScalarType::UShort => "ushort",
            ScalarType::Int => "int",
            ScalarType::UInt => "uint",
            ScalarType::Float => "float",
            ScalarType::Double => "double",
        }
    }

    /// Bytes in binary.
    pub fn size(self) -> usize {
        match self {
            ScalarType::Char | ScalarType::UChar => 1,
            ScalarType::Short | ScalarType::UShort => 2,
            ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
            ScalarType::Double => 8,
        }
    }

    /// Reads a value stored little-endian at the start of `bytes` as f64
    /// (exact for every PLY type).
    pub fn read_f64(self, bytes: &[u8]) -> f64 {
        match self {
            ScalarType::Char => bytes[0] as i8 as f64,
            ScalarType::UChar => bytes[0] as f64,
            ScalarType::Short => i16::from_le_bytes(array(bytes)) as f64,
            ScalarType::UShort => u16::from_le_bytes(array(bytes)) as f64,
            ScalarType::Int => i32::from_le_bytes(array(bytes)) as f64,
            ScalarType::UInt => u32::from_le_bytes(array(bytes)) as f64,
            ScalarType::Float => f32::from_le_bytes(array(bytes)) as f64,
            ScalarType::Double => f64::from_le_bytes(array(bytes)),
        }
    }
}

/// A property: one scalar, or a list with its count and item types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PropertyType {
    /// A single value.
    Scalar(ScalarType),
    /// A count followed by that many items.
    List {
        /// Type of the count.
        count: ScalarType,
        /// Type of each item.
        item: ScalarType,
    },
}

/// One `property` line of the header.
#[derive(Debug, Clone, PartialEq)]
pub struct Property {
    /// Property name.
    pub name: String,
    /// Its type.
    pub ty: PropertyType,
    /// The header line as written, for writing back unchanged.
    pub(crate) declaration: String,
}

/// One `element` of the file and its records, stored little-endian.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Element name (`vertex`, `face`, …).
    pub name: String,
    /// Number of records.
    pub count: usize,
    /// Properties in order.
    pub properties: Vec<Property>,
    pub(crate) declaration: String,
    /// The records in binary little-endian form, whatever the file's format.
    pub(crate) data: Vec<u8>,
}

impl Element {
    /// The records, little-endian whatever the file's format, in file order.
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// Bytes per record when there is no list property.
    pub(crate) fn fixed_stride(&self) -> Option<usize> {
        self.properties
            .iter()
            .map(|p| match p.ty {
                PropertyType::Scalar(t) => Some(t.size()),
                PropertyType::List { .. } => None,
            })
            .sum()
    }

    /// The size of each property's scalar, in order (0 for a list): what
    /// a fixed-size record's bytes are reversed by between endiannesses.
    pub(crate) fn scalar_sizes(&self) -> Vec<usize> {
        (self.properties.iter())
            .map(|p| match p.ty {
                PropertyType::Scalar(t) => t.size(),
                PropertyType::List { .. } => 0,
            })
            .collect()
    }

    /// The fewest bytes one record can take in binary (lists empty).
    pub(crate) fn min_record_bytes(&self) -> usize {
        self.properties
            .iter()
            .map(|p| match p.ty {
                PropertyType::Scalar(t) => t.size(),
                PropertyType::List { count, .. } => count.size(),
            })
            .sum()
    }
}
