//! Pair correlation functions at contact χ_ij and their exact density derivatives.
//!
//! A model implements [`ContactValue`] once, generically over dual numbers; the derivatives
//! ∂χ_ij/∂n_k then follow exactly by forward-mode automatic differentiation (`num-dual`,
//! [`ContactValues::update_dual`]), so a new model needs no hand-written derivative. The two built-in
//! models depend on the densities only through two moments, and [`ContactValues::update`] uses their
//! closed-form chain rule instead (checked against the dual numbers in the tests).

use crate::dimension::Dimension;
use crate::error::InputError;
use crate::linalg::sized;
use num_dual::{Dual64, DualNum, HyperDual64};
use serde::{Deserialize, Serialize};

/// A contact-value model: χ_ij as a function of the number densities (diameters fixed).
pub trait ContactValue {
    /// The dimension the model is defined for.
    const DIMENSION: Dimension;
    /// χ_ij for all pairs, written row-major into `chi` (length s²).
    fn chi<D: DualNum<Primitive = f64> + Copy>(&self, sigma: &[f64], n: &[D], chi: &mut [D]);
    /// Excess Helmholtz free-energy density βf^ex whose virial pressure equals that of χ_ij, so that
    /// the chemical potentials βμ_i^ex = ∂(βf^ex)/∂n_i are consistent with the contact values (this
    /// is what makes the I_ijℓ system of spec §10.2 solvable; docs/theory.md).
    fn excess_free_energy<D: DualNum<Primitive = f64> + Copy>(&self, sigma: &[f64], n: &[D]) -> D;
    /// The Hessian H_ab = ∂²(βf^ex)/∂M_a∂M_b in the moments M_k = Σ_l n_l σ_l^k (k = 0…3), for models
    /// whose free energy depends on the densities only through them; then
    /// ∂βμ_i^ex/∂n_ℓ = Σ_ab σ_i^a H_ab σ_ℓ^b. Closed forms, checked against hyper-dual
    /// differentiation of [`ContactValue::excess_free_energy`] in the tests.
    fn moment_hessian(&self, moments: [f64; 4]) -> [[f64; 4]; 4];
}

/// Boublík–Mansoori–Carnahan–Starling–Leland contact values for hard spheres, spec §2.1:
/// χ_ij = 1/(1−φ) + (3/2) ξ₂D_ij/(1−φ)² + (1/2)(ξ₂D_ij)²/(1−φ)³, with ξ_k = (π/6)Σ_l n_l σ_l^k,
/// φ = ξ₃ and D_ij = σ_iσ_j/σ_ij. One species: the Carnahan–Starling (1−φ/2)/(1−φ)³.
#[derive(Debug, Clone, Copy, Default)]
pub struct Bmcsl;

impl ContactValue for Bmcsl {
    const DIMENSION: Dimension = Dimension::Three;
    fn chi<D: DualNum<Primitive = f64> + Copy>(&self, sigma: &[f64], n: &[D], chi: &mut [D]) {
        let c = std::f64::consts::PI / 6.0;
        let xi2 = moment(sigma, n, 2) * c;
        let phi = moment(sigma, n, 3) * c;
        let y = (-phi + 1.0).recip();
        pairwise(sigma, chi, |d_ij| {
            let z = xi2 * d_ij;
            y + z * y * y * 1.5 + z * z * y * y * y * 0.5
        });
    }

    /// BMCSL free energy, spec §10.2: βf^ex = (6/π)ψ with
    /// ψ = (ξ₂³/ξ₃² − ξ₀)ln(1−ξ₃) + 3ξ₁ξ₂/(1−ξ₃) + ξ₂³/(ξ₃(1−ξ₃)²), regrouped as −ξ₀ln(1−ξ₃) + 3ξ₁ξ₂/(1−ξ₃) + ξ₂³ G(ξ₃) with the
    /// cancellation-free series form of G (see `bmcsl_g` in the source).
    fn excess_free_energy<D: DualNum<Primitive = f64> + Copy>(&self, sigma: &[f64], n: &[D]) -> D {
        let c = std::f64::consts::PI / 6.0;
        let [xi0, xi1, xi2, xi3] = [0, 1, 2, 3].map(|k| moment(sigma, n, k) * c);
        let one_m = -xi3 + 1.0;
        let psi = -xi0 * one_m.ln() + xi1 * xi2 * 3.0 / one_m + xi2 * xi2 * xi2 * bmcsl_g(xi3);
        psi * (1.0 / c)
    }

    /// Hessian of ψ in ξ_k = (π/6)M_k (spec §10.2 H_ab, regrouped with the series form of G; y = 1 − ξ₃):
    /// H₀₃ = 1/y, H₁₂ = 3/y, H₁₃ = 3ξ₂/y², H₂₂ = 6ξ₂G, H₂₃ = 3ξ₁/y² + 3ξ₂²G′,
    /// H₃₃ = ξ₀/y² + 6ξ₁ξ₂/y³ + ξ₂³G″ = (ξ₀ + 6ξ₁ξ₂/y)/y² + ξ₂³G″ (evaluated with the one
    /// reciprocal 1/y that G also needs); in the moments, ∂²(βf^ex)/∂M_a∂M_b = (π/6) H_ab.
    #[inline]
    fn moment_hessian(&self, moments: [f64; 4]) -> [[f64; 4]; 4] {
        Self::scaled_moment_hessian(moments, 1.0)
    }
}

impl Bmcsl {
    /// `scale` times [`ContactValue::moment_hessian`] (the factor folded into the π/6 of every
    /// entry: scale = 1 gives its bits).
    #[inline]
    fn scaled_moment_hessian(moments: [f64; 4], scale: f64) -> [[f64; 4]; 4] {
        let c = std::f64::consts::PI / 6.0;
        let [x0, x1, x2, x3] = moments.map(|m| m * c);
        let iy = 1.0 / (1.0 - x3);
        let iy2 = iy * iy;
        let (g, g1, g2) = bmcsl_g_derivatives(x3, iy);
        let mut h = [[0.0; 4]; 4];
        let cs = c * scale;
        let mut set = |a: usize, b: usize, v: f64| {
            h[a][b] = cs * v;
            h[b][a] = cs * v;
        };
        set(0, 3, iy);
        set(1, 2, 3.0 * iy);
        set(1, 3, 3.0 * x2 * iy2);
        set(2, 2, 6.0 * x2 * g);
        set(2, 3, 3.0 * x1 * iy2 + 3.0 * x2 * x2 * g1);
        set(3, 3, (x0 + 6.0 * x1 * x2 * iy) * iy2 + x2 * x2 * x2 * g2);
        h
    }
}

/// G(x) = ln(1−x)/x² + 1/(x(1−x)²) = Σ_{k≥0} (k + 2 − 1/(k+2)) x^k. The closed form loses
/// ~ε/x⁴ in second derivatives as x → 0 (the 1/x poles cancel), so the series is used for x < 1/4
/// (as many terms as x^k needs to fall below 1e-18: at most 30, since 0.25³⁰ < 1e-18).
fn bmcsl_g<D: DualNum<Primitive = f64> + Copy>(x: D) -> D {
    if x.re() < 0.25 {
        // Terms until x^k < 1e-18 (30 at x = 1/4, 10 at x = 0.01).
        let terms = if x.re() > 0.0 { ((-41.4 / x.re().ln()).ceil() as usize).clamp(2, 30) } else { 2 };
        (0..terms).rev().fold(D::zero(), |acc, k| {
            let k2 = k as f64 + 2.0;
            acc * x + (k2 - 1.0 / k2)
        })
    } else {
        let one_m = -x + 1.0;
        one_m.ln() / (x * x) + (x * one_m * one_m).recip()
    }
}

/// Terms kept at most of the series S(v) = Σ_k v^k/(2k+3) and its derivatives (v ≤ 1/49 where
/// they are used; see [`s_series`]).
const S_TERMS: usize = 12;

/// (S, S′, S″) at v from the first N terms of [`S_SERIES`] (Horner, N fixed so that it unrolls):
/// N = 6 for v < 2⁻¹⁰ and N = [`S_TERMS`] for v ≤ 1/49, so that the neglected v^N is below 2⁻⁶⁰
/// (≈ 8.7e-19; 49⁻¹² ≈ 5e-21). Relative to S, S′ and S″ the tails are then below 1e-18, 1e-18
/// and 2e-17 (S″ enters G″ with the weight 4T³ < 4e-3).
#[inline(always)]
fn s_series(v: f64) -> (f64, f64, f64) {
    #[inline(always)]
    fn horner<const N: usize>(v: f64) -> (f64, f64, f64) {
        S_SERIES[..N]
            .iter()
            .rev()
            .fold((0.0, 0.0, 0.0), |(a, b, c), &[k0, k1, k2]| (a * v + k0, b * v + k1, c * v + k2))
    }
    if v < 1.0 / 1024.0 { horner::<6>(v) } else { horner::<S_TERMS>(v) }
}

/// The series coefficients of (S, S′, S″) at v^k: 1/(2k+3), (k+1)/(2k+5), (k+1)(k+2)/(2k+7).
static S_SERIES: [[f64; 3]; S_TERMS] = {
    let mut t = [[0.0; 3]; S_TERMS];
    let mut k = 0;
    while k < S_TERMS {
        let kf = k as f64;
        t[k] = [1.0 / (2.0 * kf + 3.0), (kf + 1.0) / (2.0 * kf + 5.0), (kf + 1.0) * (kf + 2.0) / (2.0 * kf + 7.0)];
        k += 1;
    }
    t
};

/// (G, G′, G″) of [`bmcsl_g`] in plain f64 at x, given `iy` = 1/(1 − x), for the closed-form
/// Hessian, from G = C − R with
/// C(x) = Σ_k (k+2)x^k = 1/y + 1/y² (y = 1 − x; C′ = 1/y² + 2/y³, C″ = 2/y³ + 6/y⁴, exact) and
/// R(x) = Σ_k x^k/(k+2) = (−ln y − x)/x².
///
/// For x ≥ 1/4 R directly: R′ = (1/y − 2R)/x, R″ = (1/y² − 4/y + 6R)/x².
///
/// For x < 1/4 (where that form loses ~ε/x³) the series of −ln(1−x) = 2 artanh(u), u = x/(2−x),
/// whose first term cancels the −x exactly: R = w + T S(v), w = 1/(2−x), T = 2xw³, v = u²,
/// S(v) = Σ_k v^k/(2k+3); with v′ = 2T, T′ = 2w³(1 + 3xw), T″ = 12w⁴(1 + 2xw):
/// R′ = w² + T′S + 2T²S′, R″ = 2w³ + T″S + 6TT′S′ + 4T³S″ (every term positive; v ≤ 1/49, the
/// series by [`s_series`]).
fn bmcsl_g_derivatives(x: f64, iy: f64) -> (f64, f64, f64) {
    let (iy2, iy3) = (iy * iy, iy * iy * iy);
    let (c, c1, c2) = (iy + iy2, iy2 + 2.0 * iy3, 2.0 * iy3 + 6.0 * iy2 * iy2);
    let (r, r1, r2) = if x < 0.25 {
        let w = 1.0 / (2.0 - x);
        let (xw, w2) = (x * w, w * w);
        let (v, w3) = (xw * xw, w2 * w);
        let (s, s1, s2) = s_series(v);
        let t = 2.0 * x * w3;
        let t1 = 2.0 * w3 * (1.0 + 3.0 * xw);
        let t2 = 12.0 * w2 * w2 * (1.0 + 2.0 * xw);
        let r = w + t * s;
        (r, w2 + t1 * s + 2.0 * t * t * s1, 2.0 * w3 + t2 * s + 6.0 * t * t1 * s1 + 4.0 * t * t * t * s2)
    } else {
        let ix = 1.0 / x;
        let r = (-(1.0 - x).ln() - x) * ix * ix;
        (r, ix * (iy - 2.0 * r), ix * ix * (iy2 - 4.0 * iy + 6.0 * r))
    };
    (c - r, c1 - r1, c2 - r2)
}

/// Contact values for hard disks, spec §2.2 (Jenkins–Mancini form):
/// χ_ij = 1/(1−φ) + (9/16) φ/(1−φ)² (σ_iσ_j/σ_ij) M₁/M₂, M_k = Σ_l n_l σ_l^k, φ = (π/4)M₂.
/// One species: Henderson's (1 − 7φ/16)/(1−φ)².
#[derive(Debug, Clone, Copy, Default)]
pub struct JenkinsMancini;

impl ContactValue for JenkinsMancini {
    const DIMENSION: Dimension = Dimension::Two;
    fn chi<D: DualNum<Primitive = f64> + Copy>(&self, sigma: &[f64], n: &[D], chi: &mut [D]) {
        let m1 = moment(sigma, n, 1);
        let m2 = moment(sigma, n, 2);
        let phi = m2 * (std::f64::consts::PI / 4.0);
        let y = (-phi + 1.0).recip();
        let a = phi * y * y * (m1 / m2) * (9.0 / 16.0);
        pairwise(sigma, chi, |d_ij| y + a * d_ij);
    }

    /// The free energy whose virial pressure is that of these χ_ij (integral of (Z−1)/φ at fixed
    /// composition; docs/theory.md §2): βf^ex = −M₀ln(1−φ) + (M₁²/M₂) h(φ),
    /// h(φ) = ⅛ln(1−φ) + (9/8)φ/(1−φ). One species: βf^ex/n = −(7/8)ln(1−φ) + (9/8)φ/(1−φ).
    fn excess_free_energy<D: DualNum<Primitive = f64> + Copy>(&self, sigma: &[f64], n: &[D]) -> D {
        let [m0, m1, m2] = [0, 1, 2].map(|k| moment(sigma, n, k));
        let phi = m2 * (std::f64::consts::PI / 4.0);
        let one_m = -phi + 1.0;
        let h = one_m.ln() * 0.125 + phi / one_m * 1.125;
        -m0 * one_m.ln() + m1 * m1 / m2 * h
    }

    /// Hessian in (M₀, M₁, M₂) of βf^ex = −M₀ln(1−φ) + (M₁²/M₂)h(φ), φ = kM₂, k = π/4, with
    /// h′ = (8+φ)/(8(1−φ)²), h″ = (17+φ)/(8(1−φ)³) (docs/theory.md §2): F₀₂ = k/(1−φ), F₁₁ = 2h/M₂,
    /// F₁₂ = 2M₁(kh′/M₂ − h/M₂²), F₂₂ = M₀k²/(1−φ)² + M₁²(2h/M₂³ − 2kh′/M₂² + k²h″/M₂).
    fn moment_hessian(&self, moments: [f64; 4]) -> [[f64; 4]; 4] {
        Self::scaled_moment_hessian(moments, 1.0)
    }
}

impl JenkinsMancini {
    /// `scale` times [`ContactValue::moment_hessian`] (scale = 1 gives its bits).
    fn scaled_moment_hessian(moments: [f64; 4], scale: f64) -> [[f64; 4]; 4] {
        let [m0, m1, m2, _] = moments;
        let k = std::f64::consts::PI / 4.0;
        let phi = k * m2;
        let y = 1.0 - phi;
        let h = 0.125 * y.ln() + 1.125 * phi / y;
        let h1 = (8.0 + phi) / (8.0 * y * y);
        let h2 = (17.0 + phi) / (8.0 * y * y * y);
        let mut f = [[0.0; 4]; 4];
        let mut set = |a: usize, b: usize, v: f64| {
            f[a][b] = scale * v;
            f[b][a] = scale * v;
        };
        set(0, 2, k / y);
        set(1, 1, 2.0 * h / m2);
        set(1, 2, 2.0 * m1 * (k * h1 / m2 - h / (m2 * m2)));
        set(
            2,
            2,
            m0 * k * k / (y * y) + m1 * m1 * (2.0 * h / (m2 * m2 * m2) - 2.0 * k * h1 / (m2 * m2) + k * k * h2 / m2),
        );
        f
    }
}

/// M_k = Σ_l n_l σ_l^k.
fn moment<D: DualNum<Primitive = f64> + Copy>(sigma: &[f64], n: &[D], k: i32) -> D {
    n.iter().zip(sigma).fold(D::zero(), |acc, (&n_l, &s_l)| acc + n_l * s_l.powi(k))
}

/// Fills chi[i·s+j] = f(σ_iσ_j/σ_ij), σ_ij = (σ_i+σ_j)/2.
fn pairwise<D: Copy>(sigma: &[f64], chi: &mut [D], f: impl Fn(f64) -> D) {
    let s = sigma.len();
    for i in 0..s {
        for j in 0..s {
            chi[i * s + j] = f(2.0 * sigma[i] * sigma[j] / (sigma[i] + sigma[j]));
        }
    }
}

/// M_k = Σ_l n_l σ_l^k for k = 0…3, in plain f64 for s = S known at compile time (S = 0: any s).
#[inline(always)]
pub(crate) fn moments_sized<const S: usize>(sigma: &[f64], n: &[f64]) -> [f64; 4] {
    let s = sized::<S>(n.len());
    let mut m = [-0.0; 4]; // sums from −0 (the first addition folds away)
    for (&n_l, &s_l) in n[..s].iter().zip(&sigma[..s]) {
        let t = n_l * s_l;
        let t2 = t * s_l;
        m[0] += n_l;
        m[1] += t;
        m[2] += t2;
        m[3] += t2 * s_l;
    }
    m
}

/// The built-in contact values at fixed moments as polynomials in D_ij = σ_iσ_j/σ_ij (degree
/// d − 1; formulas at [`ContactModel::polynomials`]): χ_ij = Σ_k `chi[k]` D_ij^k,
/// ∂χ_ij/∂X_a = Σ_k `dchi_dx[a][k]` D_ij^k for the two moments X_a the model depends on, and
/// ∂X_a/∂n_l = `weight[a].0` σ_l^`weight[a].1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ContactPolynomials {
    pub chi: [f64; 3],
    pub dchi_dx: [[f64; 3]; 2],
    pub weight: [(f64, usize); 2],
}

impl ContactPolynomials {
    /// (χ, ∂χ/∂X₀, ∂χ/∂X₁) at D, by Horner, for the model of dimension `DIM` with the terms that
    /// vanish in its polynomials ([`ContactModel::polynomials`]) skipped: BMCSL (d = 3) quadratics
    /// with ∂χ/∂ξ₂ = D(c₁ + c₂D); Jenkins–Mancini (d = 2) linear with ∂χ/∂M₁ = c₁D (the same bits as
    /// the full Horner form: the skipped terms add or multiply exact zeros).
    #[inline(always)]
    fn at<const DIM: usize>(&self, d: f64) -> [f64; 3] {
        let (chi, [f0, f1]) = (&self.chi, &self.dchi_dx);
        if DIM == 3 {
            let p = |c: &[f64; 3]| (c[2] * d + c[1]) * d + c[0];
            [p(chi), p(f0), (f1[2] * d + f1[1]) * d]
        } else {
            [chi[1] * d + chi[0], f0[1] * d, f1[1] * d + f1[0]]
        }
    }
}

/// The 4 × 4 coefficients C_ab of σ_ij^d Σ_k c_k D_ij^k = Σ_ab σ_i^a C_ab σ_j^b (a, b ≤ d, k < d): with
/// σ_ij^d D_ij^k = 2^(k−d) (σ_i + σ_j)^(d−k) (σ_iσ_j)^k, C_ab = c_k binom(d−k, a−k)/2^(d−k) for
/// k = a + b − d in 0…d−1 (and 0 otherwise). Symmetric. Every pair table of the I_ijℓ system is of
/// this form (see `nonuniform.rs`).
pub(crate) fn pair_polynomial(d: usize, c: &[f64; 3]) -> [[f64; 4]; 4] {
    let mut out = [[0.0; 4]; 4];
    let mut set = |a: usize, b: usize, v: f64| {
        out[a][b] = v;
        out[b][a] = v;
    };
    if d == 3 {
        // k = 0: (σ_i + σ_j)³/8; k = 1: σ_iσ_j(σ_i + σ_j)²/4; k = 2: σ_i²σ_j²(σ_i + σ_j)/2.
        set(0, 3, c[0] / 8.0);
        set(1, 2, 3.0 * c[0] / 8.0);
        set(1, 3, c[1] / 4.0);
        set(2, 2, c[1] / 2.0);
        set(2, 3, c[2] / 2.0);
    } else {
        // k = 0: (σ_i + σ_j)²/4; k = 1: σ_iσ_j(σ_i + σ_j)/2.
        set(0, 2, c[0] / 4.0);
        set(1, 1, c[0] / 2.0);
        set(1, 2, c[1] / 2.0);
    }
    out
}

/// [`pairwise`] for three tables at once: `out[·][i·s+j] = f(σ_iσ_j/σ_ij)[·]`. D_ij is symmetric, so
/// for a compile-time s = S (unrolled) f is evaluated for i ≤ j only and written to both (i, j) and
/// (j, i); for a run-time s row by row over contiguous slices (every entry independent, so the
/// rows vectorise: at s = 10 the triangle measured +0.7k instructions per state).
#[inline(always)]
fn pairwise_sized<const S: usize>(sigma: &[f64], out: [&mut [f64]; 3], f: impl Fn(f64) -> [f64; 3]) {
    let s = sized::<S>(sigma.len());
    let sigma = &sigma[..s];
    let [o0, o1, o2] = out;
    let (o0, o1, o2) = (&mut o0[..s * s], &mut o1[..s * s], &mut o2[..s * s]);
    for (i, &s_i) in sigma.iter().enumerate() {
        if S == 0 {
            let range = i * s..(i + 1) * s;
            let (r0, r1, r2) = (&mut o0[range.clone()], &mut o1[range.clone()], &mut o2[range]);
            for j in 0..s {
                let s_j = sigma[j];
                let v = f(2.0 * s_i * s_j / (s_i + s_j));
                r0[j] = v[0];
                r1[j] = v[1];
                r2[j] = v[2];
            }
        } else {
            for j in i..s {
                let s_j = sigma[j];
                let [v0, v1, v2] = f(2.0 * s_i * s_j / (s_i + s_j));
                let (ij, ji) = (i * s + j, j * s + i);
                (o0[ij], o1[ij], o2[ij]) = (v0, v1, v2);
                if j != i {
                    (o0[ji], o1[ji], o2[ji]) = (v0, v1, v2);
                }
            }
        }
    }
}

/// The contact-value models offered (input key `contact_model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactModel {
    /// [`Bmcsl`], d = 3.
    Bmcsl,
    /// [`JenkinsMancini`], d = 2.
    JenkinsMancini,
}

impl ContactModel {
    /// BMCSL for d = 3, Jenkins–Mancini for d = 2.
    pub fn default_for(d: Dimension) -> Self {
        match d {
            Dimension::Three => Self::Bmcsl,
            Dimension::Two => Self::JenkinsMancini,
        }
    }

    /// The dimension the model is defined for.
    pub fn dimension(self) -> Dimension {
        match self {
            Self::Bmcsl => Bmcsl::DIMENSION,
            Self::JenkinsMancini => JenkinsMancini::DIMENSION,
        }
    }

    /// Input/output name of the model.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bmcsl => "bmcsl",
            Self::JenkinsMancini => "jenkins_mancini",
        }
    }

    pub(crate) fn check_dimension(self, d: Dimension) -> Result<(), InputError> {
        if self.dimension() == d {
            Ok(())
        } else {
            Err(InputError::ContactModelDimension {
                model: self.name().into(),
                model_dimension: self.dimension().get(),
                dimension: d.get(),
            })
        }
    }

    /// χ_ij, generic over dual numbers.
    pub fn chi<D: DualNum<Primitive = f64> + Copy>(self, sigma: &[f64], n: &[D], chi: &mut [D]) {
        match self {
            Self::Bmcsl => Bmcsl.chi(sigma, n, chi),
            Self::JenkinsMancini => JenkinsMancini.chi(sigma, n, chi),
        }
    }

    /// βf^ex of the model.
    pub fn excess_free_energy<D: DualNum<Primitive = f64> + Copy>(self, sigma: &[f64], n: &[D]) -> D {
        match self {
            Self::Bmcsl => Bmcsl.excess_free_energy(sigma, n),
            Self::JenkinsMancini => JenkinsMancini.excess_free_energy(sigma, n),
        }
    }

    /// The closed-form moment Hessian H_ab = ∂²(βf^ex)/∂M_a∂M_b of the model
    /// ([`ContactValue::moment_hessian`]).
    #[inline(always)]
    pub(crate) fn moment_hessian(self, moments: [f64; 4]) -> [[f64; 4]; 4] {
        match self {
            Self::Bmcsl => Bmcsl.moment_hessian(moments),
            Self::JenkinsMancini => JenkinsMancini.moment_hessian(moments),
        }
    }

    /// `scale` · H_ab of [`ContactModel::moment_hessian`], the factor folded into each entry (the
    /// I_ijℓ sources need (2/V_d) H: one product per entry instead of one per use).
    #[inline(always)]
    pub(crate) fn scaled_moment_hessian(self, moments: [f64; 4], scale: f64) -> [[f64; 4]; 4] {
        match self {
            Self::Bmcsl => Bmcsl::scaled_moment_hessian(moments, scale),
            Self::JenkinsMancini => JenkinsMancini::scaled_moment_hessian(moments, scale),
        }
    }

    /// ∂βμ_i^ex/∂n_ℓ = Σ_ab σ_i^a H_ab σ_ℓ^b from the model's closed-form moment Hessian, row-major
    /// into `out` (s²); allocation-free.
    pub fn chemical_potential_jacobian_into(self, sigma: &[f64], n: &[f64], out: &mut [f64]) {
        crate::with_size!(n.len(), S => self.chemical_potential_jacobian_sized::<S>(sigma, n, out))
    }

    /// [`ContactModel::chemical_potential_jacobian_into`] for s = S known at compile time (S = 0: any
    /// s): with w_ib = Σ_a σ_i^a H_ab, ∂βμ_i^ex/∂n_ℓ = Σ_b w_ib σ_ℓ^b (Horner in σ_ℓ).
    pub(crate) fn chemical_potential_jacobian_sized<const S: usize>(self, sigma: &[f64], n: &[f64], out: &mut [f64]) {
        let s = sized::<S>(n.len());
        let (sigma, n, out) = (&sigma[..s], &n[..s], &mut out[..s * s]);
        let powers = |x: f64| [1.0, x, x * x, x * x * x];
        let h = self.moment_hessian(moments_sized::<S>(sigma, n));
        for (i, &s_i) in sigma.iter().enumerate() {
            let p_i = powers(s_i);
            let w: [f64; 4] = std::array::from_fn(|b| p_i.iter().zip(&h).map(|(p, h_a)| p * h_a[b]).sum());
            for (o, &s_l) in out[i * s..(i + 1) * s].iter_mut().zip(sigma) {
                *o = ((w[3] * s_l + w[2]) * s_l + w[1]) * s_l + w[0];
            }
        }
    }

    /// The coefficients w_b = Σ_a σ_i^a H_ab (b = 0…3) of ∂βμ_i^ex/∂n_ℓ = Σ_b w_b σ_ℓ^b for a
    /// species of diameter `x = σ_i`, from the moment Hessian `h` of a built-in model in d = D
    /// dimensions. Both free energies are sums of products of moments M_a M_b (and M_a) with
    /// functions of φ, with every pair a + b ≥ d and a, b ≤ d (BMCSL: ξ₀, ξ₁ξ₂, ξ₂³ against ξ₃;
    /// Jenkins–Mancini: M₀, M₁² against M₂), so H_ab = 0 for a + b < d and for a or b > d
    /// ([`ContactValue::moment_hessian`]); those terms are skipped (w_b = 0 for b > d). Each w_b
    /// is evaluated by a scalar Horner scheme in x over its support a = d − b…d,
    /// w_b = x^(d−b) (H_(d−b)b + x (H_(d−b+1)b + … + x H_db)), then the power x^(d−b).
    #[inline(always)]
    pub(crate) fn chemical_potential_coefficients<const D: usize>(h: &[[f64; 4]; 4], x: f64) -> [f64; 4] {
        let p = [1.0, x, x * x, x * x * x];
        std::array::from_fn(|b| {
            if b > D {
                return 0.0;
            }
            let horner = (D - b..D).rev().fold(h[D][b], |acc, a| acc * x + h[a][b]);
            if b == D { horner } else { horner * p[D - b] }
        })
    }

    /// χ_ij, ∂χ_ij/∂X_a and w_a(σ_l) = ∂X_a/∂n_l of the built-in models as polynomials in
    /// D_ij = σ_iσ_j/σ_ij at the moments M_k = Σ_l n_l σ_l^k (symmetric in ij):
    ///
    /// BMCSL (spec §2.1), X = (φ, ξ₂), w = (π/6)(σ_l³, σ_l²), y = 1/(1−φ), z = ξ₂D_ij:
    /// χ_ij = y + (3/2)zy² + (1/2)z²y³, ∂χ_ij/∂φ = y²(1 + 3zy + (3/2)(zy)²),
    /// ∂χ_ij/∂ξ₂ = D_ij y²(3/2 + zy).
    ///
    /// Jenkins–Mancini (spec §2.2), X = (M₁, M₂), w = (σ_l, σ_l²), φ = kM₂, k = π/4, y = 1/(1−φ):
    /// χ_ij = y + (9/16)φy²(M₁/M₂)D_ij, ∂χ_ij/∂M₁ = (9/16)ky²D_ij,
    /// ∂χ_ij/∂M₂ = ky² + (9/8)k²M₁y³D_ij.
    pub(crate) fn polynomials(self, m: [f64; 4]) -> ContactPolynomials {
        match self {
            Self::Bmcsl => {
                const C: f64 = std::f64::consts::PI / 6.0;
                let (phi, xi2) = (C * m[3], C * m[2]);
                let y = 1.0 / (1.0 - phi);
                let (y2, y3) = (y * y, y * y * y);
                ContactPolynomials {
                    chi: [y, 1.5 * xi2 * y2, 0.5 * xi2 * xi2 * y3],
                    dchi_dx: [[y2, 3.0 * xi2 * y3, 1.5 * xi2 * xi2 * y3 * y], [0.0, 1.5 * y2, xi2 * y3]],
                    weight: [(C, 3), (C, 2)],
                }
            }
            Self::JenkinsMancini => {
                const K: f64 = std::f64::consts::PI / 4.0;
                let phi = K * m[2];
                let y = 1.0 / (1.0 - phi);
                let y2 = y * y;
                ContactPolynomials {
                    chi: [y, 9.0 / 16.0 * phi * y2 * (m[1] / m[2]), 0.0],
                    dchi_dx: [[0.0, 9.0 / 16.0 * K * y2, 0.0], [K * y2, 9.0 / 8.0 * K * K * m[1] * y2 * y, 0.0]],
                    weight: [(1.0, 1), (1.0, 2)],
                }
            }
        }
    }

    /// χ_ij and ∂χ_ij/∂n_k (allocating; see [`ContactValues::update`] for the reusable form).
    pub fn evaluate(self, sigma: &[f64], n: &[f64]) -> ContactValues {
        let mut cv = ContactValues::new(n.len());
        cv.update(self, sigma, n);
        cv
    }
}

/// χ_ij and ∂χ_ij/∂n_k at one state, with the scratch space to recompute them without allocating.
///
/// For the built-in models ([`ContactValues::update`]) χ_ij depends on the densities only through
/// two moments X_a = Σ_k n_k w_a(σ_k), so ∂χ_ij/∂n_k = Σ_a (∂χ_ij/∂X_a) w_a(σ_k) is a rank-2 form
/// ([`ContactValues::moment_factors`]). The public [`ContactValues::update`] also expands it into
/// the full s³ table; the closure's own update ([`crate::pair::Pairs::update`]) keeps the factors
/// only, and then the table accessors ([`ContactValues::dchi_table`]) return `None`
/// ([`ContactValues::dchi`] is computed from the factors).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactValues {
    s: usize,
    chi: Vec<f64>,
    /// ∂χ_ij/∂n_k at `[(k*s + i)*s + j]`.
    dchi: Vec<f64>,
    /// ∂χ_ij/∂X_a, `[a]` row-major s × s.
    dchi_dx: [Vec<f64>; 2],
    /// w_a(σ_k) = ∂X_a/∂n_k, `[a]` over k.
    weight: [Vec<f64>; 2],
    /// (c_a, k_a) of the monomials w_a(σ) = c_a σ^{k_a}.
    monomial: [(f64, usize); 2],
    /// The moments M_k = Σ_l n_l σ_l^k (k = 0…3) of the last factored update.
    moments: [f64; 4],
    /// Whether `dchi_dx`/`weight` describe the current ∂χ (not after [`ContactValues::update_dual`]).
    factored: bool,
    /// Whether `dchi` holds the current ∂χ (not after the crate-internal factored-only update).
    tabulated: bool,
    n_dual: Vec<Dual64>,
    out: Vec<Dual64>,
}

/// The rank-2 form ∂χ_ij/∂n_k = Σ_{a=0,1} `dchi_dx[a][i*s + j]` · `weight[a][k]` of the built-in
/// contact values (see [`ContactValues::moment_factors`]).
#[derive(Debug, Clone, Copy)]
pub struct MomentFactors<'a> {
    /// ∂χ_ij/∂X_a, row-major s × s, for the two moments X_a.
    pub dchi_dx: [&'a [f64]; 2],
    /// ∂X_a/∂n_k over k.
    pub weight: [&'a [f64]; 2],
    /// (c_a, k_a) with w_a(σ) = c_a σ^{k_a}: `weight[a][k]` = c_a σ_k^{k_a} (k_a ≤ 3).
    pub monomial: [(f64, usize); 2],
    /// The moments M_k = Σ_l n_l σ_l^k (k = 0…3) the contact values were evaluated at.
    pub moments: [f64; 4],
}

impl ContactValues {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        let zero = Dual64::from_re(0.0);
        Self {
            s,
            chi: vec![0.0; s * s],
            dchi: vec![0.0; s * s * s],
            dchi_dx: [vec![0.0; s * s], vec![0.0; s * s]],
            weight: [vec![0.0; s], vec![0.0; s]],
            monomial: [(0.0, 0); 2],
            moments: [0.0; 4],
            factored: false,
            tabulated: false,
            n_dual: vec![zero; s],
            out: vec![zero; s * s],
        }
    }

    /// Evaluates χ_ij and the exact ∂χ_ij/∂n_k of a built-in model by the closed-form chain rule
    /// through its two moments (formulas at [`ContactModel::polynomials`]): the rank-2 factors
    /// and, unlike the closure's internal update, the full table ∂χ_ij/∂n_k = Σ_a ∂χ_ij/∂X_a w_a(σ_k).
    pub fn update(&mut self, model: ContactModel, sigma: &[f64], n: &[f64]) {
        crate::with_size!(self.s, S => {
            self.update_sized::<S>(model, sigma, n);
            self.expand_factors::<S>();
        })
    }

    /// χ_ij and the rank-2 factors of ∂χ_ij/∂n_k only ([`ContactValues::update`] without the s³
    /// table: every consumer in the closure sums through [`ContactValues::moment_factors`]), for
    /// s = S known at compile time (S = 0: any s).
    pub(crate) fn update_sized<const S: usize>(&mut self, model: ContactModel, sigma: &[f64], n: &[f64]) {
        let s = sized::<S>(self.s);
        self.update_moments::<S>(model, &sigma[..s], &n[..s]);
        self.tabulated = false;
    }

    /// χ_ij, ∂χ_ij/∂X_a and w_a(σ_k) of the built-in models from their polynomials in D_ij
    /// ([`ContactModel::polynomials`]), row by row.
    #[inline(always)]
    fn update_moments<const S: usize>(&mut self, model: ContactModel, sigma: &[f64], n: &[f64]) {
        let s = sized::<S>(self.s);
        self.moments = moments_sized::<S>(sigma, n);
        let poly = model.polynomials(self.moments);
        self.monomial = poly.weight;
        // The polynomial degrees and the exponents k_a of each model's weights (see
        // `ContactModel::polynomials`) at compile time.
        let [fa, fb] = &mut self.dchi_dx;
        let out = [&mut self.chi[..s * s], &mut fa[..s * s], &mut fb[..s * s]];
        match model {
            ContactModel::Bmcsl => {
                pairwise_sized::<S>(sigma, out, |d_ij| poly.at::<3>(d_ij));
                self.fill_weights::<S, 3, 2>(sigma);
            }
            ContactModel::JenkinsMancini => {
                pairwise_sized::<S>(sigma, out, |d_ij| poly.at::<2>(d_ij));
                self.fill_weights::<S, 1, 2>(sigma);
            }
        }
        self.factored = true;
    }

    /// w_a(σ_k) = c_a σ_k^{k_a} from `self.monomial`, whose exponents are (K0, K1).
    #[inline(always)]
    fn fill_weights<const S: usize, const K0: usize, const K1: usize>(&mut self, sigma: &[f64]) {
        let s = sized::<S>(self.s);
        let [(ca, ka), (cb, kb)] = self.monomial;
        debug_assert_eq!((ka, kb), (K0, K1));
        let [wa, wb] = &mut self.weight;
        for ((wa, wb), &x) in wa[..s].iter_mut().zip(&mut wb[..s]).zip(&sigma[..s]) {
            let p = [1.0, x, x * x, x * x * x];
            *wa = ca * p[K0];
            *wb = cb * p[K1];
        }
    }

    /// ∂χ_ij/∂n_k = Σ_a ∂χ_ij/∂X_a · w_a(σ_k) into the full table, one s × s block per k.
    #[inline(always)]
    fn expand_factors<const S: usize>(&mut self) {
        let s = sized::<S>(self.s);
        let (fa, fb) = (&self.dchi_dx[0][..s * s], &self.dchi_dx[1][..s * s]);
        let (wa, wb) = (&self.weight[0][..s], &self.weight[1][..s]);
        for ((block, &a), &b) in self.dchi[..s * s * s].chunks_exact_mut(s * s).zip(wa).zip(wb) {
            for ((d, x), y) in block.iter_mut().zip(fa).zip(fb) {
                *d = x * a + y * b;
            }
        }
        self.tabulated = true;
    }

    /// Evaluates χ_ij and the exact ∂χ_ij/∂n_k of any [`ContactValue`] model by forward-mode dual
    /// numbers, one pass per k (the route for models without a closed-form derivative; afterwards
    /// [`ContactValues::moment_factors`] is `None`).
    pub fn update_dual<M: ContactValue>(&mut self, model: &M, sigma: &[f64], n: &[f64]) {
        let s = self.s;
        for (d, &v) in self.n_dual.iter_mut().zip(n) {
            *d = Dual64::from_re(v);
        }
        for k in 0..s {
            self.n_dual[k].eps = 1.0;
            model.chi(sigma, &self.n_dual, &mut self.out);
            self.n_dual[k].eps = 0.0;
            for (ij, c) in self.out.iter().enumerate() {
                self.chi[ij] = c.re;
                self.dchi[k * s * s + ij] = c.eps;
            }
        }
        self.factored = false;
        self.tabulated = true;
    }

    /// χ_ij.
    #[inline]
    pub fn chi(&self, i: usize, j: usize) -> f64 {
        self.chi[i * self.s + j]
    }

    /// All χ_ij, row-major.
    #[inline]
    pub fn chi_values(&self) -> &[f64] {
        &self.chi
    }

    /// ∂χ_ij/∂n_k at constant n_{l≠k}: from the table, or, when only the factors are held, as
    /// Σ_a ∂χ_ij/∂X_a · w_a(σ_k) (the expression the table is expanded with, so the same bits).
    #[inline]
    pub fn dchi(&self, i: usize, j: usize, k: usize) -> f64 {
        let ij = i * self.s + j;
        if self.tabulated {
            self.dchi[k * self.s * self.s + ij]
        } else {
            self.dchi_dx[0][ij] * self.weight[0][k] + self.dchi_dx[1][ij] * self.weight[1][k]
        }
    }

    /// The whole table ∂χ_ij/∂n_k, at `[(k*s + i)*s + j]`; `None` when only the rank-2 factors are
    /// held (after the closure's internal update, see [`ContactValues`]).
    #[inline]
    pub fn dchi_table(&self) -> Option<&[f64]> {
        self.tabulated.then_some(&self.dchi[..])
    }

    /// ∂χ_ij/∂n_k for fixed k, row i: the s values over j (contiguous), read from the table. For the
    /// table routes of the closure, which run only when [`ContactValues::moment_factors`] is `None`
    /// (after [`ContactValues::update_dual`]), where the table is current; callers outside the crate
    /// use [`ContactValues::dchi_table`] or [`ContactValues::dchi`].
    #[inline]
    pub(crate) fn dchi_row(&self, k: usize, i: usize) -> &[f64] {
        let start = (k * self.s + i) * self.s;
        &self.dchi[start..start + self.s]
    }

    /// The whole table ∂χ_ij/∂n_k, at `[(k*s + i)*s + j]`, under the condition of
    /// [`ContactValues::dchi_row`].
    #[inline]
    pub(crate) fn dchi_values(&self) -> &[f64] {
        &self.dchi
    }

    /// The rank-2 form of ∂χ_ij/∂n_k after [`ContactValues::update`] (`None` after
    /// [`ContactValues::update_dual`]): sums Σ_k c_k ∂χ_ij/∂n_k then cost O(s²) instead of O(s³).
    #[inline]
    pub fn moment_factors(&self) -> Option<MomentFactors<'_>> {
        self.factored.then(|| MomentFactors {
            dchi_dx: [&self.dchi_dx[0], &self.dchi_dx[1]],
            weight: [&self.weight[0], &self.weight[1]],
            monomial: self.monomial,
            moments: self.moments,
        })
    }

    /// χ as a matrix of rows.
    pub fn rows(&self) -> Vec<Vec<f64>> {
        self.chi.chunks(self.s).map(<[f64]>::to_vec).collect()
    }
}

/// ∂βμ_i^ex/∂n_l = ∂²(βf^ex)/∂n_i∂n_l of a model's free energy, exact by hyper-dual numbers, with its
/// scratch space.
#[derive(Debug, Clone)]
pub struct ChemicalPotentialJacobian {
    s: usize,
    /// Row-major s × s.
    pub values: Vec<f64>,
    h: Vec<HyperDual64>,
}

impl ChemicalPotentialJacobian {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        Self { s, values: vec![0.0; s * s], h: vec![HyperDual64::from_re(0.0); s] }
    }

    /// Evaluates the Jacobian at densities `n`.
    pub fn update(&mut self, model: ContactModel, sigma: &[f64], n: &[f64]) {
        let s = self.s;
        for (h, &v) in self.h.iter_mut().zip(n) {
            *h = HyperDual64::from_re(v);
        }
        for i in 0..s {
            for l in i..s {
                self.h[i].eps1 = 1.0;
                self.h[l].eps2 = 1.0;
                let f = model.excess_free_energy(sigma, &self.h);
                self.h[i].eps1 = 0.0;
                self.h[l].eps2 = 0.0;
                self.values[i * s + l] = f.eps1eps2;
                self.values[l * s + i] = f.eps1eps2;
            }
        }
    }
}

impl ContactModel {
    /// ∂βμ_i^ex/∂n_l by hyper-dual differentiation of the free energy itself (allocating; the
    /// reference for [`ContactModel::chemical_potential_jacobian_into`]).
    pub fn chemical_potential_jacobian(self, sigma: &[f64], n: &[f64]) -> Vec<f64> {
        let mut j = ChemicalPotentialJacobian::new(n.len());
        j.update(self, sigma, n);
        j.values
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_species_limits() {
        for phi in [0.001, 0.1, 0.3, 0.5] {
            let n3 = phi / (std::f64::consts::PI / 6.0);
            let cv = ContactModel::Bmcsl.evaluate(&[1.0], &[n3]);
            let cs = (1.0 - phi / 2.0) / (1.0 - phi).powi(3);
            assert!((cv.chi(0, 0) / cs - 1.0).abs() < 1e-15);
            let n2 = phi / (std::f64::consts::PI / 4.0);
            let cv = ContactModel::JenkinsMancini.evaluate(&[1.0], &[n2]);
            let h = (1.0 - 7.0 * phi / 16.0) / (1.0 - phi).powi(2);
            assert!((cv.chi(0, 0) / h - 1.0).abs() < 1e-15);
        }
    }

    /// The dual-number derivative equals the analytic BMCSL derivative of spec §2.1.
    #[test]
    fn bmcsl_derivative_matches_analytic_form() {
        let sigma = [1.0, 1.7, 2.3];
        let n = [0.05, 0.03, 0.01];
        let cv = ContactModel::Bmcsl.evaluate(&sigma, &n);
        let c = std::f64::consts::PI / 6.0;
        let xi2: f64 = c * n.iter().zip(&sigma).map(|(n, s)| n * s * s).sum::<f64>();
        let phi: f64 = c * n.iter().zip(&sigma).map(|(n, s)| n * s * s * s).sum::<f64>();
        let y = 1.0 - phi;
        for i in 0..3 {
            for j in 0..3 {
                let dij = 2.0 * sigma[i] * sigma[j] / (sigma[i] + sigma[j]);
                for k in 0..3 {
                    let (p_k, x_k) = (c * sigma[k].powi(3), c * sigma[k].powi(2));
                    let exact = p_k / y.powi(2)
                        + 1.5 * dij * (x_k / y.powi(2) + 2.0 * xi2 * p_k / y.powi(3))
                        + 0.5 * dij * dij * (2.0 * xi2 * x_k / y.powi(3) + 3.0 * xi2 * xi2 * p_k / y.powi(4));
                    assert!((cv.dchi(i, j, k) / exact - 1.0).abs() < 1e-14);
                }
            }
        }
    }

    /// The closed-form chain rule of [`ContactValues::update`] (χ_ij and ∂χ_ij/∂n_k through the two
    /// moments) equals forward-mode dual differentiation of [`ContactValue::chi`], for both models,
    /// s = 1…7 (every size-specialised kernel and the generic one), dilute and dense states; the
    /// rank-2 factors reproduce the table.
    #[test]
    fn closed_form_derivatives_match_dual_numbers() {
        let sigma_all = [1.0, 1.7, 2.3, 0.8, 1.2, 3.1, 0.6];
        let base_all = [0.05, 0.03, 0.01, 0.08, 0.02, 0.004, 0.1];
        for s in 1..=7 {
            let sigma = &sigma_all[..s];
            for model in [ContactModel::Bmcsl, ContactModel::JenkinsMancini] {
                let (c, p) = match model {
                    ContactModel::Bmcsl => (std::f64::consts::PI / 6.0, 3),
                    ContactModel::JenkinsMancini => (std::f64::consts::PI / 4.0, 2),
                };
                let phi0: f64 = c * base_all[..s].iter().zip(sigma).map(|(n, x)| n * x.powi(p)).sum::<f64>();
                for phi in [1e-6, 0.05, 0.3, 0.6] {
                    let n: Vec<f64> = base_all[..s].iter().map(|x| x * phi / phi0).collect();
                    let fast = model.evaluate(sigma, &n);
                    let mut dual = ContactValues::new(s);
                    match model {
                        ContactModel::Bmcsl => dual.update_dual(&Bmcsl, sigma, &n),
                        ContactModel::JenkinsMancini => dual.update_dual(&JenkinsMancini, sigma, &n),
                    }
                    assert!(dual.moment_factors().is_none());
                    for (a, b) in fast.chi_values().iter().zip(dual.chi_values()) {
                        assert!((a - b).abs() <= 1e-15 * b.abs(), "{model:?} s={s} φ={phi}: χ {a} vs {b}");
                    }
                    let big = dual.dchi_values().iter().fold(0.0f64, |m, x| m.max(x.abs()));
                    for (a, b) in fast.dchi_values().iter().zip(dual.dchi_values()) {
                        assert!((a - b).abs() <= 1e-13 * big, "{model:?} s={s} φ={phi}: ∂χ {a} vs {b}");
                    }
                    let f = fast.moment_factors().expect("built-in models are factored");
                    for k in 0..s {
                        for ij in 0..s * s {
                            let v = f.dchi_dx[0][ij] * f.weight[0][k] + f.dchi_dx[1][ij] * f.weight[1][k];
                            assert_eq!(v, fast.dchi(ij / s, ij % s, k));
                        }
                    }
                }
            }
        }
    }

    /// The monomial coefficients of [`pair_polynomial`] reproduce σ_ij^d Σ_k c_k D_ij^k.
    #[test]
    fn pair_polynomial_reproduces_pair_tables() {
        let c = [0.7, -1.3, 2.9];
        for d in [2, 3] {
            let coef = pair_polynomial(d, &c);
            for (si, sj) in [(1.0, 1.0), (1.0, 2.5), (0.3, 1.7)] {
                let (s_ij, d_ij) = (0.5 * (si + sj), si * sj / (0.5 * (si + sj)));
                let direct = s_ij.powi(d as i32) * (0..d).map(|k| c[k] * d_ij.powi(k as i32)).sum::<f64>();
                let poly: f64 = (0..4)
                    .flat_map(|a| (0..4).map(move |b| (a, b)))
                    .map(|(a, b)| f64::powi(si, a as i32) * coef[a][b] * f64::powi(sj, b as i32))
                    .sum();
                assert!((poly - direct).abs() <= 1e-14 * direct.abs(), "d={d}: {poly} vs {direct}");
            }
        }
    }

    /// The plain-f64 (G, G′, G″) of the BMCSL free energy equal dual-number differentiation of
    /// `bmcsl_g`, on both sides of the series/closed-form switch.
    #[test]
    fn bmcsl_g_derivatives_match_dual_numbers() {
        // The series to 80 terms (converged for x < 1/4 in all three; bmcsl_g itself truncates
        // G″ at ~1e-11 relative for small x, where the Hessian suppresses it by ξ₂³).
        fn long_series<D: DualNum<Primitive = f64> + Copy>(x: D) -> D {
            (0..80).rev().fold(D::zero(), |acc, k| acc * x + (k as f64 + 2.0 - 1.0 / (k as f64 + 2.0)))
        }
        for x in [1e-8, 1e-3, 0.05, 0.2, 0.2499999, 0.25, 0.3, 0.5, 0.7] {
            let reference = if x < 0.25 { long_series } else { bmcsl_g };
            let (g, g1, g2) = num_dual::second_derivative(reference, x);
            let (h, h1, h2) = bmcsl_g_derivatives(x, 1.0 / (1.0 - x));
            for (a, b) in [(h, g), (h1, g1), (h2, g2)] {
                assert!((a - b).abs() <= 1e-13 * b.abs(), "x={x}: {a} vs {b}");
            }
        }
    }

    /// The closed-form moment Hessians equal hyper-dual differentiation of the free energies
    /// (d = 2 and 3; small φ, where the BMCSL series matters, and dense states).
    #[test]
    fn closed_form_chemical_potential_jacobian_matches_hyper_duals() {
        let sigma = [1.0, 1.7, 2.3, 0.8];
        for scale in [1e-5, 1e-2, 0.2, 0.5] {
            for model in [ContactModel::Bmcsl, ContactModel::JenkinsMancini] {
                let base = [0.05, 0.03, 0.01, 0.08];
                let c = match model {
                    ContactModel::Bmcsl => {
                        std::f64::consts::PI / 6.0 * base.iter().zip(&sigma).map(|(n, s)| n * s * s * s).sum::<f64>()
                    }
                    ContactModel::JenkinsMancini => {
                        std::f64::consts::PI / 4.0 * base.iter().zip(&sigma).map(|(n, s)| n * s * s).sum::<f64>()
                    }
                };
                let n: Vec<f64> = base.iter().map(|x| x * scale / c).collect();
                // The zero pattern `chemical_potential_coefficients` skips: H_ab = 0 for a + b < d
                // and for a or b > d.
                let d = model.dimension().get();
                let h = model.moment_hessian(moments_sized::<0>(&sigma, &n));
                for (a, b) in (0..4).flat_map(|a| (0..4).map(move |b| (a, b))) {
                    if a + b < d || a.max(b) > d {
                        assert_eq!(h[a][b], 0.0, "{model:?}: H_{a}{b}");
                    }
                }
                let reference = model.chemical_potential_jacobian(&sigma, &n);
                let mut fast = vec![0.0; 16];
                model.chemical_potential_jacobian_into(&sigma, &n, &mut fast);
                let big = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                for (a, b) in fast.iter().zip(&reference) {
                    assert!((a - b).abs() <= 1e-13 * big, "{model:?} phi={scale}: {a} vs {b}");
                }
            }
        }
    }
}
