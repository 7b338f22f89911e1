//! The text form of a control law: `pd(…)` or `pid(ki = …, …)` with the numbers and words
//! of [`ControlLaw`](super::ControlLaw): `velocity = one-step | two-step | true |
//! filtered(hz = f)`, `vi` (the velocity loop's integral gain), `kvff`, `kaff`, `delay`,
//! `saturation`, and for a robot's joint
//! `gravity = urdf | none`. Read from `--controller` and
//! the settings file's `controller` key, written back in one canonical form.

use super::controller::{ControlLaw, GravityCompensation, VelocityEstimate};
use crate::number_format::number_text;

/// A law is written in reports and settings files as its text.
impl serde::Serialize for ControlLaw {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&law_text(self))
    }
}

impl<'de> serde::Deserialize<'de> for ControlLaw {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        parse_law(&text).map_err(serde::de::Error::custom)
    }
}

/// Reads a law; the error names the part and what was expected.
pub fn parse_law(text: &str) -> Result<ControlLaw, String> {
    let t = text.trim();
    let (name, inner) = match t.find('(') {
        Some(open) if t.ends_with(')') => (t[..open].trim(), &t[open + 1..t.len() - 1]),
        Some(_) => return Err(format!("expected `)` at the end of `{t}`")),
        None => (t, ""),
    };
    if !matches!(name, "pd" | "pid") {
        return Err(format!(
            "expected `pd(…)` or `pid(ki = …, …)`, found `{}`",
            if name.is_empty() { t } else { name }
        ));
    }
    let mut law = ControlLaw::default();
    let mut seen: Vec<&str> = Vec::new();
    for part in split_top_level(inner)? {
        let Some((key, value)) = part.split_once('=') else {
            return Err(format!("expected `key = value`, found `{}`", part.trim()));
        };
        let key = key.trim();
        if seen.contains(&key) {
            return Err(format!("`{key}` is given twice; give it once"));
        }
        seen.push(key);
        set(&mut law, key, value.trim())?;
    }
    let integral = law.ki != 0.0;
    if name == "pd" && integral {
        return Err("`pd` has no `ki`: write `pid(ki = …)`".into());
    }
    if name == "pid" && !integral {
        return Err("`pid` needs `ki = …` (a positive number)".into());
    }
    Ok(law)
}

/// The law's velocity filter, if it has one, lies below the Nyquist frequency of data
/// sampled every `ts` seconds: at or above it the filter is no low-pass of that data.
pub fn check_law_at(law: &ControlLaw, ts: f64) -> Result<(), String> {
    let nyquist = 0.5 / ts;
    match law.velocity {
        VelocityEstimate::Filtered { hz } if hz >= nyquist => Err(format!(
            "`filtered(hz = {})` is not below the Nyquist frequency of the data, {} Hz",
            number_text(hz),
            number_text(nyquist)
        )),
        _ => Ok(()),
    }
}

/// The comma-separated parts at the top level (the comma inside `filtered(hz = …)` is not).
fn split_top_level(text: &str) -> Result<Vec<&str>, String> {
    Ok(crate::grammar::split_top_level(text, ',')?
        .into_iter()
        .filter(|p| !p.trim().is_empty())
        .collect())
}

fn number(key: &str, value: &str) -> Result<f64, String> {
    match value.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("expected a number for `{key}`, found `{value}`")),
    }
}

fn set(law: &mut ControlLaw, key: &str, value: &str) -> Result<(), String> {
    match key {
        "velocity" => law.velocity = velocity(value)?,
        "ki" => {
            law.ki = number(key, value)?;
            if law.ki <= 0.0 {
                return Err(format!("`ki` must be positive, found {value}"));
            }
        }
        "vi" => {
            law.vi = number(key, value)?;
            if law.vi <= 0.0 {
                return Err(format!("`vi` must be positive (1/s), found {value}"));
            }
        }
        "kvff" => law.kvff = number(key, value)?,
        "kaff" => law.kaff = number(key, value)?,
        "delay" => {
            law.delay = Some(match value.parse::<usize>() {
                Ok(d) if d <= MAX_DELAY => d,
                _ => {
                    return Err(format!(
                        "`delay` is a whole number of samples from 0 to {MAX_DELAY}, found `{value}`"
                    ));
                }
            })
        }
        "saturation" => {
            let s = number(key, value)?;
            if s <= 0.0 {
                return Err(format!("`saturation` must be positive (V), found {value}"));
            }
            law.saturation = Some(s);
        }
        "gravity" => {
            law.gravity = match value {
                "urdf" => GravityCompensation::Urdf,
                "none" => GravityCompensation::None,
                v => return Err(format!("expected urdf or none for `gravity`, found `{v}`")),
            }
        }
        other => {
            return Err(format!(
                "unknown `{other}`; a law takes velocity, ki, vi, kvff, kaff, delay, saturation, gravity"
            ));
        }
    }
    Ok(())
}

/// The longest output delay a law may declare, samples.
pub const MAX_DELAY: usize = 10;

fn velocity(value: &str) -> Result<VelocityEstimate, String> {
    let expected = "one-step, two-step, true or filtered(hz = f)";
    match value {
        "one-step" => Ok(VelocityEstimate::OneStep),
        "two-step" => Ok(VelocityEstimate::TwoStep),
        "true" => Ok(VelocityEstimate::True),
        v if v.starts_with("filtered") => {
            let inner = v["filtered".len()..].trim();
            let hz = inner
                .strip_prefix('(')
                .and_then(|i| i.strip_suffix(')'))
                .and_then(|i| i.split_once('='))
                .filter(|(k, _)| k.trim() == "hz")
                .map(|(_, x)| number("hz", x.trim()))
                .ok_or_else(|| format!("expected `filtered(hz = f)`, found `{v}`"))??;
            if hz <= 0.0 {
                return Err(format!("`hz` must be positive, found {}", number_text(hz)));
            }
            Ok(VelocityEstimate::Filtered { hz })
        }
        v => Err(format!("expected {expected} for `velocity`, found `{v}`")),
    }
}

/// The law in its canonical text (numbers that are zero or not declared left out).
pub fn law_text(law: &ControlLaw) -> String {
    let name = if law.ki != 0.0 { "pid" } else { "pd" };
    let mut parts = Vec::new();
    if law.ki != 0.0 {
        parts.push(format!("ki = {}", number_text(law.ki)));
    }
    parts.push(format!("velocity = {}", law.velocity.name()));
    for (key, v) in [("vi", law.vi), ("kvff", law.kvff), ("kaff", law.kaff)] {
        if v != 0.0 {
            parts.push(format!("{key} = {}", number_text(v)));
        }
    }
    if let Some(d) = law.delay {
        parts.push(format!("delay = {d}"));
    }
    if let Some(s) = law.saturation {
        parts.push(format!("saturation = {}", number_text(s)));
    }
    if law.gravity == GravityCompensation::Urdf {
        parts.push("gravity = urdf".into());
    }
    format!("{name}({})", parts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laws_read_and_write_back() {
        for text in [
            "pd(velocity = two-step)",
            "pd(velocity = one-step, delay = 1)",
            "pid(ki = 20, velocity = filtered(hz = 150), kvff = 0.5, kaff = 0.01, saturation = 5)",
            "pd(velocity = true)",
        ] {
            let law = parse_law(text).unwrap();
            assert_eq!(law_text(&law), text);
            assert_eq!(parse_law(&law_text(&law)).unwrap(), law);
        }
        assert_eq!(parse_law("pd").unwrap(), ControlLaw::default());
    }

    #[test]
    fn errors_say_what_was_expected() {
        for (text, expected) in [
            (
                "p(velocity = two-step)",
                "expected `pd(…)` or `pid(ki = …, …)`, found `p`",
            ),
            ("pd(velocity = three-step)", "found `three-step`"),
            ("pd(ki = 3)", "`pd` has no `ki`"),
            ("pid(velocity = one-step)", "`pid` needs `ki"),
            ("pd(delay = 11)", "from 0 to 10"),
            ("pd(velocity = filtered(hz = -1))", "`hz` must be positive"),
            ("pd(gain = 1)", "unknown `gain`"),
            ("pd(velocity = one-step", "expected `)`"),
            ("pd(kvff = 1, kvff = 2)", "`kvff` is given twice"),
            (
                "pid(ki = 1, velocity = true, ki = 2)",
                "`ki` is given twice",
            ),
        ] {
            let err = parse_law(text).unwrap_err();
            assert!(err.contains(expected), "{text}: {err}");
        }
    }

    #[test]
    fn a_velocity_filter_must_lie_below_nyquist() {
        let law = parse_law("pd(velocity = filtered(hz = 500))").unwrap();
        let err = check_law_at(&law, 1e-3).unwrap_err();
        assert!(
            err.contains("not below the Nyquist frequency of the data, 500 Hz"),
            "{err}"
        );
        assert!(check_law_at(&law, 1e-4).is_ok());
        assert!(check_law_at(&ControlLaw::default(), 1e-3).is_ok());
    }
}
