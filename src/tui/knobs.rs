//! The knobs of the interface, made from the settings table: every setting with a knob
//! entry is one knob (a list setting, one knob per element), in the table's panel order.
//! Turning a knob changes the raw settings; the core validates the result.

use std::sync::LazyLock;

use crate::settings::{
    KnobSpec, RawSettings, SETTINGS, Settings, Spec, Step, Value, default_theta0,
};

/// One adjustable setting, or one element of a list setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Knob {
    /// Index into [`SETTINGS`].
    setting: usize,
    /// The element of a list setting.
    element: Option<usize>,
}

static ALL: LazyLock<Vec<Knob>> = LazyLock::new(|| {
    let mut knobs: Vec<(u8, Knob)> = Vec::new();
    for (setting, spec) in SETTINGS.iter().enumerate() {
        let Some(k) = &spec.knob else { continue };
        if k.elements.is_empty() {
            knobs.push((
                k.rank,
                Knob {
                    setting,
                    element: None,
                },
            ));
        }
        for element in 0..k.elements.len() {
            knobs.push((
                k.rank,
                Knob {
                    setting,
                    element: Some(element),
                },
            ));
        }
    }
    knobs.sort_by_key(|(rank, _)| *rank);
    knobs.into_iter().map(|(_, k)| k).collect()
});

impl Knob {
    /// Every knob, in screen order.
    pub fn all() -> &'static [Knob] {
        &ALL
    }

    /// The setting this knob turns.
    pub fn spec(self) -> &'static Spec {
        &SETTINGS[self.setting]
    }

    fn knob_spec(self) -> &'static KnobSpec {
        self.spec()
            .knob
            .as_ref()
            .expect("a knob's setting has a knob entry")
    }

    /// The name used by scripts (`set NAME VALUE`) and the config file.
    pub fn name(self) -> &'static str {
        match self.element {
            Some(j) => self.knob_spec().elements[j].name,
            None => self.spec().key,
        }
    }

    /// The label on screen.
    pub fn label(self) -> &'static str {
        match self.element {
            Some(j) => self.knob_spec().elements[j].label,
            None => self.knob_spec().label,
        }
    }

    /// Looks a knob up by its script name.
    pub fn by_name(name: &str) -> Option<Knob> {
        Knob::all().iter().copied().find(|k| k.name() == name)
    }

    /// The value in force, or `None` where the setting is unset (its `unset` text applies).
    fn current(self, s: &Settings, raw: &RawSettings) -> Option<Value> {
        let value = (self.knob_spec().current)(s, raw)?;
        match (self.element, value) {
            (Some(j), Value::Numbers(v)) => v.get(j).map(|x| Value::Number(*x)),
            (_, v) => Some(v),
        }
    }

    /// The value in force, as shown.
    pub fn value(self, s: &Settings, raw: &RawSettings) -> String {
        match self.current(s, raw) {
            Some(v) => self.knob_spec().shown.format(&v),
            None => self.spec().unset.unwrap_or("–").to_string(),
        }
    }

    /// The value in force in full (what typing starts from: a gain of the data file is
    /// 35.150652, though shown as 35.1507), or the `unset` text where it is unset.
    pub fn exact_value(self, s: &Settings, raw: &RawSettings) -> String {
        match self.current(s, raw) {
            Some(v) => v.text(),
            None => self.spec().unset.unwrap_or("").to_string(),
        }
    }

    /// Raw settings with this knob moved one step (`up` = increase / next choice).
    pub fn step(self, raw: &RawSettings, s: &Settings, up: bool) -> RawSettings {
        let sign = if up { 1.0 } else { -1.0 };
        let current = self.current(s, raw);
        if let Some(j) = self.element {
            let by = self.knob_spec().elements[j].by;
            let x = current.and_then(|v| v.number()).unwrap_or(0.0);
            return set_element(raw, s, j, x + sign * by);
        }
        let next = match &self.knob_spec().step {
            // From the value asked for if there is one (fp asked for and fp in force differ:
            // nd is an integer), else from the value in force.
            Step::Add { by, round } => (self.spec().get)(raw)
                .or(current)
                .and_then(|v| v.number())
                .map(|x| {
                    let x = x + sign * by;
                    Value::Number(round.map_or(x, |unit| round_to(x, unit)))
                }),
            Step::Count => current
                .and_then(|v| v.count())
                .map(|n| Value::Count(if up { n + 1 } else { n.saturating_sub(1) })),
            Step::Toggle => match current {
                Some(Value::Switch(b)) => Some(Value::Switch(!b)),
                other => other,
            },
            Step::Among(texts) => self.cycle(texts, current.as_ref(), up),
        };
        self.spec().assign(raw, next)
    }

    /// The value after `current` in a list of texts (the first when it is not listed).
    fn cycle(self, texts: &[&str], current: Option<&Value>, up: bool) -> Option<Value> {
        let values: Vec<Option<Value>> = texts
            .iter()
            .map(|t| self.spec().read(t).expect("a knob's listed values parse"))
            .collect();
        let i = values
            .iter()
            .position(|v| v.as_ref() == current)
            .unwrap_or(0);
        let n = values.len();
        values[if up { (i + 1) % n } else { (i + n - 1) % n }].clone()
    }

    /// Raw settings with this knob set from typed text; the error says what was expected.
    pub fn parse(self, raw: &RawSettings, s: &Settings, text: &str) -> Result<RawSettings, String> {
        if let Some(j) = self.element {
            let x = text
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    format!(
                        "{}: expected a number, found `{}`",
                        self.name(),
                        text.trim()
                    )
                })?;
            return Ok(set_element(raw, s, j, x));
        }
        let value = self.spec().read(text)?;
        Ok(self.spec().assign(raw, value))
    }

    /// Raw settings with this knob back at its default (the value of `base`), together
    /// with the settings reset with it.
    pub fn reset(self, raw: &RawSettings, base: &RawSettings) -> RawSettings {
        let mut r = raw.clone();
        let spec = self.spec();
        let with = spec
            .reset_with
            .iter()
            .filter_map(|k| crate::settings::spec(k));
        for s in std::iter::once(spec).chain(with) {
            (s.set)(&mut r, (s.get)(base));
        }
        r
    }
}

/// θ⁰ with element `j` set to `v` (starting from the θ⁰ in force, or the model's default).
fn set_element(raw: &RawSettings, s: &Settings, j: usize, v: f64) -> RawSettings {
    let mut r = raw.clone();
    let mut t = r.theta0.clone().unwrap_or_else(|| {
        let in_force = &s.iteration().theta0;
        if in_force.len() == s.model().len() {
            in_force.clone()
        } else {
            default_theta0(s.model())
        }
    });
    t[j] = v;
    r.theta0 = Some(t);
    r
}

/// `x` rounded to a multiple of `unit`, without binary noise for decimal units (244.45, not
/// 244.45000000000002): a unit below one divides by its reciprocal.
fn round_to(x: f64, unit: f64) -> f64 {
    if unit < 1.0 {
        let per = (1.0 / unit).round();
        (x * per).round() / per
    } else {
        (x / unit).round() * unit
    }
}
