//! Option objects as a front end hands them over — the own keys of a JS
//! object with their values — checked and read in plain Rust, so that the
//! fuzzer and native tests reach exactly the checks and messages JavaScript
//! gets (the bindings only turn each `JsValue` into an [`OptionValue`]).

use colorsmooth::{
    Error, NOISE_DEFAULTS, Noise, NoiseKind, OptionKind, Result, SMOOTH_OPTIONS, Setting,
    SmoothOptions,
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

/// The keys `smooth` takes (SPEC §1, §9): the core's table's, in camelCase.
pub fn smooth_keys() -> Vec<String> {
    SMOOTH_OPTIONS.iter().map(|o| o.js_name()).collect()
}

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
        allowed: &[impl AsRef<str>],
        entries: impl IntoIterator<Item = (String, Option<OptionValue>)>,
    ) -> Result<Self> {
        let mut present = Vec::new();
        for (key, value) in entries {
            if !allowed.iter().any(|a| a.as_ref() == key) {
                let allowed: Vec<&str> = allowed.iter().map(AsRef::as_ref).collect();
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

    /// A string, if given.
    pub fn text(&self, key: &str) -> Result<Option<String>> {
        match self.get(key) {
            None => Ok(None),
            Some(OptionValue::Text(s)) => Ok(Some(s.clone())),
            Some(v) => Err(self.wrong_type(key, "a string", v)),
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

    /// `smooth`'s options over the defaults, validated (SPEC §1): each
    /// option of the core's table read by its JS name and kind.
    pub fn smooth_options(&self) -> Result<SmoothOptions> {
        let mut given = Vec::new();
        for option in SMOOTH_OPTIONS {
            let key = option.js_name();
            let setting = match option.kind {
                OptionKind::Name(_) => self.text(&key)?.map(|t| option.parse(&t)).transpose()?,
                OptionKind::Number | OptionKind::OptionalNumber => {
                    self.number(&key)?.map(Setting::Number)
                }
                OptionKind::Integer => self.integer(&key)?.map(Setting::Integer),
            };
            given.extend(setting.map(|s| (option.key.to_string(), s)));
        }
        SmoothOptions::from_settings(given)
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
            &smooth_keys(),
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
