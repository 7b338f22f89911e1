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

impl Method {
    /// The methods of `--method all` and of the interface, in table order: the paper's three.
    pub const ALL: [Method; 3] = [Method::Ls, Method::Iv, Method::Aiv];
    /// Every method, DIDIM included, in table order.
    pub const EVERY: [Method; 4] = [Method::Ls, Method::Iv, Method::Aiv, Method::Didim];

    /// The name of the paper's tables.
    pub fn title(self) -> &'static str {
        match self {
            Method::Ls => "IDIM-LS",
            Method::Iv => "IDIM-IV",
            Method::Aiv => "IDIM-AIV",
            Method::Didim => "DIDIM",
        }
    }

    /// The JSON / command-line key.
    pub fn key(self) -> &'static str {
        crate::choice::Choice::name(self)
    }

    /// Position in [`Method::EVERY`].
    pub fn index(self) -> usize {
        match self {
            Method::Ls => 0,
            Method::Iv => 1,
            Method::Aiv => 2,
            Method::Didim => 3,
        }
    }
}

/// One value per method, indexed by [`Method`].
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PerMethod<T>([T; 4]);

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
