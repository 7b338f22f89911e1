//! The parameter table in the layout of the paper's tables: one column per method, each
//! parameter as value (relative standard deviation %), then iterations, AR order and the
//! Ljung–Box result; what moved since the last result is marked, warnings are marked and
//! listed.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

use crate::report::{p_value_text, significant};
use crate::result::Method;
use crate::tui::app::{App, Pane};
use crate::tui::theme::Role;

const LABEL: usize = 10;

/// How one summary row reads the app for a method.
type SummaryText = fn(&App, Method) -> String;

/// Rows the pane wants.
pub(super) fn height(app: &App) -> u16 {
    let params = app.settings.model().len() as u16;
    let warnings = warning_lines(app).len().min(3) as u16;
    2 + 1 + params + 4 + warnings
}

/// Cell text of one estimate: value to `digits` significant digits and relative σ.
pub fn cell(value: f64, rel_std_pct: f64, digits: usize) -> String {
    format!("{} ({:.2}%)", significant(value, digits), rel_std_pct)
}

fn warning_lines(app: &App) -> Vec<String> {
    Method::ALL
        .iter()
        .filter_map(|m| app.result(*m))
        .flat_map(|r| {
            r.warnings
                .iter()
                .map(move |w| format!("{} {}: {}", r.method.title(), w.code, w.message))
        })
        .collect()
}

pub(super) fn render(app: &App, frame: &mut Frame, area: Rect) {
    let block = app.block(" Estimates ", Some(Pane::Estimates));
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let g = app.glyphs();
    let col = ((inner.width as usize).saturating_sub(LABEL)) / 3;
    let digits = if col >= 18 { 6 } else { 4 };
    let names = app.settings.model().names();
    let mut lines = Vec::new();
    // Header: method names, the browsed iteration, a warning mark.
    let mut header = vec![Span::raw(format!("{:<LABEL$}", ""))];
    for m in Method::ALL {
        let mut title = m.title().to_string();
        if let (Some(i), Some(r)) = (app.cursor[m], app.result(m))
            && i < r.history.len()
        {
            title = format!("{} @{i}", m.key().to_uppercase());
        }
        if app.result(m).is_some_and(|r| !r.warnings.is_empty()) {
            title.push(' ');
            title.push_str(g.warning);
        }
        let style = if m == app.method {
            app.theme.fg(Role::Accent).add_modifier(Modifier::BOLD)
        } else {
            app.theme.fg(Role::Title)
        };
        header.push(Span::styled(format!("{title:>col$}"), style));
    }
    lines.push(Line::from(header));
    for (j, name) in names.iter().enumerate() {
        let mut spans = vec![Span::raw(format!("{name:<LABEL$}"))];
        for m in Method::ALL {
            let Some(e) = app.shown_estimate(m) else {
                spans.push(Span::raw(format!("{:>col$}", "–")));
                continue;
            };
            if j >= e.theta.len() {
                spans.push(Span::raw(format!("{:>col$}", "")));
                continue;
            }
            let text = cell(e.theta[j], e.rel_std_pct[j], digits);
            let changed = app
                .previous_estimate(m)
                .filter(|p| p.theta.len() == e.theta.len())
                .is_some_and(|p| {
                    (p.theta[j] - e.theta[j]).abs() > 1e-12 * e.theta[j].abs().max(1e-300)
                });
            let (mark, style) = if changed {
                (
                    g.changed,
                    app.theme.fg(Role::Changed).add_modifier(Modifier::BOLD),
                )
            } else {
                (" ", app.theme.fg(Role::Foreground))
            };
            spans.push(Span::styled(
                format!("{text:>w$}{mark}", w = col.saturating_sub(1)),
                style,
            ));
        }
        lines.push(Line::from(spans));
    }
    let summary: [(&str, SummaryText); 4] = [
        ("iter", |app, m| match app.result(m) {
            None => "–".into(),
            Some(r) => match r.estimate.stop.iterations {
                None => "–".into(),
                Some(n) => format!("{n} {}", short_reason(r.estimate.stop.stop_reason.name())),
            },
        }),
        ("AR order", |app, m| {
            match app.result(m).and_then(|r| r.ar_order()) {
                None => "–".into(),
                Some(p)
                    if app.result(m).is_some_and(|r| {
                        r.warnings.iter().any(|w| w.code == "ar_order_at_max")
                    }) =>
                {
                    format!("{p} (at max)")
                }
                Some(0) => "D=1 (IV stage)".into(),
                Some(p) => p.to_string(),
            }
        }),
        ("LB Q(20)", |app, m| {
            app.shown_estimate(m)
                .map_or("–".into(), |e| format!("{:.1}", e.whiteness.ljung_box.q))
        }),
        ("LB p", |app, m| {
            app.shown_estimate(m).map_or("–".into(), |e| {
                p_value_text(e.whiteness.ljung_box.p_value)
            })
        }),
    ];
    for (label, f) in summary {
        let mut spans = vec![Span::styled(
            format!("{label:<LABEL$}"),
            app.theme.fg(Role::Dim),
        )];
        for m in Method::ALL {
            spans.push(Span::raw(format!(
                "{:>w$} ",
                f(app, m),
                w = col.saturating_sub(1)
            )));
        }
        lines.push(Line::from(spans));
    }
    // Up to three lines: the warnings, or two of them and a pointer to the full list.
    let all = warning_lines(app);
    let width = inner.width as usize;
    let needs_hint = all.len() > 3 || all.iter().any(|w| w.chars().count() + 2 > width);
    let shown = if needs_hint {
        all.len().min(2)
    } else {
        all.len()
    };
    for w in all.iter().take(shown) {
        lines.push(Line::from(Span::styled(
            format!("{} {w}", g.warning),
            app.theme.fg(Role::Warning),
        )));
    }
    if needs_hint {
        let more = all.len() - shown;
        let text = if more > 0 {
            format!("{} {more} more: ! shows every warning in full", g.warning)
        } else {
            format!("{} ! shows the warnings in full", g.warning)
        };
        lines.push(Line::from(Span::styled(text, app.theme.fg(Role::Warning))));
    }
    frame.render_widget(Paragraph::new(lines), inner);
}

fn short_reason(name: &str) -> &str {
    match name {
        "converged" => "conv.",
        "cap_reached" => "cap",
        "cycling" => "cycle",
        "diverged" => "div.",
        "in_progress" => "running",
        other => other,
    }
}
