//! Homogeneous cooling state in the leading Sonine (Maxwellian) approximation, spec §3:
//! the temperature ratios γ_i = T_i/T from ζ_1 = … = ζ_s with Σ_i x_i γ_i = 1, and ζ⁽⁰⁾.
//!
//! Solver. The partial cooling rates are homogeneous of degree ½ in the T_i (ζ_ij ∝ w_ij, while
//! t_ij is scale-free), so the s − 1 equations ζ_k = ζ_r (r = the most abundant species) fix the
//! ratios only; the normalisation Σ x_i γ_i = 1 is applied at the end. The unknowns are
//! u_k = ln(γ_k/γ_r), which keeps every temperature positive; the iterate is held as the ratios
//! e^{u_k} and updated multiplicatively, so that no exp/ln is taken per evaluation. Everything in
//! the rates that does not depend on the temperatures (σ, n, χ, ε) is folded once per state into three
//! coefficients per pair ([`RateCoef`]); an evaluation is then one pass over the pairs for the rates,
//! the residual scales and (when the next Newton step needs it) the Jacobian, in kernels specialised
//! on s (`with_size!`). For s = 2 the problem has one unknown and is solved in scalars ([`Binary`]),
//! without any matrix, with the exact first three derivatives (Householder's order-4 step). Methods,
//! in order:
//! 1. damped Newton with the exact Jacobian (for s = 2 with Householder's corrections; backtracking
//!    on the scaled residual, steps ≤ 2 in u). It
//!    stops at the first iterate within tolerance once the linear model predicts that the next step
//!    would move u by less than [`SETTLED_STEP`]; otherwise one polishing step follows (for s > 2 with
//!    the last factorisation), kept only if it reduces the residual;
//! 2. for s = 2, bracketing (sign change of ζ_1 − ζ_2 in ln(T_2/T_1) is guaranteed, regula falsi);
//! 3. for any s, continuation in α from the elastic state (γ_i = 1 at α = 1), Newton at each step.
//!
//! Tolerance: every residual ζ_k − ζ_r is measured against the size of the terms that make up ζ_k
//! (at least the collision frequency ν_k = (2B/d) Σ_j n_j χ_kj σ_kj^(d−1) w_kj of the species
//! involved) — relative, unit-free, and above round-off even for extreme mass or size ratios. The
//! reported residual is that of an evaluation at the returned temperatures, or, for s = 2, a bound
//! of it by Taylor's theorem where the last step is not evaluated ([`BinaryRates::final_step`]).
//!
//! ζ⁽⁰⁾ and the pair sums of its density derivatives come from one pass over unordered pairs at the
//! solution ([`CoolingTables`], kept in [`Thermal`]).
//!
//! Density derivatives ([`HcsDerivatives`]): the implicit-function theorem on the same equations,
//! reduced with the homogeneity of the rates to the (s − 1) × (s − 1) Newton matrix: the solver's
//! at its last iterate, rescaled to the solution by the same homogeneity (the scalar F′ for s = 2,
//! [`Thermal::slope`]; for s > 2 from the Jacobian of the last evaluation, [`Thermal::newton`]),
//! with ∂χ_ij/∂n_k through the two-moment form of the contact values (O(s²) instead of O(s³)).

use crate::error::Error;
use crate::linalg::{Lu, Lu2, Mat, all_finite_short, sized};
use crate::pair::{Pairs, Thermal, first_max};
use serde::Serialize;
use std::fmt;

/// Options of the HCS solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Largest accepted max_k |ζ_k − ζ_r| / max(ν_k, ν_r).
    pub tolerance: f64,
    /// Newton iterations per solve.
    pub max_iterations: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self { tolerance: 1e-12, max_iterations: 100 }
    }
}

/// How the temperature ratios were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverMethod {
    /// No equation to solve (s = 1, or every α_ij = 1): γ_i = 1 exactly.
    Exact,
    /// Damped Newton.
    Newton,
    /// Bracketing (s = 2 fallback).
    Bracketing,
    /// Continuation from the elastic state.
    Continuation,
}

/// Convergence report of the HCS solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolverReport {
    /// The method that produced the result (the last one tried if none converged).
    pub method: SolverMethod,
    /// Total iterations over all methods tried.
    pub iterations: usize,
    /// Final scaled residual max_k |ζ_k − ζ_r| / max(ν_k, ν_r) (or a rigorous bound of it, see the
    /// module documentation).
    pub residual: f64,
    /// Whether the residual met the tolerance.
    pub converged: bool,
}

impl fmt::Display for SolverReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "method {:?}, {} iterations, scaled residual {:.3e}, converged: {}",
            self.method, self.iterations, self.residual, self.converged
        )
    }
}

/// The homogeneous cooling state of one state point.
#[derive(Debug, Clone, PartialEq)]
pub struct Hcs {
    /// γ_i = T_i/T, with Σ_i x_i γ_i = 1.
    pub gamma: Vec<f64>,
    /// T_i = γ_i T.
    pub t_i: Vec<f64>,
    /// ζ⁽⁰⁾, equal to every ζ_i at the solution (evaluated by [`cooling_rate`]).
    pub zeta0: f64,
    /// Solver report.
    pub report: SolverReport,
}

impl Hcs {
    fn with_species(s: usize) -> Self {
        let report = SolverReport { method: SolverMethod::Exact, iterations: 0, residual: 0.0, converged: true };
        Self { gamma: vec![1.0; s], t_i: vec![0.0; s], zeta0: 0.0, report }
    }
}

/// The per-state coefficients of one ordered pair (i, j) of the partial cooling rates (spec §3.1):
/// with c_ij = (2B/d) σ_ij^(d−1) n_j χ_ij,
/// ζ_ij = c ε_ij w_ij [2 − ε_ij(1 + t_ij)] = w (P − Q t), and the scale of its terms (collision
/// frequency c w and the two parts of ζ_ij) c w [1 + ε(2 + ε(1 + t))] = w (R + Q t), where
/// P = c ε(2 − ε), Q = c ε², R = c (1 + ε)². The scale is what the residual is measured against, so
/// that it sits above its own round-off floor even when t_ij is extreme.
#[derive(Debug, Clone, Copy, Default)]
struct RateCoef {
    p: f64,
    q: f64,
    r: f64,
}

impl RateCoef {
    /// From `k` = 2B/d, σ_ij^(d−1), n_j χ_ij and ε_ij.
    #[inline(always)]
    fn new(k: f64, sigma_dm1: f64, nchi: f64, eps: f64) -> Self {
        let c = k * sigma_dm1 * nchi;
        let ce = c * eps;
        let e1 = 1.0 + eps;
        Self { p: ce * (2.0 - eps), q: ce * eps, r: c * e1 * e1 }
    }

    /// The coefficients of a self pair with its t_ii = 1 folded in, (P′, Q′, R′) = (P − Q, 0, R + Q):
    /// ζ_ii = w_ii P′ and its scale w_ii R′, the w(P − Qt), w(R + Qt) of [`RateCoef::terms`] at t = 1
    /// (used by the unordered kernel only, [`rates_unordered`]).
    #[inline(always)]
    fn with_unit_t(self) -> Self {
        Self { p: self.p - self.q, q: 0.0, r: self.r + self.q }
    }

    /// (ζ_ij, scale of ζ_ij, wQt) at w = w_ij and t = t_ij; wQt is the part of the Jacobian carried
    /// by t_ij (see [`rates_kernel`]). Evaluated as w(P − Qt), w(R + Qt), w·Qt (one product fewer
    /// where wQt is not used).
    #[inline(always)]
    fn terms(self, w: f64, t: f64) -> (f64, f64, f64) {
        let qt = self.q * t;
        (w * (self.p - qt), w * (self.r + qt), w * qt)
    }

    /// (ζ_ij, wR, wQt): [`RateCoef::terms`] with the scale split as wR + wQt, for kernels that sum
    /// the t-parts wQt once per row for both the scale and the Jacobian diagonal.
    #[inline(always)]
    fn parts(self, w: f64, t: f64) -> (f64, f64, f64) {
        let wqt = w * self.q * t;
        (w * self.p - wqt, w * self.r, wqt)
    }
}

/// [`RateCoef`] of every ordered pair (row-major), once per state, with the species taken in the
/// cyclic order that starts at species `r`: position a holds species (r + a) mod s (`r` = 0: the
/// natural order). The solver for s > 2 puts its reference species first this way, so that every
/// index of the reduced equations (k ≠ r) is known at compile time ([`HcsSolver::newton_general`]).
/// For the unordered kernel ([`unordered`]) the self pairs with t_ii = 1 folded in
/// ([`RateCoef::with_unit_t`]; the row kernel evaluates them as any pair, where the fold measured slower).
#[inline(always)]
fn rate_coefficients<const S: usize>(p: &Pairs, r: usize, coef: &mut [RateCoef]) {
    let s = sized::<S>(p.s);
    let k = 2.0 * p.c.b / p.c.d;
    // Every table cut to s² once, so that the rows below need no length checks of their own.
    let (n, coef) = (&p.n[..s], &mut coef[..s * s]);
    let (chi, sigma_dm1, eps) = (&p.chi[..s * s], &p.sigma_dm1[..s * s], &p.eps[..s * s]);
    for a in 0..s {
        let i = rotated(s, r, a);
        let range = i * s..(i + 1) * s;
        let (chi, sigma_dm1, eps) = (&chi[range.clone()], &sigma_dm1[range.clone()], &eps[range]);
        for (b, c) in coef[a * s..(a + 1) * s].iter_mut().enumerate() {
            let j = rotated(s, r, b);
            *c = RateCoef::new(k, sigma_dm1[j], n[j] * chi[j], eps[j]);
        }
        if unordered::<S>(s) {
            coef[a * s + a] = coef[a * s + a].with_unit_t();
        }
    }
}

/// The species at position a of the cyclic order that starts at `r` (< s): (r + a) mod s.
#[inline(always)]
fn rotated(s: usize, r: usize, a: usize) -> usize {
    let i = r + a;
    if i >= s { i - s } else { i }
}

/// Whether [`rates_kernel`] runs over unordered pairs (s ≤ 3) rather than rows.
#[inline(always)]
const fn unordered<const S: usize>(s: usize) -> bool {
    sized::<S>(s) <= 3
}

/// Partial cooling rates ζ_i = Σ_j ζ_ij (spec §3.1) at σ_i = 2s_i = 2T_i/m_i (`s2`; `u_i` = 1/σ_i), with
/// w_ij = √(2(s_i + s_j)) = √(σ_i + σ_j) and t_ij = s_j/s_i = σ_j/σ_i, and the scales
/// ν_i = Σ_j (scale of ζ_ij) of [`RateCoef`]; with `JAC` also the exact Jacobian ∂ζ_i/∂ln T_l
/// (row-major), in the same pass: since ∂w/∂ln T_i = s_i/w, ∂t/∂ln T_i = −t and ∂t/∂ln T_j = t
/// (spec §3.3), ∂ζ_ij/∂ln T_i = ζ_ij s_i/w² + wQt and ∂ζ_ij/∂ln T_j = ζ_ij s_j/w² − wQt, evaluated as
/// (ζ_ij/2)/(σ_i + σ_j) · σ_i (s_i/w² = σ_i/(2(σ_i + σ_j))). Carrying σ rather than s saves the
/// doubling in every w_ij.
/// Up to s = 3 the pass runs over unordered pairs ([`rates_unordered`]): w_ij and 1/w_ij² are shared
/// by (i, j) and (j, i) (one square root and one division per pair), and the self pairs have
/// w_ii = √(2σ_i), t_ii = 1 (folded into their coefficients, [`RateCoef::with_unit_t`]), so that
/// ζ_ii ∝ √s_i contributes ζ_ii/2 to ∂ζ_i/∂ln T_i. For larger s it
/// runs over rows ([`rates_rows`]), whose accumulators stay in registers (the unordered pass, not
/// unrolled there, cost ≈ +1k instructions per state at s = 5).
/// Either kernel leaves the Jacobian's column 0 unwritten: the only user with `JAC`, the solver for
/// s > 2, puts its reference species at position 0, whose u_0 is fixed, and reads J_kl for l ≥ 1
/// only ([`newton_matrix`]).
#[inline(always)]
fn rates_kernel<const S: usize, const JAC: bool>(
    s: usize,
    coef: &[RateCoef],
    s2: &[f64],
    u: &[f64],
    zeta: &mut [f64],
    nu: &mut [f64],
    jac: &mut [f64],
) {
    if unordered::<S>(s) {
        rates_unordered::<S, JAC>(s, coef, s2, u, zeta, nu, jac)
    } else {
        rates_rows::<S, JAC>(s, coef, s2, u, zeta, nu, jac)
    }
}

/// [`rates_kernel`] over unordered pairs (self pairs first).
#[inline(always)]
fn rates_unordered<const S: usize, const JAC: bool>(
    s: usize,
    coef: &[RateCoef],
    s2: &[f64],
    u: &[f64],
    zeta: &mut [f64],
    nu: &mut [f64],
    jac: &mut [f64],
) {
    let s = sized::<S>(s);
    let (s2, u, zeta, nu, coef) = (&s2[..s], &u[..s], &mut zeta[..s], &mut nu[..s], &coef[..s * s]);
    let jac: &mut [f64] = if JAC { &mut jac[..s * s] } else { &mut [] };
    for i in 0..s {
        // The self pair: w_ii = √(2σ_i), t_ii = 1 folded into its coefficients.
        let (c, w) = (coef[i * s + i], (2.0 * s2[i]).sqrt());
        let (z, scale) = (w * c.p, w * c.r);
        zeta[i] = z;
        nu[i] = scale;
        if JAC && i > 0 {
            jac[i * s + i] = 0.5 * z;
        }
    }
    for i in 0..s {
        let (si, ui) = (s2[i], u[i]);
        for j in i + 1..s {
            let (sj, uj) = (s2[j], u[j]);
            let (ij, ji) = (i * s + j, j * s + i);
            let sum = si + sj;
            let w = sum.sqrt();
            let (z_ij, scale_ij, q_ij) = coef[ij].terms(w, sj * ui);
            let (z_ji, scale_ji, q_ji) = coef[ji].terms(w, si * uj);
            zeta[i] += z_ij;
            zeta[j] += z_ji;
            nu[i] += scale_ij;
            nu[j] += scale_ji;
            if JAC {
                let h = 0.5 / sum;
                let (a, b) = (z_ij * h, z_ji * h);
                jac[ij] = a * sj - q_ij;
                jac[j * s + j] += b * sj + q_ji;
                // Column 0 (the reference species, i = 0) is not read (see `rates_kernel`).
                if i > 0 {
                    jac[i * s + i] += a * si + q_ij;
                    jac[ji] = b * si - q_ji;
                }
            }
        }
    }
}

/// [`rates_kernel`] over the rows of ordered pairs.
#[inline(always)]
fn rates_rows<const S: usize, const JAC: bool>(
    s: usize,
    coef: &[RateCoef],
    s2: &[f64],
    u: &[f64],
    zeta: &mut [f64],
    nu: &mut [f64],
    jac: &mut [f64],
) {
    let s = sized::<S>(s);
    let (s2, u, zeta, nu, coef) = (&s2[..s], &u[..s], &mut zeta[..s], &mut nu[..s], &coef[..s * s]);
    for i in 0..s {
        let (si, ui) = (s2[i], u[i]);
        let coef_i = &coef[i * s..(i + 1) * s];
        let jac_i: &mut [f64] = if JAC { &mut jac[i * s..(i + 1) * s] } else { &mut [] };
        // Σ_j wR_ij, Σ_j wQt_ij and Σ_j a_ij (a_ij = (ζ_ij/2)/(σ_i + σ_j)): ν_i = Σ wR + Σ wQt and
        // the diagonal term Σ_j ∂ζ_ij/∂ln T_i = σ_i Σ_j a_ij + Σ_j wQt_ij.
        let (mut zeta_i, mut nu_i, mut q_i, mut a_i) = (0.0, 0.0, 0.0, 0.0);
        for j in 0..s {
            let sj = s2[j];
            let sum = si + sj;
            let w = sum.sqrt();
            let (z, wr, wqt) = coef_i[j].parts(w, sj * ui);
            zeta_i += z;
            nu_i += wr;
            q_i += wqt;
            if JAC {
                let a = z * (0.5 / sum);
                a_i += a;
                // Column 0 is not read (see `rates_kernel`).
                if j > 0 {
                    jac_i[j] = a * sj - wqt;
                }
            }
        }
        zeta[i] = zeta_i;
        nu[i] = nu_i + q_i;
        if JAC && i > 0 {
            jac_i[i] += si * a_i + q_i;
        }
    }
}

/// Partial cooling rates ζ_i = Σ_j ζ_ij (spec §3.1) at partial temperatures `t_i`, and the scales ν_i
/// (at least the collision frequencies) against which the solver measures residuals.
pub fn partial_cooling_rates(p: &Pairs, t_i: &[f64], zeta: &mut [f64], nu: &mut [f64]) {
    let s2: Vec<f64> = t_i.iter().zip(&p.m).map(|(t, m)| 2.0 * t / m).collect();
    let u: Vec<f64> = s2.iter().map(|x| 1.0 / x).collect();
    let mut coef = vec![RateCoef::default(); p.s * p.s];
    crate::with_size!(p.s, S => {
        rate_coefficients::<S>(p, 0, &mut coef);
        rates_kernel::<S, false>(p.s, &coef, &s2, &u, zeta, nu, &mut [])
    });
}

/// Total cooling rate, seed Eq. (6.6b) with Maxwellian f_i⁽⁰⁾ (⟨g³⟩ = w_ij³ Γ((d+3)/2)/Γ(d/2)):
/// ζ⁽⁰⁾ = (B/(2d nT)) Σ_ij (1−α_ij²) m_ij^red χ_ij σ_ij^(d−1) n_i n_j w_ij³.
/// Identically equal to Σ_i x_i γ_i ζ_i, but free of the cancellation of the elastic energy
/// exchange, so it keeps full relative precision as α → 1 (and is exactly 0 at α = 1).
pub fn cooling_rate(p: &Pairs, th: &Thermal) -> f64 {
    crate::with_size!(p.s, S => cooling_rate_sized::<S>(p, th))
}

/// [`cooling_rate`] over unordered pairs: everything but χ_ij is symmetric in ij (α_ij = α_ji), so
/// each pair i < j enters once with χ_ij + χ_ji.
fn cooling_rate_sized<const S: usize>(p: &Pairs, th: &Thermal) -> f64 {
    let s = sized::<S>(p.s);
    let (m, n) = (&p.m[..s], &p.n[..s]);
    let (alpha, mu, chi, sigma_dm1, w) =
        (&p.alpha[..s * s], &p.mu[..s * s], &p.chi[..s * s], &p.sigma_dm1[..s * s], &th.w[..s * s]);
    // (1−α_ij²) μ_ji σ_ij^(d−1) n_j w_ij³ (m_ij^red = m_i μ_ji)
    let pair = |ij: usize, ji: usize, j: usize| {
        (1.0 - alpha[ij] * alpha[ij]) * mu[ji] * sigma_dm1[ij] * n[j] * (w[ij] * w[ij] * w[ij])
    };
    let mut sum = -0.0; // a sum from −0 (the first addition folds away)
    for i in 0..s {
        let ii = i * s + i;
        let mut row = pair(ii, ii, i) * chi[ii];
        for j in i + 1..s {
            let (ij, ji) = (i * s + j, j * s + i);
            row += pair(ij, ji, j) * (chi[ij] + chi[ji]);
        }
        sum += m[i] * n[i] * row;
    }
    p.c.b / (2.0 * p.c.d * n.iter().sum::<f64>() * p.temperature) * sum
}

/// The pair sums of seed Eq. (6.6b) at the solution, shared by ζ⁽⁰⁾ and its density derivatives
/// ([`HcsDerivatives`]). With c_ij = (1−α_ij²) m_ij^red σ_ij^(d−1) and
/// S = Σ_ij c_ij χ_ij n_i n_j w_ij³ (so that ζ⁽⁰⁾ = (B/(2d nT)) S):
/// - `delta`: D_k = ∂S/∂n_k at fixed χ and w, the δ_ik n_j and n_i δ_jk terms
///   Σ_j c_kj χ_kj w_kj³ n_j + Σ_i c_ik χ_ik w_ik³ n_i;
/// - `rsum`: R_i = Σ_j (b_ij + b_ji)/m_i with b_ij = 3 c_ij χ_ij n_i n_j w_ij (the w part of ∂S/∂T_i);
/// - `q`: q_ij = c_ij w_ij³ n_i n_j (without the two-moment form of ∂χ/∂n), or `h`: H_a = Σ_ij q_ij F_a,ij
///   (with it, ∂χ_ij/∂n_k = Σ_a F_a,ij w_a,k).
///
/// S is quadratic in the n_i at fixed χ and w, so S = ½ Σ_k n_k D_k (Euler): ζ⁽⁰⁾ is read off the
/// tables, still a sum of non-negative terms (no cancellation as α → 1, exactly 0 at α = 1).
///
/// The three tables share one buffer, `[delta (s), rsum (s), q (s × s)]` (one length check per cut).
#[derive(Debug, Clone)]
pub struct CoolingTables {
    buf: Vec<f64>,
    h: [f64; 2],
    /// n = Σ_i n_i and the prefactor B/(2d nT) of ζ⁽⁰⁾, for its density derivatives.
    n_total: f64,
    pre: f64,
}

impl CoolingTables {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        Self { buf: vec![0.0; 2 * s + s * s], h: [0.0; 2], n_total: 0.0, pre: 0.0 }
    }

    /// D_k.
    #[inline(always)]
    fn delta<const S: usize>(&self, s: usize) -> &[f64] {
        &self.buf[..sized::<S>(s)]
    }

    /// R_i.
    #[inline(always)]
    fn rsum<const S: usize>(&self, s: usize) -> &[f64] {
        let s = sized::<S>(s);
        &self.buf[s..2 * s]
    }

    /// q_ij.
    #[inline(always)]
    fn q<const S: usize>(&self, s: usize) -> &[f64] {
        let s = sized::<S>(s);
        &self.buf[2 * s..2 * s + s * s]
    }

    /// The tables at the pair speeds `w` of the state in `p` (one pass over unordered pairs: c_ij,
    /// w_ij and n_i n_j are symmetric, α_ij = α_ji), and ζ⁽⁰⁾ = (B/(2d nT)) ½ Σ_k n_k D_k.
    fn update<const S: usize>(&mut self, p: &Pairs, w: &[f64]) -> f64 {
        match p.contact.moment_factors() {
            Some(f) => self.update_sized::<S, true>(p, w, f.dchi_dx[0], f.dchi_dx[1]),
            None => self.update_sized::<S, false>(p, w, &[], &[]),
        }
    }

    /// [`CoolingTables::update`], with `FACT` the F_a,ij in `f0`, `f1`.
    #[inline(always)]
    fn update_sized<const S: usize, const FACT: bool>(&mut self, p: &Pairs, w: &[f64], f0: &[f64], f1: &[f64]) -> f64 {
        let s = sized::<S>(p.s);
        let (m, n) = (&p.m[..s], &p.n[..s]);
        let (alpha, mu, chi, sigma_dm1, w) =
            (&p.alpha[..s * s], &p.mu[..s * s], &p.chi[..s * s], &p.sigma_dm1[..s * s], &w[..s * s]);
        let (delta, rest) = self.buf[..2 * s + s * s].split_at_mut(s);
        let (rsum, q) = rest.split_at_mut(s);
        let (f0, f1) = if FACT { (&f0[..s * s], &f1[..s * s]) } else { (f0, f1) };
        // Sums from −0, the exact identity of IEEE addition (the first addition folds away).
        rsum.fill(-0.0);
        delta.fill(-0.0);
        let mut h = [-0.0; 2];
        for i in 0..s {
            let (ni, mi) = (n[i], m[i]);
            for j in i..s {
                let (ij, ji) = (i * s + j, j * s + i);
                let w = w[ij];
                // c_ij w_ij with m_ij^red = m_i μ_ji; χ_ij + χ_ji carries both orders of the pair (the
                // diagonal once, as 2χ_ii added to species i only).
                let cw = (1.0 - alpha[ij] * alpha[ij]) * mi * mu[ji] * sigma_dm1[ij] * w;
                let cw3 = cw * w * w;
                let nn = ni * n[j];
                let chi2 = chi[ij] + chi[ji];
                let b = 3.0 * cw * chi2 * nn;
                let qij = cw3 * nn;
                rsum[i] += b;
                delta[i] += cw3 * chi2 * n[j];
                if j != i {
                    rsum[j] += b;
                    delta[j] += cw3 * chi2 * ni;
                }
                if FACT {
                    // Both orders of the pair, the diagonal once: q_ii F_a,ii (= ½ q_ii (F_a,ii + F_a,ii)).
                    let (a0, a1) = if j == i { (f0[ij], f1[ij]) } else { (f0[ij] + f0[ji], f1[ij] + f1[ji]) };
                    h[0] += qij * a0;
                    h[1] += qij * a1;
                } else {
                    q[ij] = qij;
                    q[ji] = qij;
                }
            }
        }
        self.h = h;
        let mut sum = -0.0;
        for i in 0..s {
            rsum[i] /= m[i];
            sum += n[i] * delta[i];
        }
        self.n_total = n.iter().sum::<f64>();
        self.pre = p.c.b / (2.0 * p.c.d * self.n_total * p.temperature);
        self.pre * (0.5 * sum)
    }
}

/// e^x for the update of the log-ratios u_k by a step x of a method of convergence order 2 (Newton)
/// or, with `QUARTIC`, 4 (Householder, s = 2): for |x| ≤ ½ the Padé approximant [1/1],
/// (1 + x/2)/(1 − x/2) = e^x (1 + x³/12 + …), or [2/2], (1 + x/2 + x²/12)/(1 − x/2 + x²/12)
/// = e^x (1 + x⁵/720 + …), so that the update is u + x + O(x³) (resp. O(x⁵)), below the error
/// O(x²) (resp. O(x⁴)) left by the step itself, and the order of convergence is unchanged (at the
/// small steps of the final iterations it is e^x to round-off); the exponential otherwise. The
/// lower orders cost fewer instructions per unknown than [3/3] and no extra iterations (measured
/// on the benchmark workload).
#[inline]
fn exp_step<const QUARTIC: bool>(x: f64) -> f64 {
    if x.abs() <= 0.5 {
        let even = if QUARTIC { 1.0 + x * x * (1.0 / 12.0) } else { 1.0 };
        let odd = 0.5 * x;
        (even + odd) / (even - odd)
    } else {
        x.exp()
    }
}

/// A converged iterate is final when the linear model predicts that the next Newton step would move
/// every u_k = ln(γ_k/γ_r) by less than this (the step size times the ratio of the last two residuals),
/// i.e. when a polishing step would change the γ_i by less than this relative amount.
pub const SETTLED_STEP: f64 = 1e-13;

/// The reduced matrix M_ab = J_kl − J_0l (k = a + 1, l = b + 1) of the solver's Jacobian `jac`
/// (s × s, row-major, column 0 not read; the reference species at position 0), times `scale`, into
/// the row-major (s − 1) × (s − 1) `out`: the equations ζ_k − ζ_0 = 0 in the unknowns u_l, l ≠ 0.
#[inline(always)]
fn newton_matrix<const S: usize>(s: usize, jac: &[f64], scale: f64, out: &mut [f64]) {
    let s = sized::<S>(s);
    let m = s - 1;
    let (jac, out) = (&jac[..s * s], &mut out[..m * m]);
    let jac_r = &jac[..s];
    for a in 0..m {
        let (jac_k, row) = (&jac[(a + 1) * s..(a + 2) * s], &mut out[a * m..(a + 1) * m]);
        for b in 0..m {
            row[b] = (jac_k[b + 1] - jac_r[b + 1]) * scale;
        }
    }
}

/// max(a, b) for the residual scales and norms of the solver, as one comparison: `a` if a > b, else `b`.
/// Equal to `f64::max` wherever neither is NaN (f64::max also returns the other operand of a NaN, at
/// several instructions more); where a NaN enters, the residual it scales is NaN and reported as
/// non-finite by the callers all the same.
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// Rates (and Jacobian) at one point of the solver for s > 2, with the per-state coefficients.
#[derive(Debug, Clone)]
struct Rates {
    coef: Vec<RateCoef>,
    /// The tables of one evaluation and the solver's iterate in one buffer (one length check per
    /// solve), each of s entries but the last, in the species order of [`Rates::setup`]:
    /// 2T/m_k (so that σ_k = 2s_k = g_k 2T/m_k), σ_k (see [`rates_kernel`]), 1/σ_k, ζ_k, ν_k, the
    /// iterate g_k, the trial point, the Newton step, and the s × s Jacobian (row-major).
    buf: Vec<f64>,
}

impl Rates {
    fn new(s: usize) -> Self {
        Self { coef: vec![RateCoef::default(); s * s], buf: vec![0.0; 8 * s + s * s] }
    }

    /// The per-state coefficients of the state in `p`, the species in the cyclic order that starts
    /// at the reference species `r` (position a: species (r + a) mod s, see [`rate_coefficients`]).
    #[inline(always)]
    fn setup<const S: usize>(&mut self, p: &Pairs, r: usize) {
        let s = sized::<S>(p.s);
        rate_coefficients::<S>(p, r, &mut self.coef);
        let m = &p.m[..s];
        for (a, tm) in self.buf[..s].iter_mut().enumerate() {
            *tm = 2.0 * p.temperature / m[rotated(s, r, a)];
        }
    }

    /// The Jacobian of the last evaluation (s × s, row-major, column 0 not written).
    #[inline(always)]
    fn jac<const S: usize>(&self, s: usize) -> &[f64] {
        let s = sized::<S>(s);
        &self.buf[8 * s..8 * s + s * s]
    }

    /// The buffers cut to s = S (see [`RatesView`]), and the iterate, trial point and step.
    #[inline(always)]
    fn view<const S: usize>(&mut self, s: usize) -> (RatesView<'_>, [&mut [f64]; 3]) {
        let s = sized::<S>(s);
        let (tm, rest) = self.buf[..8 * s + s * s].split_at_mut(s);
        let (s2, rest) = rest.split_at_mut(s);
        let (u, rest) = rest.split_at_mut(s);
        let (zeta, rest) = rest.split_at_mut(s);
        let (nu, rest) = rest.split_at_mut(s);
        let (g, rest) = rest.split_at_mut(s);
        let (trial, rest) = rest.split_at_mut(s);
        let (step, jac) = rest.split_at_mut(s);
        (RatesView { coef: &self.coef[..s * s], tm, s2, u, zeta, nu, jac }, [g, trial, step])
    }
}

/// [`Rates`] as slices cut once per solve: for a compile-time s their lengths are constants in the
/// Newton loop, so that no evaluation reloads or checks them.
struct RatesView<'a> {
    coef: &'a [RateCoef],
    tm: &'a [f64],
    s2: &'a mut [f64],
    u: &'a mut [f64],
    zeta: &'a mut [f64],
    nu: &'a mut [f64],
    jac: &'a mut [f64],
}

impl RatesView<'_> {
    /// Evaluates at ratios g (T_i = T g_i, in the order of [`Rates::setup`], the reference species r
    /// at position 0), the Jacobian with `JAC`; returns (Σ_k f_k², max_k |f_k|) with the scaled
    /// residuals f_k = (ζ_k − ζ_r)/max(ν_k, ν_r), k ≠ r (positions 1 … s − 1).
    #[inline(always)]
    fn eval<const S: usize, const JAC: bool>(&mut self, s: usize, g: &[f64]) -> (f64, f64) {
        let s = sized::<S>(s);
        // σ_k, 1/σ_k and ν_k are read within this evaluation only: for a compile-time s ≤ 3 (the
        // unordered kernel) in a local array, which the unrolled code keeps in registers, otherwise
        // in the buffers (local arrays measured +144 at s = 5).
        let mut local = [0.0; 9];
        let (s2, u, nu) = if S > 0 && unordered::<S>(s) {
            let (s2, rest) = local.split_at_mut(3);
            let (u, nu) = rest.split_at_mut(3);
            (&mut s2[..s], &mut u[..s], &mut nu[..s])
        } else {
            (&mut self.s2[..s], &mut self.u[..s], &mut self.nu[..s])
        };
        let (g, tm) = (&g[..s], &self.tm[..s]);
        for k in 0..s {
            s2[k] = tm[k] * g[k];
            u[k] = 1.0 / s2[k];
        }
        rates_kernel::<S, JAC>(s, self.coef, s2, u, self.zeta, nu, self.jac);
        let zeta = &self.zeta[..s];
        let (mut sq, mut mx) = (0.0, 0.0f64);
        for k in 1..s {
            let f = (zeta[k] - zeta[0]) / larger(nu[k], nu[0]);
            sq += f * f;
            mx = larger(f.abs(), mx);
        }
        if sq.is_finite() { (sq, mx) } else { (f64::INFINITY, f64::INFINITY) }
    }
}

/// The factorisation a Newton direction reuses (see [`direction`]): for s = 3 the 2 × 2 [`Lu2`] in
/// registers, otherwise the (s − 1) × (s − 1) [`Lu`] with its right-hand side.
struct NewtonFactors<'a> {
    lu2: Lu2,
    lu: &'a mut Lu,
    rhs: &'a mut Mat,
}

/// Newton direction from the last evaluation in `rates` into `step`, for s > 2 (the species in the
/// order of [`Rates::setup`], the reference r at position 0, whose u_r = 0 is fixed: step_0 = 0);
/// false if singular. The s − 1 equations are ζ_k − ζ_r = 0 (k = 1 … s − 1) in the unknowns u_l
/// (l = 1 … s − 1), with the reduced matrix of [`newton_matrix`] and the right-hand sides
/// ζ_r − ζ_k. With `refactor` false, the factorisation of the previous call is reused (a
/// simplified-Newton step, for the polishing and chord steps only: there the previous Jacobian is
/// within the last step size of the current one, so the step still reaches round-off). Either
/// route checks the step for finiteness as `Lu::solve_reduced` does.
#[inline(always)]
fn direction<const S: usize>(
    rates: &RatesView<'_>,
    f: &mut NewtonFactors<'_>,
    step: &mut [f64],
    refactor: bool,
) -> bool {
    let s = sized::<S>(step.len());
    let m = s - 1;
    let (jac, zeta, step) = (&rates.jac[..s * s], &rates.zeta[..s], &mut step[..s]);
    step[0] = 0.0;
    if m == 2 {
        if refactor {
            let mut a = [0.0; 4];
            newton_matrix::<S>(s, jac, 1.0, &mut a);
            match Lu2::factor(a) {
                Some(lu2) => f.lu2 = lu2,
                None => return false,
            }
        }
        let x = f.lu2.solve(std::array::from_fn(|a| zeta[0] - zeta[a + 1]));
        if !all_finite_short(&x) {
            return false;
        }
        step[1..].copy_from_slice(&x);
        return true;
    }
    let b = &mut f.rhs.as_mut_slice()[..m];
    for (a, b) in b.iter_mut().enumerate() {
        *b = zeta[0] - zeta[a + 1];
    }
    if refactor {
        newton_matrix::<S>(s, jac, 1.0, f.lu.matrix().as_mut_slice());
        if f.lu.factor_reduced::<S>("HCS Newton").is_err() {
            return false;
        }
    }
    // The checked solve of `Lu::solve_reduced`, its finiteness check inline on the m values.
    f.lu.substitute_reduced::<S>(f.rhs);
    let x = &f.rhs.as_slice()[..m];
    if !all_finite_short(x) {
        return false;
    }
    step[1..].copy_from_slice(x);
    true
}

/// The s = 2 problem in its one unknown, the ratio x = T_o/T_r (r the reference species, o the
/// other), with everything that does not depend on x hoisted per state: the self pair of r is
/// constant, and ζ_oo and its scale are ∝ √s_o (t_oo = 1, w_oo = 2√s_o). Same rates as
/// [`rates_kernel`], in scalars.
#[derive(Debug, Clone, Copy)]
struct Binary {
    /// s_r = T/m_r and 1/s_r.
    s_r: f64,
    u_r: f64,
    /// T/m_o (s_o = x T/m_o).
    s_o: f64,
    /// ζ_rr and its scale.
    zeta_rr: f64,
    nu_rr: f64,
    /// ζ_oo/√s_o and its scale/√s_o.
    zeta_oo: f64,
    nu_oo: f64,
    ro: RateCoef,
    or: RateCoef,
}

/// One evaluation of [`Binary`]: F = ζ_o − ζ_r and the scale max(ν_o, ν_r), with the parts of its
/// derivatives in u = ln T_o (combined only where a step follows, [`BinaryRates::step`]): ζ_oo,
/// s_o and s_r + s_o, ζ_or − ζ_ro and the t-parts q_or, q_ro.
#[derive(Debug, Clone, Copy)]
struct BinaryRates {
    f: f64,
    scale: f64,
    zeta_oo: f64,
    s_o: f64,
    sum: f64,
    dz: f64,
    q_or: f64,
    q_ro: f64,
}

impl BinaryRates {
    /// The scaled residual |F|/max(ν_o, ν_r) (∞ if not finite).
    #[inline(always)]
    fn residual(&self) -> f64 {
        let f = (self.f / self.scale).abs();
        if f.is_finite() { f } else { f64::INFINITY }
    }

    /// F′ = ∂(ζ_o − ζ_r)/∂u = ζ_oo/2 + φ(ζ_or − ζ_ro) + q_or + q_ro with φ = s_o/w² (see
    /// [`Binary::eval`]): the s = 2 Newton matrix of [`HcsDerivatives`] at these temperatures.
    #[inline(always)]
    fn slope(&self) -> f64 {
        let phi = self.s_o * (0.5 / self.sum);
        0.5 * self.zeta_oo + phi * self.dz + (self.q_or + self.q_ro)
    }

    /// The step in u of Householder's method of order 4,
    /// δ = n (1 + l₂/2)/(1 + l₂ + l₃/6) with n = −F/F′, l₂ = n F″/F′, l₃ = n² F‴/F′ (the root of the
    /// cubic Taylor model to O(n⁴); quartic convergence), or Newton's n where the corrections are
    /// large (|l₂| or |l₃| > 1). The derivatives (see [`Binary::eval`]), with φ = s_o/w²:
    /// F′ of [`BinaryRates::slope`],
    /// F″ = ζ_oo/4 + φ(1−φ)(ζ_or − ζ_ro) + (2φ−1)q_or + (2φ+1)q_ro,
    /// F‴ = ζ_oo/8 + φ(1 − 3φ(1−φ))(ζ_or − ζ_ro) + (1 − 3φ²)q_or + (1 + 3φ(2−φ))q_ro,
    /// evaluated in the sum q_or + q_ro (shared with F′) as
    /// F″ = ζ_oo/4 + φ(1−φ)(ζ_or − ζ_ro) + 2φ(q_or + q_ro) + (q_ro − q_or),
    /// F‴ = ζ_oo/8 + (φ − 3φ·φ(1−φ))(ζ_or − ζ_ro) + (1 − 3φ·φ)(q_or + q_ro) + 2·3φ q_ro.
    /// Not finite where F′ = 0. Returned with (F′, F″, F‴) for [`BinaryRates::final_step`].
    #[inline(always)]
    fn step(&self) -> (f64, [f64; 3]) {
        let (phi, dz, q_or, q_ro) = (self.s_o * (0.5 / self.sum), self.dz, self.q_or, self.q_ro);
        let (qs, phi1, phi3) = (q_or + q_ro, phi * (1.0 - phi), 3.0 * phi);
        let df = self.slope();
        let d2f = 0.25 * self.zeta_oo + phi1 * dz + 2.0 * phi * qs + (q_ro - q_or);
        let d3f = 0.125 * self.zeta_oo + (phi - phi3 * phi1) * dz + (1.0 - phi3 * phi) * qs + 2.0 * phi3 * q_ro;
        let newton = -self.f / df;
        let l2 = newton * d2f / df;
        let l3 = newton * newton * d3f / df;
        let step = if l2.abs() <= 1.0 && l3.abs() <= 1.0 {
            newton * (1.0 + 0.5 * l2) / (1.0 + l2 + l3 * (1.0 / 6.0))
        } else {
            newton
        };
        (step, [df, d2f, d3f])
    }

    /// For a step δ in u from these rates (with `d` = (F′, F″, F‴) here), a bound on the scaled
    /// residual at u + δ and F′ there, by Taylor's theorem without evaluating at u + δ; None unless
    /// the remainder of F′ is below its round-off, |F⁗| |δ|³/6 ≤ ε |F′|. Every term of F = ζ_o − ζ_r
    /// that varies with u (ζ_oo, w P and w Q t of the cross pairs) is e^g(u) with g′ = ψ/2 + b,
    /// b ∈ {−1, 0, ½, 1}, ψ = s_o/(s_r + s_o) ∈ [0, 1] (ψ′ = ψ(1 − ψ)), so that |g′| ≤ 3/2, |g″| ≤ 1/8,
    /// |g‴| ≤ 1/20, |g⁗| ≤ 1/8 and |(e^g)⁗| = e^g |g′⁴ + 6g′²g″ + 4g′g‴ + 3g″² + g⁗| ≤ 7.2 e^g; each
    /// term is at most its part of ν_o + ν_r ≤ 2 max(ν_o, ν_r), hence |F⁗| ≤ 16 max(ν_o, ν_r) (with
    /// the e^{3|δ|/2} of the step in the margin). Then |F(u + δ)| ≤ |F + δF′ + δ²F″/2 + δ³F‴/6| +
    /// 16 max(ν_o, ν_r) δ⁴/24, F′(u + δ) = F′ + δF″ + δ²F‴/2 to round-off, and the scale at u + δ is
    /// at least e^{−3|δ|/2} ≥ 1/(1 + 2|δ|) of this one.
    #[inline(always)]
    fn final_step(&self, delta: f64, [df, d2f, d3f]: [f64; 3]) -> Option<(f64, f64)> {
        let d = delta.abs();
        let r3 = 16.0 * self.scale * (d * d * d);
        (r3 <= 6.0 * f64::EPSILON * df.abs()).then(|| {
            let model = self.f + delta * (df + delta * (0.5 * d2f + delta * (d3f * (1.0 / 6.0))));
            let bound = (model.abs() + r3 * d * (1.0 / 24.0)) / self.scale * (1.0 + 2.0 * d);
            (bound, df + delta * (d2f + 0.5 * delta * d3f))
        })
    }
}

impl Binary {
    #[inline(always)]
    fn new(p: &Pairs, r: usize) -> Self {
        let k = 2.0 * p.c.b / p.c.d;
        let (m, n, chi, sigma_dm1, eps) = (&p.m[..2], &p.n[..2], &p.chi[..4], &p.sigma_dm1[..4], &p.eps[..4]);
        // The pair (a, b) is 2a + b: (r, r) = 3r, (r, o) = r + 1, (o, r) = 2 − r, (o, o) = 3o; r < 2,
        // written r & 1 and o = r ^ 1 so that every index is known to be in bounds.
        let (r, o) = (r & 1, (r & 1) ^ 1);
        let coef = |a: usize, b: usize| {
            let ab = 2 * a + b;
            RateCoef::new(k, sigma_dm1[ab], n[b] * chi[ab], eps[ab])
        };
        let (rr, ro, or, oo) = (coef(r, r), coef(r, o), coef(o, r), coef(o, o));
        let (m_r, m_o) = (m[r], m[o]);
        let s_r = p.temperature / m_r;
        let w_rr = 2.0 * s_r.sqrt();
        let (zeta_rr, nu_rr, _) = rr.terms(w_rr, 1.0);
        let (zeta_oo, nu_oo, _) = oo.terms(2.0, 1.0);
        Self { s_r, u_r: 1.0 / s_r, s_o: p.temperature / m_o, zeta_rr, nu_rr, zeta_oo, nu_oo, ro, or }
    }

    /// F, its scale and the parts of its derivatives in u = ln T_o at x = T_o/T_r. The cross pairs
    /// share w = √(2(s_r + s_o)); with φ = ∂ln w/∂u = s_o/w² (∂φ/∂u = φ(1 − 2φ)) and the t-parts
    /// q = wQt of [`RateCoef::terms`] (∂t_or/∂u = −t_or, ∂t_ro/∂u = t_ro), writing ζ_or = A − q_or
    /// (A = wP ∝ w: A′ = φA, A″ = φ(1−φ)A, A‴ = φ(1 − 3φ(1−φ))A; and q_or′ = (φ−1)q_or, …):
    /// ∂ζ_or/∂u = φζ_or + q_or, ∂²ζ_or/∂u² = φ(1−φ)ζ_or + (2φ−1)q_or,
    /// ∂³ζ_or/∂u³ = φ(1 − 3φ(1−φ))ζ_or + (1 − 3φ²)q_or,
    /// ∂ζ_ro/∂u = φζ_ro − q_ro, ∂²ζ_ro/∂u² = φ(1−φ)ζ_ro − (2φ+1)q_ro,
    /// ∂³ζ_ro/∂u³ = φ(1 − 3φ(1−φ))ζ_ro − (1 + 3φ(2−φ))q_ro, and ζ_oo ∝ e^{u/2}.
    #[inline(always)]
    fn eval(&self, x: f64) -> BinaryRates {
        let s_o = self.s_o * x;
        let root = s_o.sqrt();
        let (zeta_oo, nu_oo) = (self.zeta_oo * root, self.nu_oo * root);
        let sum = self.s_r + s_o;
        let w = (2.0 * sum).sqrt();
        let (z_ro, wr_ro, q_ro) = self.ro.parts(w, s_o * self.u_r);
        let (z_or, wr_or, q_or) = self.or.parts(w, self.s_r / s_o);
        let (nu_ro, nu_or) = (wr_ro + q_ro, wr_or + q_or);
        BinaryRates {
            f: (zeta_oo + z_or) - (self.zeta_rr + z_ro),
            scale: larger(nu_oo + nu_or, self.nu_rr + nu_ro),
            zeta_oo,
            s_o,
            sum,
            dz: z_or - z_ro,
            q_or,
            q_ro,
        }
    }
}

/// The HCS solver with its working arrays (reused from state to state).
#[derive(Debug, Clone)]
pub struct HcsSolver {
    /// The latest solution.
    pub hcs: Hcs,
    /// The iterate as ratios g_k = e^{u_k} = T_k/T_r (g_r = 1); for s > 2 the solver iterates in
    /// the buffers of [`Rates`] (in its species order) and writes the result back here.
    g: Vec<f64>,
    rates: Rates,
    lu: Lu,
    rhs: Mat,
    /// For s = 2: F′ of [`BinaryRates::slope`] at the last iterate (T_r = T), for [`Thermal::slope`].
    slope: f64,
    continuation: Option<Box<Pairs>>,
}

impl HcsSolver {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        let m = s.max(2) - 1;
        Self {
            hcs: Hcs::with_species(s),
            g: vec![1.0; s],
            rates: Rates::new(s),
            lu: Lu::new(m),
            rhs: Mat::zeros(m, 1),
            slope: f64::NAN,
            continuation: None,
        }
    }

    /// Solves the HCS of the state in `p` (spec §3.2); `warm_start` are previous γ_i (any positive
    /// scale). The solution is left in `self.hcs`, and `th` holds its pair variables.
    pub fn solve(
        &mut self,
        p: &Pairs,
        th: &mut Thermal,
        opts: &SolverOptions,
        warm_start: Option<&[f64]>,
    ) -> Result<(), Error> {
        crate::with_size!(p.s, S => self.solve_sized::<S>(p, th, opts, warm_start))
    }

    /// [`HcsSolver::solve`] for s = S known at compile time (S = 0: any s).
    /// Called directly by `Workspace::compute_from_pairs_sized` (one size dispatch per state); never
    /// inlined, so that each size has one copy.
    #[inline(never)]
    pub(crate) fn solve_sized<const S: usize>(
        &mut self,
        p: &Pairs,
        th: &mut Thermal,
        opts: &SolverOptions,
        warm_start: Option<&[f64]>,
    ) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        self.g[..s].fill(1.0);
        let mut report = SolverReport { method: SolverMethod::Exact, iterations: 0, residual: 0.0, converged: true };
        // The reference species, [`Pairs::most_abundant`] over the s densities cut once.
        let r = first_max(p.n[..s].iter().copied());
        th.reference = r;
        if s > 1 && !p.is_elastic() {
            if let Some(w) = warm_start.filter(|w| w.len() == s && w.iter().all(|x| x.is_finite() && *x > 0.0)) {
                for k in 0..s {
                    self.g[k] = w[k] / w[r];
                }
            }
            let (mut ok, mut it, mut res) = self.newton::<S>(p, r, opts);
            report.method = SolverMethod::Newton;
            if !ok && s == 2 {
                let (ok2, it2, res2) = self.bracket(p, r, opts);
                (ok, it, res) = (ok2, it + it2, res2);
                report.method = SolverMethod::Bracketing;
            }
            if !ok {
                let (ok3, it3, res3) = self.continuation::<S>(p, r, opts);
                (ok, it, res) = (ok3, it + it3, res3);
                report.method = SolverMethod::Continuation;
            }
            report = SolverReport { iterations: it, residual: res, converged: ok, ..report };
            if !ok {
                self.hcs.report = report;
                return Err(Error::NotConverged(report));
            }
        } else if s == 2 {
            self.slope = Binary::new(p, r).eval(1.0).slope();
        } else if s > 2 {
            // The Jacobian at γ = 1 for the Newton matrix of `normalise`.
            self.rates.setup::<S>(p, r);
            let (mut rates, [g, ..]) = self.rates.view::<S>(s);
            g.fill(1.0);
            rates.eval::<S, true>(s, g);
        }
        self.normalise::<S>(p, th, report);
        Ok(())
    }

    /// Damped Newton from `g`; returns (converged, iterations, residual). For s = 2 in scalars
    /// ([`HcsSolver::newton_binary`]), otherwise [`HcsSolver::newton_general`].
    fn newton<const S: usize>(&mut self, p: &Pairs, r: usize, opts: &SolverOptions) -> (bool, usize, f64) {
        if sized::<S>(p.s) == 2 { self.newton_binary(p, r, opts) } else { self.newton_general::<S>(p, r, opts) }
    }

    /// Damped Newton for s = 2 in x = g_o = e^{u_o}, with the corrections of Householder's method of
    /// order 4 ([`BinaryRates::step`]; steps ≤ 2 in u, Armijo backtracking on the scaled residual;
    /// stopping and polishing as in [`HcsSolver::newton_general`], the polishing step with the
    /// current derivatives, which are nearly free here). From γ = 1 on the benchmark workload this
    /// takes 2 steps (3 evaluations) where Halley's cubic method took 2.6 (3.6). A step whose Taylor
    /// bound ([`BinaryRates::final_step`]) puts the residual at u + δ at round-off (≤ 1e-15 and the
    /// tolerance) is the last and is not evaluated: the returned residual is that bound and F′ the
    /// Taylor value (about half of the benchmark states, whose second step is |δ| ≲ 3e-6).
    fn newton_binary(&mut self, p: &Pairs, r: usize, opts: &SolverOptions) -> (bool, usize, f64) {
        // g_r = 1 on entry (see `solve_sized`, `bracket`, `continuation`); g_o = x on exit.
        let o = 1 - r;
        let b = Binary::new(p, r);
        let mut x = self.g[o];
        let mut e = b.eval(x);
        let mut res = e.residual();
        let (mut polish, mut settled) = (false, false);
        let result = 'solve: {
            for it in 0..opts.max_iterations {
                let converged = res <= opts.tolerance;
                if converged && (res <= 1e-15 || polish || settled) {
                    break 'solve (true, it, res);
                }
                // Householder's step of order 4 in u_o (the derivatives are nearly free here).
                let (step, d) = e.step();
                if !step.is_finite() {
                    break 'solve (converged, it, res);
                }
                // A last step that Taylor's theorem proves to reach round-off is not evaluated.
                if let Some((bound, slope)) = e.final_step(step, d)
                    && bound <= 1e-15
                    && bound <= opts.tolerance
                {
                    (self.g[o], self.slope) = (x * exp_step::<true>(step), slope);
                    return (true, it + 1, bound);
                }
                let big = step.abs();
                let mut lambda = if big > 2.0 { 2.0 / big } else { 1.0 };
                let tries = if converged { 1 } else { 40 };
                let mut accepted = false;
                for _ in 0..tries {
                    // u_o + λδ
                    let xt = x * exp_step::<true>(lambda * step);
                    let et = b.eval(xt);
                    let r_new = et.residual();
                    let armijo = r_new * r_new <= (1.0 - 1e-4 * lambda) * (res * res);
                    if armijo || (converged && r_new < res) {
                        // Predicted next step |δ| r_new/res (linear model).
                        settled = big * r_new <= SETTLED_STEP * res;
                        (x, e, res) = (xt, et, r_new);
                        accepted = true;
                        break;
                    }
                    lambda *= 0.5;
                }
                if !accepted {
                    break 'solve (converged, it, res);
                }
                polish |= converged;
            }
            (res <= opts.tolerance, opts.max_iterations, res)
        };
        (self.g[o], self.slope) = (x, e.slope());
        result
    }

    /// Damped Newton from `g` for s > 2 (steps ≤ 2 in u, Armijo backtracking on the scaled residual).
    /// Stops at the first iterate within tolerance whose residual is at round-off or whose predicted
    /// next step (the last step times the ratio of the last two residuals) is below [`SETTLED_STEP`];
    /// otherwise one polishing step with the last factorisation, kept only if it reduces the residual.
    /// Every evaluation includes the Jacobian, so that on a converged exit `rates.jac` is at the
    /// returned iterate (re-evaluated there after a rejected trial point), for the solution's
    /// Newton matrix ([`Thermal::newton`], see [`HcsSolver::normalise`]). With the quadratic model of
    /// the last full Newton step (res_new ≈ c res², c = `contraction`), the Jacobian is not factorised
    /// where one chord step (with the current factorisation, res ≈ c res_trial res) is predicted to
    /// converge — that step is then taken, and if it fails a fresh Newton step follows.
    /// The decisions for the next iteration (stop, reuse of the factorisation) are taken where a
    /// trial point is accepted, so that the loop carries one flag besides `polish`.
    /// Returns (converged, iterations, residual).
    fn newton_general<const S: usize>(&mut self, p: &Pairs, r: usize, opts: &SolverOptions) -> (bool, usize, f64) {
        let s = sized::<S>(p.s);
        let tol = opts.tolerance;
        // The species in the cyclic order from r (position a: species (r + a) mod s), so that r is
        // at position 0 and every index of the reduced equations is known at compile time.
        self.rates.setup::<S>(p, r);
        // The buffers cut to s once; `g` and `trial` are swapped as references, and the iterate is
        // written back into `self.g` (natural order) on exit.
        let Self { g: g_out, rates, lu, rhs, .. } = self;
        let g_out = &mut g_out[..s];
        let (mut rates, [mut g, mut trial, step]) = rates.view::<S>(s);
        for (a, g) in g.iter_mut().enumerate() {
            *g = g_out[rotated(s, r, a)];
        }
        // g_0 = g_r is never changed (δ_r = 0, and e^0 = 1 exactly): the trial point shares it.
        trial[0] = g[0];
        let mut factors = NewtonFactors { lu2: Lu2::default(), lu, rhs };
        let result = 'solve: {
            let (mut merit, mut res) = rates.eval::<S, true>(s, g);
            if res <= tol && res <= 1e-15 {
                break 'solve (true, 0, res);
            }
            // c of the last full Newton step (NaN: unknown).
            let mut contraction = f64::NAN;
            // `reuse`: the next step is a polishing or chord step with the last factorisation (see
            // `direction`); `polish`: a step was taken from an iterate within tolerance.
            let (mut polish, mut reuse) = (false, false);
            let mut it = 0;
            while it < opts.max_iterations {
                let converged = res <= tol;
                if !direction::<S>(&rates, &mut factors, step, !reuse) {
                    break 'solve (converged, it, res);
                }
                it += 1;
                // max_k |δ_k| (δ_0 = 0; the step is finite, see `direction`, so `larger` is `f64::max`).
                let big = step[1..].iter().fold(0.0f64, |m, x| larger(x.abs(), m));
                let mut lambda = if big > 2.0 { 2.0 / big } else { 1.0 };
                let tries = if reuse { 1 } else { 40 };
                let mut accepted = None;
                for _ in 0..tries {
                    // u_k + λ δ_k (k ≠ r; trial_0 = g_0, set once above)
                    for k in 1..s {
                        trial[k] = g[k] * exp_step::<false>(lambda * step[k]);
                    }
                    // Every trial point with its Jacobian: the one at the returned iterate is the
                    // solution's Newton matrix ([`Thermal::newton`]).
                    let (m_new, r_new) = rates.eval::<S, true>(s, trial);
                    let armijo = m_new <= (1.0 - 1e-4 * lambda) * merit;
                    if armijo || (converged && m_new < merit) {
                        accepted = Some((m_new, r_new));
                        break;
                    }
                    lambda *= 0.5;
                }
                let Some((m_new, r_new)) = accepted else {
                    if reuse && !converged {
                        // The chord step failed: a fresh Newton step from the same iterate, with
                        // the Jacobian there.
                        rates.eval::<S, true>(s, g);
                        reuse = false;
                        continue;
                    }
                    if converged {
                        // The Jacobian at the returned iterate.
                        rates.eval::<S, true>(s, g);
                    }
                    break 'solve (converged, it - 1, res);
                };
                std::mem::swap(&mut g, &mut trial);
                // After a full Newton step: the chord prediction with the previous c, then c anew.
                let mut chord = false;
                if !reuse && lambda == 1.0 {
                    let c_res = contraction * res;
                    chord = c_res <= 1.0 && c_res * c_res * res <= 1e-3 * tol;
                    contraction = r_new / (res * res);
                }
                // Predicted next step |δ| r_new/res (linear model).
                let settled = big * r_new <= SETTLED_STEP * res;
                polish |= converged;
                (merit, res) = (m_new, r_new);
                let converged = res <= tol;
                if converged && (res <= 1e-15 || polish || settled) {
                    break 'solve (true, it, res);
                }
                reuse = converged || chord;
            }
            (res <= tol, opts.max_iterations, res)
        };
        for (a, g) in g.iter().enumerate() {
            g_out[rotated(s, r, a)] = *g;
        }
        result
    }

    /// s = 2 fallback: regula falsi (Illinois) on y = u_o − u_r, whose residual changes sign:
    /// f > 0 for y → −∞ (species o cold), f < 0 for y → +∞.
    fn bracket(&mut self, p: &Pairs, r: usize, opts: &SolverOptions) -> (bool, usize, f64) {
        let o = 1 - r;
        let b = Binary::new(p, r);
        let f = |y: f64| -> f64 {
            let e = b.eval(y.exp());
            -e.f / e.scale
        };
        let y0 = (self.g[o] / self.g[r]).ln();
        let (mut lo, mut hi) = (y0 - 1.0, y0 + 1.0);
        let (mut f_lo, mut f_hi) = (f(lo), f(hi));
        let mut it = 0;
        while (f_lo <= 0.0 || f_lo.is_nan()) && lo > -700.0 {
            lo -= 2.0 * (hi - lo);
            f_lo = f(lo);
            it += 1;
        }
        while (f_hi >= 0.0 || f_hi.is_nan()) && hi < 700.0 {
            hi += 2.0 * (hi - lo);
            f_hi = f(hi);
            it += 1;
        }
        if !(f_lo > 0.0 && f_hi < 0.0) {
            return (false, it, f64::INFINITY);
        }
        let (mut y, mut side) = (lo, 0i8);
        for _ in 0..400 {
            it += 1;
            y = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
            let fy = f(y);
            if fy.abs() <= opts.tolerance || (hi - lo) <= 1e-15 * (1.0 + y.abs()) {
                break;
            }
            if fy > 0.0 {
                (lo, f_lo) = (y, fy);
                if side == 1 {
                    f_hi *= 0.5;
                }
                side = 1;
            } else {
                (hi, f_hi) = (y, fy);
                if side == -1 {
                    f_lo *= 0.5;
                }
                side = -1;
            }
        }
        self.g[r] = 1.0;
        self.g[o] = y.exp();
        let e = b.eval(self.g[o]);
        self.slope = e.slope();
        let res = e.residual();
        (res <= opts.tolerance, it, res)
    }

    /// Continuation in α: α(λ) = 1 − λ(1 − α_ij) from λ = 0 (elastic, γ = 1) to λ = 1, adaptive steps,
    /// Newton at each step from the previous solution.
    fn continuation<const S: usize>(&mut self, p: &Pairs, r: usize, opts: &SolverOptions) -> (bool, usize, f64) {
        let mut q = self.continuation.take().unwrap_or_else(|| Box::new(p.clone()));
        (*q).clone_from(p);
        let mut alpha = p.alpha.clone();
        let mut accepted = vec![1.0; p.s];
        self.g.fill(1.0);
        let (mut lambda, mut h, mut total) = (0.0f64, 0.25f64, 0usize);
        let mut result = (true, 0, 0.0);
        while lambda < 1.0 {
            let next = (lambda + h).min(1.0);
            for (a, &a0) in alpha.iter_mut().zip(&p.alpha) {
                *a = 1.0 - next * (1.0 - a0);
            }
            q.set_restitution(&alpha);
            accepted.copy_from_slice(&self.g);
            let (ok, it, res) = self.newton::<S>(&q, r, opts);
            total += it;
            if ok {
                lambda = next;
                h *= 1.5;
                result = (true, total, res);
            } else {
                self.g.copy_from_slice(&accepted);
                h *= 0.5;
                if h < 1e-6 {
                    result = (false, total, res);
                    break;
                }
            }
        }
        self.continuation = Some(q);
        result
    }

    /// γ_i = g_i/Σ_j x_j g_j, T_i = γ_i T, the pair variables in `th`, and ζ⁽⁰⁾ (equal to
    /// [`cooling_rate`]) from the [`CoolingTables`] of `th`; for s = 2 also [`Thermal::slope`], for
    /// s > 2 [`Thermal::newton`] from the solver's Jacobian at its last iterate.
    fn normalise<const S: usize>(&mut self, p: &Pairs, th: &mut Thermal, report: SolverReport) {
        let s = sized::<S>(p.s);
        let (g, n) = (&self.g[..s], &p.n[..s]);
        let norm = g.iter().zip(n).map(|(gi, ni)| ni * gi).sum::<f64>() / n.iter().sum::<f64>();
        let hcs = &mut self.hcs;
        for ((gamma, t_i), g) in hcs.gamma[..s].iter_mut().zip(&mut hcs.t_i[..s]).zip(g) {
            *gamma = g / norm;
            *t_i = *gamma * p.temperature;
        }
        th.update_sized::<S>(p, &hcs.t_i);
        hcs.zeta0 = th.cooling.update::<S>(p, &th.w);
        hcs.report = report;
        if s == 2 {
            // The rates are homogeneous of degree ½ in the T_i, and so is F′ in ln T_o: the solver's
            // temperatures T g_k are the solution's times norm.
            th.slope = self.slope / norm.sqrt();
        } else if s > 2 {
            // M_ab = J_kl − J_rl (k, l at positions a + 1, b + 1 of the solver's order, r at 0),
            // rescaled by the same homogeneity.
            newton_matrix::<S>(s, self.rates.jac::<S>(s), 1.0 / norm.sqrt(), &mut th.newton);
        }
    }
}

/// Solves the HCS of a state (allocating convenience form of [`HcsSolver`]).
pub fn solve(p: &Pairs, opts: &SolverOptions, warm_start: Option<&[f64]>) -> Result<Hcs, Error> {
    let mut solver = HcsSolver::new(p.s);
    let mut th = Thermal::with_species(p.s);
    solver.solve(p, &mut th, opts, warm_start)?;
    Ok(solver.hcs)
}

/// Exact density derivatives of the HCS at constant T and n_{k≠j} (spec §3.3; implicit-function
/// theorem on the temperature equations — no finite differences), with working arrays.
#[derive(Debug, Clone)]
pub struct HcsDerivatives {
    /// ∂T_l/∂n_j, `[(l, j)]`.
    pub dt: Mat,
    /// ∂ζ⁽⁰⁾/∂n_j.
    pub dzeta0: Vec<f64>,
    /// The pair tables at the solution in one buffer (one length check per state), in this order:
    /// Z_ij = ζ_ij/(n_j χ_ij) (with the two-moment form of ∂χ/∂n, Z_ij χ_ij), s × s;
    /// ∂ζ_i/∂n_k (without the two-moment form of ∂χ/∂n; with it the right-hand
    /// sides are formed without this table, see [`reduced_rhs`]), s × s;
    /// V_a,i = Σ_j n_j Z_ij ∂χ_ij/∂X_a, `[a * s + i]`, 2s.
    work: Vec<f64>,
    /// The right-hand sides of the reduced system ((s − 1) × s, one column per j; for s ≤ 5 the
    /// LU kernels know both sizes at compile time), then its solution v_lj.
    rhs: Mat,
    lu: Lu,
}

impl HcsDerivatives {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        let m = s.max(2) - 1;
        Self {
            dt: Mat::zeros(s, s),
            dzeta0: vec![0.0; s],
            work: vec![0.0; 2 * s * s + 2 * s],
            rhs: Mat::zeros(m, s),
            lu: Lu::new(m),
        }
    }

    /// ∂T_l/∂n_j.
    #[inline]
    pub fn dt(&self, l: usize, j: usize) -> f64 {
        self.dt[(l, j)]
    }

    /// Solves the linearised HCS equations for ∂T_l/∂n_j (spec §3.3): the derivatives of
    /// ζ_k − ζ_r = 0 (k ≠ r, the reference species) and of Σ_l n_l T_l = nT. Writing
    /// ∂T_l/∂n_j = T_l (a_j + v_lj) with v_rj = 0, the homogeneity of the rates (Σ_l ∂ζ_k/∂ln T_l = ζ_k/2,
    /// equal for every k at the solution) removes a_j from the first s − 1 equations:
    /// Σ_{l≠r} M_kl v_lj = −(∂ζ_k/∂n_j − ∂ζ_r/∂n_j) with the Newton matrix M_kl = ∂(ζ_k − ζ_r)/∂ln T_l
    /// ((s − 1) × (s − 1), a scalar for s = 2), and then a_j = (T − T_j − Σ_l n_l T_l v_lj)/Σ_l n_l T_l.
    /// Then ∂ζ⁽⁰⁾/∂n_j by differentiating seed Eq. (6.6b) (see [`cooling_rate`]) along the solution,
    /// which keeps full precision as α → 1, from the [`CoolingTables`] of `th` (so `th` must be the
    /// pair variables left by [`HcsSolver::solve`] for this state).
    pub fn update(&mut self, p: &Pairs, th: &Thermal, zeta0: f64) -> Result<(), Error> {
        crate::with_size!(p.s, S => self.update_sized::<S>(p, th, zeta0))
    }

    /// [`HcsDerivatives::update`] for s = S known at compile time (S = 0: any s).
    /// Called directly by `Workspace::compute_from_pairs_sized` (one size dispatch per state); never
    /// inlined, so that each size has one copy.
    #[inline(never)]
    pub(crate) fn update_sized<const S: usize>(&mut self, p: &Pairs, th: &Thermal, zeta0: f64) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        // r < s (the reference species of the solver); the bound stated so that its rows are known in range.
        let r = th.reference.min(s - 1);
        // Z_ij in one pass over pairs, then ∂ζ_i/∂n_k and the ∂χ part of ∂ζ⁽⁰⁾/∂n_k (the δ terms D_k
        // from the solver's tables); the part through ∂T_l/∂n_k follows the solve.
        let tables = &th.cooling;
        let Self { dt, dzeta0, work, rhs, lu } = self;
        let (z, rest) = work[..2 * s * s + 2 * s].split_at_mut(s * s);
        let (jn, v) = rest.split_at_mut(s * s);
        let (dzeta0, rhs_v) = (&mut dzeta0[..s], &mut rhs.as_mut_slice()[..(s - 1) * s]);
        dzeta0.copy_from_slice(tables.delta::<S>(s));
        match p.contact.moment_factors() {
            Some(f) => {
                solution_tables::<S, true>(p, th, Some(f), z, v);
                let h = tables.h;
                let (g0, g1) = (&f.weight[0][..s], &f.weight[1][..s]);
                // ∂ζ_i/∂n_k = Z_ik χ_ik + Σ_a V_a,i w_a,k (`z` holds Z_ik χ_ik), straight into the
                // right-hand sides; and Σ_ij q_ij ∂χ_ij/∂n_k = Σ_a H_a w_a,k.
                reduced_rhs::<S, true>(s, r, z, (v, g0, g1), rhs_v);
                for (t, (a, b)) in dzeta0.iter_mut().zip(g0.iter().zip(g1)) {
                    *t += h[0] * a + h[1] * b;
                }
            }
            None => {
                solution_tables::<S, false>(p, th, None, z, v);
                density_jacobians::<S>(p, z, tables.q::<S>(s), v, jn, dzeta0);
                reduced_rhs::<S, false>(s, r, jn, (&[], &[], &[]), rhs_v);
            }
        }
        Self::solve_reduced::<S>(p, th, r, rhs, lu, dt)?;
        cooling_rate_derivatives::<S>(s, (tables.pre, tables.n_total), zeta0, dt, tables.rsum::<S>(s), dzeta0);
        Ok(())
    }

    /// The reduced system of [`HcsDerivatives::update`] (its right-hand sides in `rhs`,
    /// see [`reduced_rhs`]) and ∂T_l/∂n_j = T_l (a_j + v_lj) into `dt`. Row a of the reduced system
    /// is species l = (r + a + 1) mod s (the solver's cyclic order, as its Newton matrix
    /// [`Thermal::newton`]); its solution v_lj goes straight into row l of `dt`: for s = 2 by the
    /// scalar M = [`Thermal::slope`], for s = 3 by the 2 × 2 [`Lu2`] (the factorisation of
    /// `Lu::factor_2x2` in registers), otherwise by [`Lu`].
    fn solve_reduced<const S: usize>(
        p: &Pairs,
        th: &Thermal,
        r: usize,
        rhs_mat: &mut Mat,
        lu: &mut Lu,
        dt: &mut Mat,
    ) -> Result<(), Error> {
        const SYSTEM: &str = "HCS density derivatives";
        let s = sized::<S>(p.s);
        let m = s - 1;
        // r < s (the reference species); the bound stated so that every index below is known in range.
        let r = r.min(m);
        let row = |a: usize| rotated(s, r, a + 1);
        let (n, t_i) = (&p.n[..s], &th.t_i[..s]);
        let dt = &mut dt.as_mut_slice()[..s * s];
        let rhs = &rhs_mat.as_mut_slice()[..m * s];
        if m == 1 {
            // s = 2: M is a scalar (the solver's [`Thermal::slope`]), v_oj = −(∂ζ_o/∂n_j − ∂ζ_r/∂n_j)/M.
            let a = th.slope;
            // Singular unless non-zero and finite (a − a = 0 exactly when a is finite).
            #[allow(clippy::eq_op)]
            if !(a != 0.0 && a - a == 0.0) {
                return Err(Error::Singular { system: SYSTEM });
            }
            let inv = 1.0 / a;
            for j in 0..s {
                dt[row(0) * s + j] = rhs[j] * inv;
            }
        } else if m == 2 {
            let a = &th.newton[..4];
            let a = [a[0], a[1], a[2], a[3]];
            let lu = Lu2::factor(a).ok_or(Error::Singular { system: SYSTEM })?;
            for j in 0..s {
                let v = lu.solve([rhs[j], rhs[s + j]]);
                for (a, v) in v.into_iter().enumerate() {
                    dt[row(a) * s + j] = v;
                }
            }
        } else if m > 2 {
            lu.matrix().as_mut_slice()[..m * m].copy_from_slice(&th.newton[..m * m]);
            lu.factor_reduced::<S>(SYSTEM)?;
            lu.substitute_reduced::<S>(rhs_mat);
            let v = &rhs_mat.as_slice()[..m * s];
            for a in 0..m {
                dt[row(a) * s..(row(a) + 1) * s].copy_from_slice(&v[a * s..(a + 1) * s]);
            }
        }
        // a_j = (T − T_j − Σ_{l≠r} n_l T_l v_lj)/Σ_l n_l T_l, then ∂T_l/∂n_j = T_l (a_j + v_lj), and
        // ∂T_r/∂n_j = T_r a_j (s = 1: no equation besides Σ_l n_l T_l = nT).
        let inv = 1.0 / n.iter().zip(t_i).map(|(a, b)| a * b).sum::<f64>();
        if s <= 5 {
            temperature_derivatives_by_columns(s, r, p.temperature, n, t_i, inv, dt);
        } else {
            temperature_derivatives_by_rows(s, r, p.temperature, n, t_i, inv, dt);
        }
        Ok(())
    }
}

/// ∂T_l/∂n_j = T_l (a_j + v_lj) and ∂T_r/∂n_j = T_r a_j in the s × s `dt`, whose rows l ≠ r hold
/// v_lj, with a_j = (T − T_j − Σ_{l≠r} n_l T_l v_lj)·`inv` (`inv` = 1/Σ_l n_l T_l; see
/// [`HcsDerivatives::solve_reduced`]); one column j at a time, the sums in registers (for small s,
/// where the loops unroll; the row form [`temperature_derivatives_by_rows`] measured +50 at s = 2, +80
/// at s = 3, +150 at s = 5, and −1.6k at s = 10).
#[inline(always)]
fn temperature_derivatives_by_columns(s: usize, r: usize, t: f64, n: &[f64], t_i: &[f64], inv: f64, dt: &mut [f64]) {
    let row = |a: usize| a + usize::from(a >= r);
    for j in 0..s {
        let mut acc = t - t_i[j];
        for a in 0..s - 1 {
            let l = row(a);
            acc -= n[l] * t_i[l] * dt[l * s + j];
        }
        let a_j = acc * inv;
        for a in 0..s - 1 {
            let l = row(a);
            dt[l * s + j] = t_i[l] * (a_j + dt[l * s + j]);
        }
        dt[r * s + j] = t_i[r] * a_j;
    }
}

/// [`temperature_derivatives_by_columns`] row by row (contiguous rows, vectorised; for larger s):
/// row r of `dt` accumulates T − T_j − Σ_{l≠r} n_l T_l v_lj (l in increasing order, as the column
/// form), which becomes a_j.
#[inline(always)]
fn temperature_derivatives_by_rows(s: usize, r: usize, t: f64, n: &[f64], t_i: &[f64], inv: f64, dt: &mut [f64]) {
    let (before, rest) = dt.split_at_mut(r * s);
    let (a_row, after) = rest.split_at_mut(s);
    for (x, t_j) in a_row.iter_mut().zip(t_i) {
        *x = t - t_j;
    }
    for (l, dt_l) in
        before.chunks_exact(s).enumerate().chain(after.chunks_exact(s).enumerate().map(|(b, x)| (b + r + 1, x)))
    {
        let c = n[l] * t_i[l];
        for (x, y) in a_row.iter_mut().zip(dt_l) {
            *x -= c * y;
        }
    }
    for x in a_row.iter_mut() {
        *x *= inv;
    }
    for (l, dt_l) in
        before.chunks_exact_mut(s).enumerate().chain(after.chunks_exact_mut(s).enumerate().map(|(b, x)| (b + r + 1, x)))
    {
        let t_l = t_i[l];
        for (x, a) in dt_l.iter_mut().zip(a_row.iter()) {
            *x = t_l * (a + *x);
        }
    }
    for x in a_row.iter_mut() {
        *x *= t_i[r];
    }
}

/// The right-hand sides of the reduced system of [`HcsDerivatives::update`],
/// d_kj = ∂ζ_r/∂n_j − ∂ζ_k/∂n_j for the rows k ≠ r (row a: k = (r + a + 1) mod s, the order of
/// [`Thermal::newton`]) into the (s − 1) × s `out`.
/// Without `RANK2`, `base` is the s × s table ∂ζ_i/∂n_j; with it, `base` holds Z_ij χ_ij and
/// ∂ζ_i/∂n_j = Z_ij χ_ij + Σ_a V_a,i w_a,j (the two-moment form, `rank2` = (V, w_0, w_1)), so that
/// d_kj = (Z_rj χ_rj − Z_kj χ_kj) + Σ_a (V_a,r − V_a,k) w_a,j without the s × s table.
#[inline(always)]
fn reduced_rhs<const S: usize, const RANK2: bool>(
    s: usize,
    r: usize,
    base: &[f64],
    rank2: (&[f64], &[f64], &[f64]),
    out: &mut [f64],
) {
    let s = sized::<S>(s);
    let m = s - 1;
    let (base, rhs) = (&base[..s * s], &mut out[..m * s]);
    let base_r = &base[r * s..(r + 1) * s];
    for a in 0..m {
        let k = rotated(s, r, a + 1);
        let base_k = &base[k * s..(k + 1) * s];
        let row = &mut rhs[a * s..(a + 1) * s];
        let (v, g0, g1) = if RANK2 { (&rank2.0[..2 * s], &rank2.1[..s], &rank2.2[..s]) } else { rank2 };
        let dv = if RANK2 { (v[r] - v[k], v[s + r] - v[s + k]) } else { (0.0, 0.0) };
        for j in 0..s {
            let mut x = base_r[j] - base_k[j];
            if RANK2 {
                x += dv.0 * g0[j] + dv.1 * g1[j];
            }
            row[j] = x;
        }
    }
}

/// The pair tables at the solution (`th`) for [`HcsDerivatives::update`], over ordered pairs:
/// Z_ij = (2B/d) σ_ij^(d−1) ε_ij w_ij [2 − ε_ij(1 + t_ij)] = ζ_ij/(n_j χ_ij) (with `FACT`, Z_ij χ_ij) into
/// `z` and, with `FACT` (the two-moment form ∂χ_ij/∂n_k = Σ_a F_a,ij w_a,k of `f`), also
/// V_a,i = Σ_j n_j Z_ij F_a,ij into `v`. The Newton matrix is the solver's ([`Thermal::slope`],
/// [`Thermal::newton`]), and so are the tables of ∂ζ⁽⁰⁾/∂n_k ([`CoolingTables`]).
#[inline(always)]
fn solution_tables<const S: usize, const FACT: bool>(
    p: &Pairs,
    th: &Thermal,
    f: Option<crate::contact::MomentFactors<'_>>,
    z: &mut [f64],
    v: &mut [f64],
) {
    let s = sized::<S>(p.s);
    let k = 2.0 * p.c.b / p.c.d;
    let (n, chi) = (&p.n[..s], &p.chi[..s * s]);
    let (sigma_dm1, eps, w, t) = (&p.sigma_dm1[..s * s], &p.eps[..s * s], &th.w[..s * s], &th.t[..s * s]);
    let (z, v) = (&mut z[..s * s], &mut v[..2 * s]);
    let (f0, f1): (&[f64], &[f64]) = match f {
        Some(f) if FACT => (&f.dchi_dx[0][..s * s], &f.dchi_dx[1][..s * s]),
        _ => (&[], &[]),
    };
    for i in 0..s {
        let range = i * s..(i + 1) * s;
        let (w_i, t_i, e_i, sd_i, chi_i) =
            (&w[range.clone()], &t[range.clone()], &eps[range.clone()], &sigma_dm1[range.clone()], &chi[range.clone()]);
        let z_i = &mut z[range];
        let (mut v0, mut v1) = (-0.0, -0.0);
        for j in 0..s {
            let e = e_i[j];
            // c0 w with c0 = (2B/d) σ^(d−1) ε.
            let c0w = k * sd_i[j] * e * w_i[j];
            let zz = c0w * (2.0 - e - e * t_i[j]);
            // Z_ij, or with the two-moment form Z_ij χ_ij (see `reduced_rhs`).
            z_i[j] = if FACT { zz * chi_i[j] } else { zz };
            if FACT {
                let nz = n[j] * zz;
                v0 += nz * f0[i * s + j];
                v1 += nz * f1[i * s + j];
            }
        }
        if FACT {
            v[i] = v0;
            v[s + i] = v1;
        }
    }
}

/// Without the two-moment form of ∂χ/∂n: one pass over ∂χ_ij/∂n_k for two density derivatives at
/// fixed T_l: ∂ζ_i/∂n_k (spec §3.3) into `jn`: with ζ_ij = n_j χ_ij Z_ij (`z` holds Z_ij),
/// ∂ζ_i/∂n_k = Z_ik χ_ik + Σ_j n_j Z_ij ∂χ_ij/∂n_k (written so that a zero density n_k is harmless);
/// and the ∂χ term Σ_ij q_ij ∂χ_ij/∂n_k of ∂ζ⁽⁰⁾/∂n_k (`q` of [`CoolingTables`]), added to
/// `t`. `nz` is scratch for one row of n_j Z_ij.
fn density_jacobians<const S: usize>(p: &Pairs, z: &[f64], q: &[f64], nz: &mut [f64], jn: &mut [f64], t: &mut [f64]) {
    let s = sized::<S>(p.s);
    let (n, chi, nz, t) = (&p.n[..s], &p.chi[..s * s], &mut nz[..s], &mut t[..s]);
    let (z, q, jn) = (&z[..s * s], &q[..s * s], &mut jn[..s * s]);
    for i in 0..s {
        let row = i * s..(i + 1) * s;
        let (z_i, q_i, chi_i, jn_i) = (&z[row.clone()], &q[row.clone()], &chi[row.clone()], &mut jn[row]);
        for j in 0..s {
            nz[j] = n[j] * z_i[j];
        }
        for k in 0..s {
            let dchi = &p.contact.dchi_row(k, i)[..s];
            let (mut via_chi, mut tk) = (-0.0, -0.0);
            for j in 0..s {
                via_chi += nz[j] * dchi[j];
                tk += q_i[j] * dchi[j];
            }
            jn_i[k] = z_i[k] * chi_i[k] + via_chi;
            t[k] += tk;
        }
    }
}

/// ∂ζ⁽⁰⁾/∂n_k of seed Eq. (6.6b), ζ⁽⁰⁾ = (B/(2dnT)) Σ_ij c_ij χ_ij n_i n_j w_ij³ with
/// c_ij = (1−α²) m^red σ^(d−1): the density terms (in `t`, D_k of [`CoolingTables`] and
/// the ∂χ pass: the δ_ik n_j and n_i δ_jk terms and Σ_ij q_ij ∂χ_ij/∂n_k, q_ij = c_ij w_ij³ n_i n_j),
/// plus ∂w_ij³/∂n_k = 3w_ij(∂T_i/∂n_k/m_i + ∂T_j/∂n_k/m_j), which sums to Σ_i R_i ∂T_i/∂n_k with
/// R_i = Σ_j (b_ij + b_ji)/m_i, b_ij = 3 c_ij χ_ij n_i n_j w_ij (`rsum`); then −ζ⁽⁰⁾/n from the prefactor.
/// The row and column sums keep the temperature part O(s²). `(pre, n_total)` are B/(2d nT) and n, as
/// [`CoolingTables::update`] computed them.
fn cooling_rate_derivatives<const S: usize>(
    s: usize,
    (pre, n_total): (f64, f64),
    zeta0: f64,
    dt: &Mat,
    rsum: &[f64],
    t: &mut [f64],
) {
    let s = sized::<S>(s);
    let (dt, rsum, t) = (&dt.as_slice()[..s * s], &rsum[..s], &mut t[..s]);
    for i in 0..s {
        let dt_i = &dt[i * s..(i + 1) * s];
        for k in 0..s {
            t[k] += rsum[i] * dt_i[k];
        }
    }
    for t_k in t.iter_mut() {
        *t_k = pre * *t_k - zeta0 / n_total;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::workload::Workload;

    /// ζ⁽⁰⁾ read off the [`CoolingTables`] (½ Σ_k n_k D_k) equals seed Eq. (6.6b) summed over pairs
    /// ([`cooling_rate`]) to round-off, on the random workload for s = 1 … 5.
    #[test]
    fn cooling_tables_give_the_cooling_rate() {
        for s in 1..=5 {
            let (states, w) = (20, Workload::generate(s, 20, 3));
            let mut p = Pairs::for_mixture(&w.mixture);
            let (mut solver, mut th) = (HcsSolver::new(s), Thermal::with_species(s));
            for k in 0..states {
                let species = k * s..(k + 1) * s;
                p.m.copy_from_slice(&w.mass[species.clone()]);
                p.diameter.copy_from_slice(&w.diameter[species.clone()]);
                p.set_mechanics(Some(&w.restitution[k * s * s..(k + 1) * s * s]));
                let n: Vec<f64> = w.volume_fraction[species]
                    .iter()
                    .zip(&p.diameter)
                    .map(|(phi, d)| phi * 6.0 / (std::f64::consts::PI * d * d * d))
                    .collect();
                p.update(&n, w.temperature[k]);
                solver.solve(&p, &mut th, &SolverOptions::default(), None).unwrap();
                let (fused, direct) = (solver.hcs.zeta0, cooling_rate(&p, &th));
                assert!((fused - direct).abs() <= 1e-14 * direct, "s = {s}: {fused} vs {direct}");
            }
        }
    }
}
