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
    /// The command lines of the settings in force.
    CommandLine { scroll: usize },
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
            Overlay::CommandLine { scroll } => Overlay::CommandLine { scroll: by(scroll) },
            Overlay::Validation { scroll } => Overlay::Validation { scroll: by(scroll) },
        }
    }

    /// True if `other` is the same window (whatever its scroll).
    pub fn same_window(self, other: Overlay) -> bool {
        std::mem::discriminant(&self) == std::mem::discriminant(&other)
    }
}
