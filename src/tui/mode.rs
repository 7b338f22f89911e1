//! The interface's modes: which pane has the focus, which screen is shown, which window
//! lies over it. Plain enums of view state, named by the app, the key hints and the views
//! alike (so none of them has to name the app to know a screen).

/// Focusable panes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pane {
    Knobs,
    Iterations,
    Estimates,
    Bars,
}

impl Pane {
    const ORDER: [Pane; 4] = [Pane::Knobs, Pane::Iterations, Pane::Estimates, Pane::Bars];

    pub fn next(self, forward: bool) -> Pane {
        let i = Pane::ORDER.iter().position(|p| *p == self).unwrap_or(0);
        let n = Pane::ORDER.len();
        Pane::ORDER[if forward {
            (i + 1) % n
        } else {
            (i + n - 1) % n
        }]
    }
}

/// The screens.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Screen {
    Main,
    Signals,
    MonteCarlo,
    /// θ per iteration of the selected method.
    History,
    /// The model's terms and the controller's law, to add, remove and edit.
    Model,
}

/// What the signals screen plots the residual against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ResidualAxis {
    #[default]
    Time,
    /// The position: a force the model lacks that depends on where the axis is (ripple,
    /// a spring, gravity) shows as a shape; the spatial periodogram's peak is named.
    Position,
    /// The velocity: the friction law the model lacks (Stribeck, asymmetry) shows.
    Velocity,
}

impl ResidualAxis {
    /// The next axis (time, position, velocity, time, …).
    pub fn next(self) -> ResidualAxis {
        match self {
            ResidualAxis::Time => ResidualAxis::Position,
            ResidualAxis::Position => ResidualAxis::Velocity,
            ResidualAxis::Velocity => ResidualAxis::Time,
        }
    }

    /// The axis's words, for messages.
    pub fn name(self) -> &'static str {
        match self {
            ResidualAxis::Time => "time",
            ResidualAxis::Position => "position",
            ResidualAxis::Velocity => "velocity",
        }
    }
}

/// A window over the screen (one at a time).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Overlay {
    /// The help, scrolled to this first line.
    Help { scroll: usize },
    /// Every warning of the results in full, scrolled to this first line.
    Warnings { scroll: usize },
    /// The command lines of the settings in force; `plain`: without the window's frame, at
    /// the left edge, the words around them as `#` comments, so that a mouse selection
    /// copies what a shell runs (`p` switches).
    CommandLine { scroll: usize, plain: bool },
    /// The last validation on another data file.
    Validation { scroll: usize },
}

impl Overlay {
    /// The same window scrolled by `lines` (up when negative, never above its first line).
    pub fn scrolled(self, lines: isize) -> Overlay {
        let by = |scroll: usize| scroll.saturating_add_signed(lines);
        match self {
            Overlay::Help { scroll } => Overlay::Help { scroll: by(scroll) },
            Overlay::Warnings { scroll } => Overlay::Warnings { scroll: by(scroll) },
            Overlay::CommandLine { scroll, plain } => Overlay::CommandLine {
                scroll: by(scroll),
                plain,
            },
            Overlay::Validation { scroll } => Overlay::Validation { scroll: by(scroll) },
        }
    }

    /// True if `other` is the same window (whatever its scroll).
    pub fn same_window(self, other: Overlay) -> bool {
        std::mem::discriminant(&self) == std::mem::discriminant(&other)
    }
}

/// The window of the record the signals screen plots, as fractions of its duration: all
/// of it, or a zoomed part (each zoom halves it about its centre) moved by half its width.
/// Zoomed, the samples are picked within the window before they are thinned for the
/// screen, so a zoom shows detail (25,000 samples in 100 columns were a smear).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeWindow {
    zoom: u32,
    centre: f64,
}

impl Default for TimeWindow {
    fn default() -> Self {
        TimeWindow {
            zoom: 0,
            centre: 0.5,
        }
    }
}

/// A move of a [`TimeWindow`], as the keys `+` (or `=`), `-`, `<` and `>` ask for it on
/// the axis's signals screen and the robot's plot panes alike.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WindowMove {
    In,
    Out,
    Earlier,
    Later,
}

impl WindowMove {
    /// What a window that did not move says: why it could not.
    pub fn why_unmoved(self) -> &'static str {
        match self {
            WindowMove::In => "zoomed in as far as it goes",
            WindowMove::Out => "the whole record is shown",
            WindowMove::Earlier | WindowMove::Later => "the window is at the end of the record",
        }
    }
}

impl TimeWindow {
    /// The window after `step`, and, when it could not move, why.
    pub fn moved(self, step: WindowMove) -> (Self, Option<&'static str>) {
        let next = match step {
            WindowMove::In => self.zoomed_in(),
            WindowMove::Out => self.zoomed_out(),
            WindowMove::Earlier => self.panned(false),
            WindowMove::Later => self.panned(true),
        };
        (next, (next == self).then(|| step.why_unmoved()))
    }

    /// The deepest zoom: 1/1024 of the record (25 ms of the benchmark's 25 s).
    pub const MAX_ZOOM: u32 = 10;

    /// The magnification, 1 for the whole record.
    pub fn magnification(self) -> u32 {
        1 << self.zoom
    }

    /// The window's ends as fractions of the record, within [0, 1].
    pub fn range(self) -> (f64, f64) {
        let width = 1.0 / self.magnification() as f64;
        let lo = (self.centre - width / 2.0).clamp(0.0, 1.0 - width);
        (lo, lo + width)
    }

    /// Twice as deep, about the same centre (no deeper than [`Self::MAX_ZOOM`]).
    pub fn zoomed_in(self) -> Self {
        self.with_zoom((self.zoom + 1).min(Self::MAX_ZOOM))
    }

    /// Half as deep, about the same centre.
    pub fn zoomed_out(self) -> Self {
        self.with_zoom(self.zoom.saturating_sub(1))
    }

    /// Moved by half its width, later (`forward`) or earlier, within the record.
    pub fn panned(self, forward: bool) -> Self {
        let width = 1.0 / self.magnification() as f64;
        let step = if forward { width / 2.0 } else { -width / 2.0 };
        TimeWindow {
            centre: (self.range().0 + width / 2.0 + step).clamp(width / 2.0, 1.0 - width / 2.0),
            ..self
        }
    }

    fn with_zoom(self, zoom: u32) -> Self {
        let (lo, hi) = self.range();
        let width = 1.0 / (1u32 << zoom) as f64;
        TimeWindow {
            zoom,
            centre: ((lo + hi) / 2.0).clamp(width / 2.0, 1.0 - width / 2.0),
        }
    }
}

#[cfg(test)]
mod time_window_tests {
    use super::TimeWindow;

    #[test]
    fn zoom_halves_about_the_centre_and_pan_stays_within_the_record() {
        let all = TimeWindow::default();
        assert_eq!(all.range(), (0.0, 1.0));
        assert_eq!(all.panned(true), all, "the whole record does not move");
        let two = all.zoomed_in();
        assert_eq!((two.magnification(), two.range()), (2, (0.25, 0.75)));
        assert_eq!(two.panned(true).range(), (0.5, 1.0));
        assert_eq!(two.panned(true).panned(true).range(), (0.5, 1.0));
        assert_eq!(two.panned(false).panned(false).range(), (0.0, 0.5));
        let late = two.panned(true).zoomed_in();
        assert_eq!(late.range(), (0.625, 0.875));
        assert_eq!(late.zoomed_out().range(), (0.5, 1.0));
        let deepest = (0..20).fold(all, |w, _| w.zoomed_in());
        assert_eq!(deepest.magnification(), 1 << TimeWindow::MAX_ZOOM);
        assert_eq!((0..20).fold(deepest, |w, _| w.zoomed_out()), all);
    }
}
