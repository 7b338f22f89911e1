//! Cascades of second-order sections (biquads) in transposed direct form II.
//!
//! High-order, narrow-band filters (the order-8 Chebyshev of `decimate` has poles at radius
//! 0.982) are numerically fragile in transfer-function form; as biquads they are not
//! (docs/method.md, pitfall 8).

use nalgebra::Complex;

/// One biquad `(b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    pub b: [f64; 3],
    pub a: [f64; 2],
}

impl Biquad {
    /// State after an infinitely long unit step (steady state of the DF-II-T recursion).
    fn unit_step_state(&self) -> [f64; 2] {
        let gain = self.dc_gain();
        // y = g; z1 = b1 - a1 g + z2; z2 = b2 - a2 g; and y = b0 + z1.
        let z2 = self.b[2] - self.a[1] * gain;
        let z1 = self.b[1] - self.a[0] * gain + z2;
        [z1, z2]
    }

    fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1])
    }

    fn response(&self, z_inv: Complex<f64>) -> Complex<f64> {
        let z2 = z_inv * z_inv;
        (self.b[0] + z_inv * self.b[1] + z2 * self.b[2])
            / (1.0 + z_inv * self.a[0] + z2 * self.a[1])
    }
}

/// A filter as a cascade of biquads.
#[derive(Debug, Clone, PartialEq)]
pub struct Sos {
    sections: Vec<Biquad>,
    order: usize,
}

impl Sos {
    /// Builds the cascade from digital poles (conjugate pairs and real poles), all zeros at
    /// z = −1, and overall gain `k` (put in the first section, as scipy's `zpk2sos`).
    /// Sections are ordered with the poles closest to the unit circle last.
    pub(super) fn from_poles_with_zeros_at_nyquist(poles: &[Complex<f64>], k: f64) -> Self {
        let order = poles.len();
        let mut complex: Vec<Complex<f64>> =
            poles.iter().copied().filter(|p| p.im > 1e-14).collect();
        let mut real: Vec<f64> = poles
            .iter()
            .filter(|p| p.im.abs() <= 1e-14)
            .map(|p| p.re)
            .collect();
        complex.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
        real.sort_by(|x, y| x.abs().total_cmp(&y.abs()));
        let mut sections = Vec::with_capacity(order.div_ceil(2));
        // Pair the real poles first (they are the farthest from the circle for these designs).
        let mut reals = real.chunks(2);
        for pair in reals.by_ref() {
            match *pair {
                [p1, p2] => sections.push(Biquad {
                    b: [1.0, 2.0, 1.0],
                    a: [-(p1 + p2), p1 * p2],
                }),
                [p] => sections.push(Biquad {
                    b: [1.0, 1.0, 0.0],
                    a: [-p, 0.0],
                }),
                _ => unreachable!("chunks(2) yields one or two poles"),
            }
        }
        for p in complex {
            sections.push(Biquad {
                b: [1.0, 2.0, 1.0],
                a: [-2.0 * p.re, p.norm_sqr()],
            });
        }
        if let Some(first) = sections.first_mut() {
            for b in &mut first.b {
                *b *= k;
            }
        }
        Sos { sections, order }
    }

    /// Filter order (number of poles).
    pub fn order(&self) -> usize {
        self.order
    }

    /// The sections, first applied first.
    pub fn sections(&self) -> &[Biquad] {
        &self.sections
    }

    /// |H(e^{iπw})| with `w` normalised to Nyquist.
    pub fn magnitude(&self, w: f64) -> f64 {
        let z_inv = Complex::from_polar(1.0, -std::f64::consts::PI * w);
        self.sections
            .iter()
            .fold(Complex::new(1.0, 0.0), |acc, s| acc * s.response(z_inv))
            .norm()
    }

    /// Largest pole radius.
    pub fn max_pole_radius(&self) -> f64 {
        self.sections
            .iter()
            .map(|s| {
                let (a1, a2) = (s.a[0], s.a[1]);
                let disc = a1 * a1 - 4.0 * a2;
                if disc < 0.0 {
                    a2.sqrt()
                } else {
                    let r = disc.sqrt();
                    ((-a1 + r) / 2.0).abs().max(((-a1 - r) / 2.0).abs())
                }
            })
            .fold(0.0, f64::max)
    }

    /// Transfer-function coefficients `(b, a)` of the whole cascade (for cross-checks).
    pub fn to_transfer_function(&self) -> (Vec<f64>, Vec<f64>) {
        let mut b = vec![1.0];
        let mut a = vec![1.0];
        for s in &self.sections {
            b = poly_mul(&b, &s.b);
            a = poly_mul(&a, &[1.0, s.a[0], s.a[1]]);
        }
        b.truncate(self.order + 1);
        a.truncate(self.order + 1);
        (b, a)
    }

    /// Steady-state section states for a unit step at the input (scipy `sosfilt_zi`):
    /// section s sees a step scaled by the DC gain of sections 0..s.
    pub fn steady_state(&self) -> Vec<[f64; 2]> {
        let mut scale = 1.0;
        self.sections
            .iter()
            .map(|s| {
                let z = s.unit_step_state();
                let out = [z[0] * scale, z[1] * scale];
                scale *= s.dc_gain();
                out
            })
            .collect()
    }

    /// Runs the cascade over `x` in place, starting from `state` (updated).
    pub fn filter_in_place(&self, x: &mut [f64], state: &mut [[f64; 2]]) {
        let lanes: &mut [[f64; 1]] = x.as_chunks_mut::<1>().0;
        let mut lane_state: Vec<[[f64; 2]; 1]> = state.iter().map(|z| [*z]).collect();
        self.filter_lanes_in_place(lanes, &mut lane_state);
        for (z, l) in state.iter_mut().zip(lane_state) {
            *z = l[0];
        }
    }
}

/// Most columns filtered side by side: independent recursions per sample step.
pub(super) const LANES: usize = 4;

impl Sos {
    /// Runs the cascade over `L` interleaved columns in place (`x[t][lane]`), starting from
    /// `state[section][lane]` (updated). The lanes are independent recursions, so they run in
    /// lock-step (and vectorise) instead of one latency-bound chain at a time.
    pub(super) fn filter_lanes_in_place<const L: usize>(
        &self,
        x: &mut [[f64; L]],
        state: &mut [[[f64; 2]; L]],
    ) {
        match self.sections.len() {
            1 => self.filter_lanes_sample_major::<L, 1>(x, state),
            2 => self.filter_lanes_sample_major::<L, 2>(x, state),
            3 => self.filter_lanes_sample_major::<L, 3>(x, state),
            4 => self.filter_lanes_sample_major::<L, 4>(x, state),
            _ => self.filter_lanes_section_major(x, state),
        }
    }

    /// One section over the whole signal, then the next.
    fn filter_lanes_section_major<const L: usize>(
        &self,
        x: &mut [[f64; L]],
        state: &mut [[[f64; 2]; L]],
    ) {
        for (s, z) in self.sections.iter().zip(state.iter_mut()) {
            let [b0, b1, b2] = s.b;
            let [a1, a2] = s.a;
            let mut z1: [f64; L] = std::array::from_fn(|l| z[l][0]);
            let mut z2: [f64; L] = std::array::from_fn(|l| z[l][1]);
            for v in x.iter_mut() {
                for l in 0..L {
                    let input = v[l];
                    let y = b0 * input + z1[l];
                    z1[l] = b1 * input - a1 * y + z2[l];
                    z2[l] = b2 * input - a2 * y;
                    v[l] = y;
                }
            }
            for l in 0..L {
                z[l] = [z1[l], z2[l]];
            }
        }
    }

    /// Every section at one sample, then the next sample: the same operations as
    /// [`Sos::filter_lanes_section_major`] on the same values (the same numbers to the last
    /// bit), but the `S` recursions now overlap in the processor instead of running one
    /// after the other.
    fn filter_lanes_sample_major<const L: usize, const S: usize>(
        &self,
        x: &mut [[f64; L]],
        state: &mut [[[f64; 2]; L]],
    ) {
        let coef: [([f64; 3], [f64; 2]); S] =
            std::array::from_fn(|i| (self.sections[i].b, self.sections[i].a));
        let mut z: [[[f64; 2]; L]; S] = std::array::from_fn(|i| state[i]);
        for v in x.iter_mut() {
            for (([b0, b1, b2], [a1, a2]), zs) in coef.iter().zip(z.iter_mut()) {
                for l in 0..L {
                    let input = v[l];
                    let y = b0 * input + zs[l][0];
                    zs[l][0] = b1 * input - a1 * y + zs[l][1];
                    zs[l][1] = b2 * input - a2 * y;
                    v[l] = y;
                }
            }
        }
        state[..S].copy_from_slice(&z);
    }
}

fn poly_mul(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + q.len() - 1];
    for (i, pi) in p.iter().enumerate() {
        for (j, qj) in q.iter().enumerate() {
            out[i + j] += pi * qj;
        }
    }
    out
}
