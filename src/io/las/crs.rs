//! A LAS-family file's coordinate system, from its header's VLRs and
//! EVLRs alone: what a set of files (SPEC §11) must share before its
//! points are taken as one cloud. GeoTIFF keys (LASF_Projection 34735, the
//! projected or else the geographic EPSG code) and OGC WKT
//! (LASF_Projection 2112, its top-level `AUTHORITY` or `ID` giving the
//! EPSG code) are read; two systems are the same when both name an EPSG
//! code and the codes are equal, else when their WKT texts are.

use super::layout::{EVLR_HEADER, VLR_HEADER, bad, le_u16, le_u32, le_u64, vlr_spans};
use crate::error::Result;
use crate::io::Input;

/// GeoTIFF's key directory record, and its keys naming EPSG codes.
const GEO_KEY_DIRECTORY: u16 = 34735;
const PROJECTED_CS_TYPE: u16 = 3072;
const GEOGRAPHIC_TYPE: u16 = 2048;
/// GeoTIFF's "user-defined" code: names no EPSG system.
const USER_DEFINED: u16 = 32767;
/// The OGC WKT record.
const OGC_WKT: u16 = 2112;

/// What a file says of its coordinate system.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CoordinateSystem {
    /// The EPSG code it names, if any.
    pub epsg: Option<u32>,
    /// Its WKT, if it holds one (trailing NULs and spaces removed).
    pub wkt: Option<String>,
}

impl CoordinateSystem {
    /// True when the two are the same system: equal EPSG codes where both
    /// name one, else equal WKT; two files that say nothing agree.
    pub fn same_as(&self, other: &CoordinateSystem) -> bool {
        match (self.epsg, other.epsg) {
            (Some(a), Some(b)) => a == b,
            _ => self.wkt == other.wkt && (self.wkt.is_some() || self.epsg == other.epsg),
        }
    }

    /// A short name for messages: "EPSG:2056", "a WKT without an EPSG code", "none".
    pub fn describe(&self) -> String {
        match (self.epsg, &self.wkt) {
            (Some(code), _) => format!("EPSG:{code}"),
            (None, Some(wkt)) => {
                let start: String = wkt.chars().take(40).collect();
                format!("the WKT {start:?}… (no EPSG code)")
            }
            (None, None) => "no coordinate system".into(),
        }
    }
}

/// The coordinate system `input` (a LAS, LAZ or COPC file) names in its
/// VLRs and EVLRs; a WKT's code wins over GeoTIFF keys when both are there.
pub fn coordinate_system(input: &Input) -> Result<CoordinateSystem> {
    let header = input.bytes_at(0, 375)?;
    if header.len() < 227 {
        return Err(bad(format!(
            "{}: a LAS header is at least 227 bytes, the file has {}",
            input.name(),
            header.len()
        )));
    }
    let (header_size, data_start) = (le_u16(&header, 94) as usize, le_u32(&header, 96) as usize);
    let head = input.bytes_at(0, data_start as u64)?;
    let mut records: Vec<(u16, Vec<u8>)> = Vec::new();
    for span in vlr_spans(&head, header_size, data_start)? {
        if head[span.start + 2..span.start + 18].starts_with(b"LASF_Projection\0") {
            let id = le_u16(&head, span.start + 18);
            records.push((id, head[span.start + VLR_HEADER..span.end].to_vec()));
        }
    }
    if header[25] >= 4 && header.len() >= 247 {
        let (mut at, count) = (le_u64(&header, 235), le_u32(&header, 243));
        for k in 0..count {
            let evlr = input.bytes_at(at, EVLR_HEADER as u64)?;
            if evlr.len() < EVLR_HEADER {
                return Err(bad(format!(
                    "{}: EVLR {k} at byte offset {at} runs past the end of the file",
                    input.name()
                )));
            }
            let length = le_u64(&evlr, 20);
            if evlr[2..18].starts_with(b"LASF_Projection\0") {
                let id = le_u16(&evlr, 18);
                records.push((id, input.bytes_at(at + EVLR_HEADER as u64, length)?));
            }
            at = at.saturating_add(EVLR_HEADER as u64).saturating_add(length);
        }
    }
    let mut system = CoordinateSystem::default();
    for (id, payload) in &records {
        match *id {
            GEO_KEY_DIRECTORY if system.epsg.is_none() => system.epsg = geo_key_epsg(payload),
            OGC_WKT => {
                let text = String::from_utf8_lossy(payload);
                let wkt = text.trim_end_matches(['\0', ' ', '\n', '\r']).to_string();
                system.epsg = wkt_epsg(&wkt).or(system.epsg);
                system.wkt = Some(wkt);
            }
            _ => {}
        }
    }
    Ok(system)
}

/// The EPSG code of GeoTIFF's key directory: the projected system's, else
/// the geographic one's (a value held in the key itself, not user-defined).
fn geo_key_epsg(payload: &[u8]) -> Option<u32> {
    let word = |k: usize| {
        payload
            .get(2 * k..2 * k + 2)
            .map(|_| le_u16(payload, 2 * k))
    };
    let keys = word(3)? as usize;
    let value = |wanted: u16| {
        (0..keys).find_map(|k| {
            let at = 4 + 4 * k;
            (word(at)? == wanted && word(at + 1)? == 0)
                .then(|| word(at + 3))
                .flatten()
        })
    };
    [PROJECTED_CS_TYPE, GEOGRAPHIC_TYPE]
        .into_iter()
        .find_map(|key| value(key).filter(|&code| code != 0 && code != USER_DEFINED))
        .map(u32::from)
}

/// The EPSG code a WKT's top-level system names: its own `AUTHORITY["EPSG",
/// "n"]` (WKT1) or `ID["EPSG",n]` (WKT2), not one of a system inside it.
fn wkt_epsg(wkt: &str) -> Option<u32> {
    let (mut depth, mut quoted, mut found) = (0usize, false, None);
    for (at, c) in wkt.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '[' | '(' if !quoted => {
                depth += 1;
                if depth == 2 {
                    let name = wkt[..at]
                        .rsplit([',', '[', '('])
                        .next()
                        .unwrap_or("")
                        .trim();
                    if name.eq_ignore_ascii_case("AUTHORITY") || name.eq_ignore_ascii_case("ID") {
                        found = epsg_of(&wkt[at + 1..]);
                    }
                }
            }
            ']' | ')' if !quoted => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    found
}

/// `"EPSG","2056"]…` or `"EPSG",2056]…` → 2056.
fn epsg_of(inside: &str) -> Option<u32> {
    let end = inside.find([']', ')'])?;
    let mut parts = inside[..end].split(',').map(|p| p.trim().trim_matches('"'));
    if !parts.next()?.eq_ignore_ascii_case("EPSG") {
        return None;
    }
    parts.next()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wkt_names_its_own_code_not_its_datum_s() {
        let wkt1 = r#"PROJCS["CH1903+ / LV95",GEOGCS["CH1903+",DATUM["CH1903+",AUTHORITY["EPSG","6150"]],AUTHORITY["EPSG","4150"]],UNIT["metre",1],AUTHORITY["EPSG","2056"]]"#;
        assert_eq!(wkt_epsg(wkt1), Some(2056));
        let wkt2 = r#"PROJCRS["RGF93 v1 / Lambert-93",BASEGEOGCRS["RGF93 v1",ID["EPSG",4171]],ID["EPSG",2154]]"#;
        assert_eq!(wkt_epsg(wkt2), Some(2154));
        // A compound system without a code of its own names none.
        let compound = r#"COMPD_CS["x",PROJCS["a",AUTHORITY["EPSG","26915"]],VERT_CS["b",AUTHORITY["EPSG","5703"]]]"#;
        assert_eq!(wkt_epsg(compound), None);
        assert_eq!(wkt_epsg(r#"LOCAL_CS["site"]"#), None);
    }

    #[test]
    fn geotiff_keys_give_the_projected_code_first() {
        // Version 1.1.0, three keys: model type, geographic 4326, projected 32618.
        let words: [u16; 16] = [
            1, 1, 0, 3, 1024, 0, 1, 1, 2048, 0, 1, 4326, 3072, 0, 1, 32618,
        ];
        let payload: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        assert_eq!(geo_key_epsg(&payload), Some(32618));
        let user_defined: Vec<u8> = [1u16, 1, 0, 1, 3072, 0, 1, 32767]
            .iter()
            .flat_map(|w| w.to_le_bytes())
            .collect();
        assert_eq!(geo_key_epsg(&user_defined), None);
        assert_eq!(geo_key_epsg(&[1, 0]), None);
    }

    #[test]
    fn systems_compare_by_code_then_by_text() {
        let code = |c| CoordinateSystem {
            epsg: Some(c),
            wkt: None,
        };
        let text = |t: &str| CoordinateSystem {
            epsg: None,
            wkt: Some(t.into()),
        };
        assert!(code(2056).same_as(&code(2056)));
        assert!(!code(2056).same_as(&code(2154)));
        assert!(text("LOCAL_CS[\"a\"]").same_as(&text("LOCAL_CS[\"a\"]")));
        assert!(!text("LOCAL_CS[\"a\"]").same_as(&text("LOCAL_CS[\"b\"]")));
        assert!(!code(2056).same_as(&CoordinateSystem::default()));
        assert!(CoordinateSystem::default().same_as(&CoordinateSystem::default()));
    }
}
