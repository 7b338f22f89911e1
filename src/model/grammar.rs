//! The text form of a model: terms joined by `+`, each a name with optional numbers in
//! parentheses, e.g. `inertia + viscous(directions = 2) + coulomb + ripple(period = 2.5e-3,
//! harmonics = 3)`. The same text is read from the command line (`--model`), the settings
//! file (`model = "…"`) and the interface, and written back in one canonical form
//! ([`terms_text`]) that reads back to the same terms.

use super::term::Term;
use crate::number_format::number_text;

/// The term names of the grammar, for messages.
pub const TERM_NAMES: &[&str] = &[
    "inertia",
    "viscous",
    "coulomb",
    "offset",
    "stribeck",
    "ripple",
    "position",
    "gravity",
    "quadratic_viscous",
];

/// Reads a model's terms from text; the error names the term and what was expected.
pub fn parse_terms(text: &str) -> Result<Vec<Term>, String> {
    if text.trim().is_empty() {
        return Err(format!(
            "expected terms joined by `+` (e.g. `inertia + viscous + coulomb`), found `{text}`"
        ));
    }
    split_terms(text)?
        .into_iter()
        .map(|(at, part)| {
            parse_term(part).map_err(|e| format!("term {at} (`{}`): {e}", part.trim()))
        })
        .collect()
}

/// The terms' text, at the top level only (a `+` inside parentheses, as in `1e+3`, is
/// not a separator), each with its ordinal.
fn split_terms(text: &str) -> Result<Vec<(usize, &str)>, String> {
    Ok(crate::grammar::split_top_level(text, '+')?
        .into_iter()
        .enumerate()
        .map(|(i, p)| (i + 1, p))
        .collect())
}

/// One term: `name` or `name(key = value, …)`.
fn parse_term(text: &str) -> Result<Term, String> {
    let text = text.trim();
    let (name, args) = match text.find('(') {
        Some(open) if text.ends_with(')') => (
            text[..open].trim(),
            parse_arguments(&text[open + 1..text.len() - 1])?,
        ),
        Some(_) => return Err("expected `)` at the end".into()),
        None => (text, Arguments::default()),
    };
    let term = match name {
        "" => return Err("expected a term name, found nothing".into()),
        "inertia" => Term::Inertia,
        "viscous" => Term::Viscous {
            directions: args.directions()?,
        },
        "coulomb" => match (args.directions()?, args.get("smooth")) {
            (directions, None) => Term::Coulomb { directions },
            (1, Some(_)) => Term::SmoothCoulomb {
                velocity: args.positive("smooth", None)?,
            },
            (_, Some(_)) => {
                return Err(
                    "`coulomb(smooth = …)` is one parameter in both directions: give `smooth` or `directions = 2`, not both".into(),
                );
            }
        },
        "offset" => Term::Offset,
        "stribeck" => Term::Stribeck {
            velocity: args.positive("velocity", None)?,
            shape: args.positive("shape", Some(2.0))?,
        },
        "ripple" => Term::Ripple {
            period: ripple_period(args.positive("period", None)?)?,
            harmonics: args.count("harmonics", 1)?,
        },
        "position" => Term::Position {
            degree: args.count("degree", 1)?,
        },
        "gravity" => Term::Gravity,
        "quadratic_viscous" => Term::QuadraticViscous,
        "armature" => Term::Armature,
        other => {
            return Err(format!(
                "unknown term `{other}`; expected one of {} (and, for a robot's joints, armature)",
                TERM_NAMES.join(", ")
            ));
        }
    };
    args.all_used(&term)?;
    Ok(term)
}

/// The `key = value` pairs of one term.
#[derive(Debug, Default)]
struct Arguments {
    pairs: Vec<(String, f64)>,
    used: std::cell::RefCell<Vec<String>>,
}

fn parse_arguments(text: &str) -> Result<Arguments, String> {
    let mut pairs: Vec<(String, f64)> = Vec::new();
    for part in text.split(',').filter(|p| !p.trim().is_empty()) {
        let Some((key, value)) = part.split_once('=') else {
            return Err(format!("expected `key = number`, found `{}`", part.trim()));
        };
        let key = key.trim().to_string();
        let value = match value.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                return Err(format!(
                    "expected a number for `{key}`, found `{}`",
                    value.trim()
                ));
            }
        };
        if pairs.iter().any(|(k, _)| *k == key) {
            return Err(format!("`{key}` is given twice"));
        }
        pairs.push((key, value));
    }
    Ok(Arguments {
        pairs,
        used: Default::default(),
    })
}

impl Arguments {
    fn get(&self, key: &str) -> Option<f64> {
        let mut used = self.used.borrow_mut();
        if !used.iter().any(|k| k == key) {
            used.push(key.to_string());
        }
        drop(used);
        self.pairs.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
    }

    fn directions(&self) -> Result<u8, String> {
        match self.get("directions") {
            None => Ok(1),
            Some(d) if d == 1.0 || d == 2.0 => Ok(d as u8),
            Some(d) => Err(format!(
                "`directions` is 1 (both directions alike) or 2 (one parameter each), found {}",
                number_text(d)
            )),
        }
    }

    fn positive(&self, key: &str, default: Option<f64>) -> Result<f64, String> {
        match (self.get(key), default) {
            (Some(v), _) if v > 0.0 => Ok(v),
            (Some(v), _) => Err(format!(
                "`{key}` must be positive, found {}",
                number_text(v)
            )),
            (None, Some(d)) => Ok(d),
            (None, None) => Err(format!("`{key} = …` is required")),
        }
    }

    fn count(&self, key: &str, default: usize) -> Result<usize, String> {
        match self.get(key) {
            None => Ok(default),
            Some(v) if (1.0..=20.0).contains(&v) && v.fract() == 0.0 => Ok(v as usize),
            Some(v) => Err(format!(
                "`{key}` is a whole number from 1 to 20, found {}",
                number_text(v)
            )),
        }
    }

    /// Every key given must be one the term reads.
    fn all_used(&self, term: &Term) -> Result<(), String> {
        let used = self.used.borrow();
        match self.pairs.iter().find(|(k, _)| !used.contains(k)) {
            None => Ok(()),
            Some((k, _)) if used.is_empty() => {
                Err(format!("`{}` takes no numbers, found `{k}`", term.name()))
            }
            Some((k, _)) => Err(format!(
                "`{}` has no `{k}`; it takes {}",
                term.name(),
                used.join(", ")
            )),
        }
    }
}

/// One term in the canonical text form (numbers that are their defaults left out).
pub fn term_text(term: &Term) -> String {
    let name = term.name();
    match *term {
        Term::Viscous { directions: 2 } | Term::Coulomb { directions: 2 } => {
            format!("{name}(directions = 2)")
        }
        Term::SmoothCoulomb { velocity } => {
            format!("{name}(smooth = {})", number_text(velocity))
        }
        Term::Stribeck { velocity, shape } => format!(
            "{name}(velocity = {}, shape = {})",
            number_text(velocity),
            number_text(shape)
        ),
        Term::Ripple { period, harmonics } => {
            format!(
                "{name}(period = {}, harmonics = {harmonics})",
                number_text(period)
            )
        }
        Term::Position { degree } => format!("{name}(degree = {degree})"),
        _ => name.to_string(),
    }
}

/// A model's terms as a setting holds them: read from and written as the text form (the
/// `model` key of a settings file, the `--model` flag).
#[derive(Debug, Clone, PartialEq)]
pub struct Terms(pub Vec<Term>);

impl serde::Serialize for Terms {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&terms_text(&self.0))
    }
}

impl<'de> serde::Deserialize<'de> for Terms {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        parse_terms(&text)
            .map(Terms)
            .map_err(serde::de::Error::custom)
    }
}

/// The shortest ripple period taken, in the position's unit: a micrometre or microradian
/// of travel. Below it the ripple's sine is evaluated at arguments so large that its value
/// is noise (and its argument reduction slow: 38 s on a 5 s record at 1e-300).
pub const MIN_RIPPLE_PERIOD: f64 = 1e-6;

fn ripple_period(period: f64) -> Result<f64, String> {
    if period < MIN_RIPPLE_PERIOD {
        return Err(format!(
            "`period` is at least {} (a micrometre or microradian of travel), found {}",
            number_text(MIN_RIPPLE_PERIOD),
            number_text(period)
        ));
    }
    Ok(period)
}

/// The text a term starts from when it is added (its required numbers at a typical
/// value: a ripple needs its period, Stribeck friction its velocity).
pub fn term_example(name: &str) -> String {
    match name {
        "stribeck" => "stribeck(velocity = 0.01, shape = 2)".into(),
        "ripple" => "ripple(period = 2.5e-3, harmonics = 1)".into(),
        "position" => "position(degree = 1)".into(),
        "viscous" => "viscous(directions = 1)".into(),
        "coulomb" => "coulomb(directions = 1)".into(),
        other => other.into(),
    }
}

/// The terms in the canonical text form.
pub fn terms_text(terms: &[Term]) -> String {
    terms.iter().map(term_text).collect::<Vec<_>>().join(" + ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_issue_example_reads_and_writes_back() {
        let text = "inertia + viscous + coulomb + offset + ripple(period = 2.5e-3, harmonics = 3)";
        let terms = parse_terms(text).unwrap();
        assert_eq!(
            terms[4],
            Term::Ripple {
                period: 2.5e-3,
                harmonics: 3
            }
        );
        let canonical = terms_text(&terms);
        assert_eq!(
            canonical,
            "inertia + viscous + coulomb + offset + ripple(period = 0.0025, harmonics = 3)"
        );
        assert_eq!(parse_terms(&canonical).unwrap(), terms);
    }

    #[test]
    fn every_term_reads_back_from_its_text() {
        let text = "inertia+viscous(directions=2)+coulomb(directions = 2)+stribeck(velocity=1e-2)\
                    +position(degree=2)+gravity+quadratic_viscous+ripple(period=1e+0)";
        let terms = parse_terms(text).unwrap();
        assert_eq!(terms.len(), 8);
        assert_eq!(parse_terms(&terms_text(&terms)).unwrap(), terms);
    }

    #[test]
    fn errors_name_the_term_and_what_was_expected() {
        let cases = [
            (
                "inertia + viscos",
                "term 2 (`viscos`): unknown term `viscos`",
            ),
            ("inertia + ripple", "`period = …` is required"),
            (
                "inertia + ripple(period = -1)",
                "`period` must be positive, found -1",
            ),
            ("inertia + viscous(directions = 3)", "found 3"),
            ("inertia + coulomb(period = 1)", "`coulomb` has no `period`"),
            (
                "inertia + ripple(period = 1e-300)",
                "`period` is at least 1e-6 (a micrometre or microradian of travel), found 1e-300",
            ),
            ("inertia + offset(x = 1)", "`offset` takes no numbers"),
            (
                "inertia + ripple(period = x)",
                "expected a number for `period`, found `x`",
            ),
            ("inertia + ripple(period = 1", "unbalanced parentheses"),
            ("inertia + ", "expected a term name"),
            ("", "expected terms joined by `+`"),
            (
                "inertia + position(degree = 1.5)",
                "whole number from 1 to 20, found 1.5",
            ),
        ];
        for (text, expected) in cases {
            let err = parse_terms(text).unwrap_err();
            assert!(err.contains(expected), "{text}: {err}");
        }
    }
}
