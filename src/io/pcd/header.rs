//! The PCD header: its lines kept to be written back, its fields, size
//! and data kind.

use super::types::{DataKind, Line, PcdField, bad};
use crate::error::Result;

/// PCL writes a float `rgb` in ascii as the integer of its bits, and says
/// so in TYPE.
pub(super) fn as_uint(f: &PcdField, kind: DataKind) -> bool {
    kind == DataKind::Ascii && f.name.eq_ignore_ascii_case("rgb") && f.kind == b'F'
}

/// Writes the header lines of a file read as `read` and written as `kind`.
pub(super) fn write_header(
    lines: &[Line],
    fields: &[PcdField],
    read: DataKind,
    kind: DataKind,
    out: &mut Vec<u8>,
) {
    for line in lines {
        let text = match line {
            Line::Text(t) => t.clone(),
            Line::Type(t) if !fields.iter().any(|f| as_uint(f, kind)) => t.clone(),
            Line::Type(_) => {
                let types: Vec<String> = fields
                    .iter()
                    .map(|f| {
                        (if as_uint(f, kind) {
                            'U'
                        } else {
                            f.kind as char
                        })
                        .to_string()
                    })
                    .collect();
                format!("TYPE {}", types.join(" "))
            }
            Line::Data(t) if kind == read => t.clone(),
            Line::Data(_) => format!("DATA {kind}"),
        };
        out.extend_from_slice(text.as_bytes());
        out.push(b'\n');
    }
}

pub(super) struct Header {
    pub(super) lines: Vec<Line>,
    pub(super) fields: Vec<PcdField>,
    pub(super) width: usize,
    pub(super) height: usize,
    pub(super) points: usize,
    pub(super) kind: DataKind,
    pub(super) body_start: usize,
}

pub(super) fn parse_header(bytes: &[u8]) -> Result<Header> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut lines = Vec::new();
    let (mut names, mut sizes, mut types, mut counts) = (None, None, None, None);
    let (mut width, mut height, mut points) = (None, None, None);
    loop {
        line_no += 1;
        let here = format!("header line {line_no}");
        let Some(len) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            return Err(bad(here, "the header ends before its `DATA` line"));
        };
        let raw = &bytes[pos..pos + len];
        pos += len + 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let text = std::str::from_utf8(raw).map_err(|_| bad(&here, "the line is not text"))?;
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        let Some(&keyword) = words.first() else {
            lines.push(Line::Text(text.to_string()));
            continue;
        };
        if keyword.starts_with('#') {
            lines.push(Line::Text(text.to_string()));
            continue;
        }
        let values = &words[1..];
        let number = |v: &str| crate::io::bytes::parse_count(v).map_err(|what| bad(&here, what));
        let numbers = || values.iter().map(|v| number(v)).collect::<Result<Vec<_>>>();
        match keyword {
            "VERSION" | "VIEWPOINT" => {}
            "FIELDS" => names = Some(values.iter().map(|s| s.to_string()).collect::<Vec<_>>()),
            "SIZE" => sizes = Some(numbers()?),
            "TYPE" => {
                let t = values
                    .iter()
                    .map(|v| match *v {
                        "I" | "U" | "F" => Ok(v.as_bytes()[0]),
                        _ => Err(bad(
                            &here,
                            format!("unknown TYPE {v:?} (expected I, U or F)"),
                        )),
                    })
                    .collect::<Result<Vec<_>>>()?;
                types = Some(t);
                lines.push(Line::Type(text.to_string()));
                continue;
            }
            "COUNT" => counts = Some(numbers()?),
            "WIDTH" => width = Some(single(values, &here, number)?),
            "HEIGHT" => height = Some(single(values, &here, number)?),
            "POINTS" => points = Some(single(values, &here, number)?),
            "DATA" => {
                let kind = match values {
                    [k] => k.parse::<DataKind>().map_err(|_| {
                        bad(
                            &here,
                            format!(
                                "unknown DATA {k:?} (expected ascii, binary or binary_compressed)"
                            ),
                        )
                    })?,
                    _ => return Err(bad(&here, "expected `DATA ascii|binary|binary_compressed`")),
                };
                lines.push(Line::Data(text.to_string()));
                let names = names.ok_or_else(|| bad(&here, "no FIELDS line before DATA"))?;
                let sizes = sizes.ok_or_else(|| bad(&here, "no SIZE line before DATA"))?;
                let types = types.ok_or_else(|| bad(&here, "no TYPE line before DATA"))?;
                let counts = counts.unwrap_or_else(|| vec![1; names.len()]);
                if sizes.len() != names.len()
                    || types.len() != names.len()
                    || counts.len() != names.len()
                {
                    return Err(bad(
                        "header",
                        format!(
                            "{} FIELDS but {} SIZE, {} TYPE and {} COUNT values",
                            names.len(),
                            sizes.len(),
                            types.len(),
                            counts.len()
                        ),
                    ));
                }
                let fields = make_fields(names, &sizes, &types, &counts)?;
                let width = width.ok_or_else(|| bad(&here, "no WIDTH line before DATA"))?;
                let height = height.unwrap_or(1);
                let points = points.unwrap_or(width.saturating_mul(height));
                if width.checked_mul(height) != Some(points) {
                    return Err(bad(
                        "header",
                        format!("WIDTH {width} × HEIGHT {height} is not POINTS {points}"),
                    ));
                }
                return Ok(Header {
                    lines,
                    fields,
                    width,
                    height,
                    points,
                    kind,
                    body_start: pos,
                });
            }
            other => return Err(bad(here, format!("unknown header keyword {other:?}"))),
        }
        lines.push(Line::Text(text.to_string()));
    }
}

pub(super) fn single(
    values: &[&str],
    here: &str,
    number: impl Fn(&str) -> Result<usize>,
) -> Result<usize> {
    match values {
        [v] => number(v),
        _ => Err(bad(here, "expected one value")),
    }
}

pub(super) fn make_fields(
    names: Vec<String>,
    sizes: &[usize],
    types: &[u8],
    counts: &[usize],
) -> Result<Vec<PcdField>> {
    let mut offset = 0usize;
    let mut fields = Vec::with_capacity(names.len());
    for (k, name) in names.into_iter().enumerate() {
        let (size, kind, count) = (sizes[k], types[k], counts[k]);
        let valid_size = match kind {
            b'F' => matches!(size, 4 | 8),
            _ => matches!(size, 1 | 2 | 4 | 8),
        };
        if !valid_size || count == 0 {
            return Err(bad(
                "header",
                format!(
                    "field `{name}` has TYPE {} SIZE {size} COUNT {count}",
                    kind as char
                ),
            ));
        }
        if name != "_" && fields.iter().any(|f: &PcdField| f.name == name) {
            return Err(bad("header", format!("field `{name}` declared twice")));
        }
        let bytes = size
            .checked_mul(count)
            .filter(|b| *b <= 1 << 20)
            .ok_or_else(|| bad("header", format!("field `{name}` is too large")))?;
        fields.push(PcdField {
            name,
            size,
            kind,
            count,
            offset,
        });
        offset += bytes;
    }
    Ok(fields)
}
