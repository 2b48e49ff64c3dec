//! Heat flux: thermal conductivity λ, Dufour coefficients D_q,ij and thermal mobility L_ij
//! (seed Eq. 4.7, q = −λ∇T − Σ_ij (T² D_q,ij ∇ln n_j + L_ij F_j); spec §11–§13).
//!
//! Kinetic parts solve the second-Sonine systems with the heat-flux collision matrix γ_ij, driven
//! through ω_ij by the mass-flux coefficients; collisional parts are the seed's Eqs. (f.36)–(f.38)
//! with the factor c_q = 6 and the partner index μ_pi in all three (docs/theory.md §4, where the
//! spec's open points are derived and confirmed by Monte Carlo).
//!
//! The three fluxes share one structure, which the code follows. Each has a matching mass-flux
//! coefficient Y (ρD^T/T for λ, D^F for L, m_im_jn_jD_ij/(ρT²) for D_q) that
//! - drives its kinetic system through ω: the right-hand side holds −((d+2)/2)(T_i²/m_i) Σ_l ω̂_il Y_lj
//!   with ω̂_il = n_i(ω_il − ζ⁽⁰⁾δ_il)/(n_lT_l) (see `sonine_operators`);
//! - completes the kinetic coefficient, X^k = X̄ + ((d+2)/2) s_i Y_ij, s_i = T_i/m_i, where X̄ solves
//!   (γ − cζ⁽⁰⁾) X̄ = r with c = 2 (λ), ½ (L), 3/2 (D_q);
//! - enters its collisional transfer K_i[X^k, Y] (see `transfer_coefficients`).
//!
//! All pair factors are tabulated once per state into s × s tables, every O(s³) step is a product of
//! such tables over contiguous rows, and the kernels are size-specialised (`with_size!`).

use crate::Error;
use crate::hcs::HcsDerivatives;
use crate::linalg::{Lu, Mat, sized};
use crate::nonuniform::Nonuniform;
use crate::pair::{Pairs, Thermal};
use crate::transport::mass::MassFlux;

/// The coefficient c_q of the λ^k term of the collisional heat flux (docs/theory.md §4).
const C_Q: f64 = 6.0;

/// Heat-flux coefficients, kinetic and collisional parts, with the working arrays.
#[derive(Debug, Clone)]
pub struct HeatFlux {
    /// λ_i^k, partial kinetic conductivities (seed Eq. 6.15), s × 1.
    pub conductivity_partial: Mat,
    /// λ^c.
    pub conductivity_collisional: f64,
    /// D_q,ij^k (seed Eq. 6.13).
    pub dufour_kinetic: Mat,
    /// D_q,ij^c (seed Eq. f.37).
    pub dufour_collisional: Mat,
    /// L_ij^k (seed Eq. 6.14).
    pub mobility_kinetic: Mat,
    /// L_ij^c (seed Eq. f.38).
    pub mobility_collisional: Mat,
    /// λ̄_i (s × 1), kept for the Dufour source.
    lambda_bar: Mat,
    /// The matching mass-flux coefficients Y: ρD^T/T (s × 1) and m_im_jn_jD_ij/(ρT²).
    y_lambda: Mat,
    y_dufour: Mat,
    /// n_j ∂T_l/∂n_j, the form in which ∂T enters the Dufour coefficients.
    n_dt: Mat,
    /// Coefficients of X and Y in the transfer kernel K (see [`transfer_coefficients`]).
    transfer_x: Mat,
    transfer_y: Mat,
    /// Per-pair factors of the density part of the collisional heat flux (spec §13):
    /// Π_ipσ_ip(𝓑₃/d)n_in_p CP1_ip and Π_ipσ_ip(𝓑₃/d)n_in_p CPT_ip.
    c_one: Mat,
    c_temperature: Mat,
    /// Per-pair kernels of the Dufour source: K_il KS1_il, K_il KST_il.
    ks1: Mat,
    kst: Mat,
    /// The ω-drive weights −((d+2)/2)(T_i²/m_i) ω̂_il (see [`sonine_operators`]).
    omega_drive: Mat,
    gamma: Mat,
    lu: Lu,
}

impl HeatFlux {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        Self {
            conductivity_partial: Mat::zeros(s, 1),
            conductivity_collisional: 0.0,
            dufour_kinetic: Mat::zeros(s, s),
            dufour_collisional: Mat::zeros(s, s),
            mobility_kinetic: Mat::zeros(s, s),
            mobility_collisional: Mat::zeros(s, s),
            lambda_bar: Mat::zeros(s, 1),
            y_lambda: Mat::zeros(s, 1),
            y_dufour: Mat::zeros(s, s),
            n_dt: Mat::zeros(s, s),
            transfer_x: Mat::zeros(s, s),
            transfer_y: Mat::zeros(s, s),
            c_one: Mat::zeros(s, s),
            c_temperature: Mat::zeros(s, s),
            ks1: Mat::zeros(s, s),
            kst: Mat::zeros(s, s),
            omega_drive: Mat::zeros(s, s),
            gamma: Mat::zeros(s, s),
            lu: Lu::new(s),
        }
    }

    /// λ = Σ_i λ_i^k + λ^c.
    pub fn conductivity(&self) -> f64 {
        self.conductivity_partial.sum() + self.conductivity_collisional
    }

    /// Heat-flux coefficients, spec §11–§13.
    pub fn update(
        &mut self,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
        mass: &MassFlux,
        der: &HcsDerivatives,
        nonuniform: &Nonuniform,
    ) -> Result<(), Error> {
        crate::with_size!(p.s, S => self.update_sized::<S>(p, th, zeta0, mass, der, nonuniform))
    }

    /// [`HeatFlux::update`] for s = S known at compile time (S = 0: any s).
    fn update_sized<const S: usize>(
        &mut self,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
        mass: &MassFlux,
        der: &HcsDerivatives,
        nonuniform: &Nonuniform,
    ) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        let rho = p.rho();
        sonine_operators(s, p, th, zeta0, self.gamma.as_mut_slice(), self.omega_drive.as_mut_slice());
        transfer_coefficients(
            s,
            p,
            th,
            &mut self.transfer_x,
            &mut self.transfer_y,
            &mut self.c_one,
            &mut self.c_temperature,
        );
        dufour_kernels(s, p, th, self.ks1.as_mut_slice(), self.kst.as_mut_slice());
        self.solve_conductivity(s, p, th, zeta0, rho, mass)?;
        self.mobility(s, p, th, zeta0, mass)?;
        self.dufour(s, p, th, zeta0, rho, mass, der, nonuniform)
    }

    /// λ (spec §11.2–§11.3): (γ − 2ζ⁽⁰⁾) λ̄ = r^λ, λ_i^k = λ̄_i + ((d+2)/2)(ρT_i/(m_iT)) D_i^T, with
    /// r_i^λ = ((d+2)/2) n_iT_i²/(m_iT) + (3√πB/(2dT)) Σ_j n_in_jχ_ijσ_ij^d T_is_j ε_ij²[2ε_ij(1+t_ij) − 3]
    ///       − ((d+2)/2)(ρ n_iT_i²/(m_iT)) Σ_j (ω_ij − ζ⁽⁰⁾δ_ij)/(n_jT_j) D_j^T;
    /// λ^c = Σ_i K_i[λ^k, ρD^T/T] − Σ_ip Π_ip σ_ip C^T_ip/T.
    ///
    /// The collision sum of r^λ is (1/(dT)) Σ_j K_ij[KST] T_j with the Dufour kernel KST (the same
    /// summand: KST_ij T_j = (3√πB/2) n_in_jχ_ijσ_ij^d T_is_jε_ij²[2ε_ij(1+t_ij) − 3]), and with
    /// Y = ρD^T/T the ω term and the λ^k correction are the shared forms of the module docs.
    #[inline(always)]
    fn solve_conductivity(
        &mut self,
        s: usize,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
        rho: f64,
        mass: &MassFlux,
    ) -> Result<(), Error> {
        let (d, t) = (p.c.d, p.temperature);
        let h = (d + 2.0) / 2.0;
        let (n, m, t_i, s_i) = (&p.n[..s], &p.m[..s], &th.t_i[..s], &th.s_i[..s]);
        let y = &mut self.y_lambda.as_mut_slice()[..s];
        for (y, dt) in y.iter_mut().zip(&mass.thermal_diffusion.as_slice()[..s]) {
            *y = rho * dt / t;
        }
        let y = &self.y_lambda.as_slice()[..s];
        let (kst, omega) = (&self.kst.as_slice()[..s * s], &self.omega_drive.as_slice()[..s * s]);
        let rhs = &mut self.lambda_bar.as_mut_slice()[..s];
        for i in 0..s {
            let coll = dot(&kst[i * s..][..s], t_i);
            rhs[i] = h * n[i] * t_i[i] * t_i[i] / (m[i] * t) + coll / (d * t) + dot(&omega[i * s..][..s], y);
        }
        factor_shifted(&mut self.lu, &self.gamma, s, 2.0, zeta0, "thermal conductivity (λ_i)")?;
        self.lu.solve(&mut self.lambda_bar, "thermal conductivity (λ_i)")?;
        let (lb, lk) = (&self.lambda_bar.as_slice()[..s], &mut self.conductivity_partial.as_mut_slice()[..s]);
        for i in 0..s {
            lk[i] = lb[i] + h * s_i[i] * y[i];
        }
        // Σ_i K_i[λ^k, Y] − Σ_ip Π_ipσ_ipC^T_ip/T, C^T_ip = (𝓑₃/d)n_in_p CT_ip = (𝓑₃/d)n_in_p CPT_ip T_p.
        let (x, ty) = (&self.transfer_x.as_slice()[..s * s], &self.transfer_y.as_slice()[..s * s]);
        let ct = &self.c_temperature.as_slice()[..s * s];
        let mut sum = 0.0;
        for i in 0..s {
            let r = i * s..(i + 1) * s;
            sum += dot(&x[r.clone()], lk) + dot(&ty[r.clone()], y) - dot(&ct[r], t_i) / t;
        }
        self.conductivity_collisional = sum;
        Ok(())
    }

    /// L (spec §12): (γ − ½ζ⁽⁰⁾) ℓ = −((d+2)/2)(n_iT_i²/m_i) Σ_l (ω_il − ζ⁽⁰⁾δ_il)/(n_lT_l) D^F_lj,
    /// L^k = ℓ + ((d+2)/2)(T_i/m_i) D^F, L^c_ij = K_i[L^k_·j, D^F_·j] (Y = D^F in the module docs).
    #[inline(always)]
    fn mobility(&mut self, s: usize, p: &Pairs, th: &Thermal, zeta0: f64, mass: &MassFlux) -> Result<(), Error> {
        let h = (p.c.d + 2.0) / 2.0;
        let df = &mass.force_mobility.as_slice()[..s * s];
        let rhs = &mut self.mobility_kinetic.as_mut_slice()[..s * s];
        rhs.fill(0.0);
        add_products(s, [(1.0, self.omega_drive.as_slice(), df)], rhs);
        factor_shifted(&mut self.lu, &self.gamma, s, 0.5, zeta0, "thermal mobility (L_ij)")?;
        self.lu.solve(&mut self.mobility_kinetic, "thermal mobility (L_ij)")?;
        let lk = self.mobility_kinetic.as_mut_slice();
        complete_kinetic(s, h, &th.s_i[..s], df, lk);
        let lc = &mut self.mobility_collisional.as_mut_slice()[..s * s];
        lc.fill(0.0);
        add_products(s, [(1.0, self.transfer_x.as_slice(), lk), (1.0, self.transfer_y.as_slice(), df)], lc);
        Ok(())
    }

    /// D_q (spec §13): (γ − (3/2)ζ⁽⁰⁾) d̄ = r^q, D_q^k = d̄ + ((d+2)/2)(T_im_jn_j/(ρT²)) D_ij, with
    ///
    /// r^q_ij = ((d+2)/2)(n_in_jT_i/(m_iT²)) ∂T_i/∂n_j
    ///        + (1/(dT²)) Σ_l {K_il[KS1][δ_jl + ½(n_j∂ln χ_il/∂n_j + I_ilj)] + n_j ∂T_l/∂n_j K_il[KST]}
    ///        − ((d+2)/2)(m_jn_jn_iT_i²/(ρm_iT²)) Σ_l m_l(ω_il − ζ⁽⁰⁾δ_il) D_lj/(n_lT_l)
    ///        + (n_j/T) ∂ζ⁽⁰⁾/∂n_j λ̄_i,
    ///
    /// and D_q^c = K_i[D_q^k, m_qm_jn_jD_qj/(ρT²)] − Σ_p Π_ipσ_ipC_ipj/T², where
    /// C_ipj = (𝓑₃/d) n_in_p [δ_jp CP1_ip + n_j ∂T_p/∂n_j CPT_ip] (Y = m_im_jn_jD_ij/(ρT²) in the
    /// module docs). Both ∂T sums are products with the table n_j ∂T_l/∂n_j.
    #[inline(always)]
    fn dufour(
        &mut self,
        s: usize,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
        rho: f64,
        mass: &MassFlux,
        der: &HcsDerivatives,
        nonuniform: &Nonuniform,
    ) -> Result<(), Error> {
        let (d, t) = (p.c.d, p.temperature);
        let h = (d + 2.0) / 2.0;
        let (n, m, s_i) = (&p.n[..s], &p.m[..s], &th.s_i[..s]);
        let dt = &der.dt.as_slice()[..s * s];
        let dzeta0 = &der.dzeta0[..s];
        let dij = &mass.mutual_diffusion.as_slice()[..s * s];
        let (y, n_dt) = (&mut self.y_dufour.as_mut_slice()[..s * s], &mut self.n_dt.as_mut_slice()[..s * s]);
        let rho_t2 = rho * t * t;
        for l in 0..s {
            let r = l * s..(l + 1) * s;
            let (y_l, d_l, n_dt_l, dt_l) = (&mut y[r.clone()], &dij[r.clone()], &mut n_dt[r.clone()], &dt[r]);
            let ml = m[l] / rho_t2;
            for j in 0..s {
                y_l[j] = ml * m[j] * n[j] * d_l[j];
                n_dt_l[j] = n[j] * dt_l[j];
            }
        }
        let (y, n_dt) = (&self.y_dufour.as_slice()[..s * s], &self.n_dt.as_slice()[..s * s]);
        let ks1 = &self.ks1.as_slice()[..s * s];
        let lb = &self.lambda_bar.as_slice()[..s];
        let rhs = &mut self.dufour_kinetic.as_mut_slice()[..s * s];
        // Entry by entry (the gradient term runs over contiguous rows of G), then the ∂T and ω sums.
        let inv_dt2 = 1.0 / (d * t * t);
        for i in 0..s {
            let r = i * s..(i + 1) * s;
            let (ks1_i, row, n_dt_i) = (&ks1[r.clone()], &mut rhs[r.clone()], &n_dt[r]);
            let a = h * n[i] * s_i[i] / (t * t);
            let lb_i = lb[i] / t;
            for j in 0..s {
                let gradient = dot(ks1_i, &nonuniform.gradient_row(j, i)[..s]);
                row[j] = a * n_dt_i[j] + ks1_i[j] * inv_dt2 + n[j] * (0.5 * inv_dt2 * gradient + dzeta0[j] * lb_i);
            }
        }
        add_products(s, [(inv_dt2, self.kst.as_slice(), n_dt), (1.0, self.omega_drive.as_slice(), y)], rhs);
        factor_shifted(&mut self.lu, &self.gamma, s, 1.5, zeta0, "Dufour coefficients (D_q,ij)")?;
        self.lu.solve(&mut self.dufour_kinetic, "Dufour coefficients (D_q,ij)")?;
        let dk = self.dufour_kinetic.as_mut_slice();
        complete_kinetic(s, h, s_i, y, dk);
        // K_i[D_q^k, Y] − [c_one_ij + Σ_p c_temperature_ip n_j∂T_p/∂n_j]/T².
        let inv_t2 = 1.0 / (t * t);
        let dc = &mut self.dufour_collisional.as_mut_slice()[..s * s];
        for (o, c) in dc.iter_mut().zip(&self.c_one.as_slice()[..s * s]) {
            *o = -c * inv_t2;
        }
        let terms = [
            (1.0, self.transfer_x.as_slice(), &*dk),
            (1.0, self.transfer_y.as_slice(), y),
            (-inv_t2, self.c_temperature.as_slice(), n_dt),
        ];
        add_products(s, terms, dc);
        Ok(())
    }
}

/// Loads γ − cζ⁽⁰⁾ I into `lu` and factorises it.
#[inline(always)]
fn factor_shifted(lu: &mut Lu, gamma: &Mat, s: usize, c: f64, zeta0: f64, system: &'static str) -> Result<(), Error> {
    let a = &mut lu.matrix().as_mut_slice()[..s * s];
    a.copy_from_slice(&gamma.as_slice()[..s * s]);
    for i in 0..s {
        a[i * s + i] -= c * zeta0;
    }
    lu.factor(system)
}

/// Σ_k a_k b_k with two partial sums (the short dot products of this module).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 2];
    let (ac, bc) = (a.chunks_exact(2), b.chunks_exact(2));
    let tail: f64 = ac.remainder().iter().zip(bc.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ac.zip(bc) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
    }
    acc[0] + acc[1] + tail
}

/// out_ij += Σ_k c_k Σ_l A_k,il B_k,lj for the terms (c_k, A_k, B_k), all s × s row-major: the
/// matrix products of this module, accumulated row by row over contiguous rows of the B_k.
#[inline(always)]
fn add_products<const K: usize>(s: usize, terms: [(f64, &[f64], &[f64]); K], out: &mut [f64]) {
    if s > 5 {
        return add_products_paired(s, terms, out);
    }
    let out = &mut out[..s * s];
    let a: [&[f64]; K] = terms.map(|t| &t.1[..s * s]);
    let b: [&[f64]; K] = terms.map(|t| &t.2[..s * s]);
    let scale: [f64; K] = terms.map(|t| t.0);
    for i in 0..s {
        let row = &mut out[i * s..][..s];
        let a_i: [&[f64]; K] = std::array::from_fn(|k| &a[k][i * s..][..s]);
        for l in 0..s {
            let (c, b_l) = (coefficients(scale, a_i, l), rows(b, s, l));
            for j in 0..s {
                let mut o = row[j];
                for k in 0..K {
                    o += c[k] * b_l[k][j];
                }
                row[j] = o;
            }
        }
    }
}

/// [`add_products`] beyond the fixed sizes (s > 5, where the loops are not unrolled): two l share
/// each pass over the output row.
#[inline(never)]
fn add_products_paired<const K: usize>(s: usize, terms: [(f64, &[f64], &[f64]); K], out: &mut [f64]) {
    let out = &mut out[..s * s];
    let a: [&[f64]; K] = terms.map(|t| &t.1[..s * s]);
    let b: [&[f64]; K] = terms.map(|t| &t.2[..s * s]);
    let scale: [f64; K] = terms.map(|t| t.0);
    for i in 0..s {
        let row = &mut out[i * s..][..s];
        let a_i: [&[f64]; K] = std::array::from_fn(|k| &a[k][i * s..][..s]);
        for pair in 0..s / 2 {
            let l = 2 * pair;
            let (c0, c1) = (coefficients(scale, a_i, l), coefficients(scale, a_i, l + 1));
            let (b0, b1) = (rows(b, s, l), rows(b, s, l + 1));
            for j in 0..s {
                let mut o = row[j];
                for k in 0..K {
                    o += c0[k] * b0[k][j] + c1[k] * b1[k][j];
                }
                row[j] = o;
            }
        }
        if s % 2 == 1 {
            let (c, b_l) = (coefficients(scale, a_i, s - 1), rows(b, s, s - 1));
            for j in 0..s {
                let mut o = row[j];
                for k in 0..K {
                    o += c[k] * b_l[k][j];
                }
                row[j] = o;
            }
        }
    }
}

/// c_k A_k,il for the terms of [`add_products`], from the rows i of the A_k.
#[inline(always)]
fn coefficients<const K: usize>(scale: [f64; K], a_i: [&[f64]; K], l: usize) -> [f64; K] {
    std::array::from_fn(|k| scale[k] * a_i[k][l])
}

/// Rows l of the B_k of [`add_products`].
#[inline(always)]
fn rows<const K: usize>(b: [&[f64]; K], s: usize, l: usize) -> [&[f64]; K] {
    std::array::from_fn(|k| &b[k][l * s..][..s])
}

/// The kinetic coefficient from the solution X̄ of its heat-flux system (module docs):
/// X^k_ij = X̄_ij + ((d+2)/2) s_i Y_ij, in place of X̄ (s × s).
#[inline(always)]
fn complete_kinetic(s: usize, h: f64, s_i: &[f64], y: &[f64], x: &mut [f64]) {
    let (y, x) = (&y[..s * s], &mut x[..s * s]);
    for i in 0..s {
        let f = h * s_i[i];
        let (x_i, y_i) = (&mut x[i * s..][..s], &y[i * s..][..s]);
        for j in 0..s {
            x_i[j] += f * y_i[j];
        }
    }
}

/// γ_ij and the ω-drive weights, spec §11.1, in one pass over the pairs.
///
/// γ_ij = −(2B/(d(d+2)))[δ_ij Σ_k n_kχ_ikσ_ik^(d−1) s_iε_ikP⁽¹⁾_ik/(w_ik(1+t_ik))
///        + 3n_iχ_ijσ_ij^(d−1)(m_i/m_j) s_iε_ij/(w_ij(1+t_ij)) (ε_ij(1+t_ij) − 1)(4ε_ij(1+t_ij) + 1)],
/// P⁽¹⁾ = 3dε(1+t)² − 6dt² − 14dt − 8d − 12ε²(1+t)² + 24εt² + 57εt + 33ε − 12t² − 40t − 25.
///
/// ω_ij = −(4B/(d(d+2)))[δ_ij Σ_k n_kχ_ikσ_ik^(d−1)(s_i/w_ik)ε_ik P⁽³⁾_ik + n_jχ_ijσ_ij^(d−1)(s_i/w_ij)ε_ij t_ij P⁽⁴⁾_ij],
/// P⁽³⁾ = dε(1+t)² − 2d(1+t) − 4ε²(1+t)² + 2εt² + 13εt + 11ε − 4t − 7, P⁽⁴⁾ = 4ε²(1+t)² − 9ε(1+t) + 3
/// (ω couples the heat flux to the mass flux). The polynomials are evaluated in the factored forms
/// P⁽¹⁾ = (1+t)[ε(1+t)(3d − 12ε) − 2d(3t+4) + 3ε(8t+11)] − (6t+5)(2t+5) and
/// P⁽³⁾ = (1+t)[ε(1+t)(d − 4ε) − 2d + ε(2t+11) − 4] − 3 (the same polynomials). The systems need ω̂_ij = n_i(ω_ij − ζ⁽⁰⁾δ_ij)/(n_jT_j),
/// formed without dividing by a zero density: writing ω_ij = δ_ij a_i + n_j b_ij,
/// ω̂_ij = δ_ij (a_i + n_i b_ii − ζ⁽⁰⁾)/T_i + (1 − δ_ij) n_i b_ij/T_j. `omega_drive` holds the weights
/// −((d+2)/2)(T_i²/m_i) ω̂_ij with which every right-hand side carries it (module docs).
#[inline(always)]
fn sonine_operators(s: usize, p: &Pairs, th: &Thermal, zeta0: f64, gamma: &mut [f64], omega_drive: &mut [f64]) {
    let d = p.c.d;
    let c_gamma = -2.0 * p.c.b / (d * (d + 2.0));
    let c_omega = -4.0 * p.c.b / (d * (d + 2.0));
    let h = (d + 2.0) / 2.0;
    let (n, m, t_i, s_i) = (&p.n[..s], &p.m[..s], &th.t_i[..s], &th.s_i[..s]);
    let (gamma, omega_drive) = (&mut gamma[..s * s], &mut omega_drive[..s * s]);
    let (eps, tt, chi, sigma_dm1, w) =
        (&p.eps[..s * s], &th.t[..s * s], &p.chi[..s * s], &p.sigma_dm1[..s * s], &th.w[..s * s]);
    for i in 0..s {
        let r = i * s..(i + 1) * s;
        let (eps, tt, chi) = (&eps[r.clone()], &tt[r.clone()], &chi[r.clone()]);
        let (sigma_dm1, w) = (&sigma_dm1[r.clone()], &w[r]);
        let (g_row, o_row) = (&mut gamma[i * s..][..s], &mut omega_drive[i * s..][..s]);
        let (mut g_diag, mut a) = (0.0, -zeta0);
        for j in 0..s {
            let (e, t) = (eps[j], tt[j]);
            let u = 1.0 + t;
            let eu = e * u;
            // χ_ijσ_ij^(d−1) s_iε_ij/w_ij, common to both operators.
            let base = chi[j] * sigma_dm1[j] * s_i[i] * e / w[j];
            let hg = c_gamma * base / u;
            let p1 = u * (eu * (3.0 * d - 12.0 * e) - 2.0 * d * (3.0 * t + 4.0) + 3.0 * e * (8.0 * t + 11.0))
                - (6.0 * t + 5.0) * (2.0 * t + 5.0);
            g_diag += n[j] * hg * p1;
            g_row[j] = 3.0 * n[i] * hg * m[i] / m[j] * (eu - 1.0) * (4.0 * eu + 1.0);
            let g = c_omega * base;
            let p3 = u * (eu * (d - 4.0 * e) - 2.0 * d + e * (2.0 * t + 11.0) - 4.0) - 3.0;
            let p4 = 4.0 * eu * eu - 9.0 * eu + 3.0;
            a += n[j] * g * p3;
            let b = g * t * p4;
            if i == j {
                a += n[i] * b;
            } else {
                o_row[j] = n[i] * b / t_i[j];
            }
        }
        g_row[i] += g_diag;
        o_row[i] = a / t_i[i];
        let f = -h * t_i[i] * t_i[i] / m[i];
        for o in o_row.iter_mut() {
            *o *= f;
        }
    }
}

/// The collisional-transfer kernel shared by seed Eqs. (f.36)–(f.38) (with c_q = 6 and μ_pi):
/// K_i[X, Y] = Σ_p Π_ip { k⁽⁴⁾_ip [2X_p/m_p + (d+2)T_iY_p/(m_im_p)]
///                       + k⁽²⁾_i [c_q μ_pi X_p/m_p − (d+2)(2μ_ip − μ_pi)T_iY_p/(m_im_p)] },
/// k⁽⁴⁾_ip = 2𝓑₄(1−α_ip)(μ_ip − μ_pi)n_i, k⁽²⁾_i = 8𝓑₂n_i/(d+2), written K_i = Σ_p (x_ip X_p + y_ip Y_p)
/// with the state's coefficient tables x_ip = Π_ip(2k⁽⁴⁾ + c_q μ_pi k⁽²⁾)/m_p and
/// y_ip = Π_ip(k⁽⁴⁾ − (2μ_ip − μ_pi)k⁽²⁾)(d+2)T_i/(m_im_p). X is the kinetic coefficient of the same
/// flux and Y the matching mass-flux coefficient; Π_ip = (1+α_ip) m_p μ_ip σ_ip^d χ_ip/8
/// (seed Eqs. f.36–f.38).
///
/// In the same pass, the density part of the collisional heat flux (spec §11.3, §13), with the
/// weight Π_ipσ_ip(𝓑₃/d)n_in_p: `c_one` = weight·CP1_ip and `c_temperature` = weight·CPT_ip,
/// CPT_ip = CT_ip/(s_pm_p) (see [`ct_over_sp`], [`cp1`]). The tables are formed with Π_ip/m_p, in
/// which the m_p of Π_ip cancels the 1/m_p of x, y and CPT.
#[inline(always)]
fn transfer_coefficients(s: usize, p: &Pairs, th: &Thermal, x: &mut Mat, y: &mut Mat, c_one: &mut Mat, c_t: &mut Mat) {
    let d = p.c.d;
    let k2_per_n = 8.0 * p.c.b2 / (d + 2.0);
    let b3 = p.c.b3 / d;
    let g = -p.c.g_d * (d + 1.0);
    let (n, m, t_i, s_i) = (&p.n[..s], &p.m[..s], &th.t_i[..s], &th.s_i[..s]);
    let (mu, alpha, sigma, sigma_d) = (&p.mu[..s * s], &p.alpha[..s * s], &p.sigma[..s * s], &p.sigma_d[..s * s]);
    let (chi, eps, tt, w) = (&p.chi[..s * s], &p.eps[..s * s], &th.t[..s * s], &th.w[..s * s]);
    let (x, y) = (&mut x.as_mut_slice()[..s * s], &mut y.as_mut_slice()[..s * s]);
    let (c_one, c_t) = (&mut c_one.as_mut_slice()[..s * s], &mut c_t.as_mut_slice()[..s * s]);
    for i in 0..s {
        let r = i * s..(i + 1) * s;
        let (alpha, mu_i, sigma) = (&alpha[r.clone()], &mu[r.clone()], &sigma[r.clone()]);
        let (sigma_d, chi, eps) = (&sigma_d[r.clone()], &chi[r.clone()], &eps[r.clone()]);
        let (tt, w) = (&tt[r.clone()], &w[r.clone()]);
        let k2 = k2_per_n * n[i];
        let k4_per = 2.0 * p.c.b4 * n[i];
        let y_scale = (d + 2.0) * t_i[i] / m[i];
        for q in 0..s {
            let (mu_iq, mu_qi) = (mu_i[q], mu[q * s + i]);
            let k4 = k4_per * (1.0 - alpha[q]) * (mu_iq - mu_qi);
            // Π_ip/m_p: the m_p of Π cancels against the 1/m_p of x, y and CPT.
            let pi_m = (1.0 + alpha[q]) * mu_iq * sigma_d[q] * chi[q] / 8.0;
            let iq = i * s + q;
            x[iq] = pi_m * (2.0 * k4 + C_Q * mu_qi * k2);
            y[iq] = pi_m * (k4 - (2.0 * mu_iq - mu_qi) * k2) * y_scale;
            let weight_m = pi_m * sigma[q] * b3 * n[i] * n[q];
            let (e, t, gs) = (eps[q], tt[q], g * s_i[i] / mu_qi);
            c_one[iq] = weight_m * m[q] * cp1(gs, e, t, mu_qi, w[q]);
            c_t[iq] = weight_m * ct_over_sp(gs, e, t, mu_qi, w[q]);
        }
    }
}

/// The per-pair kernels of the Dufour source (spec §13), K_il = n_in_lχ_ilσ_il^d:
/// K_il[KS1] = (3√πB/2) K_il T_is_i ε(ε(1+t) − 2)(ε(1+t) − 1),
/// K_il[KST] = (3√πB/2) K_il ε² (T_i/m_l)(2ε(1+t) − 3), ε = ε_il, t = t_il.
#[inline(always)]
fn dufour_kernels(s: usize, p: &Pairs, th: &Thermal, ks1: &mut [f64], kst: &mut [f64]) {
    let c_k = 1.5 * p.c.sqrt_pi * p.c.b;
    let (n, m, t_i, s_i) = (&p.n[..s], &p.m[..s], &th.t_i[..s], &th.s_i[..s]);
    let (ks1, kst) = (&mut ks1[..s * s], &mut kst[..s * s]);
    let (chi, sigma_d, eps, tt) = (&p.chi[..s * s], &p.sigma_d[..s * s], &p.eps[..s * s], &th.t[..s * s]);
    for i in 0..s {
        let r = i * s..(i + 1) * s;
        let (chi, sigma_d, eps, tt) = (&chi[r.clone()], &sigma_d[r.clone()], &eps[r.clone()], &tt[r.clone()]);
        let (ks1_i, kst_i) = (&mut ks1[r.clone()], &mut kst[r]);
        let ci = c_k * n[i] * t_i[i];
        for l in 0..s {
            let e = eps[l];
            let eu = e * (1.0 + tt[l]);
            let k = ci * n[l] * chi[l] * sigma_d[l];
            ks1_i[l] = k * s_i[i] * e * (eu - 2.0) * (eu - 1.0);
            kst_i[l] = k * e * e / m[l] * (2.0 * eu - 3.0);
        }
    }
}

/// The pair integral CT_ip of the collisional heat flux (seed Eq. f.28 with Maxwellians; spec §11.3):
/// CT_ip = −(G_d(d+1)/μ_pi)(s_is_p/w_ip)[6εμ_pi(1+t) − 3ε(1+t) + 6μ_pi t + 2μ_pi], ε = ε_ip, t = t_ip.
/// Returns CT_ip/s_p, the form shared with CPT (spec §13) = that divided by m_p;
/// `gs` = −G_d(d+1) s_i/μ_pi.
#[inline(always)]
fn ct_over_sp(gs: f64, e: f64, t: f64, mu: f64, w: f64) -> f64 {
    gs / w * (6.0 * e * mu * (1.0 + t) - 3.0 * e * (1.0 + t) + 6.0 * mu * t + 2.0 * mu)
}

/// CP1_ip = −(G_d(d+1)/μ_pi) s_i w_ip [2εμ_pi(1+t) − ε(1+t) + 2μ_pi(t−1)] (seed Eq. f.29; spec §13);
/// `gs` = −G_d(d+1) s_i/μ_pi.
#[inline(always)]
fn cp1(gs: f64, e: f64, t: f64, mu: f64, w: f64) -> f64 {
    gs * w * (2.0 * e * mu * (1.0 + t) - e * (1.0 + t) + 2.0 * mu * (t - 1.0))
}
