//! What is known about one setting: its names, kind, default, help, what a change to it
//! invalidates, and how the interface shows and turns it. The table in
//! [`table`](super::table) holds one [`Spec`] per setting; the command line, the settings
//! file, the interface and the settings reference in the README are all made from it.

use super::value::{Kind, Value};
use super::{RawSettings, Settings};
use crate::method::Method;

/// Which systems a setting means something for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// The axis and every robot, whose joints share it: the filters and decimation, the
    /// low-speed cut, the derivatives' alignment, the caps and the σ's form.
    Shared,
    /// The axis only: a robot gives it per joint in its description (gains, terms, law), or
    /// has no such stage.
    AxisOnly,
}

/// One setting.
#[derive(Debug)]
pub struct Spec {
    /// The TOML key, the knob and script name, and the field of [`RawSettings`].
    pub key: &'static str,
    /// Which systems it means something for: a robot takes the shared ones from the same
    /// flags and file, and refuses the others by name.
    pub scope: Scope,
    /// The long flag, without `--`.
    pub flag: &'static str,
    /// The placeholder of the flag's value in `--help`.
    pub value_name: &'static str,
    /// One line of help (the doc comment of the declaration).
    pub help: &'static str,
    /// The unit, or "" for a pure number or a name.
    pub unit: &'static str,
    /// The default, as the reference documents it.
    pub default: &'static str,
    pub kind: Kind,
    /// Text that means "not set": the default applies (`auto`, `off`).
    pub unset: Option<&'static str>,
    /// The methods whose results a change can alter.
    pub affects: &'static [Method],
    /// Keys whose values are reset together with this one.
    pub reset_with: &'static [&'static str],
    /// Settings that follow this one when it is set (`before` is the raw settings before).
    pub couple: Option<fn(before: &RawSettings, after: &mut RawSettings)>,
    /// How the interface shows it, if it is a knob.
    pub knob: Option<KnobSpec>,
    /// The raw value.
    pub get: fn(&RawSettings) -> Option<Value>,
    /// Sets the raw value (`None` unsets it). A value of another kind is ignored.
    pub set: fn(&mut RawSettings, Option<Value>),
    /// Reads a value from text.
    pub parse: fn(&str) -> Result<Value, String>,
}

impl Spec {
    /// Reads text into a raw value: `None` for the `unset` text.
    pub fn read(&self, text: &str) -> Result<Option<Value>, String> {
        if self.unset.is_some_and(|u| u == text.trim()) {
            return Ok(None);
        }
        (self.parse)(text)
            .map(Some)
            .map_err(|e| format!("{}: {e}", self.key))
    }

    /// `after` with this setting set to `value`, and the settings it couples adjusted.
    pub fn assign(&self, before: &RawSettings, value: Option<Value>) -> RawSettings {
        let mut after = before.clone();
        (self.set)(&mut after, value);
        if let Some(couple) = self.couple {
            couple(before, &mut after);
        }
        after
    }

    /// The help line without the doc comment's leading space.
    pub fn help_line(&self) -> &'static str {
        self.help.trim()
    }
}

/// How a knob shows and steps its setting.
#[derive(Debug)]
pub struct KnobSpec {
    /// Position in the knob panel (ascending).
    pub rank: u8,
    /// The row label.
    pub label: &'static str,
    pub step: Step,
    pub shown: Shown,
    /// The value in force (`None`: the `unset` text is shown).
    pub current: fn(&Settings, &RawSettings) -> Option<Value>,
    /// A list setting shown as one knob per element.
    pub elements: &'static [Element],
}

/// What one turn of a knob does.
#[derive(Debug)]
pub enum Step {
    /// Adds ±`by` to the value in force, then rounds to a multiple of `round`.
    Add { by: f64, round: Option<f64> },
    /// Adds ±1 (not below 0).
    Count,
    /// Cycles through these texts (read with the setting's parser; `unset` included).
    Among(&'static [&'static str]),
    /// Turns a switch over.
    Toggle,
}

/// How the value in force is written on the knob.
#[derive(Debug, Clone, Copy)]
pub enum Shown {
    /// As [`Value::text`].
    Plain,
    /// With this many decimals.
    Fixed(usize),
    /// In scientific notation.
    Exp,
}

impl Shown {
    /// The value as this knob writes it.
    pub fn format(self, value: &Value) -> String {
        match (self, value) {
            (Shown::Fixed(d), Value::Number(x)) => format!("{x:.d$}"),
            (Shown::Exp, Value::Number(x)) => format!("{x:e}"),
            (_, v) => v.text(),
        }
    }
}

/// One element of a list setting as a knob of its own.
#[derive(Debug)]
pub struct Element {
    pub name: &'static str,
    pub label: &'static str,
    /// The step of one turn.
    pub by: f64,
}
