//! The flags of the identification settings, made from the settings table: one flag per
//! setting (two for a switch: `--offset` and `--no-offset`), each read with the setting's
//! own parser, so a flag accepts exactly what the settings file and the interface accept.

use std::path::PathBuf;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Arg, ArgAction, ArgMatches, Args, Command, FromArgMatches};

use idim::settings::{Kind, RawSettings, SETTINGS, Spec, Value};

fn possible(
    name: &'static str,
    aliases: &'static [&'static str],
    help: &'static str,
) -> PossibleValue {
    PossibleValue::new(name)
        .aliases(aliases.iter().copied())
        .help(help.trim())
}

/// The id of a switch's `--no-…` flag.
fn no_id(spec: &Spec) -> String {
    format!("no_{}", spec.key)
}

fn help(spec: &Spec) -> String {
    let line = spec.help_line().trim_end_matches('.');
    let unit = match spec.unit {
        "" => String::new(),
        unit => format!(", in {unit}"),
    };
    format!("{line}{unit} [default: {}]", spec.default)
}

/// The flags of one setting.
fn args_of(spec: &'static Spec) -> Vec<Arg> {
    let long = Arg::new(spec.key).long(spec.flag).help(help(spec));
    match spec.kind {
        Kind::Switch => vec![
            long.action(ArgAction::SetTrue).conflicts_with(no_id(spec)),
            Arg::new(no_id(spec))
                .long(format!("no-{}", spec.flag))
                .action(ArgAction::SetTrue)
                .help(format!(
                    "The opposite of --{} (overrides a preset or a settings file)",
                    spec.flag
                )),
        ],
        Kind::Choice(info) => {
            let mut names: Vec<PossibleValue> = info
                .iter()
                .map(|c| possible(c.name, c.aliases, c.help))
                .collect();
            if let Some(unset) = spec.unset {
                names.insert(0, PossibleValue::new(unset).help("the default"));
            }
            let parser = PossibleValuesParser::new(names).try_map(move |s| spec.read(&s));
            vec![long.value_name(spec.value_name).value_parser(parser)]
        }
        Kind::Number | Kind::Count | Kind::Numbers | Kind::Terms | Kind::Law => vec![
            long.value_name(spec.value_name)
                .allow_hyphen_values(true)
                .value_parser(move |s: &str| spec.read(s)),
        ],
    }
}

fn augment(cmd: Command, keep: fn(&Spec) -> bool) -> Command {
    SETTINGS
        .iter()
        .filter(|s| keep(s))
        .flat_map(args_of)
        .fold(cmd, Command::arg)
}

fn read(m: &ArgMatches, keep: fn(&Spec) -> bool) -> RawSettings {
    let mut raw = RawSettings::default();
    for spec in SETTINGS.iter().filter(|s| keep(s)) {
        let value = match spec.kind {
            Kind::Switch if m.get_flag(spec.key) => Some(Value::Switch(true)),
            Kind::Switch if m.get_flag(&no_id(spec)) => Some(Value::Switch(false)),
            Kind::Switch => None,
            _ => m.get_one::<Option<Value>>(spec.key).cloned().flatten(),
        };
        (spec.set)(&mut raw, value);
    }
    raw
}

/// A set of setting flags: which settings of the table it has.
macro_rules! setting_flags {
    ($(#[$doc:meta])* $name:ident, $keep:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Default)]
        pub struct $name {
            /// The settings given (unset flags stay unset).
            pub raw: RawSettings,
            /// The settings file they override (`--config`).
            pub config: Option<PathBuf>,
        }

        impl $name {
            const KEEP: fn(&Spec) -> bool = $keep;
        }

        impl FromArgMatches for $name {
            fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
                Ok($name {
                    raw: read(m, Self::KEEP),
                    config: m.get_one::<PathBuf>(CONFIG_ID).cloned(),
                })
            }
            fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
                *self = Self::from_arg_matches(m)?;
                Ok(())
            }
        }

        impl Args for $name {
            fn augment_args(cmd: Command) -> Command {
                with_config(augment(cmd, Self::KEEP))
            }
            fn augment_args_for_update(cmd: Command) -> Command {
                Self::augment_args(cmd)
            }
        }
    };
}

/// The id of `--config`.
const CONFIG_ID: &str = "config";

/// `cmd` with `--config FILE`.
fn with_config(cmd: Command) -> Command {
    cmd.arg(
        Arg::new(CONFIG_ID)
            .long("config")
            .value_name("FILE")
            .value_parser(clap::value_parser!(PathBuf))
            .help(
                "Settings file (TOML, as the interface's w writes it); the flags given \
                 override its values (simulate reads its plant and controller keys)",
            ),
    )
}

setting_flags!(
    /// Every identification setting (`identify`, `validate`, `montecarlo`, `tui`, `bench`).
    IdentifyFlags,
    |_| true
);

setting_flags!(
    /// Every identification setting but the model (`compare`, which takes several).
    CompareFlags,
    |s| s.key != "model"
);

setting_flags!(
    /// The settings that describe the plant and its controller (`simulate`).
    PlantFlags,
    |s| matches!(s.key, "model" | "friction" | "offset" | "controller" | "kp" | "kv" | "gtau" | "delay")
);
