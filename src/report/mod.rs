//! Renderings of every command's result: the paper's table layout and JSON reports with
//! stable names, for `identify` ([`identify`]), `validate` ([`validate`]) and `montecarlo`
//! ([`montecarlo`]). The JSON is derived with serde from report structs that borrow the
//! result types; the tables and the interface share the number formats ([`mod@format`]) and
//! the summary rows ([`rows`]), so every view shows the same numbers.

pub mod compare;
pub mod consistent;
pub mod excitation;
pub mod format;
pub mod identify;
pub mod montecarlo;
pub mod regimes;
pub mod robot;
pub mod rows;
pub mod validate;

pub use format::{iterations_text, significant, value_with_rel_std};

/// A report as pretty JSON with its keys in alphabetical order (the stable layout of the
/// reports: serialised through a `serde_json::Value`, whose maps are ordered).
pub fn pretty_json<T: serde::Serialize>(report: &T) -> String {
    let value = serde_json::to_value(report).expect("reports serialise to JSON");
    serde_json::to_string_pretty(&value).expect("a JSON value prints")
}
