//! The one table of smoothing options (SPEC §1, §9): each option's key,
//! what it takes, its range and a line of help. Every front-end is made
//! from it by one rule each — the CLI's flags in kebab-case
//! (`--sigma-s`), the JS names in camelCase (`sigmaS`), the plan's JSON
//! keys as they are (`sigma_s`) — and errors name an option by its key,
//! which each front-end renames its own way ([`Error::naming_options`]).
//! The defaults are [`SmoothOptions::default`]'s, read through the table.

use crate::error::{Error, Result};
use crate::options::{ColorRange, Filter, Method, SmoothOptions};

/// What an option takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OptionKind {
    /// One of these names.
    Name(&'static [&'static str]),
    /// A number.
    Number,
    /// A number, or none (a default that follows other options).
    OptionalNumber,
    /// A non-negative integer.
    Integer,
}

/// One smoothing option.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OptionSpec {
    /// The key, in snake_case: the plan's JSON key and the name errors give.
    pub key: &'static str,
    /// What it takes.
    pub kind: OptionKind,
    /// Its allowed values, as a front-end shows them.
    pub range: &'static str,
    /// One line of help.
    pub help: &'static str,
}

/// An option's value.
#[derive(Debug, Clone, PartialEq)]
pub enum Setting {
    /// A name (of a filter, a method, a range).
    Name(String),
    /// A number.
    Number(f64),
    /// A non-negative integer.
    Integer(u64),
    /// No value: the default that follows other options.
    Unset,
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Setting::Name(name) => f.write_str(name),
            Setting::Number(v) => write!(f, "{v}"),
            Setting::Integer(v) => write!(f, "{v}"),
            Setting::Unset => f.write_str("none"),
        }
    }
}

/// The smoothing options, in the order front-ends show them.
pub const SMOOTH_OPTIONS: &[OptionSpec] = &[
    OptionSpec {
        key: "filter",
        kind: OptionKind::Name(Filter::NAMES),
        range: "mean | gaussian | bilateral | median | lattice",
        help: "The filter; lattice is approximate and linear in the points (SPEC §3.1).",
    },
    OptionSpec {
        key: "method",
        kind: OptionKind::Name(Method::NAMES),
        range: "original | discrimination | variation | batch",
        help: "How the filter is applied (SPEC §5).",
    },
    OptionSpec {
        key: "radius",
        kind: OptionKind::Number,
        range: "> 0",
        help: "Neighbourhood radius in metres (R_max for variation and batch).",
    },
    OptionSpec {
        key: "sigma_s",
        kind: OptionKind::OptionalNumber,
        range: "> 0, or none",
        help: "Spatial sigma in metres [default: the radius each point is smoothed with; a third of it for the lattice].",
    },
    OptionSpec {
        key: "sigma_c",
        kind: OptionKind::Number,
        range: "> 0",
        help: "Range sigma of the bilateral filter and the lattice, in levels of 0..255.",
    },
    OptionSpec {
        key: "range",
        kind: OptionKind::Name(ColorRange::NAMES),
        range: "band | rgb (bilateral); rgb | none (lattice)",
        help: "Color distance: band (per band), rgb (one weight for all bands) or none (the lattice as a Gaussian); the lattice's default is rgb.",
    },
    OptionSpec {
        key: "threshold",
        kind: OptionKind::Number,
        range: "0..=8",
        help: "Entropy threshold in bits (discrimination, variation, batch).",
    },
    OptionSpec {
        key: "seed",
        kind: OptionKind::Integer,
        range: "0..2^64",
        help: "Seed of the batch visiting order.",
    },
    OptionSpec {
        key: "max_pairs",
        kind: OptionKind::Integer,
        range: "0..2^64",
        help: "Work budget: a run whose estimated neighbour pairs exceed it is refused before it starts (SPEC §9).",
    },
];

impl OptionSpec {
    /// The option named `key`, if it is one.
    pub fn of(key: &str) -> Option<&'static OptionSpec> {
        SMOOTH_OPTIONS.iter().find(|o| o.key == key)
    }

    /// The command line's flag: the key in kebab-case, without dashes.
    pub fn flag(&self) -> String {
        self.key.replace('_', "-")
    }

    /// JavaScript's name: the key in camelCase.
    pub fn js_name(&self) -> String {
        camel_case(self.key)
    }

    /// The default value ([`SmoothOptions::default`]'s).
    pub fn default_setting(&self) -> Setting {
        SmoothOptions::default().setting(self.key)
    }

    /// Reads the option from text (a flag's value, a JSON string): a name
    /// among its choices, a number, or an integer — which may be written as
    /// a number (`1e10`, `4.00e9`) that is a whole one, as this tool prints
    /// them back.
    pub fn parse(&self, text: &str) -> Result<Setting> {
        let text = text.trim();
        let wrong = |reason: &'static str| Error::invalid(self.key, text, reason);
        match self.kind {
            OptionKind::Name(names) => match names.iter().find(|n| **n == text) {
                Some(name) => Ok(Setting::Name((*name).to_string())),
                None => Err(Error::UnknownName {
                    what: self.key,
                    name: text.to_string(),
                    expected: names.join(", "),
                }),
            },
            OptionKind::Number => (text.parse::<f64>())
                .map(Setting::Number)
                .map_err(|_| wrong("must be a number")),
            OptionKind::OptionalNumber if text.is_empty() || text == "none" => Ok(Setting::Unset),
            OptionKind::OptionalNumber => (text.parse::<f64>())
                .map(Setting::Number)
                .map_err(|_| wrong("must be a number, or none")),
            OptionKind::Integer => match text.parse::<u64>() {
                Ok(v) => Ok(Setting::Integer(v)),
                Err(_) => match text.parse::<f64>() {
                    Ok(v) => whole(v)
                        .map(Setting::Integer)
                        .ok_or_else(|| wrong("must be a whole number in 0..2^64")),
                    Err(_) => Err(wrong("must be a non-negative integer")),
                },
            },
        }
    }
}

/// The error of a key that is not one of [`SMOOTH_OPTIONS`].
fn unknown_option(key: &str) -> Error {
    Error::UnknownOptionKey {
        what: "option",
        key: key.to_string(),
        expected: SMOOTH_OPTIONS
            .iter()
            .map(|o| o.key)
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// `v` as a u64 when it is a whole number that fits.
fn whole(v: f64) -> Option<u64> {
    // 2^64 as f64 is exact; every whole f64 below it converts exactly.
    (v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v < 18_446_744_073_709_551_616.0)
        .then_some(v as u64)
}

/// `snake_case` as `camelCase`.
fn camel_case(key: &str) -> String {
    let mut out = String::with_capacity(key.len());
    let mut upper = false;
    for c in key.chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            out.extend(c.to_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

impl Setting {
    /// As JSON: a string, a number, or null.
    pub fn to_json(&self) -> serde_json::Value {
        match self {
            Setting::Name(name) => name.as_str().into(),
            Setting::Number(v) => (*v).into(),
            Setting::Integer(v) => (*v).into(),
            Setting::Unset => serde_json::Value::Null,
        }
    }

    /// Option `spec` from JSON, as [`SmoothOptions::to_json`] writes it.
    pub fn from_json(spec: &OptionSpec, value: &serde_json::Value) -> Result<Self> {
        use serde_json::Value;
        match (spec.kind, value) {
            (OptionKind::Name(_), Value::String(text)) => spec.parse(text),
            (OptionKind::OptionalNumber, Value::Null) => Ok(Setting::Unset),
            (OptionKind::Number | OptionKind::OptionalNumber, Value::Number(v)) => {
                Ok(Setting::Number(v.as_f64().unwrap_or(f64::NAN)))
            }
            (OptionKind::Integer, Value::Number(v)) => match v.as_u64() {
                Some(v) => Ok(Setting::Integer(v)),
                None => spec.parse(&v.to_string()),
            },
            _ => Err(Error::invalid(
                spec.key,
                value,
                "is not of the option's kind",
            )),
        }
    }
}

impl SmoothOptions {
    /// Every option as JSON, by key (what a plan and a report hold).
    pub fn to_json(&self) -> serde_json::Map<String, serde_json::Value> {
        (SMOOTH_OPTIONS.iter())
            .map(|o| (o.key.to_string(), self.setting(o.key).to_json()))
            .collect()
    }

    /// The options from JSON by key, as [`SmoothOptions::to_json`] writes
    /// them (a key left out takes its default), validated.
    pub fn from_json(map: &serde_json::Map<String, serde_json::Value>) -> Result<Self> {
        let settings = map.iter().map(|(key, value)| {
            let spec = OptionSpec::of(key).ok_or_else(|| unknown_option(key))?;
            Ok((key.clone(), Setting::from_json(spec, value)?))
        });
        Self::from_settings(settings.collect::<Result<Vec<_>>>()?)
    }

    /// The value of option `key` ([`SMOOTH_OPTIONS`]); [`Setting::Unset`]
    /// for a key that is not one.
    pub fn setting(&self, key: &str) -> Setting {
        match key {
            "filter" => Setting::Name(self.filter.name().into()),
            "method" => Setting::Name(self.method.name().into()),
            "radius" => Setting::Number(self.radius),
            "sigma_s" => self.sigma_s.map_or(Setting::Unset, Setting::Number),
            "sigma_c" => Setting::Number(self.sigma_c),
            "range" => Setting::Name(self.range.name().into()),
            "threshold" => Setting::Number(self.threshold),
            "seed" => Setting::Integer(self.seed),
            "max_pairs" => Setting::Integer(self.max_pairs),
            _ => Setting::Unset,
        }
    }

    /// The options from settings by key over the defaults (a range not
    /// given is the filter's default), validated (SPEC §1).
    pub fn from_settings(settings: impl IntoIterator<Item = (String, Setting)>) -> Result<Self> {
        let mut options = SmoothOptions::default();
        let mut range_given = false;
        for (key, value) in settings {
            range_given |= key == "range";
            options.set(&key, value)?;
        }
        if !range_given {
            options.range = ColorRange::default_for(options.filter);
        }
        options.validate()?;
        Ok(options)
    }

    /// Sets option `key` to `value` (not yet validated).
    fn set(&mut self, key: &str, value: Setting) -> Result<()> {
        let spec = OptionSpec::of(key).ok_or_else(|| unknown_option(key))?;
        let mismatch = || Error::invalid(spec.key, &value, "is not of the option's kind");
        match (key, &value) {
            ("filter", Setting::Name(n)) => self.filter = n.parse()?,
            ("method", Setting::Name(n)) => self.method = n.parse()?,
            ("range", Setting::Name(n)) => self.range = n.parse()?,
            ("radius", Setting::Number(v)) => self.radius = *v,
            ("sigma_s", Setting::Number(v)) => self.sigma_s = Some(*v),
            ("sigma_s", Setting::Unset) => self.sigma_s = None,
            ("sigma_c", Setting::Number(v)) => self.sigma_c = *v,
            ("threshold", Setting::Number(v)) => self.threshold = *v,
            ("seed", Setting::Integer(v)) => self.seed = *v,
            ("max_pairs", Setting::Integer(v)) => self.max_pairs = *v,
            _ => return Err(mismatch()),
        }
        Ok(())
    }
}

impl Error {
    /// The message with each smoothing option named as `name` calls it
    /// (a front-end's flag or JS name); `to_string` names them by key.
    pub fn naming_options(&self, name: impl Fn(&OptionSpec) -> String) -> String {
        let rename = |key: &str| OptionSpec::of(key).map_or_else(|| key.to_string(), &name);
        match self {
            Error::InvalidParameter {
                name: key,
                value,
                reason,
            } => crate::error::invalid_parameter(&rename(key), value, reason),
            Error::TooMuchWork {
                estimate,
                max_pairs,
                radius,
                points,
            } => crate::error::too_much_work(
                *estimate,
                *max_pairs,
                *radius,
                *points,
                &rename("max_pairs"),
            ),
            other => other.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_front_end_s_name_comes_from_the_key_by_one_rule() {
        let spec = OptionSpec::of("max_pairs").unwrap();
        assert_eq!(
            (spec.flag(), spec.js_name()),
            ("max-pairs".into(), "maxPairs".into())
        );
        let names: Vec<String> = SMOOTH_OPTIONS.iter().map(|o| o.js_name()).collect();
        assert_eq!(
            names,
            [
                "filter",
                "method",
                "radius",
                "sigmaS",
                "sigmaC",
                "range",
                "threshold",
                "seed",
                "maxPairs"
            ]
        );
    }

    #[test]
    fn every_default_read_back_through_the_table_gives_the_defaults() {
        let settings = SMOOTH_OPTIONS
            .iter()
            .map(|o| (o.key.to_string(), o.default_setting()));
        assert_eq!(
            SmoothOptions::from_settings(settings),
            Ok(SmoothOptions::default())
        );
        let lattice =
            SmoothOptions::from_settings([("filter".into(), Setting::Name("lattice".into()))]);
        assert_eq!(
            lattice.unwrap().range,
            ColorRange::Rgb,
            "the filter's own range"
        );
    }

    #[test]
    fn options_go_to_json_and_back() {
        let options = SmoothOptions::new(Filter::Lattice, Method::Batch)
            .with_radius(0.07)
            .with_sigma_s(0.02)
            .with_seed(u64::MAX);
        assert_eq!(SmoothOptions::from_json(&options.to_json()), Ok(options));
        let mut edited = SmoothOptions::default().to_json();
        edited.insert("radius".into(), serde_json::json!("10"));
        assert!(
            SmoothOptions::from_json(&edited).is_err(),
            "a string radius"
        );
        edited.insert("radius".into(), serde_json::json!(-1));
        assert!(SmoothOptions::from_json(&edited).is_err(), "validated");
    }

    #[test]
    fn every_value_printed_is_accepted_back() {
        let pairs = OptionSpec::of("max_pairs").unwrap();
        for text in ["1e10", "4.00e9", "4000000000", "18446744073709551615"] {
            assert!(pairs.parse(text).is_ok(), "{text}");
        }
        assert_eq!(pairs.parse("4.00e9"), Ok(Setting::Integer(4_000_000_000)));
        for bad in ["-1", "1.5", "1e20", "NaN", "many"] {
            assert!(pairs.parse(bad).is_err(), "{bad}");
        }
        let options = SmoothOptions::default().with_sigma_s(0.02);
        for spec in SMOOTH_OPTIONS {
            let printed = options.setting(spec.key).to_string();
            assert_eq!(
                spec.parse(&printed),
                Ok(options.setting(spec.key)),
                "{}",
                spec.key
            );
        }
        let error = OptionSpec::of("filter").unwrap().parse("box").unwrap_err();
        assert_eq!(
            error.to_string(),
            "unknown filter \"box\"; expected one of mean, gaussian, bilateral, median, lattice"
        );
    }
}
