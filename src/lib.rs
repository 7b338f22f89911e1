//! # idim — Inverse Dynamic Identification Model of closed-loop axes
//!
//! idim identifies the inertia and friction parameters of an electro-mechanical axis under
//! position control (the EMPS benchmark: one prismatic axis, PD control at 1 kHz) from what
//! a test bench records: the measured position `qm`, the reference `qg` and the controller
//! output `vir`. It implements the method of Brunot, Janot, Young & Carrillo, *An automated
//! instrumental variable method for rigid industrial robot identification* (IFAC SYSID
//! 2018), cited as \[P\]. Section and equation numbers in the comments (`§5.5`, `eq. S9`)
//! are those of the project's account of the method, `docs/method.md`.
//!
//! ## How data flows
//!
//! ```text
//! Dataset (dataset)  ── validated once
//!   │ qm ── Butterworth filtfilt → diffcent ×2      (signal)       ─┐
//!   │ qm ── IRW smoother ×2, NVR by ML             (smoothing)     ─┤ φ(q̈, q̇) rows (model)
//!   │                                                              ▼
//!   │            trim borders → decimate each column → W           (signal)
//!   │ vir ─ gτ· → trim → decimate → y
//!   │ qg ── closed-loop simulation at θ (simulation) → φ → Z       (estimation::instruments)
//!   ▼
//! IDIM-LS  θ = argmin‖y − Wθ‖                      (estimation::ls)
//! IDIM-IV  θ ← (ZᵀW)⁻¹Zᵀy, Z from the simulation   (estimation::stepper, one step = one iteration)
//! IDIM-AIV as IV on y, W, Z filtered by D, the AR noise model chosen by AIC (estimation::ar)
//!   ▼
//! MethodResult (result): θ, σ, covariance, whiteness (diagnostics), history, warnings
//! ```
//!
//! [`Settings`](settings::Settings) are validated from [`RawSettings`](settings::RawSettings)
//! once; [`identify`](identify::identify) runs the methods; [`Problem`](identify::Problem)
//! exposes the IV/AIV steppers for step-through. Nothing here prints or touches a terminal.
//!
//! ## Example
//!
//! ```no_run
//! use idim::{dataset::Dataset, identify::identify, method::Method, settings::RawSettings};
//! let data = Dataset::load("DATA_EMPS.mat".as_ref())?;
//! let settings = RawSettings::default().validate(data.sample_rate(), &data.scalars)?;
//! let id = identify(&data, &settings, &Method::ALL)?;
//! for r in &id.results {
//!     println!("{}: M = {:.3} kg", r.method.title(), r.estimate.theta[0]);
//! }
//! # Ok::<(), idim::error::Error>(())
//! ```

// `!(x > 0.0)` is used on purpose throughout: unlike `x <= 0.0` it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod choice;
pub mod compare;
pub mod controller_fit;
pub mod csv_table;
pub mod dataset;
pub mod derivatives;
pub mod diagnostics;
pub mod embedded;
pub mod error;
pub mod estimation;
pub mod grammar;
pub mod identifiability;
pub mod identify;
pub mod input;
pub mod matv5;
pub mod method;
pub mod model;
pub mod montecarlo;
pub mod number_format;
pub mod omitted_offset;
pub mod optimize;
pub mod output;
pub mod regimes;
pub mod report;
pub mod residual_map;
pub mod result;
pub mod robot;
pub mod session;
pub mod settings;
pub mod signal;
pub mod simulation;
pub mod smoothing;
pub mod synthetic;
#[cfg(feature = "tui")]
pub mod tui;
pub mod validate;
pub mod warnings;
