//! Rendering: one function per region, all reading the [`App`] and the results it holds.

mod bars;
pub(crate) mod batch;
pub mod estimates;
pub(crate) mod grid;
mod help;
mod history;
mod iterations;
mod knobs;
mod model;
mod montecarlo;
mod signals;
pub(crate) mod text;

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::symbols::border;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

use super::app::{App, Overlay, Pane, Screen, StatusKind};
use crate::tui::theme::Role;

/// Smallest usable terminal.
pub use crate::tui::app::MIN_SIZE;

/// Characters of one drawing style (Unicode blocks or plain ASCII).
#[derive(Debug, Clone, Copy)]
pub struct Glyphs {
    pub full: &'static str,
    pub empty: &'static str,
    pub zero: &'static str,
    pub bound: &'static str,
    pub outside: &'static str,
    pub selected: &'static str,
    pub changed: &'static str,
    pub warning: &'static str,
    pub left: &'static str,
    pub right: &'static str,
    pub spark: [&'static str; 8],
    pub border: border::Set<'static>,
}

/// Unicode glyphs (the default).
pub const UNICODE: Glyphs = Glyphs {
    full: "█",
    empty: "·",
    zero: "│",
    bound: ":",
    outside: "*",
    selected: "▶",
    changed: "Δ",
    warning: "!",
    left: "◀",
    right: "▶",
    spark: ["▁", "▂", "▃", "▄", "▅", "▆", "▇", "█"],
    border: border::PLAIN,
};

/// Pure ASCII glyphs (`--ascii`).
pub const ASCII: Glyphs = Glyphs {
    full: "#",
    empty: ".",
    zero: "|",
    bound: ":",
    outside: "*",
    selected: ">",
    changed: "~",
    warning: "!",
    left: "<",
    right: ">",
    spark: ["_", ".", ",", "-", "=", "+", "*", "#"],
    border: border::Set {
        top_left: "+",
        top_right: "+",
        bottom_left: "+",
        bottom_right: "+",
        vertical_left: "|",
        vertical_right: "|",
        horizontal_top: "-",
        horizontal_bottom: "-",
    },
};

impl App {
    /// The glyph set in force.
    pub fn glyphs(&self) -> &'static Glyphs {
        if self.ascii { &ASCII } else { &UNICODE }
    }

    /// A bordered block, highlighted when `pane` has the focus.
    pub(crate) fn block<'a>(&self, title: impl Into<Line<'a>>, pane: Option<Pane>) -> Block<'a> {
        let focused = pane == Some(self.focus) && self.screen() == Screen::Main;
        let border = if focused {
            self.theme
                .fg(Role::BorderFocus)
                .add_modifier(Modifier::BOLD)
        } else {
            self.theme.fg(Role::Border)
        };
        Block::bordered()
            .border_set(self.glyphs().border)
            .border_style(border)
            .title(title.into().style(self.theme.fg(Role::Title)))
    }
}

/// Draws the whole screen.
pub fn render(app: &App, frame: &mut Frame) {
    let area = frame.area();
    let background = Style::new()
        .bg(app.theme.color(Role::Background))
        .fg(app.theme.color(Role::Foreground));
    frame.render_widget(Block::new().style(background), area);
    if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
        let text = format!(
            "terminal too small (need {}×{}; q quits)",
            MIN_SIZE.0, MIN_SIZE.1
        );
        let text = if app.ascii {
            text.replace('×', "x")
        } else {
            text
        };
        frame.render_widget(Paragraph::new(text), area);
        return;
    }
    let (title, body, bottom) = screen_areas(area);
    render_title(app, frame, title);
    match app.screen() {
        Screen::Main => render_main(app, frame, body),
        Screen::Signals => signals::render(app, frame, body),
        Screen::MonteCarlo => montecarlo::render(app, frame, body),
        Screen::History => history::render(app, frame, body),
        Screen::Model => model::render(app, frame, body),
    }
    render_bottom(app, frame, bottom);
    match app.overlay() {
        Some(Overlay::Warnings { scroll }) => help::render_warnings(app, frame, body, scroll),
        Some(Overlay::Help { .. }) => help::render(app, frame, body),
        Some(Overlay::CommandLine { scroll, plain }) => {
            batch::render_command_line(app, frame, body, (scroll, plain))
        }
        Some(Overlay::Validation { scroll }) => batch::render_validation(app, frame, body, scroll),
        None => {}
    }
    if app.ascii {
        to_ascii(frame.buffer_mut());
    }
}

/// Replaces every non-ASCII symbol left in the buffer (a safety net for `--ascii`: text
/// from results and messages may carry Greek letters or dashes).
pub(crate) fn to_ascii(buffer: &mut ratatui::buffer::Buffer) {
    let area = buffer.area;
    for y in area.top()..area.bottom() {
        for x in area.left()..area.right() {
            let cell = &mut buffer[(x, y)];
            if !cell.symbol().is_ascii() {
                let replacement = match cell.symbol() {
                    "–" | "—" | "─" | "−" => "-",
                    "Δ" => "d",
                    "θ" => "t",
                    "±" => "+",
                    "⁰" => "0",
                    "…" | "·" => ".",
                    "×" => "x",
                    "²" => "2",
                    "σ" => "s",
                    "│" => "|",
                    _ => "?",
                };
                cell.set_symbol(replacement);
            }
        }
    }
}

/// A right-hand column this tall has room for the warnings in full.
const TALL_PANE: u16 = 40;
/// Rows the residual plot keeps on such a column.
const MIN_PLOT_ROWS_TALL: u16 = 20;

/// Rows of the iteration strip (six lines and its border).
const ITERATION_ROWS: u16 = 8;

/// The title line, the body and the status row of a screen of `area`. The status is one
/// row whatever its message (a long one is cut with a mark, and `!` shows it whole), so a
/// message never moves the panes.
fn screen_areas(area: Rect) -> (Rect, Rect, Rect) {
    let [title, body, bottom] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Min(0),
        Constraint::Length(1),
    ])
    .areas(area);
    (title, body, bottom)
}

/// Where the panes of the main screen are, for drawing and for the mouse.
pub struct MainAreas {
    pub knobs: Rect,
    pub iterations: Rect,
    pub estimates: Rect,
    pub bars: Rect,
}

/// The panes of the main screen in `body`.
pub fn main_areas(app: &App, body: Rect) -> MainAreas {
    let left_width = if body.width >= 96 { 31 } else { 27 };
    let [left, right] =
        Layout::horizontal([Constraint::Length(left_width), Constraint::Min(0)]).areas(body);
    // The knob list scrolls; the iteration strip keeps its four lines and room for θ.
    let strip_rows =
        ITERATION_ROWS.max(2 + iterations::strip_lines(app, left_width - 2).len() as u16);
    let knob_rows =
        (super::knobs::Knob::all().len() as u16 + 2).min(body.height.saturating_sub(strip_rows));
    let [knobs, iterations] =
        Layout::vertical([Constraint::Length(knob_rows), Constraint::Min(0)]).areas(left);
    // Warnings get three rows; on a tall screen, all the rows the residual plot can spare.
    let warning_rows = if right.height >= TALL_PANE {
        right.height.saturating_sub(MIN_PLOT_ROWS_TALL + 12)
    } else {
        3
    };
    // The residual plot keeps six rows, unless the table's own rows (verdict included) need
    // them: the parameters and the verdict before the plot's bars.
    let est_rows = estimates::height(app, right.width, warning_rows).min(
        right
            .height
            .saturating_sub(6)
            .max(estimates::fixed_rows(app).min(right.height.saturating_sub(4))),
    );
    let [estimates, bars] =
        Layout::vertical([Constraint::Length(est_rows), Constraint::Min(0)]).areas(right);
    MainAreas {
        knobs,
        iterations,
        estimates,
        bars,
    }
}

fn render_main(app: &App, frame: &mut Frame, body: Rect) {
    let a = main_areas(app, body);
    knobs::render(app, frame, a.knobs);
    iterations::render(app, frame, a.iterations);
    estimates::render(app, frame, a.estimates);
    bars::render(app, frame, a.bars);
}

/// What a click at (`column`, `row`) of a screen of `area` selects: a knob of the knob list,
/// or a method by its column of the estimates (main screen, no window open).
pub fn click(app: &App, area: Rect, column: u16, row: u16) -> Option<crate::tui::action::Action> {
    use crate::tui::action::Action;
    if app.screen() != Screen::Main
        || app.overlay().is_some()
        || area.width < MIN_SIZE.0
        || area.height < MIN_SIZE.1
    {
        return None;
    }
    let (_, body, _) = screen_areas(area);
    let a = main_areas(app, body);
    let inside =
        |r: Rect| column > r.x && column + 1 < r.right() && row > r.y && row + 1 < r.bottom();
    if inside(a.knobs) {
        let rows = a.knobs.height.saturating_sub(2) as usize;
        let index = knobs::first_shown(app, rows) + (row - a.knobs.y - 1) as usize;
        return super::knobs::Knob::all()
            .get(index)
            .map(|k| Action::SelectKnob(*k));
    }
    if inside(a.estimates) {
        let inner_width = a.estimates.width.saturating_sub(2);
        return estimates::method_at(app, inner_width, column - a.estimates.x - 1)
            .map(Action::SelectMethod);
    }
    None
}

fn render_title(app: &App, frame: &mut Frame, area: Rect) {
    // Where the controller gains in force come from (a knob turn sets them).
    let set = app.raw.kp.is_some() || app.raw.kv.is_some() || app.raw.gtau.is_some();
    let gains = match (set, app.file_scalars.kp.is_some()) {
        (true, _) => "  gains as set",
        (false, true) => "  gains from file",
        (false, false) => "  default gains",
    };
    let rate = if (app.fs - app.fs.round()).abs() < 1e-6 {
        format!("{:.0}", app.fs)
    } else {
        format!("{:.3}", app.fs)
    };
    let right = if app.computing() {
        if app.ascii {
            "[computing...]  ? help "
        } else {
            "[computing…]  ? help "
        }
    } else {
        "? help "
    };
    // The longest description that leaves room for the state on the right.
    let room = (area.width as usize).saturating_sub(" idim ".len() + right.chars().count() + 1);
    let name = &app.data_name;
    let samples = format!("  {} samples @ {rate} Hz", app.samples);
    let middle = text::cut(
        &text::first_fitting(
            vec![
                format!(" {name}{samples}{gains}"),
                format!(" {name}{samples}"),
                format!(" {name}  {rate} Hz"),
                format!(" {name}"),
            ],
            room,
        ),
        room,
    );
    let mut spans = vec![
        Span::styled(
            " idim ",
            app.theme.fg(Role::Title).add_modifier(Modifier::BOLD),
        ),
        Span::raw(middle),
    ];
    let used: usize = spans.iter().map(|s| s.content.chars().count()).sum();
    let pad = (area.width as usize).saturating_sub(used + right.chars().count());
    spans.push(Span::raw(" ".repeat(pad)));
    spans.push(Span::styled(right, app.theme.fg(Role::Accent)));
    frame.render_widget(Paragraph::new(Line::from(spans)), area);
}

/// What the status row says: the text being typed for a knob (what is typed must be seen),
/// else the message, else the key hints.
fn render_bottom(app: &App, frame: &mut Frame, area: Rect) {
    let width = area.width as usize;
    let line = match (&app.editing, &app.status) {
        (Some(t), _) => Line::from(text::cut(
            &match app.entry {
                crate::tui::app::Entry::Knob => format!(
                    "{} = {t}_   (Enter applies, Esc cancels, Ctrl-U clears)",
                    app.knob().name()
                ),
                crate::tui::app::Entry::ValidationFile if !app.path_matches.is_empty() => format!(
                    "validate on file: {t}_   ({} match: {})",
                    app.path_matches.len(),
                    app.path_matches.join("  ")
                ),
                crate::tui::app::Entry::ValidationFile if app.offered => format!(
                    "validate on file: {t}_   (Enter validates on it again, typing replaces it, Esc cancels)"
                ),
                crate::tui::app::Entry::ValidationFile => {
                    format!(
                        "validate on file: {t}_   (Enter validates, Tab completes, Esc cancels)"
                    )
                }
                crate::tui::app::Entry::HelpSearch => {
                    format!("search the help: {t}_   (Enter keeps it, Esc clears)")
                }
                crate::tui::app::Entry::ModelRow(_) => {
                    format!("{t}_   (Enter applies, empty removes the term, Esc cancels)")
                }
            },
            width,
        )),
        (None, Some((message, kind))) => {
            let (style, mark) = match kind {
                StatusKind::Error => (app.theme.fg(Role::Warning), app.glyphs().warning),
                StatusKind::Info => (app.theme.fg(Role::Accent), ""),
            };
            let lead = if mark.is_empty() {
                String::new()
            } else {
                format!("{mark} ")
            };
            Line::from(vec![
                Span::styled(lead.clone(), style.add_modifier(Modifier::BOLD)),
                Span::styled(
                    status_text(app, message, width.saturating_sub(lead.chars().count())),
                    style,
                ),
            ])
        }
        (None, None) => Line::from(Span::styled(
            super::action::screen_hints(app.screen(), app.ascii, width),
            app.theme.fg(Role::Dim),
        )),
    };
    frame.render_widget(Paragraph::new(line), area);
}

/// A status message in one row of `width`: whole if it fits, else cut with a pointer to the
/// warnings window, which shows it whole.
fn status_text(app: &App, message: &str, width: usize) -> String {
    let message = text::in_charset(message, app.ascii);
    if message.chars().count() <= width {
        return message;
    }
    let more = if app.ascii {
        "... (! shows all)"
    } else {
        "… (! shows all)"
    };
    let room = width.saturating_sub(more.chars().count());
    let kept: String = message.chars().take(room).collect();
    format!("{}{more}", kept.trim_end())
}

/// The screen as plain text, one line per row (for scripted runs and snapshot tests).
pub fn screen_text(buffer: &ratatui::buffer::Buffer) -> String {
    let area = buffer.area;
    let mut out = String::with_capacity((area.width as usize + 1) * area.height as usize);
    for y in 0..area.height {
        let mut line = String::new();
        for x in 0..area.width {
            line.push_str(buffer[(x, y)].symbol());
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}
