//! The PLY header: magic, format, comments, obj_info, elements, properties.

use super::types::{Element, Format, Property, PropertyType, ScalarType};
use crate::error::{Error, Result};

/// One header line, kept in order so the file is written back as it was read.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum HeaderLine {
    /// The `format` line (rewritten when the output format changes).
    Format,
    /// A `comment` or `obj_info` line (or a blank one), verbatim: its bytes
    /// in the file's header text, which need not be UTF-8 (writers put
    /// Latin-1 in comments). One buffer for all of them, so that a header of
    /// megabytes of comments costs its size once.
    Text(std::ops::Range<usize>),
    /// An `element` line and its `property` lines (index into the elements).
    Element(usize),
}

pub(crate) struct Header {
    pub format: Format,
    pub lines: Vec<HeaderLine>,
    /// The bytes of the `Text` lines.
    pub text: Vec<u8>,
    pub elements: Vec<Element>,
    /// Byte offset of the body.
    pub body_start: usize,
    /// Number of lines in the header (for ascii body line numbers).
    pub line_count: usize,
}

pub(crate) fn parse_header(bytes: &[u8]) -> Result<Header> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut format = None;
    let mut lines = Vec::new();
    // Sized once: up to where the header seems to end.
    let header_len = bytes
        .windows(11)
        .position(|w| w == b"\nend_header")
        .unwrap_or(0);
    let mut header_text = Vec::new();
    crate::io::reserve(&mut header_text, header_len)?;
    let mut push_text = |lines: &mut Vec<HeaderLine>, raw: &[u8]| {
        let start = header_text.len();
        header_text.extend_from_slice(raw);
        lines.push(HeaderLine::Text(start..header_text.len()));
    };
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let Some(len) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            if line_no == 0 {
                return Err(bad_magic(bytes));
            }
            return Err(Error::BadHeader {
                line: line_no + 1,
                message: "the header has no `end_header` line".into(),
            });
        };
        let raw = &bytes[pos..pos + len];
        pos += len + 1;
        line_no += 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let free_text = |keyword: &[u8]| {
            raw.strip_prefix(keyword)
                .is_some_and(|rest| rest.first().is_none_or(|b| b.is_ascii_whitespace()))
        };
        if line_no > 1 && (free_text(b"comment") || free_text(b"obj_info")) {
            push_text(&mut lines, raw);
            continue;
        }
        let Ok(text) = std::str::from_utf8(raw) else {
            if line_no == 1 {
                return Err(bad_magic(bytes));
            }
            return Err(Error::BadHeader {
                line: line_no,
                message: "the header line is not text".into(),
            });
        };
        if line_no == 1 {
            if text.trim_end() != "ply" {
                return Err(bad_magic(bytes));
            }
            continue;
        }
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        let bad = |message: String| Error::BadHeader {
            line: line_no,
            message,
        };
        match words.first().copied() {
            None => push_text(&mut lines, raw),
            Some("end_header") => {
                let format =
                    format.ok_or_else(|| bad("`end_header` before any `format` line".into()))?;
                return Ok(Header {
                    format,
                    lines,
                    text: header_text,
                    elements,
                    body_start: pos,
                    line_count: line_no,
                });
            }
            Some("format") => {
                if format.is_some() {
                    return Err(bad("a second `format` line".into()));
                }
                let f = match (words.get(1), words.get(2)) {
                    (Some(name), Some(&"1.0")) if words.len() == 3 => name.parse::<Format>().ok(),
                    _ => None,
                };
                format = Some(f.ok_or_else(|| Error::UnknownFormat {
                    line: line_no,
                    format: words[1..].join(" "),
                })?);
                lines.push(HeaderLine::Format);
            }
            Some("element") => {
                let (Some(name), Some(count), 3) = (words.get(1), words.get(2), words.len()) else {
                    return Err(bad("expected `element NAME COUNT`".into()));
                };
                let count = crate::io::bytes::parse_count(count)
                    .map_err(|what| bad(format!("element count {what}")))?;
                lines.push(HeaderLine::Element(elements.len()));
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                    declaration: text.to_string(),
                    data: Vec::new(),
                });
            }
            Some("property") => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| bad("`property` before any `element`".into()))?;
                let scalar = |name: &str| {
                    ScalarType::parse(name).ok_or_else(|| Error::UnknownPropertyType {
                        line: line_no,
                        type_name: name.to_string(),
                    })
                };
                let (ty, name) = match words.as_slice() {
                    ["property", "list", count, item, name] => {
                        let count = scalar(count)?;
                        if matches!(count, ScalarType::Float | ScalarType::Double) {
                            return Err(bad(format!(
                                "list count type {} must be an integer type",
                                count.name()
                            )));
                        }
                        (
                            PropertyType::List {
                                count,
                                item: scalar(item)?,
                            },
                            name,
                        )
                    }
                    ["property", "list", ..] => {
                        return Err(bad(
                            "expected `property list COUNT_TYPE ITEM_TYPE NAME`".into()
                        ));
                    }
                    ["property", ty, name] => (PropertyType::Scalar(scalar(ty)?), name),
                    _ => return Err(bad("expected `property TYPE NAME`".into())),
                };
                if element.properties.iter().any(|p| p.name == *name) {
                    return Err(bad(format!(
                        "property `{name}` declared twice in element `{}`",
                        element.name
                    )));
                }
                element.properties.push(Property {
                    name: name.to_string(),
                    ty,
                    declaration: text.to_string(),
                });
            }
            Some(other) => return Err(bad(format!("unknown header keyword {other:?}"))),
        }
    }
}

fn bad_magic(bytes: &[u8]) -> Error {
    Error::BadMagic {
        found: crate::io::bytes::first_line(bytes),
    }
}
