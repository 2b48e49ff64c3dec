//! Homogeneous cooling state in the leading Sonine (Maxwellian) approximation, spec §3:
//! the temperature ratios γ_i = T_i/T from ζ_1 = … = ζ_s with Σ_i x_i γ_i = 1, and ζ⁽⁰⁾.
//!
//! Solver. The partial cooling rates are homogeneous of degree ½ in the T_i (ζ_ij ∝ w_ij, while
//! t_ij is scale-free), so the s − 1 equations ζ_k = ζ_r (r = the most abundant species) fix the
//! ratios only; the normalisation Σ x_i γ_i = 1 is applied at the end. The unknowns are
//! u_k = ln(γ_k/γ_r), which keeps every temperature positive; the iterate is held as the ratios
//! e^{u_k} and updated multiplicatively, so that no exp/ln is taken per evaluation. Each evaluation is
//! one fused pass over the pairs for the rates, the residual scales and the Jacobian, in kernels
//! specialised on s (`with_size!`). Methods, in order:
//! 1. damped Newton with the exact Jacobian (backtracking on the scaled residual, steps ≤ 2 in u; the
//!    final polishing step reuses the last factorisation);
//! 2. for s = 2, bracketing (sign change of ζ_1 − ζ_2 in ln(T_2/T_1) is guaranteed, regula falsi);
//! 3. for any s, continuation in α from the elastic state (γ_i = 1 at α = 1), Newton at each step.
//!
//! Tolerance: every residual ζ_k − ζ_r is measured against the size of the terms that make up ζ_k
//! (at least the collision frequency ν_k = (2B/d) Σ_j n_j χ_kj σ_kj^(d−1) w_kj of the species
//! involved) — relative, unit-free, and above round-off even for extreme mass or size ratios.

use crate::error::Error;
use crate::linalg::{Lu, Mat, sized};
use crate::pair::{Pairs, Thermal};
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
    /// Final scaled residual max_k |ζ_k − ζ_r| / max(ν_k, ν_r).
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

/// One ordered pair (i, j) of the partial cooling rates: ζ_ij, the scale of its terms, its exact
/// log-derivatives, and Z_ij = ζ_ij/(n_j χ_ij).
#[derive(Debug, Clone, Copy)]
struct PairRate {
    zeta: f64,
    scale: f64,
    d_i: f64,
    d_j: f64,
    z: f64,
}

/// ζ_ij = (2B/d) n_j χ_ij σ_ij^(d−1) ε_ij w_ij [2 − ε_ij(1 + t_ij)] (spec §3.1), the scale
/// c w_ij [1 + ε_ij(2 + ε_ij(1+t_ij))] of its terms (c = (2B/d) n_j χ_ij σ_ij^(d−1); at least the collision
/// frequency c w_ij) used to measure residuals, and the exact log-derivatives
/// (∂ζ_ij/∂ln T_i, ∂ζ_ij/∂ln T_j) = cε[(s_i/w)h + wεt, (s_j/w)h − wεt], h = 2 − ε(1+t) (spec §3.3).
/// Arguments: `c0` = (2B/d) σ_ij^(d−1), `nchi` = n_j χ_ij, w = w_ij and its inverse, t = t_ij = s_j/s_i.
#[inline(always)]
fn zeta_pair(c0: f64, nchi: f64, eps: f64, w: f64, inv_w: f64, s_i: f64, s_j: f64, t: f64) -> PairRate {
    let h = 2.0 - eps * (1.0 + t);
    let c = c0 * nchi;
    let ce = c * eps;
    let wet = w * eps * t;
    let z = c0 * eps * w * h;
    // The scale is the size of the terms summed (collision frequency c·w and the two parts of ζ_ij),
    // so that the residual is measured against its own round-off floor even when t_ij is extreme.
    PairRate {
        zeta: nchi * z,
        scale: c * w * (1.0 + eps * (2.0 + eps * (1.0 + t))),
        d_i: ce * (s_i * inv_w * h + wet),
        d_j: ce * (s_j * inv_w * h - wet),
        z,
    }
}

/// Partial cooling rates ζ_i = Σ_j ζ_ij (spec §3.1) at s_i = T_i/m_i and w_ij = √(2(s_i + s_j))
/// (row-major), the scales ν_i = Σ_j (scale of ζ_ij) of [`zeta_pair`], and optionally the exact
/// Jacobian ∂ζ_i/∂ln T_l (row-major) and the pair table Z_ij = ζ_ij/(n_j χ_ij), in one pass over pairs.
#[inline(always)]
fn pair_rates<const S: usize>(
    p: &Pairs,
    s_i: &[f64],
    w: &[f64],
    zeta: &mut [f64],
    nu: &mut [f64],
    mut jac: Option<&mut [f64]>,
    mut z: Option<&mut [f64]>,
) {
    let s = sized::<S>(p.s);
    let (s_i, w, zeta, nu) = (&s_i[..s], &w[..s * s], &mut zeta[..s], &mut nu[..s]);
    let (n, chi, sigma_dm1, eps) = (&p.n[..s], &p.chi[..s * s], &p.sigma_dm1[..s * s], &p.eps[..s * s]);
    let k = 2.0 * p.c.b / p.c.d;
    for i in 0..s {
        let (mut zeta_i, mut nu_i, mut d_ii) = (0.0, 0.0, 0.0);
        for j in 0..s {
            let ij = i * s + j;
            let w = w[ij];
            let pr = zeta_pair(k * sigma_dm1[ij], n[j] * chi[ij], eps[ij], w, 1.0 / w, s_i[i], s_i[j], s_i[j] / s_i[i]);
            zeta_i += pr.zeta;
            nu_i += pr.scale;
            d_ii += pr.d_i;
            if let Some(jm) = jac.as_deref_mut() {
                jm[..s * s][ij] = pr.d_j;
            }
            if let Some(zt) = z.as_deref_mut() {
                zt[..s * s][ij] = pr.z;
            }
        }
        zeta[i] = zeta_i;
        nu[i] = nu_i;
        if let Some(jm) = jac.as_deref_mut() {
            jm[..s * s][i * s + i] += d_ii;
        }
    }
}

/// w_ij = √(2(s_i + s_j)) (row-major), once per unordered pair.
#[inline(always)]
fn thermal_speeds<const S: usize>(s: usize, s_i: &[f64], w: &mut [f64]) {
    let s = sized::<S>(s);
    let (s_i, w) = (&s_i[..s], &mut w[..s * s]);
    for i in 0..s {
        for j in i..s {
            let v = (2.0 * (s_i[i] + s_i[j])).sqrt();
            w[i * s + j] = v;
            w[j * s + i] = v;
        }
    }
}

/// Partial cooling rates ζ_i = Σ_j ζ_ij (spec §3.1) at partial temperatures `t_i`, and the scales ν_i
/// (at least the collision frequencies) against which the solver measures residuals.
pub fn partial_cooling_rates(p: &Pairs, t_i: &[f64], zeta: &mut [f64], nu: &mut [f64]) {
    let s_i: Vec<f64> = t_i.iter().zip(&p.m).map(|(t, m)| t / m).collect();
    let mut w = vec![0.0; p.s * p.s];
    crate::with_size!(p.s, S => {
        thermal_speeds::<S>(p.s, &s_i, &mut w);
        pair_rates::<S>(p, &s_i, &w, zeta, nu, None, None)
    });
}

/// Total cooling rate, seed Eq. (6.6b) with Maxwellian f_i⁽⁰⁾ (⟨g³⟩ = w_ij³ Γ((d+3)/2)/Γ(d/2)):
/// ζ⁽⁰⁾ = (B/(2d nT)) Σ_ij (1−α_ij²) m_ij^red χ_ij σ_ij^(d−1) n_i n_j w_ij³.
/// Identically equal to Σ_i x_i γ_i ζ_i, but free of the cancellation of the elastic energy
/// exchange, so it keeps full relative precision as α → 1 (and is exactly 0 at α = 1).
pub fn cooling_rate(p: &Pairs, th: &Thermal) -> f64 {
    crate::with_size!(p.s, S => cooling_rate_sized::<S>(p, th))
}

fn cooling_rate_sized<const S: usize>(p: &Pairs, th: &Thermal) -> f64 {
    let s = sized::<S>(p.s);
    let (m, n) = (&p.m[..s], &p.n[..s]);
    let (alpha, mu, chi, sigma_dm1, w) =
        (&p.alpha[..s * s], &p.mu[..s * s], &p.chi[..s * s], &p.sigma_dm1[..s * s], &th.w[..s * s]);
    let mut sum = 0.0;
    for i in 0..s {
        for j in 0..s {
            let ij = i * s + j;
            // m_ij^red = m_i μ_ji
            let m_red = m[i] * mu[j * s + i];
            sum +=
                (1.0 - alpha[ij] * alpha[ij]) * m_red * chi[ij] * sigma_dm1[ij] * n[i] * n[j] * w[ij] * w[ij] * w[ij];
        }
    }
    p.c.b / (2.0 * p.c.d * n.iter().sum::<f64>() * p.temperature) * sum
}

/// e^x for the update of the log-ratios u_k by a Newton step x: the [3/3] Padé approximant for
/// |x| ≤ ½ (relative error ≈ x⁷/100800, below 1e-7, so the update is still u + x + O(x⁷) and Newton's
/// convergence is unchanged; at the small steps of the final iterations it is e^x to round-off),
/// the exponential otherwise.
#[inline]
fn exp_step(x: f64) -> f64 {
    if x.abs() <= 0.5 {
        let x2 = x * x;
        let even = 1.0 + x2 * (1.0 / 10.0);
        let odd = x * (0.5 + x2 * (1.0 / 120.0));
        (even + odd) / (even - odd)
    } else {
        x.exp()
    }
}

/// Rates and Jacobian at one point of the solver.
#[derive(Debug, Clone)]
struct Rates {
    s_i: Vec<f64>,
    w: Vec<f64>,
    zeta: Vec<f64>,
    nu: Vec<f64>,
    jac: Mat,
}

impl Rates {
    /// Evaluates at ratios g (T_i = T g_i, g_i = e^{u_i}), Jacobian included; returns (Σ_k f_k²,
    /// max_k |f_k|) with the scaled residuals f_k = (ζ_k − ζ_r)/max(ν_k, ν_r), k ≠ r.
    fn eval<const S: usize>(&mut self, p: &Pairs, r: usize, g: &[f64]) -> (f64, f64) {
        let s = sized::<S>(p.s);
        let (g, m, s_i) = (&g[..s], &p.m[..s], &mut self.s_i[..s]);
        for k in 0..s {
            s_i[k] = p.temperature * g[k] / m[k];
        }
        thermal_speeds::<S>(s, s_i, &mut self.w);
        pair_rates::<S>(p, s_i, &self.w, &mut self.zeta, &mut self.nu, Some(self.jac.as_mut_slice()), None);
        let (zeta, nu) = (&self.zeta[..s], &self.nu[..s]);
        let (mut sq, mut mx) = (0.0, 0.0f64);
        for k in 0..s {
            if k != r {
                let f = (zeta[k] - zeta[r]) / nu[k].max(nu[r]);
                sq += f * f;
                mx = mx.max(f.abs());
            }
        }
        if sq.is_finite() { (sq, mx) } else { (f64::INFINITY, f64::INFINITY) }
    }
}

/// The HCS solver with its working arrays (reused from state to state).
#[derive(Debug, Clone)]
pub struct HcsSolver {
    /// The latest solution.
    pub hcs: Hcs,
    /// The iterate as ratios g_k = e^{u_k} = T_k/T_r (g_r = 1).
    g: Vec<f64>,
    step: Vec<f64>,
    trial: Vec<f64>,
    rates: Rates,
    lu: Lu,
    rhs: Mat,
    continuation: Option<Box<Pairs>>,
}

impl HcsSolver {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        let m = s.max(2) - 1;
        Self {
            hcs: Hcs::with_species(s),
            g: vec![1.0; s],
            step: vec![0.0; s],
            trial: vec![1.0; s],
            rates: Rates {
                s_i: vec![0.0; s],
                w: vec![0.0; s * s],
                zeta: vec![0.0; s],
                nu: vec![0.0; s],
                jac: Mat::zeros(s, s),
            },
            lu: Lu::new(m),
            rhs: Mat::zeros(m, 1),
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

    fn solve_sized<const S: usize>(
        &mut self,
        p: &Pairs,
        th: &mut Thermal,
        opts: &SolverOptions,
        warm_start: Option<&[f64]>,
    ) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        self.g.fill(1.0);
        let mut report = SolverReport { method: SolverMethod::Exact, iterations: 0, residual: 0.0, converged: true };
        if s > 1 && !p.is_elastic() {
            let r = p.most_abundant();
            if let Some(w) = warm_start.filter(|w| w.len() == s && w.iter().all(|x| x.is_finite() && *x > 0.0)) {
                for k in 0..s {
                    self.g[k] = w[k] / w[r];
                }
            }
            let (mut ok, mut it, mut res) = self.newton::<S>(p, r, opts);
            report.method = SolverMethod::Newton;
            if !ok && s == 2 {
                let (ok2, it2, res2) = self.bracket::<S>(p, r, opts);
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
        }
        self.normalise::<S>(p, th, report);
        Ok(())
    }

    /// Newton direction from the last evaluation into `step` (u_r fixed at 0); false if singular.
    /// The s − 1 equations are ζ_k − ζ_r = 0 (k ≠ r) in the unknowns u_l (l ≠ r). With `refactor`
    /// false, the factorisation of the previous call is reused (a simplified-Newton step, for the
    /// polishing step only: there the previous Jacobian is within the last step size of the current one,
    /// so the step still reaches round-off).
    fn direction<const S: usize>(&mut self, p: &Pairs, r: usize, refactor: bool) -> bool {
        let s = sized::<S>(p.s);
        let m = s - 1;
        let idx = |a: usize| if a < r { a } else { a + 1 };
        let (jac, zeta) = (&self.rates.jac.as_slice()[..s * s], &self.rates.zeta[..s]);
        let rhs = &mut self.rhs.as_mut_slice()[..m];
        for (a, k) in (0..m).map(idx).enumerate() {
            rhs[a] = zeta[r] - zeta[k];
        }
        if refactor {
            let jac_r = &jac[r * s..(r + 1) * s];
            let a = &mut self.lu.matrix().as_mut_slice()[..m * m];
            for (row_a, k) in (0..m).map(idx).enumerate() {
                let jac_k = &jac[k * s..(k + 1) * s];
                for (b, l) in (0..m).map(idx).enumerate() {
                    a[row_a * m + b] = jac_k[l] - jac_r[l];
                }
            }
        }
        if m == 1 {
            // s = 2: one equation, solved directly (the 1 × 1 LU, without its set-up).
            let (a, rhs) = (self.lu.matrix().as_slice()[0], &mut self.rhs.as_mut_slice()[0]);
            *rhs /= a;
            if a == 0.0 || !a.is_finite() || !rhs.is_finite() {
                return false;
            }
        } else if (refactor && self.lu.factor("HCS Newton").is_err())
            || self.lu.solve(&mut self.rhs, "HCS Newton").is_err()
        {
            return false;
        }
        let (step, rhs) = (&mut self.step[..s], &self.rhs.as_slice()[..m]);
        step[r] = 0.0;
        for (a, &x) in rhs.iter().enumerate() {
            step[idx(a)] = x;
        }
        true
    }

    /// Damped Newton from `g` (steps ≤ 2 in u, Armijo backtracking on the scaled residual, then —
    /// unless the residual is already at round-off — one polishing step kept only if it reduces it);
    /// returns (converged, iterations, residual).
    fn newton<const S: usize>(&mut self, p: &Pairs, r: usize, opts: &SolverOptions) -> (bool, usize, f64) {
        let s = sized::<S>(p.s);
        let (mut merit, mut res) = self.rates.eval::<S>(p, r, &self.g);
        let (mut polish, mut factored) = (0, false);
        for it in 0..opts.max_iterations {
            let converged = res <= opts.tolerance;
            // One polishing step once converged, unless already at round-off.
            if converged && (res <= 1e-15 || polish == 1) {
                return (true, it, res);
            }
            if !self.direction::<S>(p, r, !(converged && factored)) {
                return (converged, it, res);
            }
            factored = true;
            let big = self.step[..s].iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let mut lambda = if big > 2.0 { 2.0 / big } else { 1.0 };
            let tries = if converged { 1 } else { 40 };
            let mut accepted = false;
            for _ in 0..tries {
                let (g, step, trial) = (&self.g[..s], &self.step[..s], &mut self.trial[..s]);
                for k in 0..s {
                    // u_k + λ δ_k
                    trial[k] = g[k] * exp_step(lambda * step[k]);
                }
                let (m_new, r_new) = self.rates.eval::<S>(p, r, &self.trial);
                let armijo = m_new <= (1.0 - 1e-4 * lambda) * merit;
                if armijo || (converged && m_new < merit) {
                    std::mem::swap(&mut self.g, &mut self.trial);
                    (merit, res) = (m_new, r_new);
                    accepted = true;
                    break;
                }
                lambda *= 0.5;
            }
            if !accepted {
                return (converged, it, res);
            }
            if converged {
                polish += 1;
            }
        }
        (res <= opts.tolerance, opts.max_iterations, res)
    }

    /// s = 2 fallback: regula falsi (Illinois) on y = u_o − u_r, whose residual changes sign:
    /// f > 0 for y → −∞ (species o cold), f < 0 for y → +∞.
    fn bracket<const S: usize>(&mut self, p: &Pairs, r: usize, opts: &SolverOptions) -> (bool, usize, f64) {
        let o = 1 - r;
        let f = |y: f64, this: &mut Self| -> f64 {
            this.trial[r] = 1.0;
            this.trial[o] = y.exp();
            let (zeta, nu) = {
                let rt = &mut this.rates;
                rt.eval::<S>(p, r, &this.trial);
                (&rt.zeta, &rt.nu)
            };
            (zeta[r] - zeta[o]) / nu[r].max(nu[o])
        };
        let y0 = self.g[o].ln();
        let (mut lo, mut hi) = (y0 - 1.0, y0 + 1.0);
        let (mut f_lo, mut f_hi) = (f(lo, self), f(hi, self));
        let mut it = 0;
        while (f_lo <= 0.0 || f_lo.is_nan()) && lo > -700.0 {
            lo -= 2.0 * (hi - lo);
            f_lo = f(lo, self);
            it += 1;
        }
        while (f_hi >= 0.0 || f_hi.is_nan()) && hi < 700.0 {
            hi += 2.0 * (hi - lo);
            f_hi = f(hi, self);
            it += 1;
        }
        if !(f_lo > 0.0 && f_hi < 0.0) {
            return (false, it, f64::INFINITY);
        }
        let (mut y, mut side) = (lo, 0i8);
        for _ in 0..400 {
            it += 1;
            y = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
            let fy = f(y, self);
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
        let (_, res) = self.rates.eval::<S>(p, r, &self.g);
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

    /// γ_i = g_i/Σ_j x_j g_j, T_i = γ_i T, and ζ⁽⁰⁾ by [`cooling_rate`].
    fn normalise<const S: usize>(&mut self, p: &Pairs, th: &mut Thermal, report: SolverReport) {
        let s = sized::<S>(p.s);
        let (g, n) = (&self.g[..s], &p.n[..s]);
        let norm = g.iter().zip(n).map(|(gi, ni)| ni * gi).sum::<f64>() / n.iter().sum::<f64>();
        let hcs = &mut self.hcs;
        for k in 0..s {
            hcs.gamma[k] = g[k] / norm;
            hcs.t_i[k] = hcs.gamma[k] * p.temperature;
        }
        th.update(p, &hcs.t_i);
        hcs.zeta0 = cooling_rate_sized::<S>(p, th);
        hcs.report = report;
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
    jt: Mat,
    jn: Mat,
    z: Mat,
    q: Mat,
    zeta: Vec<f64>,
    nu: Vec<f64>,
    row: Vec<f64>,
    rsum: Vec<f64>,
    lu: Lu,
}

impl HcsDerivatives {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        Self {
            dt: Mat::zeros(s, s),
            dzeta0: vec![0.0; s],
            jt: Mat::zeros(s, s),
            jn: Mat::zeros(s, s),
            z: Mat::zeros(s, s),
            q: Mat::zeros(s, s),
            zeta: vec![0.0; s],
            nu: vec![0.0; s],
            row: vec![0.0; s],
            rsum: vec![0.0; s],
            lu: Lu::new(s),
        }
    }

    /// ∂T_l/∂n_j.
    #[inline]
    pub fn dt(&self, l: usize, j: usize) -> f64 {
        self.dt[(l, j)]
    }

    /// Solves the linearised HCS equations for ∂T_l/∂n_j (spec §3.3): row r (the reference species)
    /// is the derivative of Σ_l n_l T_l = nT, Σ_l n_l ∂T_l/∂n_j = T − T_j; rows k ≠ r are the
    /// derivatives of ζ_k − ζ_r = 0. Then ∂ζ⁽⁰⁾/∂n_j by differentiating seed Eq. (6.6b) (see
    /// [`cooling_rate`]) along the solution, which keeps full precision as α → 1.
    pub fn update(&mut self, p: &Pairs, th: &Thermal, zeta0: f64) -> Result<(), Error> {
        crate::with_size!(p.s, S => self.update_sized::<S>(p, th, zeta0))
    }

    fn update_sized<const S: usize>(&mut self, p: &Pairs, th: &Thermal, zeta0: f64) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        let r = p.most_abundant();
        // ∂ζ_k/∂ln T_l and Z_ij at the solution, in one pass over pairs.
        pair_rates::<S>(
            p,
            &th.s_i,
            &th.w,
            &mut self.zeta,
            &mut self.nu,
            Some(self.jt.as_mut_slice()),
            Some(self.z.as_mut_slice()),
        );
        // The pair tables of ∂ζ⁽⁰⁾/∂n_k, then ∂ζ_i/∂n_k and the ∂χ part of ∂ζ⁽⁰⁾/∂n_k in one pass
        // over ∂χ_ij/∂n_k; the part through ∂T_l/∂n_k follows the solve.
        cooling_rate_pair_tables::<S>(p, th, &mut self.q, &mut self.rsum, &mut self.dzeta0);
        density_jacobians::<S>(p, &self.z, &self.q, &mut self.row, &mut self.jn, &mut self.dzeta0);
        let (n, t_i) = (&p.n[..s], &th.t_i[..s]);
        let (jt, jn) = (&self.jt.as_slice()[..s * s], &self.jn.as_slice()[..s * s]);
        let (jt_r, jn_r) = (&jt[r * s..(r + 1) * s], &jn[r * s..(r + 1) * s]);
        let a = &mut self.lu.matrix().as_mut_slice()[..s * s];
        let b = &mut self.dt.as_mut_slice()[..s * s];
        for k in 0..s {
            let (a_k, b_k) = (&mut a[k * s..(k + 1) * s], &mut b[k * s..(k + 1) * s]);
            if k == r {
                a_k.copy_from_slice(n);
                for j in 0..s {
                    b_k[j] = p.temperature - t_i[j];
                }
            } else {
                let (jt_k, jn_k) = (&jt[k * s..(k + 1) * s], &jn[k * s..(k + 1) * s]);
                for l in 0..s {
                    a_k[l] = (jt_k[l] - jt_r[l]) / t_i[l];
                    b_k[l] = -(jn_k[l] - jn_r[l]);
                }
            }
        }
        self.lu.factor("HCS density derivatives")?;
        self.lu.solve(&mut self.dt, "HCS density derivatives")?;
        cooling_rate_derivatives::<S>(p, zeta0, &self.dt, &self.rsum, &mut self.dzeta0);
        Ok(())
    }
}

/// The pair tables of ∂ζ⁽⁰⁾/∂n_k (seed Eq. (6.6b), see [`cooling_rate_derivatives`]), with
/// c_ij = (1−α_ij²) m_ij^red σ_ij^(d−1): q_ij = c_ij w_ij³ n_i n_j into `q`, the sums
/// R_i = Σ_j (b_ij + b_ji)/m_i of b_ij = 3 c_ij χ_ij n_i n_j w_ij into `rsum`, and the δ_ik n_j and n_i δ_jk
/// terms Σ_j c_kj χ_kj w_kj³ n_j + Σ_i c_ik χ_ik w_ik³ n_i into `out`.
fn cooling_rate_pair_tables<const S: usize>(p: &Pairs, th: &Thermal, q: &mut Mat, rsum: &mut [f64], out: &mut [f64]) {
    let s = sized::<S>(p.s);
    let (m, n) = (&p.m[..s], &p.n[..s]);
    let (alpha, mu, chi, sigma_dm1, w) =
        (&p.alpha[..s * s], &p.mu[..s * s], &p.chi[..s * s], &p.sigma_dm1[..s * s], &th.w[..s * s]);
    let (q, rsum, out) = (&mut q.as_mut_slice()[..s * s], &mut rsum[..s], &mut out[..s]);
    rsum.fill(0.0);
    out.fill(0.0);
    for i in 0..s {
        for j in 0..s {
            let ij = i * s + j;
            // c_ij w_ij with m_ij^red = m_i μ_ji
            let cw = (1.0 - alpha[ij] * alpha[ij]) * m[i] * mu[j * s + i] * sigma_dm1[ij] * w[ij];
            let cw3 = cw * w[ij] * w[ij];
            q[ij] = cw3 * n[i] * n[j];
            let b = 3.0 * cw * chi[ij] * n[i] * n[j];
            rsum[i] += b;
            rsum[j] += b;
            out[i] += cw3 * chi[ij] * n[j];
            out[j] += cw3 * chi[ij] * n[i];
        }
    }
    for i in 0..s {
        rsum[i] /= m[i];
    }
}

/// One pass over ∂χ_ij/∂n_k for two density derivatives at fixed T_l:
/// ∂ζ_i/∂n_k (spec §3.3) into `jn`: with ζ_ij = n_j χ_ij Z_ij (`z` holds Z_ij),
/// ∂ζ_i/∂n_k = Z_ik χ_ik + Σ_j n_j Z_ij ∂χ_ij/∂n_k (written so that a zero density n_k is harmless);
/// and the ∂χ term Σ_ij q_ij ∂χ_ij/∂n_k of ∂ζ⁽⁰⁾/∂n_k (`q` from [`cooling_rate_pair_tables`]), added to
/// `t`. `nz` is scratch for one row of n_j Z_ij.
fn density_jacobians<const S: usize>(p: &Pairs, z: &Mat, q: &Mat, nz: &mut [f64], jn: &mut Mat, t: &mut [f64]) {
    let s = sized::<S>(p.s);
    let (n, chi, nz, t) = (&p.n[..s], &p.chi[..s * s], &mut nz[..s], &mut t[..s]);
    let (z, q, jn) = (&z.as_slice()[..s * s], &q.as_slice()[..s * s], &mut jn.as_mut_slice()[..s * s]);
    for i in 0..s {
        let row = i * s..(i + 1) * s;
        let (z_i, q_i, chi_i, jn_i) = (&z[row.clone()], &q[row.clone()], &chi[row.clone()], &mut jn[row]);
        for j in 0..s {
            nz[j] = n[j] * z_i[j];
        }
        for k in 0..s {
            let dchi = &p.contact.dchi_row(k, i)[..s];
            let (mut via_chi, mut tk) = (0.0, 0.0);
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
/// c_ij = (1−α²) m^red σ^(d−1): the density terms (in `t`, from [`cooling_rate_pair_tables`] and
/// [`density_jacobians`]: the δ_ik n_j and n_i δ_jk terms and Σ_ij q_ij ∂χ_ij/∂n_k, q_ij = c_ij w_ij³ n_i n_j),
/// plus ∂w_ij³/∂n_k = 3w_ij(∂T_i/∂n_k/m_i + ∂T_j/∂n_k/m_j), which sums to Σ_i R_i ∂T_i/∂n_k with
/// R_i = Σ_j (b_ij + b_ji)/m_i, b_ij = 3 c_ij χ_ij n_i n_j w_ij (`rsum`); then −ζ⁽⁰⁾/n from the prefactor.
/// The row and column sums keep the temperature part O(s²).
fn cooling_rate_derivatives<const S: usize>(p: &Pairs, zeta0: f64, dt: &Mat, rsum: &[f64], t: &mut [f64]) {
    let s = sized::<S>(p.s);
    let (n, dt, rsum, t) = (&p.n[..s], &dt.as_slice()[..s * s], &rsum[..s], &mut t[..s]);
    let n_total: f64 = n.iter().sum();
    let pre = p.c.b / (2.0 * p.c.d * n_total * p.temperature);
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
