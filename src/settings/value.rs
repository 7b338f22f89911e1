//! The typed value of a setting, and how each Rust type of the table is read from text.
//!
//! Every way into the settings (a flag, a TOML key, a knob typed in the interface, a script
//! line) reads its text with the same [`SettingType::parse`], so they accept the same values
//! and refuse the rest with the same message.

use crate::choice::{Choice, ChoiceInfo, expected};
use crate::model::{Terms, parse_terms, terms_text};
use crate::number_format::number_text;
use crate::simulation::{ControlLaw, law_text, parse_law};

/// A setting's value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A finite real number.
    Number(f64),
    /// A whole number.
    Count(usize),
    /// On or off.
    Switch(bool),
    /// One of the names of an enumerated setting.
    Choice(&'static str),
    /// A comma-separated list of numbers.
    Numbers(Vec<f64>),
    /// Text in a grammar of its own (a model's terms), kept in its canonical form.
    Text(String),
}

impl Value {
    /// The value as text that reads back to the same value.
    pub fn text(&self) -> String {
        match self {
            Value::Number(x) => number_text(*x),
            Value::Count(n) => n.to_string(),
            Value::Switch(b) => if *b { "on" } else { "off" }.to_string(),
            Value::Choice(name) => (*name).to_string(),
            Value::Numbers(v) => v
                .iter()
                .map(|&x| number_text(x))
                .collect::<Vec<_>>()
                .join(","),
            Value::Text(t) => t.clone(),
        }
    }

    /// The number, if the value is one.
    pub fn number(&self) -> Option<f64> {
        match self {
            Value::Number(x) => Some(*x),
            _ => None,
        }
    }

    /// The count, if the value is one.
    pub fn count(&self) -> Option<usize> {
        match self {
            Value::Count(n) => Some(*n),
            _ => None,
        }
    }
}

/// What kind of value a setting takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    Number,
    Count,
    Switch,
    Choice(&'static [ChoiceInfo]),
    Numbers,
    /// A model's terms (see [`crate::model::parse_terms`]).
    Terms,
    /// A control law (see [`crate::simulation::parse_law`]).
    Law,
}

impl Kind {
    /// What a value of this kind looks like, for messages and the settings reference.
    pub fn expected(self) -> String {
        match self {
            Kind::Number => "a number".into(),
            Kind::Count => "a whole number".into(),
            Kind::Switch => "on or off".into(),
            Kind::Choice(info) => expected(info),
            Kind::Numbers => "comma-separated numbers".into(),
            Kind::Law => "a law pd(…) or pid(ki = …, …)".into(),
            Kind::Terms => format!(
                "terms joined by `+` ({})",
                crate::model::TERM_NAMES.join(", ")
            ),
        }
    }
}

/// A Rust type that a setting can have.
pub trait SettingType: Clone + Sized {
    const KIND: Kind;
    /// Reads the value from text; the error says what was expected and what was found.
    fn parse(text: &str) -> Result<Self, String>;
    fn to_value(&self) -> Value;
    fn from_value(value: &Value) -> Option<Self>;
}

fn found(kind: Kind, text: &str) -> String {
    format!("expected {}, found `{text}`", kind.expected())
}

fn number(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(found(Kind::Number, text)),
    }
}

impl SettingType for f64 {
    const KIND: Kind = Kind::Number;
    fn parse(text: &str) -> Result<Self, String> {
        number(text)
    }
    fn to_value(&self) -> Value {
        Value::Number(*self)
    }
    fn from_value(value: &Value) -> Option<Self> {
        value.number()
    }
}

impl SettingType for usize {
    const KIND: Kind = Kind::Count;
    fn parse(text: &str) -> Result<Self, String> {
        text.trim()
            .parse::<usize>()
            .map_err(|_| found(Kind::Count, text))
    }
    fn to_value(&self) -> Value {
        Value::Count(*self)
    }
    fn from_value(value: &Value) -> Option<Self> {
        value.count()
    }
}

impl SettingType for bool {
    const KIND: Kind = Kind::Switch;
    fn parse(text: &str) -> Result<Self, String> {
        match text.trim() {
            "on" | "true" | "yes" | "1" => Ok(true),
            "off" | "false" | "no" | "0" => Ok(false),
            _ => Err(found(Kind::Switch, text)),
        }
    }
    fn to_value(&self) -> Value {
        Value::Switch(*self)
    }
    fn from_value(value: &Value) -> Option<Self> {
        match value {
            Value::Switch(b) => Some(*b),
            _ => None,
        }
    }
}

impl SettingType for Vec<f64> {
    const KIND: Kind = Kind::Numbers;
    fn parse(text: &str) -> Result<Self, String> {
        text.split(',')
            .map(|part| number(part).map_err(|_| found(Kind::Numbers, text)))
            .collect()
    }
    fn to_value(&self) -> Value {
        Value::Numbers(self.clone())
    }
    fn from_value(value: &Value) -> Option<Self> {
        match value {
            Value::Numbers(v) => Some(v.clone()),
            _ => None,
        }
    }
}

impl SettingType for Terms {
    const KIND: Kind = Kind::Terms;
    fn parse(text: &str) -> Result<Self, String> {
        parse_terms(text).map(Terms)
    }
    fn to_value(&self) -> Value {
        Value::Text(terms_text(&self.0))
    }
    fn from_value(value: &Value) -> Option<Self> {
        match value {
            Value::Text(t) => parse_terms(t).ok().map(Terms),
            _ => None,
        }
    }
}

impl SettingType for ControlLaw {
    const KIND: Kind = Kind::Law;
    fn parse(text: &str) -> Result<Self, String> {
        parse_law(text)
    }
    fn to_value(&self) -> Value {
        Value::Text(law_text(self))
    }
    fn from_value(value: &Value) -> Option<Self> {
        match value {
            Value::Text(t) => parse_law(t).ok(),
            _ => None,
        }
    }
}

impl<T: Choice> SettingType for T {
    const KIND: Kind = Kind::Choice(T::INFO);
    fn parse(text: &str) -> Result<Self, String> {
        T::from_name(text.trim()).ok_or_else(|| found(Self::KIND, text))
    }
    fn to_value(&self) -> Value {
        Value::Choice(self.name())
    }
    fn from_value(value: &Value) -> Option<Self> {
        match value {
            Value::Choice(name) => T::from_name(name),
            _ => None,
        }
    }
}
