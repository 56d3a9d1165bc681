//! Option objects as a front end hands them over — the own keys of a JS
//! object with their values — checked and read in plain Rust, so that the
//! fuzzer and native tests reach exactly the checks and messages JavaScript
//! gets (the bindings only turn each `JsValue` into an [`OptionValue`]).

use colorsmooth::{
    ColorRange, Error, Filter, Method, NOISE_DEFAULTS, Noise, NoiseKind, Result, SmoothOptions,
};

/// One option's value, by its JavaScript type.
#[derive(Debug, Clone, PartialEq)]
pub enum OptionValue {
    /// A boolean.
    Bool(bool),
    /// A number.
    Number(f64),
    /// A BigInt: its value when it fits a u64, `None` when not.
    BigInt(Option<u64>),
    /// A string.
    Text(String),
    /// Anything else, by its type name (`object`, `Array`, `function`, …).
    Other(String),
}

impl OptionValue {
    /// How an error message names the value.
    fn describe(&self) -> String {
        match self {
            OptionValue::Bool(_) => "boolean".into(),
            OptionValue::Number(n) => format!("the number {n}"),
            OptionValue::BigInt(_) => "bigint".into(),
            OptionValue::Text(s) => format!("the string {s:?}"),
            OptionValue::Other(name) => name.clone(),
        }
    }
}

/// The keys `smooth` takes (SPEC §1, §9).
pub const SMOOTH_KEYS: &[&str] = &[
    "filter",
    "method",
    "radius",
    "sigmaS",
    "sigmaC",
    "range",
    "threshold",
    "seed",
    "maxPairs",
];

/// The keys `addNoise` and a scene's `noise` take (SPEC §6).
pub const NOISE_KEYS: &[&str] = &[
    "kind", "sigma", "rho", "a", "b", "c", "seed", "width", "height",
];

/// An options object whose keys have been checked against a list.
#[derive(Debug, Clone)]
pub struct OptionObject {
    what: &'static str,
    entries: Vec<(String, OptionValue)>,
}

impl OptionObject {
    /// `entries` are the object's own keys in order, `None` for a value that
    /// is `undefined` or `null` (the default applies). `what` names the
    /// object in messages ("option", "noise option", …).
    pub fn new(
        what: &'static str,
        allowed: &[&str],
        entries: impl IntoIterator<Item = (String, Option<OptionValue>)>,
    ) -> Result<Self> {
        let mut present = Vec::new();
        for (key, value) in entries {
            if !allowed.contains(&key.as_str()) {
                return Err(Error::UnknownOptionKey {
                    what,
                    key,
                    expected: allowed.join(", "),
                });
            }
            if let Some(value) = value {
                present.push((key, value));
            }
        }
        Ok(OptionObject {
            what,
            entries: present,
        })
    }

    /// An object with no keys: every default.
    pub fn empty(what: &'static str) -> Self {
        OptionObject {
            what,
            entries: Vec::new(),
        }
    }

    fn get(&self, key: &str) -> Option<&OptionValue> {
        self.entries
            .iter()
            .rev()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v)
    }

    fn wrong_type(&self, key: &str, expected: &'static str, got: &OptionValue) -> Error {
        Error::OptionType {
            option: format!("{} {key}", self.what),
            expected,
            got: got.describe(),
        }
    }

    /// A number, if given.
    pub fn number(&self, key: &str) -> Result<Option<f64>> {
        match self.get(key) {
            None => Ok(None),
            Some(OptionValue::Number(n)) => Ok(Some(*n)),
            Some(v) => Err(self.wrong_type(key, "a number", v)),
        }
    }

    /// A boolean, if given.
    pub fn boolean(&self, key: &str) -> Result<Option<bool>> {
        match self.get(key) {
            None => Ok(None),
            Some(OptionValue::Bool(b)) => Ok(Some(*b)),
            Some(v) => Err(self.wrong_type(key, "a boolean", v)),
        }
    }

    /// A non-negative integer given as a safe-integer number or a BigInt.
    pub fn integer(&self, key: &str) -> Result<Option<u64>> {
        const MAX_SAFE_INTEGER: f64 = 9_007_199_254_740_991.0;
        match self.get(key) {
            None => Ok(None),
            Some(OptionValue::Number(n))
                if n.fract() == 0.0 && (0.0..=MAX_SAFE_INTEGER).contains(n) =>
            {
                Ok(Some(*n as u64))
            }
            Some(OptionValue::BigInt(Some(v))) => Ok(Some(*v)),
            Some(v) => Err(self.wrong_type(key, "a non-negative integer (number or BigInt)", v)),
        }
    }

    /// A name parsed as `T` (a filter, method, color space, …), if given.
    pub fn name<T: std::str::FromStr<Err = Error>>(&self, key: &str) -> Result<Option<T>> {
        match self.get(key) {
            None => Ok(None),
            Some(OptionValue::Text(s)) => s.parse().map(Some),
            Some(v) => Err(self.wrong_type(key, "a string", v)),
        }
    }

    /// `smooth`'s options over the defaults, validated (SPEC §1).
    pub fn smooth_options(&self) -> Result<SmoothOptions> {
        let d = SmoothOptions::default();
        let filter = self.name::<Filter>("filter")?.unwrap_or(d.filter);
        let options = SmoothOptions {
            filter,
            method: self.name::<Method>("method")?.unwrap_or(d.method),
            radius: self.number("radius")?.unwrap_or(d.radius),
            sigma_s: self.number("sigmaS")?,
            sigma_c: self.number("sigmaC")?.unwrap_or(d.sigma_c),
            range: self
                .name::<ColorRange>("range")?
                .unwrap_or(ColorRange::default_for(filter)),
            threshold: self.number("threshold")?.unwrap_or(d.threshold),
            seed: self.integer("seed")?.unwrap_or(d.seed),
            max_pairs: self.integer("maxPairs")?.unwrap_or(d.max_pairs),
        };
        options.validate()?;
        Ok(options)
    }

    /// The seed of the noise ([`NOISE_DEFAULTS`] unless given).
    pub fn noise_seed(&self) -> Result<u64> {
        Ok(self.integer("seed")?.unwrap_or(NOISE_DEFAULTS.seed))
    }

    /// A noise model (SPEC §6): `kind` is required, the parameters default to
    /// [`NOISE_DEFAULTS`].
    pub fn noise(&self) -> Result<Noise> {
        let kind = self
            .name::<NoiseKind>("kind")?
            .ok_or(Error::MissingOption {
                option: format!("{} kind", self.what),
                expected: "gaussian, salt-pepper or vignetting",
            })?;
        let d = NOISE_DEFAULTS;
        Ok(match kind {
            NoiseKind::Gaussian => Noise::Gaussian {
                sigma: self.number("sigma")?.unwrap_or(d.sigma),
            },
            NoiseKind::SaltPepper => Noise::SaltPepper {
                rho: self.number("rho")?.unwrap_or(d.rho),
            },
            NoiseKind::Vignetting => Noise::Vignetting {
                a: self.number("a")?.unwrap_or(d.a),
                b: self.number("b")?.unwrap_or(d.b),
                c: self.number("c")?.unwrap_or(d.c),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn object(entries: &[(&str, Option<OptionValue>)]) -> Result<OptionObject> {
        OptionObject::new(
            "option",
            SMOOTH_KEYS,
            entries.iter().map(|(k, v)| (k.to_string(), v.clone())),
        )
    }

    #[test]
    fn messages_name_the_key_and_the_value() {
        let e = object(&[("radious", Some(OptionValue::Number(0.1)))]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown option key \"radious\"; expected one of filter, method, radius, sigmaS, sigmaC, range, threshold, seed, maxPairs"
        );
        let o = object(&[("radius", Some(OptionValue::Text("big".into())))]).unwrap();
        assert_eq!(
            o.smooth_options().unwrap_err().to_string(),
            "option radius must be a number, got the string \"big\""
        );
        let o = object(&[("seed", Some(OptionValue::Number(1.5)))]).unwrap();
        assert_eq!(
            o.smooth_options().unwrap_err().to_string(),
            "option seed must be a non-negative integer (number or BigInt), got the number 1.5"
        );
    }

    #[test]
    fn integers_are_safe_non_negative_numbers_or_bigints() {
        let read = |v: OptionValue| object(&[("seed", Some(v))]).unwrap().integer("seed");
        assert_eq!(read(OptionValue::Number(-0.0)), Ok(Some(0)));
        assert_eq!(
            read(OptionValue::Number(9_007_199_254_740_991.0)),
            Ok(Some((1 << 53) - 1))
        );
        assert!(read(OptionValue::Number(9_007_199_254_740_992.0)).is_err());
        assert!(read(OptionValue::Number(-1.0)).is_err());
        assert!(read(OptionValue::BigInt(None)).is_err());
        assert_eq!(
            read(OptionValue::BigInt(Some(u64::MAX))),
            Ok(Some(u64::MAX))
        );
    }

    #[test]
    fn absent_values_take_the_defaults() {
        let o = object(&[("radius", None), ("filter", None)]).unwrap();
        assert_eq!(o.smooth_options(), Ok(SmoothOptions::default()));
        let noise = OptionObject::empty("noise option").noise().unwrap_err();
        assert_eq!(
            noise.to_string(),
            "noise option kind is required: gaussian, salt-pepper or vignetting"
        );
    }
}
