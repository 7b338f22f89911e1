//! Residual autocorrelation as signed horizontal bars around a zero column, with the ±2/√N
//! bound drawn as marks and written as text, bars outside it starred, the count outside
//! and the Ljung–Box result in the title line.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

use super::text::{first_fitting, in_charset, more_marks};
use crate::diagnostics::Whiteness;
use crate::number_format::p_value_text;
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
    let (which, short) = match app.shown_iteration(app.method()) {
        Some(i) if !app.all_methods() => {
            let total = app.result(app.method()).map_or(0, |r| r.history.len());
            (
                format!("{}, iteration {i}/{total}", app.method().title()),
                format!("{} it {i}/{total}", app.method().key().to_uppercase()),
            )
        }
        _ if app.all_methods() => {
            let keys: Vec<String> = app
                .methods()
                .iter()
                .map(|m| m.key().to_uppercase())
                .collect();
            (keys.join(" | "), keys.join("|"))
        }
        _ => (
            app.method().title().to_string(),
            app.method().key().to_uppercase(),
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

/// The header of several methods' bars in `width`: counts outside the bound and Ljung–Box
/// Q per method where they fit, else the counts alone, so that no method is left out.
fn all_methods_summary(
    methods: &[Method],
    whites: &[Option<&Whiteness>],
    pm: &str,
    scale: f64,
    width: usize,
) -> String {
    let each = |with_q: bool| -> Vec<String> {
        methods
            .iter()
            .zip(whites)
            .map(|(m, w)| {
                w.map_or(format!("{} –", m.key()), |w| {
                    if with_q {
                        format!(
                            "{} out {}/{} Q {:.0}",
                            m.key(),
                            w.outside,
                            w.acf.len(),
                            w.ljung_box.q
                        )
                    } else {
                        format!("{} {}", m.key(), w.outside)
                    }
                })
            })
            .collect()
    };
    let lags = whites
        .iter()
        .flatten()
        .map(|w| w.acf.len())
        .max()
        .unwrap_or(0);
    first_fitting(
        vec![
            format!("lag scale {pm}{scale:.2}  {}", each(true).join("  ")),
            format!(
                "scale {pm}{scale:.2} out of {lags}: {}",
                each(false).join(" ")
            ),
            format!("out of {lags}: {}", each(false).join(" ")),
        ],
        width,
    )
}

/// Value cells' width (`+0.123*`) and the narrowest bar worth drawing.
const VALUE_WIDTH: usize = 8;
const MIN_BAR: usize = 5;

/// How each method's column of a row is laid out: a bar and the value, or the value alone
/// where three bars would not fit (the `a` view of a narrow pane).
struct Columns {
    /// Cells per method.
    per: usize,
    /// Cells of each bar (odd), 0 for none.
    bar: usize,
}

impl Columns {
    fn of(methods: usize, width: usize) -> Columns {
        let per = width.saturating_sub(4) / methods.max(1);
        if per < MIN_BAR + VALUE_WIDTH + 1 && methods > 1 {
            return Columns {
                per: VALUE_WIDTH + 1,
                bar: 0,
            };
        }
        let w = per.saturating_sub(VALUE_WIDTH + 1).max(MIN_BAR);
        Columns {
            per,
            bar: if w.is_multiple_of(2) { w - 1 } else { w },
        }
    }

    /// The methods' names over their columns, right-aligned over the values.
    fn labels(&self, methods: &[Method]) -> String {
        let mut line = String::from("    ");
        for m in methods {
            let cell = format!("{}{:>7}", " ".repeat(self.bar), m.key().to_uppercase());
            line.push_str(&format!("{cell:<per$}", per = self.per));
        }
        line.trim_end().to_string()
    }

    /// One method's cells of the row of `lag`.
    fn cells(
        &self,
        app: &App,
        w: Option<&Whiteness>,
        lag: usize,
        scale: f64,
    ) -> Vec<Span<'static>> {
        let Some(w) = w else {
            return vec![Span::raw(format!("{:<per$}", " –", per = self.per))];
        };
        let r = w.acf[lag];
        let mut spans = if self.bar > 0 {
            bar(app, r, w.bound, scale, self.bar)
        } else {
            vec![]
        };
        let star = if r.abs() > w.bound {
            app.glyphs().outside
        } else {
            " "
        };
        spans.push(Span::raw(format!(" {r:+.3}{star}")));
        spans.push(Span::raw(
            " ".repeat(self.per.saturating_sub(self.bar + VALUE_WIDTH)),
        ));
        spans
    }
}

/// The lags shown in `rows` rows from the pane's scroll, and the bottom border's mark of
/// them when they are not all shown (nothing is hidden without a mark).
fn shown_lags(
    app: &App,
    lags: usize,
    rows: usize,
    width: usize,
) -> (std::ops::Range<usize>, Option<String>) {
    let first = app.bars_scroll.min(lags.saturating_sub(rows));
    let shown = first..(first + rows).min(lags);
    if shown.len() == lags {
        return (shown, None);
    }
    let more = more_marks(&shown, lags);
    let how = if app.focus == Pane::Bars {
        "↑↓ PgUp PgDn"
    } else {
        "Tab here, ↑↓"
    };
    let (a, b) = (shown.start + 1, shown.end);
    let mark = first_fitting(
        vec![
            in_charset(
                &format!(" lags {a}-{b} of {lags} {more} ({how}) "),
                app.ascii,
            ),
            in_charset(&format!(" lags {a}-{b} of {lags} {more} "), app.ascii),
            in_charset(&format!(" {a}-{b}/{lags}{more} "), app.ascii),
        ],
        width,
    );
    (shown, Some(mark))
}

pub(super) fn render(app: &App, frame: &mut Frame, area: Rect) {
    let methods: Vec<Method> = if app.all_methods() {
        app.methods().to_vec()
    } else {
        vec![app.method()]
    };
    let whites: Vec<Option<&Whiteness>> = methods.iter().map(|m| whiteness_of(app, *m)).collect();
    let block = app.block(pane_title(app, area.width), Some(Pane::Bars));
    let Some(first) = whites.iter().flatten().next() else {
        let inner = block.inner(area);
        frame.render_widget(block, area);
        frame.render_widget(Paragraph::new("no result yet for this method"), inner);
        return;
    };
    // A common scale for the bars: the largest |r| over every lag (scrolling does not
    // change it), at least twice the bound.
    let scale = whites
        .iter()
        .flatten()
        .flat_map(|w| w.acf.iter().map(|r| r.abs()).chain([2.0 * w.bound]))
        .fold(0.0_f64, f64::max);
    let pm = if app.ascii { "+/-" } else { "±" };
    let width = area.width.saturating_sub(2) as usize;
    let head = if methods.len() == 1 {
        summary(first, pm, scale, width)
    } else {
        all_methods_summary(&methods, &whites, pm, scale, width)
    };
    let mut lines = vec![Line::from(Span::styled(head, app.theme.fg(Role::Dim)))];
    let layout = Columns::of(methods.len(), width);
    if methods.len() > 1 {
        // Which column is which method.
        lines.push(Line::from(Span::styled(
            layout.labels(&methods),
            app.theme.fg(Role::Dim),
        )));
    }
    let rows = (area.height.saturating_sub(2) as usize).saturating_sub(lines.len());
    let (shown, mark) = shown_lags(app, first.acf.len(), rows, width);
    for lag in shown {
        let mut spans = vec![Span::raw(format!("{:>3} ", lag + 1))];
        for w in &whites {
            spans.extend(layout.cells(app, *w, lag, scale));
        }
        lines.push(Line::from(spans));
    }
    let block = match mark {
        Some(m) => block.title_bottom(Line::from(Span::styled(m, app.theme.fg(Role::Dim)))),
        None => block,
    };
    let inner = block.inner(area);
    frame.render_widget(block, area);
    frame.render_widget(Paragraph::new(lines), inner);
}
