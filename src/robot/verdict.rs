//! Which robot estimate to report, and why: the axis's rule, with the robot's checks.
//!
//! A verdict is given only for a method that ran to convergence at a physical estimate (no
//! floored inertia matrix in its last simulation) that is plausible (no friction or armature
//! more than 3 σ below zero, the `implausible` warning). AIV is preferred, because its σ account
//! for each joint's coloured residual (the Monte Carlo of docs/robot-evidence.md: with the
//! white form AIV's σ ratios were 0.71–1.01 where LS's and IV's were 0.41–0.55; with a
//! robot's default lag window all three hold, and AIV stays first as the method whose noise
//! model whitens the rows it solves on), but only when it agrees with IV: two
//! consistent estimators of the same parameters that disagree by more than
//! [`AGREEMENT_SIGMAS`] of AIV's σ on a well-determined parameter say that one of them (or
//! the model) is wrong, and then IV, which assumes less, is reported with the gap named. LS is
//! never recommended when an iterative method ran: in closed loop it is biased by the noise
//! the loop feeds back.

use super::base_parameters::joint_of_name;
use super::identify::RobotEstimate;
use crate::estimation::CovarianceForm;
use crate::method::Method;

/// The gap between AIV and IV, in AIV's σ, above which they disagree.
pub const AGREEMENT_SIGMAS: f64 = 3.0;

/// Relative σ, %, below which a base parameter is well determined (the gap is judged there).
pub const WELL_DETERMINED_PCT: f64 = 5.0;

/// One method's result as the verdict sees it.
#[derive(Debug, Clone, Copy)]
pub struct Candidate<'a> {
    pub method: Method,
    pub estimate: &'a RobotEstimate,
    /// None for LS (no iterations).
    pub converged: Option<bool>,
    /// A friction or armature more than 3 σ below zero (the `implausible` warning): no
    /// physical joint's, so never reported nor taken as the reference.
    pub implausible: bool,
}

impl Candidate<'_> {
    /// Converged, at a physical estimate (no floored inertia matrix), and plausible.
    fn usable(&self) -> bool {
        self.converged == Some(true) && self.estimate.inertia_floored == 0 && !self.implausible
    }
}

/// The method to report and the reason, in words a user can act on.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotVerdict {
    pub method: Method,
    pub why: String,
    /// Per joint, AIV's largest gap to IV on the joint's well-determined base parameters
    /// (when both converged): where a disagreement sits, or that every joint agrees.
    pub joints: Vec<JointGap>,
}

/// A joint's largest |θ_AIV − θ_IV| / σ_AIV, on the base parameters whose leading
/// standard parameter is the joint's and that AIV determines to better than
/// [`WELL_DETERMINED_PCT`].
#[derive(Debug, Clone, PartialEq)]
pub struct JointGap {
    pub joint: String,
    pub parameter: String,
    pub sigmas: f64,
    /// Above [`AGREEMENT_SIGMAS`].
    pub disagrees: bool,
}

/// The verdict over the methods that ran; None when none could be recommended.
pub fn robot_verdict(candidates: &[Candidate<'_>]) -> Option<RobotVerdict> {
    let the = Ran(candidates);
    let (iv_sigmas, iv_only) = covariance_words(candidates);
    if let Some(aiv) = the.usable(Method::Aiv) {
        return Some(aiv_verdict(&the, aiv, iv_sigmas));
    }
    let not_usable = if the.implausible(Method::Aiv) {
        "AIV is implausible (a friction or armature below zero); "
    } else if the.ran(Method::Aiv) {
        "AIV did not converge to a physical estimate; "
    } else {
        ""
    };
    for (method, title) in [(Method::Iv, "IV"), (Method::Didim, "DIDIM")] {
        if the.usable(method).is_some() {
            return Some(RobotVerdict {
                method,
                why: format!("{not_usable}{title} converged; {iv_only}"),
                joints: Vec::new(),
            });
        }
    }
    let iterative = [Method::Iv, Method::Aiv, Method::Didim];
    if iterative.iter().any(|m| the.ran(*m)) {
        return None;
    }
    candidates
        .iter()
        .find(|c| c.method == Method::Ls)
        .map(|_| RobotVerdict {
            method: Method::Ls,
            why: "only LS ran: in closed loop it is biased by the noise the loop feeds back; give --method iv,aiv (they need the record's references, qg_<joint>)".into(),
            joints: Vec::new(),
        })
}

/// The methods that ran, asked about by method.
struct Ran<'c, 'a>(&'c [Candidate<'a>]);

impl<'c, 'a> Ran<'c, 'a> {
    fn usable(&self, m: Method) -> Option<&'c Candidate<'a>> {
        self.0.iter().find(|c| c.method == m && c.usable())
    }

    fn ran(&self, m: Method) -> bool {
        self.0.iter().any(|c| c.method == m)
    }

    fn implausible(&self, m: Method) -> bool {
        self.0.iter().any(|c| c.method == m && c.implausible)
    }
}

/// What the σ of LS, IV and DIDIM assume, in the words of the verdict's reasons: beside
/// AIV's, and when IV or DIDIM is reported alone.
fn covariance_words(candidates: &[Candidate<'_>]) -> (&'static str, &'static str) {
    let covariance = candidates
        .first()
        .map_or(CovarianceForm::White, |c| c.estimate.covariance);
    match covariance {
        CovarianceForm::White => (
            "its σ take the residual for white and are too small",
            "its σ take the residual for white and are too small when it is coloured (add aiv to --method for σ that account for it)",
        ),
        CovarianceForm::LagWindow => (
            "its σ come from the residual's own autocorrelation",
            "its σ come from the residual's own autocorrelation (--covariance lag-window)",
        ),
    }
}

/// The verdict when AIV is usable: AIV unless it disagrees with a usable IV by more than
/// [`AGREEMENT_SIGMAS`] on some joint, then IV, which assumes less.
fn aiv_verdict(the: &Ran<'_, '_>, aiv: &Candidate<'_>, iv_sigmas: &str) -> RobotVerdict {
    let Some(iv) = the.usable(Method::Iv) else {
        let unchecked = if the.implausible(Method::Iv) {
            "IV is implausible (a friction or armature below zero), so nothing cross-checks it"
        } else if the.ran(Method::Iv) {
            "IV did not converge to a physical estimate, so nothing cross-checks it"
        } else {
            "add iv to --method to cross-check it"
        };
        return RobotVerdict {
            method: Method::Aiv,
            why: format!(
                "AIV converged; its σ account for each joint's coloured residual ({unchecked})"
            ),
            joints: Vec::new(),
        };
    };
    let joints = joint_gaps(aiv.estimate, iv.estimate);
    let largest = joints
        .iter()
        .max_by(|a, b| a.sigmas.total_cmp(&b.sigmas))
        .map(|j| (j.parameter.clone(), j.sigmas));
    match largest {
        Some((name, gap)) if gap > AGREEMENT_SIGMAS => RobotVerdict {
            method: Method::Iv,
            why: format!(
                "AIV disagrees with IV by {gap:.1} of its σ on {name}: one of them, or the model, is wrong there; IV assumes less ({iv_sigmas})"
            ),
            joints,
        },
        gap => RobotVerdict {
            method: Method::Aiv,
            why: format!(
                "AIV converged, agrees with IV (largest gap {:.1} σ), and its σ account for each joint's coloured residual",
                gap.map_or(0.0, |(_, g)| g)
            ),
            joints,
        },
    }
}

/// Where LS's σ do not cover its closed-loop bias: LS against the instrumental estimate
/// (IV's, else AIV's, converged at a physical estimate), on the base parameters LS
/// determines to better than [`WELL_DETERMINED_PCT`]. The largest gap, in LS's σ, with the
/// parameter and the relative difference in %, when it is above [`AGREEMENT_SIGMAS`] (on
/// a 7-joint arm a well-determined Coulomb coefficient was 3.3 σ and 8.4 % off, and
/// nothing said so).
pub fn ls_bias(candidates: &[Candidate<'_>]) -> Option<(String, f64, f64)> {
    let usable = |m: Method| candidates.iter().find(|c| c.method == m && c.usable());
    let ls = candidates.iter().find(|c| c.method == Method::Ls)?;
    let reference = usable(Method::Iv).or_else(|| usable(Method::Aiv))?;
    let (name, gap) = gaps(ls.estimate, reference.estimate)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .filter(|(_, gap)| *gap > AGREEMENT_SIGMAS)?;
    let k = ls.estimate.names.iter().position(|n| *n == name)?;
    let relative = 100.0 * (ls.estimate.theta[k] - reference.estimate.theta[k])
        / reference.estimate.theta[k].abs();
    Some((name, gap, relative))
}

/// |θ_AIV − θ_IV| / σ_AIV and the name of each base parameter AIV determines to better
/// than [`WELL_DETERMINED_PCT`].
fn gaps<'a>(
    aiv: &'a RobotEstimate,
    iv: &'a RobotEstimate,
) -> impl Iterator<Item = (String, f64)> + 'a {
    (0..aiv.theta.len())
        .filter(|&k| 100.0 * aiv.std[k] / aiv.theta[k].abs() < WELL_DETERMINED_PCT)
        .map(|k| {
            (
                aiv.names[k].clone(),
                (aiv.theta[k] - iv.theta[k]).abs() / aiv.std[k],
            )
        })
        .filter(|(_, gap)| gap.is_finite())
}

/// Per joint (in the order the base parameters name them), the largest gap.
fn joint_gaps(aiv: &RobotEstimate, iv: &RobotEstimate) -> Vec<JointGap> {
    let mut joints: Vec<JointGap> = Vec::new();
    for (name, gap) in gaps(aiv, iv) {
        let joint = joint_of_name(&name);
        match joints.iter_mut().find(|j| j.joint == joint) {
            Some(j) if gap > j.sigmas => (j.parameter, j.sigmas) = (name.clone(), gap),
            Some(_) => {}
            None => joints.push(JointGap {
                joint: joint.to_string(),
                parameter: name.clone(),
                sigmas: gap,
                disagrees: false,
            }),
        }
    }
    for j in &mut joints {
        j.disagrees = j.sigmas > AGREEMENT_SIGMAS;
    }
    joints
}

#[cfg(test)]
mod tests {
    use super::*;

    fn estimate(theta: &[f64], std: &[f64]) -> RobotEstimate {
        RobotEstimate {
            names: (0..theta.len()).map(|k| format!("p{k}")).collect(),
            theta: theta.to_vec(),
            std: std.to_vec(),
            covariance: Default::default(),
            covariance_matrix: vec![],
            joint_sigma: vec![1.0],
            joint_rows: vec![100],
            joint_unexplained: vec![0.1],
            non_physical_postures: vec![],
            effort_above_passband: vec![0.0],
            joint_offset: vec![],
            joint_ripple: vec![],
            joint_whiteness_p: vec![None],
            inertia_floored: 0,
            condition: 1.0,
            scaled_condition: 1.0,
            tangled: vec![],
        }
    }

    fn candidate(method: Method, e: &RobotEstimate, converged: bool) -> Candidate<'_> {
        Candidate {
            method,
            estimate: e,
            converged: (method != Method::Ls).then_some(converged),
            implausible: false,
        }
    }

    #[test]
    fn aiv_is_reported_when_it_agrees_with_iv_and_iv_when_it_does_not() {
        let ls = estimate(&[1.0, 2.0], &[0.01, 0.01]);
        let iv = estimate(&[1.0, 2.0], &[0.01, 0.01]);
        let close = estimate(&[1.02, 2.0], &[0.01, 1.0]);
        let far = estimate(&[1.04, 2.0], &[0.01, 1.0]);
        let with = |aiv: &RobotEstimate| {
            robot_verdict(&[
                candidate(Method::Ls, &ls, true),
                candidate(Method::Iv, &iv, true),
                candidate(Method::Aiv, aiv, true),
            ])
            .unwrap()
        };
        assert_eq!(with(&close).method, Method::Aiv);
        let v = with(&far);
        assert_eq!(v.method, Method::Iv);
        assert!(v.why.contains("4.0 of its σ on p0"), "{}", v.why);
    }

    /// An implausible method (a friction or armature more than 3 σ below zero) is never
    /// reported, and the reason names it (the robot verdict ignored it before issue 34).
    #[test]
    fn an_implausible_method_is_not_reported() {
        let ls = estimate(&[1.0, 2.0], &[0.01, 0.01]);
        let iv = estimate(&[1.0, 2.0], &[0.01, 0.01]);
        let aiv = estimate(&[1.0, 2.0], &[0.01, 1.0]);
        fn implausible(c: Candidate<'_>) -> Candidate<'_> {
            Candidate {
                implausible: true,
                ..c
            }
        }
        let v = robot_verdict(&[
            candidate(Method::Ls, &ls, true),
            candidate(Method::Iv, &iv, true),
            implausible(candidate(Method::Aiv, &aiv, true)),
        ])
        .unwrap();
        assert_eq!(v.method, Method::Iv);
        assert!(v.why.starts_with("AIV is implausible"), "{}", v.why);
        let v = robot_verdict(&[
            candidate(Method::Ls, &ls, true),
            implausible(candidate(Method::Iv, &iv, true)),
            candidate(Method::Aiv, &aiv, true),
        ])
        .unwrap();
        assert_eq!(v.method, Method::Aiv);
        assert!(v.why.contains("IV is implausible"), "{}", v.why);
    }

    /// LS 5 of its σ from a converged IV on a well-determined parameter is named, with the
    /// relative gap; within 3 σ, against an IV that did not converge, or on a parameter LS
    /// determines poorly, nothing is said.
    #[test]
    fn ls_bias_beyond_its_sigma_is_named() {
        let ls = estimate(&[1.0, 2.0, 0.01], &[0.01, 0.01, 1.0]);
        let iv = estimate(&[0.95, 2.02, 1.0], &[0.02, 0.02, 1.0]);
        let ls_c = Candidate {
            method: Method::Ls,
            estimate: &ls,
            converged: None,
            implausible: false,
        };
        let (name, gap, relative) =
            ls_bias(&[ls_c, candidate(Method::Iv, &iv, true)]).expect("named");
        assert_eq!(name, "p0");
        assert!((gap - 5.0).abs() < 1e-9, "{gap}");
        assert!((relative - 100.0 * 0.05 / 0.95).abs() < 1e-9, "{relative}");
        assert_eq!(ls_bias(&[ls_c, candidate(Method::Iv, &iv, false)]), None);
        let near = estimate(&[0.98, 2.0, 1.0], &[0.02, 0.02, 1.0]);
        assert_eq!(ls_bias(&[ls_c, candidate(Method::Iv, &near, true)]), None);
        assert_eq!(ls_bias(&[ls_c]), None, "no instrumental estimate");
    }

    #[test]
    fn the_gap_is_given_per_joint() {
        let named = |theta: &[f64], std: &[f64]| RobotEstimate {
            names: vec![
                "m.shoulder".into(),
                "IzzR.shoulder".into(),
                "Fv.elbow".into(),
                "Fc.elbow".into(),
            ],
            ..estimate(theta, std)
        };
        let iv = named(&[1.0, 2.0, 3.0, 4.0], &[0.01; 4]);
        // Fc.elbow is 40 % uncertain: not judged.
        let aiv = named(&[1.01, 2.05, 3.02, 9.0], &[0.01, 0.01, 0.01, 1.6]);
        let v = robot_verdict(&[
            candidate(Method::Iv, &iv, true),
            candidate(Method::Aiv, &aiv, true),
        ])
        .unwrap();
        assert_eq!(v.method, Method::Iv);
        let gaps: Vec<(&str, &str, bool)> = v
            .joints
            .iter()
            .map(|j| (j.joint.as_str(), j.parameter.as_str(), j.disagrees))
            .collect();
        assert_eq!(
            gaps,
            [
                ("shoulder", "IzzR.shoulder", true),
                ("elbow", "Fv.elbow", false)
            ]
        );
        assert!((v.joints[0].sigmas - 5.0).abs() < 1e-9);
    }

    #[test]
    fn no_verdict_for_what_did_not_converge_or_is_not_physical() {
        let ls = estimate(&[1.0], &[0.01]);
        let mut floored = estimate(&[1.0], &[0.01]);
        floored.inertia_floored = 3;
        let v = robot_verdict(&[
            candidate(Method::Ls, &ls, true),
            candidate(Method::Iv, &ls, false),
            candidate(Method::Aiv, &floored, true),
        ]);
        assert_eq!(v, None);
        let v = robot_verdict(&[
            candidate(Method::Iv, &ls, true),
            candidate(Method::Aiv, &ls, false),
        ])
        .unwrap();
        assert_eq!(v.method, Method::Iv);
        assert!(v.why.starts_with("AIV did not converge"), "{}", v.why);
        let v = robot_verdict(&[candidate(Method::Ls, &ls, true)]).unwrap();
        assert_eq!(v.method, Method::Ls);
    }
}
