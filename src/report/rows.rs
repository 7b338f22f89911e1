//! The summary rows under the parameters, one model for the batch table and the
//! interface: each row has a label and reads a method's result (and, in the interface,
//! the estimate of the iteration shown) in a full or a compact form.

use super::format::short_reason;
use crate::choice::Choice;
use crate::estimation::EstimateSummary;
use crate::number_format::p_value_text;
use crate::result::MethodResult;

/// A summary row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Row {
    Derivatives,
    Iterations,
    ArOrder,
    LjungBoxQ,
    LjungBoxP,
    RelError,
    Lead,
}

/// How much room a cell has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Width {
    /// The batch table's.
    Full,
    /// The interface's.
    Compact,
    /// The interface's on a small terminal (about 7 characters).
    Narrow,
}

impl Row {
    /// The batch table's rows.
    pub const TABLE: [Row; 7] = [
        Row::Derivatives,
        Row::Iterations,
        Row::ArOrder,
        Row::LjungBoxQ,
        Row::LjungBoxP,
        Row::RelError,
        Row::Lead,
    ];
    /// The interface's rows.
    pub const INTERFACE: [Row; 4] = [
        Row::Iterations,
        Row::ArOrder,
        Row::LjungBoxQ,
        Row::LjungBoxP,
    ];

    /// The row label.
    pub fn label(self, width: Width) -> &'static str {
        match (self, width) {
            (Row::Derivatives, _) => "derivatives",
            (Row::Iterations, Width::Full) => "iterations",
            (Row::Iterations, Width::Compact | Width::Narrow) => "iter",
            (Row::ArOrder, _) => "AR order",
            (Row::LjungBoxQ, _) => "LB Q(20)",
            (Row::LjungBoxP, Width::Full) => "LB p-value",
            (Row::LjungBoxP, Width::Compact | Width::Narrow) => "LB p",
            (Row::RelError, _) => "rel. error %",
            (Row::Lead, _) => "lead (samp.)",
        }
    }

    /// The cell of `r`; `shown` is the estimate on display (an iteration's, or the final).
    pub fn text(self, r: &MethodResult, shown: &EstimateSummary, width: Width) -> String {
        match self {
            Row::Derivatives => r.derivatives.name().to_string(),
            Row::Iterations => match (r.estimate.stop.iterations, width) {
                (None, _) => "–".into(),
                (Some(n), Width::Full) => format!("{n} {}", r.estimate.stop.stop_reason.name()),
                (Some(n), Width::Compact) => {
                    format!("{n} {}", short_reason(r.estimate.stop.stop_reason.name()))
                }
                (Some(n), Width::Narrow) => {
                    let reason = match r.estimate.stop.stop_reason.name() {
                        "converged" => "ok",
                        "cap_reached" => "cap",
                        "cycling" => "cyc",
                        "diverged" => "div",
                        _ => "run",
                    };
                    format!("{n} {reason}")
                }
            },
            Row::ArOrder => ar_order_text(r, width),
            Row::LjungBoxQ if width == Width::Narrow => {
                format!("{:.0}", shown.whiteness.ljung_box.q)
            }
            Row::LjungBoxQ => format!("{:.1}", shown.whiteness.ljung_box.q),
            Row::LjungBoxP if width == Width::Narrow => match shown.whiteness.ljung_box.p_value {
                Some(p) if p < 1e-300 => "~0".into(),
                Some(p) if p < 1e-3 => format!("{p:.0e}"),
                Some(p) => format!("{p:.2}"),
                None => "–".into(),
            },
            Row::LjungBoxP => p_value_text(shown.whiteness.ljung_box.p_value),
            Row::RelError => format!("{:.4}", shown.idim_rel_error_pct),
            Row::Lead => format!("{:+.3}", r.regressor_lead_samples),
        }
    }
}

fn ar_order_text(r: &MethodResult, width: Width) -> String {
    let at_max = r.warnings.iter().any(|w| w.code == "ar_order_at_max");
    match (r.ar_order(), width) {
        (None, _) => "–".into(),
        (Some(p), Width::Full) => p.to_string(),
        (Some(p), Width::Compact) if at_max => format!("{p} (at max)"),
        (Some(0), Width::Compact) => "D=1 (IV stage)".into(),
        (Some(p), Width::Compact) => p.to_string(),
        (Some(p), Width::Narrow) if at_max => format!("{p} max"),
        (Some(0), Width::Narrow) => "D=1".into(),
        (Some(p), Width::Narrow) => p.to_string(),
    }
}
