//! θ per iteration of the selected method: how the estimate moved from θ⁰ to its stop, with
//! the stage, the relative change, the noise model and the whiteness of each iteration. The
//! browsed iteration is marked and kept in view; the columns that do not fit are left out
//! whole.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

use crate::estimation::{IterationRecord, Stage};
use crate::number_format::p_value_text;
use crate::report::format::significant;
use crate::result::Method;
use crate::tui::app::App;
use crate::tui::theme::Role;

/// Width of a parameter column.
const THETA_WIDTH: usize = 9;

/// The columns after the parameters, in the order they are dropped when space runs out
/// (last first): header, width, cell.
type Extra = (&'static str, usize, fn(&IterationRecord) -> String);

const EXTRAS: &[Extra] = &[
    ("Δθ", 7, |r| {
        if r.iteration == 1 {
            "–".into()
        } else {
            format!("{:.1e}", r.change)
        }
    }),
    ("AR", 3, |r| r.noise_model.order.to_string()),
    ("LB p", 8, |r| {
        p_value_text(r.estimate.whiteness.ljung_box.p_value)
    }),
    ("rms", 9, |r| significant(r.residual_rms, 4)),
];

fn stage(r: &IterationRecord) -> &'static str {
    match r.stage {
        Stage::Iv => "IV",
        Stage::NoiseModelEvery => "D every",
        Stage::NoiseModelFixed => "D fixed",
        Stage::OutputError => "OE",
    }
}

/// How the table's columns fit a width: the parameters' width and digits, and the extra
/// columns kept.
struct Columns {
    theta_width: usize,
    digits: usize,
    extras: Vec<&'static Extra>,
}

impl Columns {
    /// `it`, the stage, the parameters (six digits where they fit, else five or four), then
    /// the extras that fit `width`.
    fn fitting(parameters: usize, width: usize) -> Columns {
        let (theta_width, digits) = [(THETA_WIDTH, 6), (THETA_WIDTH - 1, 5), (THETA_WIDTH - 2, 4)]
            .into_iter()
            .find(|(w, _)| 4 + 8 + parameters * (w + 1) <= width)
            .unwrap_or((THETA_WIDTH - 2, 4));
        let mut used = 4 + 8 + parameters * (theta_width + 1);
        let extras = EXTRAS
            .iter()
            .take_while(|(_, w, _)| {
                used += w + 1;
                used <= width
            })
            .collect();
        Columns {
            theta_width,
            digits,
            extras,
        }
    }

    fn theta_cells(&self, theta: &[f64]) -> String {
        theta
            .iter()
            .map(|t| {
                format!(
                    " {:>w$}",
                    significant(*t, self.digits),
                    w = self.theta_width
                )
            })
            .collect()
    }

    /// The header and the θ⁰ row.
    fn head(&self, app: &App, names: &[String]) -> Vec<Line<'static>> {
        let mut header = format!(" {:>3} {:<7}", "it", "stage");
        for n in names {
            header.push_str(&format!(" {n:>w$}", w = self.theta_width));
        }
        for (h, w, _) in &self.extras {
            header.push_str(&format!(" {h:>w$}"));
        }
        let start = format!(
            " {:>3} {:<7}{}",
            0,
            "θ⁰",
            self.theta_cells(&app.computed.iteration().theta0)
        );
        vec![
            Line::from(Span::styled(header, app.theme.fg(Role::Dim))),
            Line::from(Span::styled(start, app.theme.fg(Role::Dim))),
        ]
    }

    /// One iteration's row, highlighted where it is the one browsed.
    fn row(&self, app: &App, rec: &IterationRecord, shown: usize) -> Line<'static> {
        let here = rec.iteration == shown;
        let mark = if here { app.glyphs().selected } else { " " };
        let mut text = format!("{mark}{:>3} {:<7}", rec.iteration, stage(rec));
        text.push_str(&self.theta_cells(&rec.estimate.theta));
        for (_, w, cell) in &self.extras {
            text.push_str(&format!(" {:>w$}", cell(rec)));
        }
        let style = if here {
            app.theme
                .fg(Role::Accent)
                .add_modifier(Modifier::BOLD | Modifier::REVERSED)
        } else {
            app.theme.fg(Role::Foreground)
        };
        Line::from(Span::styled(text, style))
    }
}

pub(super) fn render(app: &App, frame: &mut Frame, body: Rect) {
    let m = app.method();
    let block = app.block(format!(" θ per iteration — {} ", m.title()), None);
    let inner = block.inner(body);
    frame.render_widget(block, body);
    let Some(r) = app.result(m).filter(|_| m != Method::Ls) else {
        let text = if m == Method::Ls {
            "LS is a closed form: no iterations (m selects IV or AIV)"
        } else {
            "at θ⁰: no iteration yet (s steps, S runs)"
        };
        frame.render_widget(Paragraph::new(text), inner);
        return;
    };
    let width = inner.width as usize;
    let names = app.computed.model().names();
    let columns = Columns::fitting(names.len(), width);
    let shown = app.shown_iteration(m).unwrap_or(r.history.len());
    // Header, θ⁰, the footer; the browsed iteration kept in view.
    let rows = (inner.height as usize).saturating_sub(3);
    let first = shown
        .saturating_sub(rows)
        .min(r.history.len().saturating_sub(rows));
    let mut lines = columns.head(app, &names);
    lines.extend(
        r.history
            .iter()
            .skip(first)
            .take(rows)
            .map(|rec| columns.row(app, rec, shown)),
    );
    lines.push(Line::from(Span::styled(
        format!(
            "{} iterations, {} · ←→ browse · m method · t back",
            r.history.len(),
            r.estimate.stop.stop_reason.name().replace('_', " ")
        ),
        app.theme.fg(Role::Dim),
    )));
    let room = (inner.height as usize).saturating_sub(lines.len() + 2);
    if room >= names.len() {
        lines.extend(paths_section(app, r, shown, width));
    }
    frame.render_widget(Paragraph::new(lines), inner);
}

/// The sparklines of every parameter under the table, with their legend.
fn paths_section(
    app: &App,
    r: &crate::result::MethodResult,
    shown: usize,
    width: usize,
) -> Vec<Line<'static>> {
    let g = app.glyphs();
    let mut lines = vec![
        Line::from(""),
        Line::from(Span::styled(
            format!(
                "each θ on its own scale, {} lowest to {} highest:",
                g.spark[0], g.spark[7]
            ),
            app.theme.fg(Role::Dim),
        )),
    ];
    lines.extend(paths(app, r, shown, width));
    lines
}

/// One line per parameter: its value at each iteration as a sparkline on the parameter's own
/// range (the browsed iteration marked), with the first and last values.
fn paths(
    app: &App,
    r: &crate::result::MethodResult,
    shown: usize,
    width: usize,
) -> Vec<Line<'static>> {
    let names = app.computed.model().names();
    // Name, a space, the sparkline, then `  first → last`.
    let spark_width = width.saturating_sub(8 + 2 + 24).max(1);
    names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let values: Vec<f64> = r.history.iter().map(|h| h.estimate.theta[j]).collect();
            // A parameter that never moved draws mid-height.
            let spark =
                super::iterations::scaled_sparkline(app, &values, spark_width, shown, (0.0, 3));
            let (a, b) = (values[0], values[values.len() - 1]);
            Line::from(vec![
                Span::raw(format!("{name:<8}")),
                Span::styled(spark, app.theme.fg(Role::Bar)),
                Span::raw(format!("  {} → {}", significant(a, 6), significant(b, 6))),
            ])
        })
        .collect()
}
