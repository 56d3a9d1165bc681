//! The paper's own numbers (Table 1) and settings, which our tables set
//! beside ours.

use super::*;

/// A row of the paper's Table 1 (one synthetic Kinect scene, 640×480).
pub(super) struct PaperRow {
    pub(super) family: &'static str,
    pub(super) method: Method,
    pub(super) config: &'static str,
    pub(super) uqi: f64,
    pub(super) seconds: f64,
}

pub(super) const fn paper(
    family: &'static str,
    method: Method,
    config: &'static str,
    uqi: f64,
    seconds: f64,
) -> PaperRow {
    PaperRow {
        family,
        method,
        config,
        uqi,
        seconds,
    }
}

pub(super) const PAPER_TABLE_1: &[PaperRow] = &[
    paper(
        "gaussian",
        Method::Original,
        "Gaussian, r = 0.03",
        0.36,
        3.11,
    ),
    paper(
        "gaussian",
        Method::Discrimination,
        "Gaussian, r = 0.03, t = 4.5",
        0.39,
        3.10,
    ),
    paper(
        "gaussian",
        Method::Variation,
        "Gaussian, r = 0.11, t = 4.5",
        0.56,
        49.9,
    ),
    paper(
        "gaussian",
        Method::Batch,
        "Gaussian, r = 0.11, t = 4",
        0.50,
        17.1,
    ),
    paper(
        "salt-pepper",
        Method::Original,
        "bilateral σc = 1, r = 0.01",
        0.64,
        1.12,
    ),
    paper(
        "salt-pepper",
        Method::Discrimination,
        "bilateral σc = 5, r = 0.01, t = 2",
        0.64,
        2.1,
    ),
    paper(
        "salt-pepper",
        Method::Variation,
        "bilateral σc = 5, r = 0.01, t = 0.25",
        0.69,
        13.11,
    ),
    paper(
        "salt-pepper",
        Method::Batch,
        "bilateral σc = 5, r = 0.01, t = 0.25",
        0.69,
        12.1,
    ),
    paper(
        "vignetting",
        Method::Original,
        "bilateral σc = 1, r = 0.11",
        0.53,
        104.15,
    ),
    paper(
        "vignetting",
        Method::Discrimination,
        "bilateral σc = 5, r = 0.11, t = 1",
        0.54,
        70.1,
    ),
    paper(
        "vignetting",
        Method::Variation,
        "bilateral σc = 5, r = 0.01, t = 0.25",
        0.54,
        10.3,
    ),
    paper(
        "vignetting",
        Method::Batch,
        "bilateral σc = 5, r = 0.11, t = 0.25",
        0.532,
        44.1,
    ),
];

pub(super) fn family(noise: &str) -> &str {
    noise.split_whitespace().next().unwrap_or("")
}

/// The filter the paper's Table 1 uses for a noise.
pub(crate) fn paper_filter(noise: &str) -> Filter {
    if family(noise) == "gaussian" {
        Filter::Gaussian
    } else {
        Filter::Bilateral
    }
}

pub(super) fn paper_row(noise: &str, method: Method) -> Option<&'static PaperRow> {
    PAPER_TABLE_1
        .iter()
        .find(|p| p.family == family(noise) && p.method == method)
}

/// The paper's settings: its three filters, σc = 5.
pub(super) fn at_paper_settings(c: &Config) -> bool {
    PAPER_FILTERS.contains(&c.filter) && c.sigma_c == PAPER_SIGMA_C
}
