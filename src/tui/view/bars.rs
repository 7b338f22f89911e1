//! Residual autocorrelation as signed horizontal bars around a zero column, with the ±2/√N
//! bound drawn as marks and written as text, bars outside it starred, the count outside
//! and the Ljung–Box result in the title line.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

use super::text::first_fitting;
use crate::diagnostics::Whiteness;
use crate::report::format::p_value_text;
use crate::result::Method;
use crate::tui::app::{App, Pane};
use crate::tui::theme::Role;

/// One signed bar of `width` cells (odd) for r, scaled so that ±`scale` fills a half.
pub fn bar(app: &App, r: f64, bound: f64, scale: f64, width: usize) -> Vec<Span<'static>> {
    let g = app.glyphs();
    let half = width / 2;
    let cells = |v: f64| ((v.abs() / scale) * half as f64).round().min(half as f64) as usize;
    let (filled, bound_at) = (cells(r), cells(bound).max(1));
    let outside = r.abs() > bound;
    let bar_style = if outside {
        app.theme.fg(Role::BarOutside)
    } else {
        app.theme.fg(Role::Bar)
    };
    let mut spans = Vec::with_capacity(width);
    for i in 0..width {
        let offset = i as isize - half as isize;
        let distance = offset.unsigned_abs();
        let on_side = (offset < 0 && r < 0.0) || (offset > 0 && r > 0.0);
        let (symbol, style) = if offset == 0 {
            (g.zero, app.theme.fg(Role::Dim))
        } else if on_side && distance <= filled {
            (g.full, bar_style)
        } else if distance == bound_at {
            (g.bound, app.theme.fg(Role::Bound))
        } else {
            (g.empty, app.theme.fg(Role::Dim))
        };
        spans.push(Span::styled(symbol, style));
    }
    spans
}

fn whiteness_of(app: &App, m: Method) -> Option<&Whiteness> {
    app.shown_estimate(m).map(|e| &e.whiteness)
}

/// The header of one method's bars, fitted to `width`: the parts that least change a
/// reading (dof, the scale, the bound) go first, the Ljung–Box p-value last, and no number
/// is ever cut.
fn summary(w: &Whiteness, pm: &str, scale: f64, width: usize) -> String {
    // (keep rank: lower is kept longer, text) in display order.
    let parts = [
        (4, format!("lag scale {pm}{scale:.2}")),
        (3, format!("bound {pm}{:.3}", w.bound)),
        (2, format!("out {}/{}", w.outside, w.acf.len())),
        (1, format!("Q({})={:.1}", w.ljung_box.lags, w.ljung_box.q)),
        (5, format!("dof {}", w.ljung_box.dof)),
        (0, format!("p={}", p_value_text(w.ljung_box.p_value))),
    ];
    fit(&parts, width)
}

/// The parts joined by spaces, dropping the highest-ranked ones until the line fits.
fn fit(parts: &[(u8, String)], width: usize) -> String {
    let mut kept: Vec<&(u8, String)> = parts.iter().collect();
    loop {
        let line = kept
            .iter()
            .map(|(_, t)| t.as_str())
            .collect::<Vec<_>>()
            .join(" ");
        if line.chars().count() <= width || kept.len() <= 1 {
            return line;
        }
        let drop = kept
            .iter()
            .enumerate()
            .max_by_key(|(_, (rank, _))| *rank)
            .map(|(i, _)| i)
            .expect("parts left");
        kept.remove(drop);
    }
}

/// The pane's title: which method and iteration, long where it fits `width`, else short
/// (the pane's border takes two columns).
fn pane_title(app: &App, width: u16) -> String {
    let (which, short) = match app.shown_iteration(app.method) {
        Some(i) if !app.all_methods => {
            let total = app.result(app.method).map_or(0, |r| r.history.len());
            (
                format!("{}, iteration {i}/{total}", app.method.title()),
                format!("{} it {i}/{total}", app.method.key().to_uppercase()),
            )
        }
        _ if app.all_methods => ("LS | IV | AIV".into(), "LS|IV|AIV".into()),
        _ => (
            app.method.title().to_string(),
            app.method.key().to_uppercase(),
        ),
    };
    first_fitting(
        vec![
            format!(" Residual autocorrelation — {which} "),
            format!(" ACF — {short} "),
        ],
        (width as usize).saturating_sub(2),
    )
}

pub(super) fn render(app: &App, frame: &mut Frame, area: Rect) {
    let methods: Vec<Method> = if app.all_methods {
        Method::ALL.to_vec()
    } else {
        vec![app.method]
    };
    let title = pane_title(app, area.width);
    let block = app.block(title, Some(Pane::Bars));
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let whites: Vec<Option<&Whiteness>> = methods.iter().map(|m| whiteness_of(app, *m)).collect();
    let Some(first) = whites.iter().flatten().next() else {
        frame.render_widget(Paragraph::new("no result yet for this method"), inner);
        return;
    };
    let lags = first.acf.len();
    let rows = (inner.height as usize).saturating_sub(1);
    let scroll = app.bars_scroll.min(lags.saturating_sub(rows));
    // A common scale for the bars: the largest |r|, at least twice the bound.
    let scale = whites
        .iter()
        .flatten()
        .flat_map(|w| {
            // Over every lag, so that scrolling does not change the scale.
            w.acf.iter().map(|r| r.abs()).chain([2.0 * w.bound])
        })
        .fold(0.0_f64, f64::max);
    let pm = if app.ascii { "+/-" } else { "±" };
    let mut lines = Vec::new();
    let head = if methods.len() == 1 {
        summary(first, pm, scale, inner.width as usize)
    } else {
        let parts: Vec<String> = methods
            .iter()
            .zip(&whites)
            .map(|(m, w)| {
                w.map_or(format!("{}: –", m.key()), |w| {
                    format!(
                        "{} out {}/{} Q {:.0}",
                        m.key(),
                        w.outside,
                        w.acf.len(),
                        w.ljung_box.q
                    )
                })
            })
            .collect();
        format!("lag scale {pm}{scale:.2}  {}", parts.join("  "))
    };
    lines.push(Line::from(Span::styled(head, app.theme.fg(Role::Dim))));
    let value_width = 8;
    let per = ((inner.width as usize).saturating_sub(4)) / methods.len();
    let bar_width = {
        let w = per.saturating_sub(value_width + 1).max(5);
        if w.is_multiple_of(2) { w - 1 } else { w }
    };
    for lag in scroll..(scroll + rows).min(lags) {
        let mut spans = vec![Span::raw(format!("{:>3} ", lag + 1))];
        for w in &whites {
            match w {
                Some(w) => {
                    let r = w.acf[lag];
                    spans.extend(bar(app, r, w.bound, scale, bar_width));
                    let star = if r.abs() > w.bound {
                        app.glyphs().outside
                    } else {
                        " "
                    };
                    spans.push(Span::raw(format!(" {r:+.3}{star}")));
                    spans.push(Span::raw(
                        " ".repeat(per.saturating_sub(bar_width + value_width)),
                    ));
                }
                None => spans.push(Span::raw(format!("{:<per$}", " –"))),
            }
        }
        lines.push(Line::from(spans));
    }
    frame.render_widget(Paragraph::new(lines), inner);
}
