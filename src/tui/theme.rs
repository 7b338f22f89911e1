//! Themes are data: `themes/*.toml`, one colour per named role, with `inherits` to start
//! from another theme. The three bundled themes are compiled in; a path loads a user's.
//! Unknown keys and colours that do not parse are errors that name the key and the file.
//! Nothing is conveyed by colour alone: selection is also reverse video, marks and text
//! say what colour says.

use std::collections::BTreeMap;
use std::str::FromStr;

use ratatui::style::{Color, Modifier, Style};
use serde::Deserialize;

use crate::choice::Choice;

/// Bundled themes, name → TOML.
pub const BUNDLED: [(&str, &str); 3] = [
    ("dark", include_str!("../../themes/dark.toml")),
    ("light", include_str!("../../themes/light.toml")),
    ("mono", include_str!("../../themes/mono.toml")),
];

crate::choice_enum! {
    /// The colour roles a theme sets (the keys of its `[colors]` table).
    pub enum Role {
        /// Text.
        Foreground = "foreground",
        /// The screen.
        Background = "background",
        /// Secondary text.
        Dim = "dim",
        /// Pane titles.
        Title = "title",
        /// Keys and highlights.
        Accent = "accent",
        /// Text of the selected row.
        SelectionFg = "selection_fg",
        /// Background of the selected row.
        SelectionBg = "selection_bg",
        /// Values the last change moved (Δ).
        Changed = "changed",
        /// Warnings (!).
        Warning = "warning",
        /// Converged, white.
        Good = "good",
        /// Autocorrelation bars inside the bound.
        Bar = "bar",
        /// Bars outside the bound (*).
        BarOutside = "bar_outside",
        /// The ±bound marks (:).
        Bound = "bound",
        /// Pane borders.
        Border = "border",
        /// The focused pane's border.
        BorderFocus = "border_focus",
        /// The measured position curve.
        Position = "position",
        /// The model curve.
        Model = "model",
        /// The residual curve.
        Residual = "residual",
    }
}

/// Errors of theme files.
#[derive(Debug, thiserror::Error)]
pub enum ThemeError {
    #[error("theme {source_name}: {message}")]
    Invalid {
        source_name: String,
        message: String,
    },
    #[error("theme `{0}` is neither a bundled theme (dark, light, mono) nor a readable file")]
    NotFound(String),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ThemeFile {
    name: Option<String>,
    inherits: Option<String>,
    #[serde(default)]
    colors: BTreeMap<String, String>,
}

/// A resolved theme.
#[derive(Debug, Clone, PartialEq)]
pub struct Theme {
    pub name: String,
    colors: BTreeMap<&'static str, Color>,
}

impl Theme {
    /// The default theme (dark).
    pub fn default_theme() -> Theme {
        Theme::bundled("dark").expect("the bundled dark theme is valid")
    }

    /// A bundled theme by name.
    pub fn bundled(name: &str) -> Result<Theme, ThemeError> {
        let (_, text) = BUNDLED
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| ThemeError::NotFound(name.into()))?;
        Theme::parse(&format!("themes/{name}.toml"), text, 0)
    }

    /// The theme a user asked for by `--theme` (a name or a file), else `mono` when
    /// NO_COLOR is set and not empty, else the default.
    pub fn asked(name: Option<&str>) -> Result<Theme, ThemeError> {
        match name {
            Some(name) => Theme::load(name),
            None if std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty()) => {
                Theme::bundled("mono")
            }
            None => Ok(Theme::default_theme()),
        }
    }

    /// A bundled theme name or a path to a TOML file.
    pub fn load(name_or_path: &str) -> Result<Theme, ThemeError> {
        if BUNDLED.iter().any(|(n, _)| *n == name_or_path) {
            return Theme::bundled(name_or_path);
        }
        if !std::path::Path::new(name_or_path).exists() {
            return Err(ThemeError::NotFound(name_or_path.into()));
        }
        let text = crate::input::read_regular_text(
            std::path::Path::new(name_or_path),
            crate::input::MAX_TEXT_BYTES,
        )
        .map_err(|e| ThemeError::Invalid {
            source_name: name_or_path.into(),
            message: e.to_string(),
        })?;
        Theme::parse(name_or_path, &text, 0)
    }

    /// Parses theme TOML; `depth` guards against inheritance loops.
    pub fn parse(source_name: &str, text: &str, depth: usize) -> Result<Theme, ThemeError> {
        let invalid = |message: String| ThemeError::Invalid {
            source_name: source_name.into(),
            message,
        };
        if depth > 8 {
            return Err(invalid("`inherits` chain is too long (a loop?)".into()));
        }
        let file: ThemeFile =
            toml::from_str(text).map_err(|e| invalid(e.to_string().trim().replace('\n', " ")))?;
        let mut colors = match &file.inherits {
            Some(parent) => {
                let (_, parent_text) =
                    BUNDLED.iter().find(|(n, _)| n == parent).ok_or_else(|| {
                        invalid(format!("inherits `{parent}`, which is not a bundled theme"))
                    })?;
                Theme::parse(&format!("themes/{parent}.toml"), parent_text, depth + 1)?.colors
            }
            None => BTreeMap::new(),
        };
        for (key, value) in &file.colors {
            let role = Role::from_name(key).ok_or_else(|| {
                let known: Vec<&str> = Role::INFO.iter().map(|r| r.name).collect();
                invalid(format!(
                    "unknown colour key `{key}` (known: {})",
                    known.join(", ")
                ))
            })?;
            let color = Color::from_str(value).map_err(|_| {
                invalid(format!("`{key}` = \"{value}\" is not a colour (a name, \"#rrggbb\", an index 0-255 or \"reset\")"))
            })?;
            colors.insert(role.name(), color);
        }
        if let Some(missing) = Role::INFO
            .iter()
            .map(|r| r.name)
            .find(|r| !colors.contains_key(r))
        {
            return Err(invalid(format!(
                "colour `{missing}` is not set (and not inherited)"
            )));
        }
        Ok(Theme {
            name: file.name.unwrap_or_else(|| source_name.into()),
            colors,
        })
    }

    /// The colour of a role.
    pub fn color(&self, role: Role) -> Color {
        self.colors
            .get(role.name())
            .copied()
            .unwrap_or(Color::Reset)
    }

    /// Foreground style of a role.
    pub fn fg(&self, role: Role) -> Style {
        Style::new().fg(self.color(role))
    }

    /// Selection: theme colours plus reverse video, so it shows without colour too.
    pub fn selection(&self) -> Style {
        let s = Style::new()
            .fg(self.color(Role::SelectionFg))
            .bg(self.color(Role::SelectionBg));
        if self.name == "mono" {
            s.add_modifier(Modifier::REVERSED)
        } else {
            s.add_modifier(Modifier::BOLD)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_themes_load() {
        for (name, _) in BUNDLED {
            let t = Theme::bundled(name).unwrap();
            assert_eq!(t.name, name);
        }
    }

    /// On a white background ANSI light grey (`gray`) and white vanish: the light theme's
    /// text colours are neither (its `dim` was `gray`: the key hints and row labels were
    /// invisible).
    #[test]
    fn the_light_themes_text_shows_on_white() {
        let light = Theme::bundled("light").unwrap();
        for (key, colour) in &light.colors {
            if matches!(*key, "background" | "selection_fg") {
                continue;
            }
            assert!(
                !matches!(colour, Color::Gray | Color::White),
                "light `{key}` is {colour:?}"
            );
        }
    }

    #[test]
    fn unknown_keys_and_bad_colours_are_reported() {
        let err = Theme::parse("t.toml", "[colors]\nforegroud = \"red\"\n", 0)
            .unwrap_err()
            .to_string();
        assert!(err.contains("unknown colour key `foregroud`"), "{err}");
        let err = Theme::parse(
            "t.toml",
            "inherits = \"dark\"\n[colors]\nbar = \"purplish\"\n",
            0,
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("`bar` = \"purplish\" is not a colour"),
            "{err}"
        );
        let err = Theme::parse("t.toml", "colour = 1\n", 0)
            .unwrap_err()
            .to_string();
        assert!(err.contains("unknown field"), "{err}");
        let err = Theme::parse("t.toml", "[colors]\nbar = \"red\"\n", 0)
            .unwrap_err()
            .to_string();
        assert!(err.contains("is not set"), "{err}");
    }
}
