//! The parameter table in the layout of the paper's tables: one column per method, each
//! parameter as value (relative standard deviation %), then iterations, AR order and the
//! Ljung–Box result; what moved since the last result is marked, warnings are marked and
//! listed.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

use super::text::{cut, first_fitting, in_charset, wrap_words};
pub use crate::report::format::cell;
use crate::report::rows::{Row, Width};
use crate::result::Method;
use crate::tui::app::{App, Pane};
use crate::tui::theme::Role;

const LABEL: usize = 10;
/// The widest the label column grows for long parameter names (ripple_sin1, …).
const LABEL_MAX: usize = 14;

/// The label column's width for the parameters of `app`'s model: [`LABEL`], or the
/// longest name and a space, up to [`LABEL_MAX`].
pub(super) fn label_width(app: &App) -> usize {
    let longest = app
        .computed
        .model()
        .names()
        .iter()
        .map(|n| n.chars().count() + 1)
        .max()
        .unwrap_or(0);
    longest.clamp(LABEL, LABEL_MAX)
}

/// The narrowest a method's column gets before the table shows fewer methods.
const MIN_COLUMN: usize = 11;
/// The fewest methods the table shows side by side (the paper's three fit every size).
const MIN_SHOWN: usize = 3;

/// The methods whose columns the pane shows in `inner` columns: every method run where
/// each column is at least [`MIN_COLUMN`] wide, else [`MIN_SHOWN`] of them around the
/// selected one (←/→ and `m` move the selection, and the window follows it).
pub(super) fn shown_methods(app: &App, inner: usize) -> Vec<Method> {
    let methods = app.methods();
    let room = inner.saturating_sub(label_width(app));
    let fits = (MIN_SHOWN..=methods.len())
        .rev()
        .find(|&n| room / n >= MIN_COLUMN)
        .unwrap_or(MIN_SHOWN)
        .min(methods.len());
    let selected = methods.iter().position(|&m| m == app.method()).unwrap_or(0);
    let start = selected.saturating_sub(fits / 2).min(methods.len() - fits);
    methods[start..start + fits].to_vec()
}

/// Rows of the pane other than its warnings: borders, header, parameters, summary, verdict.
pub(super) fn fixed_rows(app: &App) -> u16 {
    // With estimates pinned, a row of changes under each parameter.
    let params = app.computed.model().len() as u16 * if app.is_pinned() { 2 } else { 1 };
    let verdict = u16::from(app.result(Method::Aiv).is_some());
    2 + 1 + params + 4 + verdict
}

/// Rows the pane wants at `width` columns (borders included) when its warnings may take up
/// to `warning_rows` rows.
pub(super) fn height(app: &App, width: u16, warning_rows: u16) -> u16 {
    let inner = width.saturating_sub(2) as usize;
    let warnings = warning_block(app, inner, warning_rows as usize).len() as u16;
    fixed_rows(app) + warnings
}

fn warning_lines(app: &App) -> Vec<String> {
    app.methods()
        .iter()
        .filter_map(|m| app.result(*m))
        .flat_map(|r| {
            r.warnings.iter().map(move |w| {
                let message = crate::tui::app::in_knob_words(&w.message);
                in_charset(
                    &format!("{} {}: {message}", r.method.title(), w.code),
                    app.ascii,
                )
            })
        })
        .collect()
}

pub(super) fn render(app: &App, frame: &mut Frame, area: Rect) {
    // Never cut by the border: the longest title that fits.
    let title = if app.is_pinned() {
        first_fitting(
            vec![
                " Estimates — Δ against the pinned ones (p unpins) ".into(),
                " Estimates — Δ pinned (p unpins) ".into(),
                " Estimates, pinned ".into(),
            ],
            (area.width as usize).saturating_sub(2),
        )
    } else {
        " Estimates ".into()
    };
    let block = app.block(title, Some(Pane::Estimates));
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let shown = shown_methods(app, inner.width as usize);
    let col = ((inner.width as usize).saturating_sub(label_width(app))) / shown.len().max(1);
    let mut lines = vec![header_line(app, &shown, col)];
    lines.extend(parameter_lines(app, &shown, col));
    lines.extend(summary_lines(app, &shown, col));
    lines.extend(verdict_line(app, inner.width as usize));
    let rows = (inner.height as usize).saturating_sub(lines.len());
    lines.extend(warning_block(app, inner.width as usize, rows));
    frame.render_widget(Paragraph::new(lines), inner);
}

/// The method whose column holds inner column `x` of a pane `width` wide (None on the labels).
pub(super) fn method_at(app: &App, width: u16, x: u16) -> Option<Method> {
    let label = label_width(app);
    let shown = shown_methods(app, width as usize);
    let col = (width as usize).saturating_sub(label) / shown.len().max(1);
    let x = (x as usize).checked_sub(label)?;
    shown.get(x / col.max(1)).copied()
}

/// The methods run but not shown, with the side they are on (`◀LS`, `DIDIM▶`): `m` and
/// ←/→ bring them in. Empty when every method is shown.
fn hidden_methods_text(app: &App, shown: &[Method]) -> String {
    let methods = app.methods();
    let (Some(first), Some(last)) = (shown.first(), shown.last()) else {
        return String::new();
    };
    let at = |m: &Method| methods.iter().position(|x| x == m).unwrap_or(0);
    let key = |m: &Method| m.key().to_uppercase();
    let left: Vec<String> = methods[..at(first)].iter().map(key).collect();
    let right: Vec<String> = methods[at(last) + 1..].iter().map(key).collect();
    let g = app.glyphs();
    let mut text = String::new();
    if !left.is_empty() {
        text = format!("{}{}", g.left, left.join(","));
    }
    if !right.is_empty() {
        text = format!("{text} {}{}", right.join(","), g.right)
            .trim()
            .to_string();
    }
    text
}

/// Method names, the browsed iteration, a warning mark; the selected method highlighted.
fn header_line(app: &App, shown: &[Method], col: usize) -> Line<'static> {
    let label = label_width(app);
    let mut header = vec![Span::styled(
        format!("{:<label$}", hidden_methods_text(app, shown)),
        app.theme.fg(Role::Dim),
    )];
    for &m in shown {
        // The paper's titles where they fit with a space to spare, else the short keys.
        let mut title = if col >= "IDIM-AIV !".len() + 2 {
            m.title().to_string()
        } else {
            m.key().to_uppercase()
        };
        if let (Some(i), Some(r)) = (app.cursor(m), app.result(m))
            && i < r.history.len()
        {
            title = format!("{} @{i}", m.key().to_uppercase());
        }
        if app.result(m).is_some_and(|r| !r.warnings.is_empty()) {
            // The mark's space only where a space is left before the title.
            if title.chars().count() + 2 < col {
                title.push(' ');
            }
            title.push_str(app.glyphs().warning);
        }
        let style = if m == app.method() {
            app.theme.fg(Role::Accent).add_modifier(Modifier::BOLD)
        } else {
            app.theme.fg(Role::Title)
        };
        header.push(Span::styled(format!("{title:>col$}"), style));
    }
    Line::from(header)
}

/// One line per parameter: value (rel σ), marked where the last change moved it.
fn parameter_lines(app: &App, shown: &[Method], col: usize) -> Vec<Line<'static>> {
    // Full digits where there is room; in a narrow pane the value alone (σ in the
    // warnings' popup and the JSON), never a number cut by the pane.
    let (digits, with_sigma) = match col {
        18.. => (6, true),
        13..18 => (4, true),
        _ => (4, false),
    };
    let g = app.glyphs();
    let names = app.computed.model().names();
    let units = app.computed.model().units();
    let label_w = label_width(app);
    let mut lines = Vec::new();
    for (j, name) in names.iter().enumerate() {
        // The unit beside the name, in the short form N·s/m for N/(m/s).
        let label = format!("{name} {}", units[j].replace("N/(m/s)", "N·s/m"));
        let label = if label.chars().count() <= label_w {
            label
        } else {
            name.to_string()
        };
        let mut spans = vec![Span::raw(format!("{label:<label_w$}"))];
        for &m in shown {
            let Some(e) = app.shown_estimate(m) else {
                // A method reset before its first iteration stands at θ⁰.
                let theta0 = &app.computed.iteration().theta0;
                let text = match (m.is_iterative(), app.has_results(), theta0.get(j)) {
                    (true, true, Some(t)) => {
                        format!("θ⁰ {}", crate::report::format::significant(*t, digits))
                    }
                    _ => "–".into(),
                };
                spans.push(Span::raw(format!("{text:>w$} ", w = col.saturating_sub(1))));
                continue;
            };
            if j >= e.theta.len() {
                spans.push(Span::raw(format!("{:>col$}", "")));
                continue;
            }
            let plain = || {
                crate::report::format::significant_within(
                    e.theta[j],
                    digits.min(col.saturating_sub(2)),
                    col.saturating_sub(1),
                )
            };
            // The value with its σ where both fit the column beside the change mark (one
            // column, the space between cells), else the value alone.
            let text = with_sigma
                .then(|| crate::report::format::fitted_cell(e.theta[j], e.rel_std_pct[j], 6, col))
                .flatten()
                .unwrap_or_else(plain);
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
        if app.is_pinned() {
            lines.push(pinned_line(app, shown, name, col));
        }
    }
    lines
}

/// Under a parameter, each method's change against the pinned estimate of the parameter of
/// the same name, in %: `new` where the pinned model had no such parameter (a model changed
/// since the pin), `–` where nothing of that method was pinned.
fn pinned_line(app: &App, shown: &[Method], name: &str, col: usize) -> Line<'static> {
    let mut spans = vec![Span::styled(
        format!(
            "{:<w$}",
            in_charset(" Δ pinned", app.ascii),
            w = label_width(app)
        ),
        app.theme.fg(Role::Dim),
    )];
    for &m in shown {
        let pinned = app.pinned(m);
        let now = app.shown_estimate(m).zip(app.result(m));
        let text = match (pinned, now) {
            (Some(b), Some((e, r))) => {
                let at = |names: &[String]| names.iter().position(|n| n == name);
                match (at(&b.names), at(&r.names)) {
                    (Some(i), Some(j)) => {
                        let base = b.estimate.theta[i];
                        let change =
                            100.0 * (e.theta[j] - base) / base.abs().max(f64::MIN_POSITIVE);
                        if change.abs() < 0.005 {
                            "<0.01%".into()
                        } else {
                            format!("{change:+.2}%")
                        }
                    }
                    _ => "new".into(),
                }
            }
            _ => "–".into(),
        };
        spans.push(Span::styled(
            format!("{text:>w$} ", w = col.saturating_sub(1)),
            app.theme.fg(Role::Dim),
        ));
    }
    Line::from(spans)
}

/// The summary rows of the shared row model, in their compact form.
fn summary_lines(app: &App, shown: &[Method], col: usize) -> Vec<Line<'static>> {
    let width = if col >= 13 {
        Width::Compact
    } else {
        Width::Narrow
    };
    Row::INTERFACE
        .iter()
        .map(|row| {
            let mut spans = vec![Span::styled(
                format!("{:<w$}", row.label(width), w = label_width(app)),
                app.theme.fg(Role::Dim),
            )];
            for &m in shown {
                let text = match (app.result(m), app.shown_estimate(m)) {
                    (Some(r), Some(e)) => {
                        browsed_text(app, m, *row).unwrap_or_else(|| row.text(r, e, width))
                    }
                    _ => "–".into(),
                };
                spans.push(Span::raw(format!("{text:>w$} ", w = col.saturating_sub(1))));
            }
            Line::from(spans)
        })
        .collect()
}

/// While an iteration is browsed, its own position and AR order (not the final ones).
fn browsed_text(app: &App, m: Method, row: Row) -> Option<String> {
    let r = app.result(m)?;
    let i = app.cursor(m).filter(|i| *i >= 1 && *i < r.history.len())?;
    match row {
        Row::Iterations => Some(format!("{i}/{}", r.history.len())),
        Row::ArOrder => Some(r.history[i - 1].noise_model.order.to_string()),
        _ => None,
    }
}

/// Which estimate to report, from the AIV–IV cross-check (when AIV has a result).
fn verdict_line(app: &App, width: usize) -> Option<Line<'static>> {
    let v = crate::warnings::verdict(app.methods().iter().filter_map(|m| app.result(*m)))?;
    let style = if v.agree() {
        app.theme.fg(Role::Good)
    } else {
        app.theme.fg(Role::Warning)
    };
    let text = first_fitting(
        v.short_with_didim()
            .into_iter()
            .chain([v.short(), v.tiny()])
            .map(|t| in_charset(&t, app.ascii))
            .collect(),
        width,
    );
    Some(Line::from(Span::styled(
        text,
        style.add_modifier(Modifier::BOLD),
    )))
}

/// The warnings in at most `rows` rows: all of them wrapped in full where they fit; else one
/// line each, cut with `…`, as many as fit beside a pointer to the full list.
fn warning_block(app: &App, width: usize, rows: usize) -> Vec<Line<'static>> {
    let g = app.glyphs();
    let style = app.theme.fg(Role::Warning);
    let all: Vec<String> = warning_lines(app)
        .iter()
        .map(|w| format!("{} {w}", g.warning))
        .collect();
    let wrapped: Vec<String> = all.iter().flat_map(|w| wrap_words(w, width, 2)).collect();
    let texts: Vec<String> = if wrapped.len() <= rows {
        wrapped
    } else if rows == 0 {
        vec![]
    } else {
        let shown = all.len().min(rows - 1);
        let mut texts: Vec<String> = all[..shown].iter().map(|w| cut(w, width)).collect();
        let more = all.len() - shown;
        let hint = if more > 0 {
            format!("{} {more} more: ! shows every warning in full", g.warning)
        } else {
            format!("{} (cut: ! shows them in full)", g.warning)
        };
        texts.push(first_fitting(
            vec![hint, format!("{} {more} more (!)", g.warning)],
            width,
        ));
        texts
    };
    texts
        .into_iter()
        .map(|t| Line::from(Span::styled(t, style)))
        .collect()
}
