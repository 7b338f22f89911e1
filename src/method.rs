//! The identification methods, and a value per method.

use std::ops::{Index, IndexMut};

use serde::Serialize;

crate::choice_enum! {
    /// An identification method.
    pub enum Method {
        /// IDIM-LS: least squares on the filtered, decimated model.
        Ls = "ls",
        /// IDIM-IV: instruments from a closed-loop simulation of the model.
        Iv = "iv",
        /// IDIM-AIV: IV with IRW derivatives and an AR noise model (the automated IV).
        Aiv = "aiv",
        /// DIDIM: the closed-loop output-error method (Gautier, Janot & Vandanjon 2013):
        /// least squares of the measured force on the regressor of the closed loop
        /// simulated at the previous estimate.
        Didim = "didim",
    }
}

/// How a method estimates: what [`crate::identify::Problem`] builds for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Estimator {
    /// One least-squares solve on the measured regressor (no iterations).
    LeastSquares,
    /// Instruments simulated at the previous estimate, iterated to a fixed point; with the
    /// settings' noise model (`noise_model`) when `noise_model` is true.
    Instrumental { noise_model: bool },
    /// Output error: least squares on the regressor of the loop simulated at the previous
    /// estimate, iterated to a fixed point.
    OutputError,
}

/// Which of the settings' two derivative sources a method's regressor uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Derivatives {
    /// `derivatives_ls_iv` (Butterworth unless set otherwise).
    LsIv,
    /// `derivatives_aiv` (IRWSM unless set otherwise).
    Aiv,
}

/// What the program knows of a method: one entry of [`REGISTRY`]. Everything that lists,
/// names, orders, builds or steps the methods reads it (the table, the JSON, the
/// interface's columns, the Monte Carlo); adding a method is its estimator's code, a
/// variant of [`Method`] and one entry here.
#[derive(Debug, Clone, Copy)]
pub struct MethodInfo {
    pub method: Method,
    /// The name of the paper's tables.
    pub title: &'static str,
    pub estimator: Estimator,
    pub derivatives: Derivatives,
    /// Part of `--method all` and of the interface's start (the paper's three).
    pub in_all: bool,
    /// Run on a thread of its own beside the others (the longest run: AIV).
    pub own_thread: bool,
}

/// Every method, in table order.
pub static REGISTRY: [MethodInfo; 4] = [
    MethodInfo {
        method: Method::Ls,
        title: "IDIM-LS",
        estimator: Estimator::LeastSquares,
        derivatives: Derivatives::LsIv,
        in_all: true,
        own_thread: false,
    },
    MethodInfo {
        method: Method::Iv,
        title: "IDIM-IV",
        estimator: Estimator::Instrumental { noise_model: false },
        derivatives: Derivatives::LsIv,
        in_all: true,
        own_thread: false,
    },
    MethodInfo {
        method: Method::Aiv,
        title: "IDIM-AIV",
        estimator: Estimator::Instrumental { noise_model: true },
        derivatives: Derivatives::Aiv,
        in_all: true,
        own_thread: true,
    },
    MethodInfo {
        method: Method::Didim,
        title: "DIDIM",
        estimator: Estimator::OutputError,
        derivatives: Derivatives::LsIv,
        in_all: false,
        own_thread: false,
    },
];

/// The methods of the registry for which `keep` holds, in table order (a const fn, so
/// that [`Method::ALL`] and [`Method::EVERY`] are constants).
const fn registry_methods<const N: usize>(all_only: bool) -> [Method; N] {
    let mut out = [Method::Ls; N];
    let (mut i, mut n) = (0, 0);
    while i < REGISTRY.len() {
        if !all_only || REGISTRY[i].in_all {
            out[n] = REGISTRY[i].method;
            n += 1;
        }
        i += 1;
    }
    assert!(n == N, "the registry's count of methods");
    out
}

/// How many methods the registry holds in `--method all`.
const fn count_in_all() -> usize {
    let (mut i, mut n) = (0, 0);
    while i < REGISTRY.len() {
        if REGISTRY[i].in_all {
            n += 1;
        }
        i += 1;
    }
    n
}

impl Method {
    /// The methods of `--method all` and of the interface's start, in table order: the
    /// paper's three.
    pub const ALL: [Method; count_in_all()] = registry_methods(true);
    /// Every method, DIDIM included, in table order.
    pub const EVERY: [Method; REGISTRY.len()] = registry_methods(false);

    /// This method's entry of the registry.
    pub fn info(self) -> &'static MethodInfo {
        &REGISTRY[self.index()]
    }

    /// The name of the paper's tables.
    pub fn title(self) -> &'static str {
        self.info().title
    }

    /// The JSON / command-line key.
    pub fn key(self) -> &'static str {
        crate::choice::Choice::name(self)
    }

    /// True for a method that iterates (it has a stepper: IV, AIV, DIDIM).
    pub fn is_iterative(self) -> bool {
        self.info().estimator != Estimator::LeastSquares
    }

    /// Position in [`Method::EVERY`] (and in [`REGISTRY`]).
    pub fn index(self) -> usize {
        self as usize
    }
}

/// One value per method, indexed by [`Method`].
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PerMethod<T>([T; REGISTRY.len()]);

impl<T> PerMethod<T> {
    /// A value per method from a function of the method.
    pub fn from_fn(mut f: impl FnMut(Method) -> T) -> Self {
        PerMethod(Method::EVERY.map(&mut f))
    }

    /// The methods with their values, in table order.
    pub fn iter(&self) -> impl Iterator<Item = (Method, &T)> {
        Method::EVERY.into_iter().zip(self.0.iter())
    }

    /// The methods with their values to change, in table order.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = (Method, &mut T)> {
        Method::EVERY.into_iter().zip(self.0.iter_mut())
    }
}

impl<T> Index<Method> for PerMethod<T> {
    type Output = T;
    fn index(&self, m: Method) -> &T {
        &self.0[m.index()]
    }
}

impl<T> IndexMut<Method> for PerMethod<T> {
    fn index_mut(&mut self, m: Method) -> &mut T {
        &mut self.0[m.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The registry is in the enum's order, and each entry is its method's.
    #[test]
    fn the_registry_is_in_table_order() {
        for (i, info) in REGISTRY.iter().enumerate() {
            assert_eq!(info.method.index(), i, "{:?}", info.method);
        }
        assert_eq!(
            Method::EVERY.len(),
            <Method as crate::choice::Choice>::VARIANTS.len()
        );
        assert_eq!(Method::ALL, [Method::Ls, Method::Iv, Method::Aiv]);
    }
}
