//! Mass flux: thermal diffusion D_i^T, mobility D_ij^F and ordinary diffusion D_ij
//! (seed Eq. 4.6, j_0i = −Σ_j (m_i m_j n_j/ρ) D_ij ∇ln n_j − ρ D_i^T ∇ln T − Σ_j D_ij^F F_j;
//! spec §8–§10), each solved under Σ_i j_0i = 0 (spec §14.1).

use crate::Error;
use crate::hcs::HcsDerivatives;
use crate::linalg::{Lu, Mat, sized};
use crate::nonuniform::Nonuniform;
use crate::pair::{Pairs, Thermal};

/// The mass-flux coefficients, the operators they share and the working arrays.
#[derive(Debug, Clone)]
pub struct MassFlux {
    /// D_i^T (s × 1).
    pub thermal_diffusion: Mat,
    /// D_ij^F.
    pub force_mobility: Mat,
    /// D_ij.
    pub mutual_diffusion: Mat,
    /// ν_ij (spec §8.1).
    pub nu: Mat,
    /// Partial pressures p_i.
    pub partial_pressure: Vec<f64>,
    /// ∂p/∂n_j at constant T.
    pub dp: Vec<f64>,
    /// Per-pair tables of one state (see [`PairTables`]).
    tables: PairTables,
    /// Per-species scratch (2s) of the diffusion right-hand side.
    scratch: Vec<f64>,
    lu: Lu,
}

/// Per-pair factors, computed in one pass over the pairs and shared by ∂p/∂n_j and the diffusion
/// source (all s × s row-major, pair (i, l) at `i * s + l`; g_il = (1+α_il)σ_il^dχ_il):
/// - `a_over_n` = A_il/(d n_l) = 𝓑₂ n_i g_il (μ_li T_i + μ_il T_l), `half_a` = ½A_il/d, and
///   `c_il` = C_il/d = 𝓑₂ n_in_l μ_il g_il (A, C of [`diffusion_rhs`]);
/// - `q` = μ_li(1+α_il)σ_il^d n_iT_in_l, the weight of ∂χ_il/∂n_j in ∂p/∂n_j;
/// - `h` = Σ_l μ_li g_il n_l and `col` = Σ_i μ_li g_il n_iT_i (length s; see [`pressure_derivatives`]).
#[derive(Debug, Clone)]
struct PairTables {
    a_over_n: Vec<f64>,
    half_a: Vec<f64>,
    c_il: Vec<f64>,
    q: Vec<f64>,
    h: Vec<f64>,
    col: Vec<f64>,
}

impl PairTables {
    fn new(s: usize) -> Self {
        Self {
            a_over_n: vec![0.0; s * s],
            half_a: vec![0.0; s * s],
            c_il: vec![0.0; s * s],
            q: vec![0.0; s * s],
            h: vec![0.0; s],
            col: vec![0.0; s],
        }
    }
}

impl MassFlux {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        Self {
            thermal_diffusion: Mat::zeros(s, 1),
            force_mobility: Mat::zeros(s, s),
            mutual_diffusion: Mat::zeros(s, s),
            nu: Mat::zeros(s, s),
            partial_pressure: vec![0.0; s],
            dp: vec![0.0; s],
            tables: PairTables::new(s),
            scratch: vec![0.0; 2 * s],
            lu: Lu::new(s),
        }
    }

    /// Evaluates D^T, D^F and D_ij (spec §8–§10) at the HCS in `th`.
    pub fn update(
        &mut self,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
        der: &HcsDerivatives,
        nonuniform: &Nonuniform,
    ) -> Result<(), Error> {
        crate::with_size!(p.s, S => self.update_sized::<S>(p, th, zeta0, der, nonuniform))
    }

    /// [`MassFlux::update`] for s = S known at compile time (S = 0: any s).
    fn update_sized<const S: usize>(
        &mut self,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
        der: &HcsDerivatives,
        nonuniform: &Nonuniform,
    ) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        pair_pass::<S>(p, th, &mut self.nu, &mut self.partial_pressure, &mut self.tables);
        pressure_derivatives::<S>(p, th, der, &self.tables, &mut self.dp);
        let (m, n) = (&p.m[..s], &p.n[..s]);
        // ρ, and the species of largest ρ_i (as `Pairs::heaviest_component`), whose equation the
        // constraint Σ_i X_i = 0 replaces.
        let (mut rho, mut constrained, mut rho_max) = (0.0, 0, m[0] * n[0]);
        for (i, (&mi, &ni)) in m.iter().zip(n).enumerate() {
            let rho_i = mi * ni;
            rho += rho_i;
            if rho_i > rho_max {
                (constrained, rho_max) = (i, rho_i);
            }
        }
        let pressure: f64 = self.partial_pressure.iter().sum();

        // Thermal diffusion, spec §8.2: Σ_j (ν_ij − ζ⁽⁰⁾δ_ij) D_j^T = b_i^T, b_i^T = (p_i − (ρ_i/ρ)p)/ρ.
        self.lu.load_shifted(&self.nu, -zeta0);
        self.lu.factor_constrained(constrained, "thermal diffusion (D_i^T)")?;
        let p_i = &self.partial_pressure[..s];
        for (((b, &pi), &mi), &ni) in self.thermal_diffusion.as_mut_slice()[..s].iter_mut().zip(p_i).zip(m).zip(n) {
            *b = (pi - mi * ni / rho * pressure) / rho;
        }
        self.lu.solve_constrained(constrained, &mut self.thermal_diffusion, "thermal diffusion (D_i^T)")?;

        // Mobility, spec §9: Σ_l (ν_il + ½ζ⁽⁰⁾δ_il) D_lj^F = −(ρ_i/m_j)(δ_ij − ρ_j/ρ)
        // = (ρ_i/ρ) n_j − δ_ij n_i.
        self.lu.load_shifted(&self.nu, 0.5 * zeta0);
        self.lu.factor_constrained(constrained, "mobility (D_ij^F)")?;
        let df = &mut self.force_mobility.as_mut_slice()[..s * s];
        for (i, df_i) in df.chunks_exact_mut(s).enumerate() {
            let x_i = m[i] * n[i] / rho;
            for (x, &nj) in df_i.iter_mut().zip(n) {
                *x = x_i * nj;
            }
            df_i[i] -= n[i];
        }
        self.lu.solve_constrained(constrained, &mut self.force_mobility, "mobility (D_ij^F)")?;

        // Ordinary diffusion, spec §10.1, with X_lj = m_l D_lj:
        // Σ_l (ν_il − ½ζ⁽⁰⁾δ_il) X_lj = (ρ²/m_j) ∂ζ⁽⁰⁾/∂n_j D_i^T − (ρ/(d m_j)) M̃_ij, Σ_l X_lj = 0.
        self.lu.load_shifted(&self.nu, -0.5 * zeta0);
        self.lu.factor_constrained(constrained, "ordinary diffusion (D_ij)")?;
        diffusion_rhs::<S>(
            p,
            th,
            der,
            &self.dp,
            nonuniform,
            &self.tables,
            self.thermal_diffusion.as_slice(),
            rho,
            &mut self.scratch,
            &mut self.mutual_diffusion,
        );
        self.lu.solve_constrained(constrained, &mut self.mutual_diffusion, "ordinary diffusion (D_ij)")?;
        let x = &mut self.mutual_diffusion.as_mut_slice()[..s * s];
        for (x_l, &ml) in x.chunks_exact_mut(s).zip(m) {
            let inv = 1.0 / ml;
            for v in x_l {
                *v *= inv;
            }
        }
        Ok(())
    }
}

/// Row i (length s) of an s × s row-major pair table.
#[inline(always)]
fn row(x: &[f64], i: usize, s: usize) -> &[f64] {
    &x[i * s..(i + 1) * s]
}

/// Row i (length s) of an s × s row-major pair table, mutable.
#[inline(always)]
fn row_mut(x: &mut [f64], i: usize, s: usize) -> &mut [f64] {
    &mut x[i * s..(i + 1) * s]
}

/// Σ_k a_k b_k for rows of equal length s: in order over s = S for a compile-time S (unrolled), in
/// four interleaved partial sums for S = 0 (which vectorise).
#[inline(always)]
fn dot<const S: usize>(a: &[f64], b: &[f64]) -> f64 {
    if S > 0 {
        return a[..S].iter().zip(&b[..S]).map(|(x, y)| x * y).sum();
    }
    let (a4, b4) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = a4.remainder().iter().zip(b4.remainder()).map(|(x, y)| x * y).sum();
    let mut acc = [0.0; 4];
    for (x, y) in a4.zip(b4) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

/// One pass over the ordered pairs (i, l): the collision matrix, the partial pressures and the
/// per-pair tables of [`PairTables`].
///
/// Mass-flux collision matrix, spec §8.1:
/// ν_ij = (2B/d)[δ_ij Σ_k n_kχ_ikσ_ik^(d−1)μ_ki(1+α_ik)w_ik − n_iχ_ijσ_ij^(d−1)μ_ij(1+α_ij)w_ij]
/// (column sums vanish: Σ_i ν_ij = 0).
///
/// Partial pressures p_i = n_iT_i + 𝓑₂ Σ_j n_in_jχ_ijσ_ij^d μ_ij(1+α_ij) T_j = n_iT_i + Σ_j (C_ij/d) T_j
/// (Σ_i p_i = p; spec §8.2).
fn pair_pass<const S: usize>(p: &Pairs, th: &Thermal, nu: &mut Mat, pi: &mut [f64], tab: &mut PairTables) {
    let s = sized::<S>(p.s);
    let ss = s * s;
    let (n, t_i) = (&p.n[..s], &th.t_i[..s]);
    let (chi, alpha, mu) = (&p.chi[..ss], &p.alpha[..ss], &p.mu[..ss]);
    let (sigma_d, sigma_dm1, w) = (&p.sigma_d[..ss], &p.sigma_dm1[..ss], &th.w[..ss]);
    let nu = &mut nu.as_mut_slice()[..ss];
    let pi = &mut pi[..s];
    let a_over_n = &mut tab.a_over_n[..ss];
    let half_a = &mut tab.half_a[..ss];
    let c_il = &mut tab.c_il[..ss];
    let q = &mut tab.q[..ss];
    let h = &mut tab.h[..s];
    let col = &mut tab.col[..s];
    let c_nu = 2.0 * p.c.b / p.c.d;
    let b2 = p.c.b2;
    col.fill(0.0);
    for i in 0..s {
        let (chi_i, alpha_i, mu_i) = (row(chi, i, s), row(alpha, i, s), row(mu, i, s));
        let (sd_i, sdm1_i, w_i) = (row(sigma_d, i, s), row(sigma_dm1, i, s), row(w, i, s));
        let nu_i = row_mut(nu, i, s);
        let (an_i, ha_i, c_i, q_i) =
            (row_mut(a_over_n, i, s), row_mut(half_a, i, s), row_mut(c_il, i, s), row_mut(q, i, s));
        let (ni, ti) = (n[i], t_i[i]);
        let (niti, b2ni, cni) = (ni * ti, b2 * ni, c_nu * ni);
        let (mut diag, mut hi, mut pc) = (0.0, 0.0, 0.0);
        for (l, mu_l) in mu.chunks_exact(s).enumerate() {
            let (nl, tl) = (n[l], t_i[l]);
            let (mu_il, mu_li) = (mu_i[l], mu_l[i]);
            let one_alpha = 1.0 + alpha_i[l];
            let gv = chi_i[l] * sdm1_i[l] * one_alpha * w_i[l];
            diag += nl * gv * mu_li;
            nu_i[l] = -cni * gv * mu_il;
            let base = one_alpha * sd_i[l];
            let base_li = base * mu_li;
            let g_li = base_li * chi_i[l];
            let g_il = base * chi_i[l] * mu_il;
            let u = g_li * niti;
            let ci = b2ni * nl * g_il;
            let an = b2 * u + b2ni * g_il * tl;
            an_i[l] = an;
            ha_i[l] = 0.5 * an * nl;
            c_i[l] = ci;
            q_i[l] = base_li * niti * nl;
            hi += g_li * nl;
            col[l] += u;
            pc += ci * tl;
        }
        nu_i[i] += c_nu * diag;
        h[i] = hi;
        pi[i] = niti + pc;
    }
}

/// Density derivatives of the pressure at constant T (spec §3.3):
/// ∂p/∂n_j = T + 𝓑₂ Σ_ab μ_ba(1+α_ab)σ_ab^d [∂χ_ab/∂n_j n_an_bT_a + χ_ab(δ_aj n_bT_a + n_aδ_bj T_a
/// + n_an_b ∂T_a/∂n_j)],
///
/// evaluated as T + 𝓑₂ [Σ_ab q_ab ∂χ_ab/∂n_j + T_j h_j + col_j + Σ_a n_a h_a ∂T_a/∂n_j] with the
/// tables of [`PairTables`].
fn pressure_derivatives<const S: usize>(
    p: &Pairs,
    th: &Thermal,
    der: &HcsDerivatives,
    tab: &PairTables,
    out: &mut [f64],
) {
    let s = sized::<S>(p.s);
    let (n, t_i) = (&p.n[..s], &th.t_i[..s]);
    let (q, h, col) = (&tab.q[..s * s], &tab.h[..s], &tab.col[..s]);
    let dt = &der.dt.as_slice()[..s * s];
    let out = &mut out[..s];
    // Σ_a n_a h_a ∂T_a/∂n_j over contiguous rows of ∂T/∂n.
    for j in 0..s {
        out[j] = t_i[j] * h[j] + col[j];
    }
    for ((dt_a, &na), &ha) in dt.chunks_exact(s).zip(n).zip(h) {
        let w = na * ha;
        for (o, &x) in out.iter_mut().zip(dt_a) {
            *o += w * x;
        }
    }
    for (j, o) in out.iter_mut().enumerate() {
        let mut sum = 0.0;
        for (a, q_a) in q.chunks_exact(s).enumerate() {
            sum += dot::<S>(q_a, p.contact.dchi_row(j, a));
        }
        *o = p.temperature + p.c.b2 * (*o + sum);
    }
}

/// The right-hand side of the ordinary-diffusion equations, spec §10.1:
/// B_ij = (ρ²/m_j) ∂ζ⁽⁰⁾/∂n_j D_i^T − (ρ/(d m_j)) M̃_ij, with the source M̃_ij = M_ij/n_j (divided by
/// n_j so that it is finite for a zero-density species j):
/// M̃_ij = −d ∂(n_iT_i)/∂n_j + d (ρ_i/ρ) ∂p/∂n_j
///        − Σ_l { A_il [δ_jl/n_j + ½(∂ln χ_il/∂n_j + Ĩ_ilj)] + ∂T_l/∂n_j C_il }
/// (the bracket ∂ln χ_il/∂n_j + Ĩ_ilj is the tabulated G_ilj of [`Nonuniform`]),
/// A_il = d𝓑₂ n_in_l(1+α_il)σ_il^dχ_il(μ_li T_i + μ_il T_l), C_il = d𝓑₂ n_in_l μ_il(1+α_il)σ_il^dχ_il,
/// so that −M̃_ij/d = δ_ijT_i + n_i ∂T_i/∂n_j − (ρ_i/ρ)∂p/∂n_j + A_ij/(d n_j) + Σ_l (½A_il G_ilj
/// + C_il ∂T_l/∂n_j)/d.
fn diffusion_rhs<const S: usize>(
    p: &Pairs,
    th: &Thermal,
    der: &HcsDerivatives,
    dp: &[f64],
    nonuniform: &Nonuniform,
    tab: &PairTables,
    thermal_diffusion: &[f64],
    rho: f64,
    scratch: &mut [f64],
    out: &mut Mat,
) {
    let s = sized::<S>(p.s);
    let ss = s * s;
    let (m, n, t_i) = (&p.m[..s], &p.n[..s], &th.t_i[..s]);
    let (dp, dzeta0, d_t) = (&dp[..s], &der.dzeta0[..s], &thermal_diffusion[..s]);
    let dt = &der.dt.as_slice()[..ss];
    let (a_over_n, half_a, c_il) = (&tab.a_over_n[..ss], &tab.half_a[..ss], &tab.c_il[..ss]);
    let out = &mut out.as_mut_slice()[..ss];
    // ρ/m_j and (ρ²/m_j) ∂ζ⁽⁰⁾/∂n_j.
    let (w, z) = scratch[..2 * s].split_at_mut(s);
    for j in 0..s {
        w[j] = rho / m[j];
        z[j] = rho * w[j] * dzeta0[j];
    }
    for i in 0..s {
        let out_i = row_mut(out, i, s);
        // Σ_l C_il ∂T_l/∂n_j / d over contiguous rows of ∂T/∂n.
        out_i.fill(0.0);
        for (&c, dt_l) in row(c_il, i, s).iter().zip(dt.chunks_exact(s)) {
            for (o, &x) in out_i.iter_mut().zip(dt_l) {
                *o += c * x;
            }
        }
        let (ni, x_i, d_ti) = (n[i], m[i] * n[i] / rho, d_t[i]);
        let (half_a_i, a_i, dt_i) = (row(half_a, i, s), row(a_over_n, i, s), row(dt, i, s));
        for j in 0..s {
            let gradient = dot::<S>(half_a_i, nonuniform.gradient_row(j, i));
            let minus_m = ni * dt_i[j] - x_i * dp[j] + a_i[j] + gradient + out_i[j];
            out_i[j] = z[j] * d_ti + w[j] * minus_m;
        }
        out_i[i] += w[i] * t_i[i];
    }
}
