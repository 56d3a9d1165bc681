//! Arguments several commands share: the smoothing options, the run's
//! threads and report, and the parsers of names and sizes.

use colorsmooth::{Error, IndexKind, Result, SMOOTH_OPTIONS, Setting, SmoothOptions};

/// The smoothing options (SPEC §1), shared by `smooth` and `tiles plan`:
/// a flag per row of the core's table (`colorsmooth::SMOOTH_OPTIONS`), its
/// key in kebab-case, its help and default from there.
pub(crate) struct OptionArgs {
    /// The options given, by key.
    given: Vec<(String, Setting)>,
}

impl OptionArgs {
    /// The options over the defaults (the filter's range unless one is
    /// given), validated.
    pub(crate) fn options(&self) -> Result<SmoothOptions> {
        SmoothOptions::from_settings(self.given.iter().cloned())
    }
}

impl clap::FromArgMatches for OptionArgs {
    fn from_arg_matches(matches: &clap::ArgMatches) -> std::result::Result<Self, clap::Error> {
        let given = (SMOOTH_OPTIONS.iter())
            .filter_map(|o| {
                Some((
                    o.key.to_string(),
                    matches.get_one::<Setting>(o.key)?.clone(),
                ))
            })
            .collect();
        Ok(OptionArgs { given })
    }

    fn update_from_arg_matches(
        &mut self,
        matches: &clap::ArgMatches,
    ) -> std::result::Result<(), clap::Error> {
        *self = Self::from_arg_matches(matches)?;
        Ok(())
    }
}

impl clap::Args for OptionArgs {
    fn augment_args(command: clap::Command) -> clap::Command {
        SMOOTH_OPTIONS.iter().fold(command, |command, option| {
            let default = match option.default_setting() {
                Setting::Unset => String::new(),
                value => format!(" [default: {value}]"),
            };
            command.arg(
                clap::Arg::new(option.key)
                    .long(option.flag())
                    .value_name(option.key.to_uppercase())
                    .help(format!("{} Takes {}.{default}", option.help, option.range))
                    .allow_negative_numbers(true)
                    .value_parser(move |text: &str| option.parse(text).map_err(|e| e.to_string())),
            )
        })
    }

    fn augment_args_for_update(command: clap::Command) -> clap::Command {
        Self::augment_args(command)
    }
}

#[derive(clap::Args)]
pub(crate) struct RunArgs {
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub(crate) json: bool,
}

pub(crate) fn parse_name<T: std::str::FromStr<Err = Error>>(
    s: &str,
) -> std::result::Result<T, String> {
    s.parse().map_err(|e: Error| e.to_string())
}

pub(crate) fn parse_index(s: &str) -> std::result::Result<IndexKind, String> {
    match s {
        "grid" => Ok(IndexKind::Grid),
        "kdtree" => Ok(IndexKind::KdTree),
        _ => Err(format!("unknown index {s:?}; expected grid or kdtree")),
    }
}

/// A size in bytes: a number with an optional unit, B, KB/MB/GB/TB
/// (powers of 1000) or KiB/MiB/GiB/TiB (powers of 1024).
pub(crate) fn parse_bytes(s: &str) -> std::result::Result<u64, String> {
    let t = s.trim();
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let scale: f64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kb" => 1e3,
        "m" | "mb" => 1e6,
        "g" | "gb" => 1e9,
        "t" | "tb" => 1e12,
        "kib" => 1024.0,
        "mib" => 1024f64.powi(2),
        "gib" => 1024f64.powi(3),
        "tib" => 1024f64.powi(4),
        _ => {
            return Err(format!(
                "{s:?}: unknown unit {unit:?} (B, KB, MB, GB, TB, KiB, MiB, GiB, TiB)"
            ));
        }
    };
    match number.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok((v * scale) as u64),
        _ => Err(format!("{s:?} is not a positive size (e.g. 2GiB)")),
    }
}
