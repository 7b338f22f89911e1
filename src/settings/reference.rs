//! The settings reference of the README, made from the table (a test keeps the README's
//! copy current).

use super::SETTINGS;

/// A Markdown table: key, flag, kind, unit, default, what a change reruns, whether robots
/// take it (their joints share it; the others a robot's description gives per joint, or
/// it has no such stage), help.
pub fn markdown() -> String {
    let mut out = String::from(
        "| TOML key / knob | flag | value | unit | default | a change reruns | robots | what it is |\n|---|---|---|---|---|---|---|---|\n",
    );
    for s in SETTINGS {
        let flag = match s.kind {
            super::Kind::Switch => format!("`--{0}`, `--no-{0}`", s.flag),
            _ => format!("`--{} {}`", s.flag, s.value_name),
        };
        let value = match s.unset {
            Some(u) => format!("{}, or `{u}`", s.kind.expected()),
            None => s.kind.expected(),
        };
        let cells = [
            format!("`{}`", s.key),
            flag,
            value,
            s.unit.to_string(),
            s.default.to_string(),
            s.affects
                .iter()
                .map(|m| m.key().to_uppercase())
                .collect::<Vec<_>>()
                .join(", "),
            match s.scope {
                super::Scope::Shared => "yes".to_string(),
                super::Scope::AxisOnly => "–".to_string(),
            },
            s.help_line().to_string(),
        ];
        let row: Vec<String> = cells.iter().map(|c| c.replace('|', "\\|")).collect();
        out.push_str(&format!("| {} |\n", row.join(" | ")));
    }
    out
}
