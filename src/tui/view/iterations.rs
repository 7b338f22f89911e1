//! The iteration strip of the selected method: position in the history, the relative
//! change, the noise model used, the stop reason and a sparkline of log10 Δθ.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

use crate::estimation::{IterationRecord, Stage};
use crate::report::format::significant;
use crate::result::MethodResult;
use crate::tui::app::{App, Pane};
use crate::tui::theme::Role;

/// A text sparkline of log10 of the changes (one glyph per iteration), with the iteration
/// `shown` (1-based) drawn as the selection mark.
pub fn sparkline(app: &App, changes: &[f64], width: usize, shown: usize) -> String {
    let logs: Vec<f64> = changes.iter().map(|c| c.max(1e-16).log10()).collect();
    scaled_sparkline(app, &logs, width, shown, (1e-9, 0))
}

/// The last `width` of `values` as sparkline glyphs from their lowest (▁) to their highest
/// (█), over a range of at least `floor.0`; a series with no range at all draws glyph
/// `floor.1`. Value `shown` (1-based) is drawn as the selection mark, unless it is the last.
pub(super) fn scaled_sparkline(
    app: &App,
    values: &[f64],
    width: usize,
    shown: usize,
    floor: (f64, usize),
) -> String {
    let g = app.glyphs();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let span = hi - lo;
    let first = values.len().saturating_sub(width);
    values
        .iter()
        .enumerate()
        .skip(first)
        .map(|(i, v)| {
            if i + 1 == shown && shown < values.len() {
                g.selected
            } else if span > 0.0 || floor.0 > 0.0 {
                let scale = span.max(floor.0);
                g.spark[(((v - lo) / scale) * 7.0).round().clamp(0.0, 7.0) as usize]
            } else {
                g.spark[floor.1]
            }
        })
        .collect()
}

pub(super) fn render(app: &App, frame: &mut Frame, area: Rect) {
    let block = app.block(
        format!(" Iterations — {} ", app.method().key().to_uppercase()),
        Some(Pane::Iterations),
    );
    let inner = block.inner(area);
    frame.render_widget(block, area);
    frame.render_widget(Paragraph::new(strip_lines(app, inner.width)), inner);
}

/// The lines of the strip at an inner width of `width` (their count sizes the pane).
pub(super) fn strip_lines(app: &App, width: u16) -> Vec<Line<'static>> {
    match app.result(app.method()) {
        _ if !app.method().is_iterative() => vec![
            Line::from("LS: closed form, no iterations"),
            Line::from("m selects an iterative method"),
        ],
        None => vec![
            Line::from("at θ⁰: no iteration yet"),
            Line::from("s steps, S runs"),
        ]
        .into_iter()
        .chain(labelled(
            app,
            &app.computed.iteration().theta0,
            width as usize,
        ))
        .collect(),
        Some(r) if r.history.is_empty() => vec![Line::from("no iteration yet")],
        Some(r) => stepped_lines(app, r, width as usize),
    }
}

/// The strip of a method with iterations: the one shown of them, the stop reason, its
/// change, stage and noise model, the changes' sparkline, then its estimate.
fn stepped_lines(app: &App, r: &MethodResult, width: usize) -> Vec<Line<'static>> {
    let g = app.glyphs();
    let shown = app.shown_iteration(app.method()).unwrap_or(r.history.len());
    let rec = &r.history[shown - 1];
    let position = format!("{} {shown}/{} {}", g.left, r.history.len(), g.right);
    // The stop reason in words, shorter where the strip is narrow.
    let room = width.saturating_sub(position.chars().count() + 2);
    let reason = match r.estimate.stop.stop_reason.name() {
        "in_progress" if room >= 22 => "stepping (s: one more)",
        "in_progress" => "stepping",
        "cap_reached" if room >= 21 => "iteration cap reached",
        "cap_reached" => "cap reached",
        other => other,
    };
    let changes: Vec<f64> = r.history.iter().map(|h| h.change).collect();
    vec![
        Line::from(vec![
            Span::styled(position, app.theme.fg(Role::Accent)),
            Span::raw(format!("  {reason}")),
        ]),
        Line::from(
            // The first change is against θ⁰, whose zeros make it meaningless.
            if shown == 1 {
                format!("Δθ from θ⁰  {}", stage_words(rec.stage))
            } else {
                format!("Δθ {:.1e}  {}", rec.change, stage_words(rec.stage))
            }
            .replace('Δ', if app.ascii { "d" } else { "Δ" }),
        ),
        Line::from(noise_model_words(rec)),
        Line::from(Span::styled(
            sparkline(
                app,
                &changes[1..],
                width.saturating_sub(10),
                shown.saturating_sub(1),
            ) + " log Δθ",
            app.theme.fg(Role::Bar),
        )),
    ]
    .into_iter()
    .chain(labelled(app, &rec.estimate.theta, width))
    .collect()
}

/// An iteration's stage, short.
fn stage_words(stage: Stage) -> &'static str {
    match stage {
        Stage::Iv => "IV",
        Stage::NoiseModelEvery => "D every it.",
        Stage::NoiseModelFixed => "D fixed",
        Stage::OutputError => "output error",
    }
}

/// The noise model an iteration prefiltered with, and the AR order it chose if it did.
fn noise_model_words(rec: &IterationRecord) -> String {
    let noise = if rec.noise_model.order == 0 {
        "D = 1".to_string()
    } else {
        format!(
            "AR {} from it {}",
            rec.noise_model.order,
            rec.noise_model_from.unwrap_or(0)
        )
    };
    match rec.ar_order_chosen {
        Some(p) => format!("{noise}; chose AR {p}"),
        None => noise,
    }
}

/// Parameter values with their names, e.g. `M 95.25 Fv 203.1 Fc 20.42`, over as many lines
/// of `width` as they need: a name stays with its value.
fn labelled(app: &App, theta: &[f64], width: usize) -> Vec<Line<'static>> {
    let mut lines = vec![String::new()];
    for (n, t) in app.computed.model().names().iter().zip(theta) {
        let item = format!("{n} {}", significant(*t, 5));
        let line = lines.last_mut().expect("one line at least");
        if line.is_empty() {
            line.push_str(&item);
        } else if line.chars().count() + 1 + item.chars().count() <= width {
            line.push(' ');
            line.push_str(&item);
        } else {
            lines.push(item);
        }
    }
    lines.into_iter().map(Line::from).collect()
}
