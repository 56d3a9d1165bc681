//! A virtual point cloud (VPC: PDAL wrench's and QGIS's index of many
//! files as one layer) of LAS-family files, from their headers alone: a
//! STAC ItemCollection (GeoJSON FeatureCollection) with an item per file —
//! its point count, point format's dimensions, coordinate system
//! (`proj:epsg`, `proj:wkt2`) and 3D box in its own coordinates
//! (`proj:bbox`, `proj:geometry`, which readers use before the WGS 84
//! ones). Without a projection library the WGS 84 `bbox` and `geometry`
//! are those same native values, as wrench writes them when it cannot
//! transform.

use serde_json::{Value, json};

use super::crs::coordinate_system;
use super::layout::{bad, declared_points, le_f64, le_u16, vlr_spans};
use crate::error::Result;
use crate::io::Input;

/// The VPC of `files`: each with the `href` the VPC names it by (relative
/// to the VPC, `./name`) and its input, read for its header and VLRs.
pub fn virtual_point_cloud(files: &[(String, &Input)]) -> Result<String> {
    let features = (files.iter())
        .map(|(href, input)| item(href, input))
        .collect::<Result<Vec<Value>>>()?;
    let collection = json!({"type": "FeatureCollection", "features": features});
    let mut text = serde_json::to_string_pretty(&collection).unwrap_or_default();
    text.push('\n');
    Ok(text)
}

/// The STAC item of one file.
fn item(href: &str, input: &Input) -> Result<Value> {
    let header = input.bytes_at(0, 375)?;
    let points = declared_points(&header)?;
    let (header_size, data_start) = (
        le_u16(&header, 94) as usize,
        u32::from_le_bytes(crate::io::bytes::array(&header[96..])) as usize,
    );
    let head = input.bytes_at(0, data_start as u64)?;
    let copc = vlr_spans(&head, header_size, data_start)?
        .iter()
        .any(|s| s.copc);
    let format = header[104] & 0x3f;
    let compressed = header[104] & 0xc0 != 0;
    // max x, min x, max y, min y, max z, min z.
    let bound = |k: usize| le_f64(&header, 179 + 8 * k);
    let (min, max) = (
        [bound(1), bound(3), bound(5)],
        [bound(0), bound(2), bound(4)],
    );
    if !min.iter().chain(&max).all(|v| v.is_finite()) {
        return Err(bad(format!(
            "{}: the header's bounds {min:?} to {max:?} are not finite",
            input.name()
        )));
    }
    let bbox = json!([min[0], min[1], min[2], max[0], max[1], max[2]]);
    let ring = [
        [min[0], min[1]],
        [max[0], min[1]],
        [max[0], max[1]],
        [min[0], max[1]],
        [min[0], min[1]],
    ];
    let geometry = json!({"type": "Polygon", "coordinates": [ring]});
    let system = coordinate_system(input)?;
    let (day, year) = (le_u16(&header, 90), le_u16(&header, 92));
    let datetime = match (year, day) {
        (1970..=9999, 1..=366) => Value::String(date_of(year, day)),
        _ => Value::Null,
    };
    let id = href.rsplit('/').next().unwrap_or(href);
    let encoding = match (copc, compressed) {
        (true, _) => "application/vnd.laszip+copc",
        (false, true) => "application/vnd.laszip",
        (false, false) => "application/vnd.las",
    };
    let mut properties = json!({
        "datetime": datetime,
        "pc:count": points,
        "pc:type": "lidar",
        "pc:encoding": encoding,
        "pc:schemas": schema(format),
        "proj:bbox": bbox,
        "proj:geometry": geometry,
        "proj:wkt2": system.wkt,
    });
    if let Some(code) = system.epsg {
        properties["proj:epsg"] = json!(code);
    }
    if datetime.is_null() {
        // STAC: a null datetime needs a range; the header gives none.
        properties["start_datetime"] = json!("1970-01-01T00:00:00Z");
        properties["end_datetime"] = json!("9999-12-31T23:59:59Z");
    }
    Ok(json!({
        "type": "Feature",
        "stac_version": "1.0.0",
        "stac_extensions": [
            "https://stac-extensions.github.io/pointcloud/v1.0.0/schema.json",
            "https://stac-extensions.github.io/projection/v1.1.0/schema.json"
        ],
        "id": id,
        "geometry": geometry,
        "bbox": bbox,
        "properties": properties,
        "links": [],
        "assets": {"data": {"href": href, "roles": ["data"]}},
    }))
}

/// Day `day` of `year` as an RFC 3339 date at midnight UTC.
fn date_of(year: u16, day: u16) -> String {
    let leap = (year.is_multiple_of(4) && !year.is_multiple_of(100)) || year.is_multiple_of(400);
    let lengths = [
        31,
        if leap { 29 } else { 28 },
        31,
        30,
        31,
        30,
        31,
        31,
        30,
        31,
        30,
        31,
    ];
    let (mut month, mut left) = (0, day.min(if leap { 366 } else { 365 }));
    while left > lengths[month] {
        left -= lengths[month];
        month += 1;
    }
    format!("{year:04}-{:02}-{left:02}T00:00:00Z", month + 1)
}

/// The dimensions of point format `format` as PDAL names them.
fn schema(format: u8) -> Vec<Value> {
    let mut dims: Vec<(&str, &str, u8)> = vec![
        ("X", "floating", 8),
        ("Y", "floating", 8),
        ("Z", "floating", 8),
        ("Intensity", "unsigned", 2),
        ("ReturnNumber", "unsigned", 1),
        ("NumberOfReturns", "unsigned", 1),
        ("ScanDirectionFlag", "unsigned", 1),
        ("EdgeOfFlightLine", "unsigned", 1),
        ("Classification", "unsigned", 1),
    ];
    let extended = format >= 6;
    if extended {
        dims.extend([
            ("ScanChannel", "unsigned", 1),
            ("ClassFlags", "unsigned", 1),
        ]);
    }
    dims.extend([
        ("ScanAngleRank", "floating", 4),
        ("UserData", "unsigned", 1),
        ("PointSourceId", "unsigned", 2),
    ]);
    if extended || matches!(format, 1 | 3 | 4 | 5) {
        dims.push(("GpsTime", "floating", 8));
    }
    if matches!(format, 2 | 3 | 5 | 7 | 8 | 10) {
        dims.extend([
            ("Red", "unsigned", 2),
            ("Green", "unsigned", 2),
            ("Blue", "unsigned", 2),
        ]);
    }
    if matches!(format, 8 | 10) {
        dims.push(("Infrared", "unsigned", 2));
    }
    (dims.into_iter())
        .map(|(name, kind, size)| json!({"name": name, "type": kind, "size": size}))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_days_are_calendar_dates() {
        assert_eq!(date_of(2024, 1), "2024-01-01T00:00:00Z");
        assert_eq!(date_of(2024, 60), "2024-02-29T00:00:00Z");
        assert_eq!(date_of(2023, 60), "2023-03-01T00:00:00Z");
        assert_eq!(date_of(2023, 365), "2023-12-31T00:00:00Z");
    }
}
