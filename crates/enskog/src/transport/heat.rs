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
//!   with ω̂_il = n_i(ω_il − ζ⁽⁰⁾δ_il)/(n_lT_l) (see [`PairTerms`]);
//! - completes the kinetic coefficient, X^k = X̄ + ((d+2)/2) s_i Y_ij, s_i = T_i/m_i, where X̄ solves
//!   (γ − cζ⁽⁰⁾) X̄ = r with c = 2 (λ), ½ (L), 3/2 (D_q) (for s ≤ 3 by the adjugate, [`ShiftedInverse`],
//!   else by LU: [`solve_shifted`]);
//! - enters its collisional transfer K_i[X^k, Y] (see [`PairTerms`]).
//!
//! Every pair factor is formed once per state ([`HeatFlux::pair_terms`]), and whatever is only
//! needed summed is contracted in one pass over the finished tables: the whole right-hand side of
//! the λ system and every part of λ^c but Σ_i K_i[λ^k, ·], which needs only the column sums of the
//! transfer table. What remains O(s³) are the products of pair tables with the s × s coefficients
//! of L and D_q (one kernel, [`add_products`], specialised for every s ≤ 12 like the LU kernels;
//! for odd s the products with a common factor in pairs, [`add_product_pairs`] and
//! [`add_products_shared_right`]) and the
//! gradient sum of the Dufour source ([`DufourSource`]).

use crate::Error;
use crate::hcs::HcsDerivatives;
use crate::linalg::{Lu, Mat, reciprocal_pivot, sized};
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
    /// The right-hand side of the λ system, then λ̄_i (s × 1), kept for the Dufour source.
    lambda_bar: Mat,
    /// ρD^T/T, the mass-flux coefficient matching λ (s).
    y_lambda: Vec<f64>,
    /// Σ_i x_ip, the column sums of the transfer table, all λ^c needs of it (s).
    x_colsum: Vec<f64>,
    /// The pair tables of [`PairTerms`] (with the Dufour inputs Y and n∂T).
    tables: PairTerms,
    lu: Lu,
}

/// The per-pair tables of one state (s × s row-major, pair (i, l) at `i * s + l`), formed by
/// [`HeatFlux::pair_terms`]:
/// - `gamma`: γ_il, spec §11.1;
/// - `omega_drive`: the ω-drive weights −((d+2)/2)(T_i²/m_i) ω̂_il, spec §11.1 (module docs);
/// - `transfer_x`, `transfer_y`: the coefficients x_il, y_il of the collisional-transfer kernel
///   K_i[X, Y] = Σ_l (x_il X_l + y_il Y_l) of seed Eqs. (f.36)–(f.38);
/// - `c_temperature`: −Π_ilσ_il(𝓑₃/d)n_in_l CPT_il/T², the ∂T part of the density term of the
///   collisional Dufour coefficient, spec §13;
/// - `ks1`, `kst`: the Dufour kernels K_il[KS1]/(dT²) and K_il[KST]/(dT²) + δ_il ((d+2)/2) n_is_i/T²
///   (the second with the kinetic ∂T_i/∂n_j term of r^q on its diagonal), spec §13;
/// - `y`, `n_dt`: the other matching mass-flux coefficient, m_im_jn_jD_ij/(ρT²), and
///   n_j ∂T_l/∂n_j, the form in which ∂T enters the Dufour coefficients.
///
/// `omega_drive` and `transfer_y` multiply only mass-flux coefficients Y, whose columns sum to zero
/// (Σ_l D_l^T = 0, Σ_l D^F_lj = 0, Σ_l m_lD_lj = 0: the constraint Σ_i j_0i = 0 of spec §14.1). So
/// Σ_l A_il Y_lj = Σ_{l<s−1} (A_il − A_i(s−1)) Y_lj, and [`table_sums`] leaves `transfer_y` for s ≤ 5
/// ([`y_in_zero_sum_form`]), and for s = 2 `omega_drive` ([`omega_in_zero_sum_form`]), in that
/// zero-sum form (columns l < s − 1 hold A_il − A_i(s−1); column s − 1 is not read again): every
/// product and sum of such a table with a Y runs over s − 1 terms ([`Term`]). The dropped term A_i(s−1) Σ_l Y_lj is the round-off of Y's
/// column sum, ≈ ε|A_i(s−1)| Σ_l |Y_lj|, against ≈ ε Σ_l |A_il||Y_lj| in the direct sum. That is no
/// more when row i of A scales as one with the densities: every y_il carries n_i (k⁽⁴⁾, k⁽²⁾ ∝ n_i),
/// so y may be taken in zero-sum form for every s. The diagonal of ω-drive does not ((a_i − ζ⁽⁰⁾)/T_i,
/// while n_ib_il/T_l carries n_i): for a dilute species i = s − 1 among two or more others the drop
/// would be ≈ ε/n_i relative in its row (Y_(s−1)j ∝ n_(s−1) while the others are O(1)). For s = 2
/// the constraint makes the two rows of Y equal and opposite (Y_rj = −Y_oj, the mass-flux
/// solution's X_r = −X_o), so there the drop is round-off relative to the row of either species.
///
/// All but γ (which the LU loader takes as a matrix) share one buffer, cut into the tables by
/// [`PairTerms::views`]: one length check per state instead of one per table and use.
#[derive(Debug, Clone)]
struct PairTerms {
    gamma: Mat,
    buffer: Vec<f64>,
}

/// The s × s tables of [`PairTerms`] held in its buffer.
struct Tables<'a> {
    omega_drive: &'a mut [f64],
    transfer_x: &'a mut [f64],
    transfer_y: &'a mut [f64],
    c_temperature: &'a mut [f64],
    ks1: &'a mut [f64],
    kst: &'a mut [f64],
    y: &'a mut [f64],
    n_dt: &'a mut [f64],
}

impl PairTerms {
    /// The number of s × s tables in `buffer`.
    const TABLES: usize = 8;

    fn new(s: usize) -> Self {
        Self { gamma: Mat::zeros(s, s), buffer: vec![0.0; Self::TABLES * s * s] }
    }

    /// The tables for s species (s as the caller's compile-time size, so the cuts need no checks).
    #[inline(always)]
    fn views(buffer: &mut [f64], s: usize) -> Tables<'_> {
        let ss = s * s;
        let rest = &mut buffer[..Self::TABLES * ss];
        let (omega_drive, rest) = rest.split_at_mut(ss);
        let (transfer_x, rest) = rest.split_at_mut(ss);
        let (transfer_y, rest) = rest.split_at_mut(ss);
        let (c_temperature, rest) = rest.split_at_mut(ss);
        let (ks1, rest) = rest.split_at_mut(ss);
        let (kst, rest) = rest.split_at_mut(ss);
        let (y, n_dt) = rest.split_at_mut(ss);
        Tables { omega_drive, transfer_x, transfer_y, c_temperature, ks1, kst, y, n_dt }
    }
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
            y_lambda: vec![0.0; s],
            x_colsum: vec![0.0; s],
            tables: PairTerms::new(s),
            lu: Lu::new(s),
        }
    }

    /// λ = Σ_i λ_i^k + λ^c.
    pub fn conductivity(&self) -> f64 {
        self.conductivity_sized::<0>()
    }

    /// [`HeatFlux::conductivity`] with the sum over the s = S entries at compile-time length (S = 0:
    /// all of them), for the batch record.
    #[inline(always)]
    pub(crate) fn conductivity_sized<const S: usize>(&self) -> f64 {
        let k = self.conductivity_partial.as_slice();
        k[..sized::<S>(k.len())].iter().sum::<f64>() + self.conductivity_collisional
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
    /// Called directly by `Workspace::compute_from_pairs_sized` (one size dispatch per state); never
    /// inlined, so that each size has one copy.
    #[inline(never)]
    pub(crate) fn update_sized<const S: usize>(
        &mut self,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
        mass: &MassFlux,
        der: &HcsDerivatives,
        nonuniform: &Nonuniform,
    ) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        // ρ = Σ_i m_in_i over the compile-time length (`Pairs::rho` runs a loop of run-time length).
        let rho: f64 = p.m[..s].iter().zip(&p.n[..s]).map(|(m, n)| m * n).sum();
        let lambda_c_rest = self.pair_terms::<S>(s, p, th, zeta0, rho, mass);
        self.solve_conductivity::<S>(s, p, th, zeta0, lambda_c_rest)?;
        self.mobility_and_dufour::<S>(s, p, th, zeta0, rho, mass, der, nonuniform)
    }

    /// All pair factors of the state, in three passes over the pairs (i, j) (γ and ω, the Dufour
    /// kernels, the transfer and density tables: one fused pass needs more registers than there
    /// are and is slower at s = 2), into the tables of [`PairTerms`] and −C_ij/T² of D_q^c into
    /// `dufour_collisional`; then every sum over a finished table in one pass ([`table_sums`]:
    /// running sums in the pair passes cost ≈ 1000 instructions per state at s = 5): the λ
    /// right-hand side r^λ into `lambda_bar`, Σ_i x_ij into `x_colsum`. Returns the part of λ^c
    /// known before the λ solve, Σ_ij y_ij ρD_j^T/T − Σ_ij Π_ijσ_ijC^T_ij/T (see
    /// [`HeatFlux::solve_conductivity`]).
    ///
    /// **γ and ω** (spec §11.1):
    /// γ_ij = −(2B/(d(d+2)))[δ_ij Σ_k n_kχ_ikσ_ik^(d−1) s_iε_ikP⁽¹⁾_ik/(w_ik(1+t_ik))
    ///        + 3n_iχ_ijσ_ij^(d−1)(m_i/m_j) s_iε_ij/(w_ij(1+t_ij)) (ε_ij(1+t_ij) − 1)(4ε_ij(1+t_ij) + 1)],
    /// P⁽¹⁾ = 3dε(1+t)² − 6dt² − 14dt − 8d − 12ε²(1+t)² + 24εt² + 57εt + 33ε − 12t² − 40t − 25;
    /// ω_ij = −(4B/(d(d+2)))[δ_ij Σ_k n_kχ_ikσ_ik^(d−1)(s_i/w_ik)ε_ik P⁽³⁾_ik + n_jχ_ijσ_ij^(d−1)(s_i/w_ij)ε_ij t_ij P⁽⁴⁾_ij],
    /// P⁽³⁾ = dε(1+t)² − 2d(1+t) − 4ε²(1+t)² + 2εt² + 13εt + 11ε − 4t − 7, P⁽⁴⁾ = 4ε²(1+t)² − 9ε(1+t) + 3
    /// (ω couples the heat flux to the mass flux). The polynomials are evaluated in u = 1+t and
    /// x = ε(1+t), through the factor G = (x − 1)(4x + 1) = (ε(1+t) − 1)(4ε(1+t) + 1) of γ_ij (i ≠ j):
    /// P⁽¹⁾ = u((3d+24)x − (6d+12)u − (2d+16)) − 3G, P⁽⁴⁾ = G − 6x + 4 and
    /// P⁽³⁾ = (d+2)u(x − 2) − P⁽⁴⁾ (the same polynomials, expanded in x, u and regrouped:
    /// P⁽¹⁾ = (3d+24)xu + 9x − 12x² − (6d+12)u² − (2d+16)u + 3, P⁽³⁾ = (d+2)xu + 9x − 4x² − (2d+4)u − 3,
    /// P⁽⁴⁾ = 4x² − 9x + 3, G = 4x² − 3x − 1). So Σ_k of γ_ii takes n_k q_ik P⁽¹⁾_ik/u_ik
    /// = 3 n_k (q_ik((d+8)x − (2d+4)u − (2d+16)/3) − q_ikG_ik/u_ik), the factor 3 in the row factor
    /// of γ_ii as in that of γ_ik, and q_ikG_ik/u_ik shared with γ_ik (q = χσ^(d−1)ε/w). The systems need
    /// ω̂_ij = n_i(ω_ij − ζ⁽⁰⁾δ_ij)/(n_jT_j), formed without dividing by a zero density: writing
    /// ω_ij = δ_ij a_i + n_j b_ij, ω̂_ij = n_i b_ij/T_j + δ_ij (a_i − ζ⁽⁰⁾)/T_i (the diagonal's n_i b_ii/T_i
    /// written with the off-diagonal entries, a_i added to it).
    /// `omega_drive` holds the weights −((d+2)/2)(T_i²/m_i) ω̂_ij with which every right-hand side
    /// carries it (module docs).
    ///
    /// **Collisional transfer** (seed Eqs. f.36–f.38, with c_q = 6 and μ_pi):
    /// K_i[X, Y] = Σ_p Π_ip { k⁽⁴⁾_ip [2X_p/m_p + (d+2)T_iY_p/(m_im_p)]
    ///                       + k⁽²⁾_i [c_q μ_pi X_p/m_p − (d+2)(2μ_ip − μ_pi)T_iY_p/(m_im_p)] },
    /// k⁽⁴⁾_ip = 2𝓑₄(1−α_ip)(μ_ip − μ_pi)n_i, k⁽²⁾_i = 8𝓑₂n_i/(d+2), written K_i = Σ_p (x_ip X_p + y_ip Y_p)
    /// with x_ip = Π_ip(2k⁽⁴⁾ + c_q μ_pi k⁽²⁾)/m_p and y_ip = Π_ip(k⁽⁴⁾ − (2μ_ip − μ_pi)k⁽²⁾)(d+2)T_i/(m_im_p).
    /// X is the kinetic coefficient of the same flux and Y the matching mass-flux coefficient;
    /// Π_ip = (1+α_ip) m_p μ_ip σ_ip^d χ_ip/8. All tables are formed with Π_ip/m_p, in which the m_p
    /// of Π_ip cancels the 1/m_p of x, y and CPT.
    ///
    /// **Density part of the collisional heat flux** (spec §11.3, §13), weight Π_ipσ_ip(𝓑₃/d)n_in_p:
    /// CT_ip = −(G_d(d+1)/μ_pi)(s_is_p/w_ip)[6εμ_pi(1+t) − 3ε(1+t) + 6μ_pi t + 2μ_pi] (seed Eq. f.28
    /// with Maxwellians), CPT_ip = CT_ip/(s_pm_p), and
    /// CP1_ip = −(G_d(d+1)/μ_pi) s_i w_ip [2εμ_pi(1+t) − ε(1+t) + 2μ_pi(t−1)] (seed Eq. f.29), ε = ε_ip,
    /// t = t_ip; the brackets are evaluated as B = ε(1+t)(2μ_pi − 1) + 2μ_pi(t − 1) (CP1) and
    /// 3ε(1+t)(2μ_pi − 1) + 2μ_pi(3t + 1) = 3B + 8μ_pi (CT), with 2μ_pi − 1 = −(μ_ip − μ_pi) (shared
    /// with k⁽⁴⁾).
    ///
    /// **Dufour kernels** (spec §13), K_il = n_in_lχ_ilσ_il^d:
    /// K_il[KS1] = (3√πB/2) K_il T_is_i ε(ε(1+t) − 2)(ε(1+t) − 1),
    /// K_il[KST] = (3√πB/2) K_il ε² (T_i/m_l)(2ε(1+t) − 3), ε = ε_il, t = t_il.
    ///
    /// **λ right-hand side** (spec §11.2):
    ///
    /// r_i^λ = ((d+2)/2) n_iT_i²/(m_iT) + (3√πB/(2dT)) Σ_j n_in_jχ_ijσ_ij^d T_is_j ε_ij²[2ε_ij(1+t_ij) − 3]
    ///       − ((d+2)/2)(ρ n_iT_i²/(m_iT)) Σ_j (ω_ij − ζ⁽⁰⁾δ_ij)/(n_jT_j) D_j^T;
    ///
    /// the collision sum is (1/(dT)) Σ_j K_ij[KST] T_j = T Σ_j kst_ij T_j (the same summand, taken
    /// from the `kst` table before its diagonal term) and the ω sum
    /// Σ_j (ω-drive)_ij ρD_j^T/T.
    #[inline(always)]
    fn pair_terms<const S: usize>(
        &mut self,
        s: usize,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
        rho: f64,
        mass: &MassFlux,
    ) -> f64 {
        let s = sized::<S>(s);
        let inv_t = 1.0 / p.temperature;
        let y_lambda = &mut self.y_lambda[..s];
        for (y, dt) in y_lambda.iter_mut().zip(&mass.thermal_diffusion.as_slice()[..s]) {
            *y = rho * dt * inv_t;
        }
        let mut tb = PairTerms::views(&mut self.tables.buffer, s);
        let (rhs, y_lambda) = (&mut self.lambda_bar.as_mut_slice()[..s], &self.y_lambda[..s]);
        sonine_operators(s, p, th, zeta0, self.tables.gamma.as_mut_slice(), &mut *tb.omega_drive, rhs);
        dufour_kernels(s, p, th, &mut *tb.ks1, &mut *tb.kst);
        let dc = self.dufour_collisional.as_mut_slice();
        transfer_coefficients(s, p, th, &mut *tb.transfer_x, &mut *tb.transfer_y, &mut *tb.c_temperature, dc);
        table_sums::<S>(s, p, th, y_lambda, &mut tb, rhs, &mut self.x_colsum)
    }

    /// λ (spec §11.2–§11.3): (γ − 2ζ⁽⁰⁾) λ̄ = r^λ, λ_i^k = λ̄_i + ((d+2)/2)(ρT_i/(m_iT)) D_i^T (Y = ρD^T/T
    /// in the module docs); λ^c = Σ_i K_i[λ^k, ρD^T/T] − Σ_ip Π_ip σ_ip C^T_ip/T with
    /// C^T_ip = (𝓑₃/d)n_in_p CT_ip. The right-hand side and every term of λ^c but
    /// Σ_ip x_ip λ^k_p = Σ_p (Σ_i x_ip) λ^k_p come from [`HeatFlux::pair_terms`] (`rest`).
    #[inline(always)]
    fn solve_conductivity<const S: usize>(
        &mut self,
        s: usize,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
        rest: f64,
    ) -> Result<(), Error> {
        let h = (p.c.d + 2.0) / 2.0;
        let system = "thermal conductivity (λ_i)";
        solve_shifted::<S, 1>(&mut self.lu, &self.tables.gamma, -2.0 * zeta0, &mut self.lambda_bar, system)?;
        let (lb, lk) = (&self.lambda_bar.as_slice()[..s], &mut self.conductivity_partial.as_mut_slice()[..s]);
        let (s_i, y, x_colsum) = (&th.s_i[..s], &self.y_lambda[..s], &self.x_colsum[..s]);
        let mut sum = rest;
        for i in 0..s {
            lk[i] = lb[i] + h * s_i[i] * y[i];
            sum += x_colsum[i] * lk[i];
        }
        self.conductivity_collisional = sum;
        Ok(())
    }

    /// L (spec §12) and D_q (spec §13), whose systems share their products.
    ///
    /// L: (γ − ½ζ⁽⁰⁾) ℓ = −((d+2)/2)(n_iT_i²/m_i) Σ_l (ω_il − ζ⁽⁰⁾δ_il)/(n_lT_l) D^F_lj,
    /// L^k = ℓ + ((d+2)/2)(T_i/m_i) D^F, L^c_ij = K_i[L^k_·j, D^F_·j] (Y = D^F in the module docs).
    ///
    /// D_q: (γ − (3/2)ζ⁽⁰⁾) d̄ = r^q, D_q^k = d̄ + ((d+2)/2)(T_im_jn_j/(ρT²)) D_ij, with
    ///
    /// r^q_ij = ((d+2)/2)(n_in_jT_i/(m_iT²)) ∂T_i/∂n_j
    ///        + (1/(dT²)) Σ_l {K_il[KS1][δ_jl + ½(n_j∂ln χ_il/∂n_j + I_ilj)] + n_j ∂T_l/∂n_j K_il[KST]}
    ///        − ((d+2)/2)(m_jn_jn_iT_i²/(ρm_iT²)) Σ_l m_l(ω_il − ζ⁽⁰⁾δ_il) D_lj/(n_lT_l)
    ///        + (n_j/T) ∂ζ⁽⁰⁾/∂n_j λ̄_i,
    ///
    /// and D_q^c = K_i[D_q^k, m_qm_jn_jD_qj/(ρT²)] − Σ_p Π_ipσ_ipC_ipj/T², where
    /// C_ipj = (𝓑₃/d) n_in_p [δ_jp CP1_ip + n_j ∂T_p/∂n_j CPT_ip] (Y = m_im_jn_jD_ij/(ρT²) in the
    /// module docs). The first term of r^q sits on the diagonal of the `kst` table, so that both ∂T
    /// sums of r^q, like that of D_q^c, are products with the table n_j ∂T_l/∂n_j; the bracket
    /// (n_j∂ln χ_il/∂n_j + I_ilj) is n_j G_ilj (see [`Nonuniform`]).
    #[inline(always)]
    fn mobility_and_dufour<const S: usize>(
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
        let (h, t) = ((p.c.d + 2.0) / 2.0, p.temperature);
        let (n, m, s_i) = (&p.n[..s], &p.m[..s], &th.s_i[..s]);
        let tb = PairTerms::views(&mut self.tables.buffer, s);
        let (omega, kst, ks1) = (&*tb.omega_drive, &*tb.kst, &*tb.ks1);
        let (tx, ty, ct) = (&*tb.transfer_x, &*tb.transfer_y, &*tb.c_temperature);
        let df = &mass.force_mobility.as_slice()[..s * s];
        // Y = m_lm_jn_jD_lj/(ρT²) and n_j ∂T_l/∂n_j.
        {
            let (dij, dt) = (&mass.mutual_diffusion.as_slice()[..s * s], &der.dt.as_slice()[..s * s]);
            let (y, n_dt) = (&mut *tb.y, &mut *tb.n_dt);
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
        }
        let (y, n_dt) = (&*tb.y, &*tb.n_dt);
        let rl = &mut self.mobility_kinetic.as_mut_slice()[..s * s];
        // r^q: row by row (the gradient sums of G through `Nonuniform`), then the ∂T and ω sums.
        let rq = &mut self.dufour_kinetic.as_mut_slice()[..s * s];
        let (dzeta0, lb) = (&der.dzeta0[..s], &self.lambda_bar.as_slice()[..s]);
        let source = DufourSource { ks1, n, dzeta0, lb, inv_t: 1.0 / t, nonuniform };
        if S > 0 {
            source.write::<S>(s, rq);
        } else {
            match s {
                6 => source.write::<6>(s, rq),
                7 => source.write::<7>(s, rq),
                8 => source.write::<8>(s, rq),
                9 => source.write::<9>(s, rq),
                10 => source.write::<10>(s, rq),
                11 => source.write::<11>(s, rq),
                12 => source.write::<12>(s, rq),
                _ => source.write_any(s, rq),
            }
        }
        // r^L = (ω-drive)·D^F and the ∂T and ω sums of r^q, kst·n∂T + (ω-drive)·Y: for odd s the
        // products with the common factor ω-drive in one pass ([`add_product_pairs`]), and those
        // with n∂T, kst·n∂T and the ∂T sum ct·n∂T of D_q^c (onto −C/T², see below), in another.
        // y, and for s = 2 ω-drive, in zero-sum form (l < s − 1, [`PairTerms`]).
        let (omega_zero_sum, y_zero_sum) = (omega_in_zero_sum_form::<S>(), y_in_zero_sum_form::<S>());
        if s % 2 == 1 {
            let dc = &mut self.dufour_collisional.as_mut_slice()[..s * s];
            add_products_shared_right::<S>(s, (kst, ct, n_dt), rq, dc);
            add_product_pairs::<S, 1>(s, [(omega, df, y, omega_zero_sum)], rl, rq);
        } else {
            // Products into outputs cleared to −0, the first add of each entry exact ((−0) + x = x)
            // and dropped where the compiler sees the cleared value (as the sums of ShiftedInverse).
            rl.fill(-0.0);
            add_products::<S, 1>(s, [(omega, df, omega_zero_sum)], rl);
            add_products::<S, 2>(s, [(kst, n_dt, false), (omega, y, omega_zero_sum)], rq);
        }
        let (lu, gamma) = (&mut self.lu, &self.tables.gamma);
        solve_shifted::<S, S>(lu, gamma, -0.5 * zeta0, &mut self.mobility_kinetic, "thermal mobility (L_ij)")?;
        solve_shifted::<S, S>(lu, gamma, -1.5 * zeta0, &mut self.dufour_kinetic, "Dufour coefficients (D_q,ij)")?;
        let (lk, dk) =
            (&mut self.mobility_kinetic.as_mut_slice()[..s * s], &mut self.dufour_kinetic.as_mut_slice()[..s * s]);
        complete_kinetic(s, h, s_i, df, lk);
        complete_kinetic(s, h, s_i, y, dk);
        // L^c = K[L^k, D^F]; D_q^c = K[D_q^k, Y] + (−C_ij/T², already in place, for odd s with its
        // ∂T sum).
        let lc = &mut self.mobility_collisional.as_mut_slice()[..s * s];
        let dc = &mut self.dufour_collisional.as_mut_slice()[..s * s];
        if s % 2 == 1 {
            add_product_pairs::<S, 2>(s, [(tx, &*lk, &*dk, false), (ty, df, y, y_zero_sum)], lc, dc);
        } else {
            lc.fill(-0.0);
            add_products::<S, 2>(s, [(tx, &*lk, false), (ty, df, y_zero_sum)], lc);
            add_products::<S, 3>(s, [(tx, &*dk, false), (ty, y, y_zero_sum), (ct, n_dt, false)], dc);
        }
        Ok(())
    }
}

/// The entry-by-entry part of r^q (see [`HeatFlux::mobility_and_dufour`]), with `ks1` = K[KS1]/(dT²):
/// r_ij = ks1_ij + n_j (½ Σ_l ks1_il G_ilj + ∂ζ⁽⁰⁾/∂n_j λ̄_i/T), the gradient sums
/// Σ_l ks1_il G_ilj of row i by [`Nonuniform::add_gradient_sums`] (O(s²) per row for the built-in
/// contact models).
struct DufourSource<'a> {
    ks1: &'a [f64],
    n: &'a [f64],
    dzeta0: &'a [f64],
    lb: &'a [f64],
    inv_t: f64,
    nonuniform: &'a Nonuniform,
}

impl DufourSource<'_> {
    /// For s = N known at compile time (N = 0: any s), with the loops unrolled for N > 0.
    #[inline(always)]
    fn write<const N: usize>(&self, s: usize, rq: &mut [f64]) {
        let s = sized::<N>(s);
        let (ks1, n, dzeta0, lb) = (&self.ks1[..s * s], &self.n[..s], &self.dzeta0[..s], &self.lb[..s]);
        for (i, row) in rq[..s * s].chunks_exact_mut(s).enumerate() {
            let ks1_i = &ks1[i * s..][..s];
            // ½g + y = ½(g + 2y) exactly (scaling by 2 is exact): row_j = 2 ∂ζ⁽⁰⁾/∂n_j λ̄_i/T, then
            // the gradient sums g are added in place.
            let lb_i = 2.0 * lb[i] * self.inv_t;
            for j in 0..s {
                row[j] = dzeta0[j] * lb_i;
            }
            self.nonuniform.add_gradient_sums::<N>(i, ks1_i, row);
            for j in 0..s {
                row[j] = ks1_i[j] + n[j] * (0.5 * row[j]);
            }
        }
    }

    /// For any s.
    #[inline(never)]
    fn write_any(&self, s: usize, rq: &mut [f64]) {
        self.write::<0>(s, rq);
    }
}

/// One term A·B of a product sum (s × s row-major) and whether it is in zero-sum form: the columns
/// of B sum to zero and A holds A_il − A_i(s−1) in its columns l < s − 1, so that only the rows
/// l < s − 1 of B enter (see [`table_sums`]).
type Term<'a> = (&'a [f64], &'a [f64], bool);

/// Two terms A·B0, A·B1 with a common left factor and the flag of [`Term`] for both.
type TermPair<'a> = (&'a [f64], &'a [f64], &'a [f64], bool);

/// The number of rows of B that enter a term of a product sum over s = N species (see [`Term`]).
#[inline(always)]
const fn term_rows<const N: usize>(zero_sum: bool) -> usize {
    if zero_sum { N - 1 } else { N }
}

/// out_ij += Σ_k Σ_l A_k,il B_k,lj for the terms (A_k, B_k), all s × s row-major: the matrix
/// products of this module (l < s − 1 for the terms in zero-sum form, [`Term`]). s = S when S > 0;
/// for S = 0 (s > 5) the kernel is still specialised for every s ≤ 12, as the LU kernels are.
#[inline(always)]
fn add_products<const S: usize, const K: usize>(s: usize, terms: [Term; K], out: &mut [f64]) {
    if S > 0 {
        return products_sized::<S, K>(terms, out);
    }
    match s {
        6 => products_sized::<6, K>(terms, out),
        7 => products_sized::<7, K>(terms, out),
        8 => products_sized::<8, K>(terms, out),
        9 => products_sized::<9, K>(terms, out),
        10 => products_sized::<10, K>(terms, out),
        11 => products_sized::<11, K>(terms, out),
        12 => products_sized::<12, K>(terms, out),
        _ => products_any(s, terms, out),
    }
}

/// [`add_products`] for s = N: each output row accumulates in registers over the rows of the B_k;
/// for even N the rows are taken two at a time, each row of a B_k loaded once for both (for odd N
/// the pairing measured slower, from register pressure). Every entry sums its terms in the same
/// order either way.
#[inline(always)]
fn products_sized<const N: usize, const K: usize>(terms: [Term; K], out: &mut [f64]) {
    let out = &mut out[..N * N];
    let a: [&[f64]; K] = terms.map(|t| &t.0[..N * N]);
    let b: [&[f64]; K] = terms.map(|t| &t.1[..N * N]);
    let used: [usize; K] = terms.map(|t| term_rows::<N>(t.2));
    if N % 2 == 1 {
        for (i, row) in out.chunks_exact_mut(N).enumerate() {
            let mut acc = [0.0; N];
            acc.copy_from_slice(row);
            for l in 0..N {
                for k in 0..K {
                    if l >= used[k] {
                        continue;
                    }
                    let (c, b_l) = (a[k][i * N + l], &b[k][l * N..][..N]);
                    for j in 0..N {
                        acc[j] += c * b_l[j];
                    }
                }
            }
            row.copy_from_slice(&acc);
        }
        return;
    }
    for (p, rows) in out.chunks_exact_mut(2 * N).enumerate() {
        let (i, (r0, r1)) = (2 * p, rows.split_at_mut(N));
        let (mut acc0, mut acc1) = ([0.0; N], [0.0; N]);
        acc0.copy_from_slice(r0);
        acc1.copy_from_slice(r1);
        for l in 0..N {
            for k in 0..K {
                if l >= used[k] {
                    continue;
                }
                let (c0, c1, b_l) = (a[k][i * N + l], a[k][(i + 1) * N + l], &b[k][l * N..][..N]);
                for j in 0..N {
                    acc0[j] += c0 * b_l[j];
                    acc1[j] += c1 * b_l[j];
                }
            }
        }
        r0.copy_from_slice(&acc0);
        r1.copy_from_slice(&acc1);
    }
}

/// The pairs of products with a common left factor, out0_ij = Σ_k Σ_l A_k,il B0_k,lj (written, not
/// added to) and out1_ij += Σ_k Σ_l A_k,il B1_k,lj for the terms (A_k, B0_k, B1_k), all s × s row-major: each
/// coefficient A_k,il is loaded once for both rows B0_k,l and B1_k,l (for odd s, where the row
/// pairing of [`add_products`] measured slower). Every entry sums its terms in the same order as
/// [`add_products`] would. The flag of a term is that of [`Term`], for both products.
#[inline(always)]
fn add_product_pairs<const S: usize, const K: usize>(
    s: usize,
    terms: [TermPair; K],
    out0: &mut [f64],
    out1: &mut [f64],
) {
    match sized::<S>(s) {
        1 => product_pairs_sized::<1, K>(terms, out0, out1),
        3 => product_pairs_sized::<3, K>(terms, out0, out1),
        5 => product_pairs_sized::<5, K>(terms, out0, out1),
        7 => product_pairs_sized::<7, K>(terms, out0, out1),
        9 => product_pairs_sized::<9, K>(terms, out0, out1),
        11 => product_pairs_sized::<11, K>(terms, out0, out1),
        // Even s: the products one by one (with their row pairing).
        _ => {
            out0[..s * s].fill(-0.0);
            add_products::<S, K>(s, terms.map(|t| (t.0, t.1, t.3)), out0);
            add_products::<S, K>(s, terms.map(|t| (t.0, t.2, t.3)), out1);
        }
    }
}

/// [`add_product_pairs`] for s = N: output rows i of both products accumulate together in
/// registers over the rows l of the B_k.
#[inline(always)]
fn product_pairs_sized<const N: usize, const K: usize>(terms: [TermPair; K], out0: &mut [f64], out1: &mut [f64]) {
    let (out0, out1) = (&mut out0[..N * N], &mut out1[..N * N]);
    let a: [&[f64]; K] = terms.map(|t| &t.0[..N * N]);
    let b0: [&[f64]; K] = terms.map(|t| &t.1[..N * N]);
    let b1: [&[f64]; K] = terms.map(|t| &t.2[..N * N]);
    let used: [usize; K] = terms.map(|t| term_rows::<N>(t.3));
    for i in 0..N {
        let (r0, r1) = (&mut out0[i * N..][..N], &mut out1[i * N..][..N]);
        let mut acc = [[-0.0; N]; 2];
        acc[1].copy_from_slice(r1);
        for l in 0..N {
            for k in 0..K {
                if l >= used[k] {
                    continue;
                }
                let (c, b0_l, b1_l) = (a[k][i * N + l], &b0[k][l * N..][..N], &b1[k][l * N..][..N]);
                for j in 0..N {
                    acc[0][j] += c * b0_l[j];
                }
                for j in 0..N {
                    acc[1][j] += c * b1_l[j];
                }
            }
        }
        r0.copy_from_slice(&acc[0]);
        r1.copy_from_slice(&acc[1]);
    }
}

/// out0 += A0·B and out1 += A1·B (s × s row-major) in one pass for s = S = 1, 3, each row of B
/// loaded once for both; else the two [`add_products`] (for s = 5 the pass measured slower, from
/// register pressure, and even s has the row pairing).
#[inline(always)]
fn add_products_shared_right<const S: usize>(
    s: usize,
    (a0, a1, b): (&[f64], &[f64], &[f64]),
    out0: &mut [f64],
    out1: &mut [f64],
) {
    if S == 0 || S.is_multiple_of(2) || S > 3 {
        add_products::<S, 1>(s, [(a0, b, false)], out0);
        return add_products::<S, 1>(s, [(a1, b, false)], out1);
    }
    let (a0, a1, b) = (&a0[..S * S], &a1[..S * S], &b[..S * S]);
    let (out0, out1) = (&mut out0[..S * S], &mut out1[..S * S]);
    for i in 0..S {
        let (r0, r1) = (&mut out0[i * S..][..S], &mut out1[i * S..][..S]);
        let (mut acc0, mut acc1) = ([0.0; S], [0.0; S]);
        acc0.copy_from_slice(r0);
        acc1.copy_from_slice(r1);
        for l in 0..S {
            let (c0, c1, b_l) = (a0[i * S + l], a1[i * S + l], &b[l * S..][..S]);
            for j in 0..S {
                acc0[j] += c0 * b_l[j];
                acc1[j] += c1 * b_l[j];
            }
        }
        r0.copy_from_slice(&acc0);
        r1.copy_from_slice(&acc1);
    }
}

/// [`add_products`] for any s (beyond the specialised sizes), over contiguous rows.
#[inline(never)]
fn products_any<const K: usize>(s: usize, terms: [Term; K], out: &mut [f64]) {
    let out = &mut out[..s * s];
    let a: [&[f64]; K] = terms.map(|t| &t.0[..s * s]);
    let b: [&[f64]; K] = terms.map(|t| &t.1[..s * s]);
    let used: [usize; K] = terms.map(|t| if t.2 { s - 1 } else { s });
    for (i, row) in out.chunks_exact_mut(s).enumerate() {
        for l in 0..s {
            for k in 0..K {
                if l >= used[k] {
                    continue;
                }
                let (c, b_l) = (a[k][i * s + l], &b[k][l * s..][..s]);
                for (o, x) in row.iter_mut().zip(b_l) {
                    *o += c * x;
                }
            }
        }
    }
}

/// Solves the heat-flux system (γ + shift·I) X = B in place of B (s × m, m = M when M > 0; shift
/// = −cζ⁽⁰⁾, module docs): for s = S ≤ 3 by the adjugate ([`ShiftedInverse`]), else by the LU
/// factorisation (with its `Error::Singular` naming `system`).
#[inline(always)]
fn solve_shifted<const S: usize, const M: usize>(
    lu: &mut Lu,
    gamma: &Mat,
    shift: f64,
    b: &mut Mat,
    system: &'static str,
) -> Result<(), Error> {
    if (1..=3).contains(&S) {
        ShiftedInverse::<S>::new(gamma.as_slice(), shift, system)?.apply::<M>(b.as_mut_slice());
        return Ok(());
    }
    lu.load_shifted::<S>(gamma, shift);
    lu.factor::<S>(system)?;
    lu.substitute::<S>(b);
    Ok(())
}

/// The inverse of A = γ + shift·I for s = S ≤ 3 as adj(A)/det A (Cramer's rule): no pivoting, no
/// factor buffer, the s² entries of A read once into registers. adj(A)_ij is the cofactor C_ji:
/// for s = 2, C_ij = (−1)^(i+j) A_(1−i)(1−j); for s = 3, with indices mod 3,
/// C_ij = A_(i+1)(j+1)A_(i+2)(j+2) − A_(i+1)(j+2)A_(i+2)(j+1) (the sign is in the cyclic order); for
/// s = 1, adj = 1. det A = Σ_j A_0j C_0j. The same verdict as [`Lu::factor`]: A is singular when
/// q = det A · (1/det A) is not finite (det = 0: 0·∞; det non-finite, which every non-finite
/// entry of A makes it, as each appears in a product of the expansion: ∞·0 or ∞; |det| < 2⁻¹⁰²⁴,
/// whose reciprocal overflows).
struct ShiftedInverse<const S: usize> {
    /// adj(A).
    adj: [[f64; S]; S],
    /// 1/det A.
    inv_det: f64,
}

impl<const S: usize> ShiftedInverse<S> {
    #[inline(always)]
    fn new(gamma: &[f64], shift: f64, system: &'static str) -> Result<Self, Error> {
        let g = &gamma[..S * S];
        let mut a = [[0.0; S]; S];
        for i in 0..S {
            a[i].copy_from_slice(&g[i * S..][..S]);
            a[i][i] += shift;
        }
        let mut adj = [[0.0; S]; S];
        for i in 0..S {
            for j in 0..S {
                adj[i][j] = cofactor(&a, j, i);
            }
        }
        // Sums start from −0: (−0) + x = x for every x, so the first add folds away (from +0 it
        // cannot: (+0) + (−0) = +0); the sums are those from +0 but for the sign of an exact zero.
        let mut det = -0.0;
        for j in 0..S {
            det += a[0][j] * adj[j][0];
        }
        let inv_det = reciprocal_pivot(det).ok_or(Error::Singular { system })?;
        Ok(Self { adj, inv_det })
    }

    /// X = adj(A) B / det A in place of B (S × m row-major; m = M when M > 0, else S), column by
    /// column (column j of X needs only column j of B, so no copy of B).
    #[inline(always)]
    fn apply<const M: usize>(&self, b: &mut [f64]) {
        let m = if M == 0 { S } else { M };
        let b = &mut b[..S * m];
        for j in 0..m {
            let mut b_j = [0.0; S];
            for k in 0..S {
                b_j[k] = b[k * m + j];
            }
            for i in 0..S {
                let mut x = -0.0;
                for k in 0..S {
                    x += self.adj[i][k] * b_j[k];
                }
                b[i * m + j] = x * self.inv_det;
            }
        }
    }
}

/// The cofactor C_ij of the S × S matrix a, S ≤ 3 (see [`ShiftedInverse`]).
#[inline(always)]
fn cofactor<const S: usize>(a: &[[f64; S]; S], i: usize, j: usize) -> f64 {
    match S {
        1 => 1.0,
        2 if (i + j).is_multiple_of(2) => a[1 - i][1 - j],
        2 => -a[1 - i][1 - j],
        _ => {
            let (i1, i2, j1, j2) = ((i + 1) % S, (i + 2) % S, (j + 1) % S, (j + 2) % S);
            a[i1][j1] * a[i2][j2] - a[i1][j2] * a[i2][j1]
        }
    }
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

/// γ, ω-drive and the kinetic term ((d+2)/2) n_iT_i²/(m_iT) of the λ right-hand side
/// ([`HeatFlux::pair_terms`]).
#[inline(always)]
fn sonine_operators(
    s: usize,
    p: &Pairs,
    th: &Thermal,
    zeta0: f64,
    gamma: &mut [f64],
    omega: &mut [f64],
    rhs: &mut [f64],
) {
    let d = p.c.d;
    let h = (d + 2.0) / 2.0;
    let c_gamma = -2.0 * p.c.b / (d * (d + 2.0));
    let c_omega = -4.0 * p.c.b / (d * (d + 2.0));
    let inv_t = 1.0 / p.temperature;
    let (n, m, t_i, s_i) = (&p.n[..s], &p.m[..s], &th.t_i[..s], &th.s_i[..s]);
    let (eps, tt, w, chi, sigma_dm1) =
        (&p.eps[..s * s], &th.t[..s * s], &th.w[..s * s], &p.chi[..s * s], &p.sigma_dm1[..s * s]);
    let (gamma, omega, rhs) = (&mut gamma[..s * s], &mut omega[..s * s], &mut rhs[..s]);
    // The coefficients of P⁽¹⁾, P⁽³⁾ in u = 1+t, x = εu and G (see [`HeatFlux::pair_terms`]).
    // P⁽¹⁾ = 3(u((d+8)x − (2d+4)u − (2d+16)/3) − G), the 3 in the row factor of γ_ii.
    let (a1, b1, c1) = (d + 8.0, 2.0 * d + 4.0, (2.0 * d + 16.0) / 3.0);
    let a3 = d + 2.0;
    // Per row with s_i = T_i/m_i: T_i²/m_i = T_is_i and m_is_i = T_i.
    let c_gamma3 = 3.0 * c_gamma;
    for i in 0..s {
        let drive = -h * t_i[i] * s_i[i];
        let (g_diag_f, g_off_f) = (c_gamma3 * s_i[i], c_gamma3 * n[i] * t_i[i]);
        let w_diag_f = c_omega * s_i[i] * drive;
        let w_off_f = w_diag_f * n[i];
        let (mut g_diag, mut a) = (-0.0, -0.0);
        for j in 0..s {
            let ij = i * s + j;
            let (e, t) = (eps[ij], tt[ij]);
            let u = 1.0 + t;
            let x = e * u;
            let g = (x - 1.0) * (4.0 * x + 1.0);
            // χ_ijσ_ij^(d−1)ε_ij/w_ij, common to both operators, and qG/u.
            let q = chi[ij] * sigma_dm1[ij] * e / w[ij];
            let qg_u = q / u * g;
            g_diag += n[j] * (q * (a1 * x - b1 * u - c1) - qg_u);
            gamma[ij] = g_off_f * qg_u / m[j];
            let p4 = g - 6.0 * x + 4.0;
            let p3 = a3 * u * (x - 2.0) - p4;
            a += n[j] * q * p3;
            let b = q * t * p4;
            // Written for every j (no branch in the loop): on the diagonal it is the n_i b_ii part
            // of ω_ii = a_i + n_i b_ii (w_off_f = w_diag_f n_i), to which the a_i part is added below.
            omega[ij] = w_off_f * b / t_i[j];
        }
        let ii = i * s + i;
        gamma[ii] += g_diag_f * g_diag;
        omega[ii] += (w_diag_f * a - zeta0 * drive) / t_i[i];
        rhs[i] = -drive * n[i] * inv_t;
    }
}

/// The Dufour tables `ks1` = K[KS1]/(dT²) and `kst` = K[KST]/(dT²) + δ_il ((d+2)/2) n_is_i/T² (see
/// [`PairTerms`]), the diagonal term added later ([`table_sums`]).
#[inline(always)]
fn dufour_kernels(s: usize, p: &Pairs, th: &Thermal, ks1: &mut [f64], kst: &mut [f64]) {
    let d = p.c.d;
    let c_k = 1.5 * p.c.sqrt_pi * p.c.b;
    let inv_dt2 = 1.0 / (d * p.temperature * p.temperature);
    let (n, m, t_i, s_i) = (&p.n[..s], &p.m[..s], &th.t_i[..s], &th.s_i[..s]);
    let (ks1, kst) = (&mut ks1[..s * s], &mut kst[..s * s]);
    let (chi, sigma_d, eps, tt) = (&p.chi[..s * s], &p.sigma_d[..s * s], &p.eps[..s * s], &th.t[..s * s]);
    for i in 0..s {
        let k_f = c_k * n[i] * t_i[i];
        let ks1_f = k_f * s_i[i] * inv_dt2;
        for j in 0..s {
            let ij = i * s + j;
            let e = eps[ij];
            let eu = e * (1.0 + tt[ij]);
            let k = n[j] * chi[ij] * sigma_d[ij] * e;
            let k_st = k * e / m[j] * (2.0 * eu - 3.0);
            ks1[ij] = ks1_f * k * (eu - 2.0) * (eu - 1.0);
            kst[ij] = k_f * inv_dt2 * k_st;
        }
    }
}

/// The transfer tables and the density part of D_q^c (into `dc`) ([`HeatFlux::pair_terms`]).
#[inline(always)]
fn transfer_coefficients(
    s: usize,
    p: &Pairs,
    th: &Thermal,
    tx: &mut [f64],
    ty: &mut [f64],
    ct: &mut [f64],
    dc: &mut [f64],
) {
    let c = &p.c;
    let d = c.d;
    let k2_per_n = 8.0 * c.b2 / (d + 2.0);
    let g = -c.g_d * (d + 1.0);
    let inv_t2 = 1.0 / (p.temperature * p.temperature);
    let (n, m, t_i, s_i) = (&p.n[..s], &p.m[..s], &th.t_i[..s], &th.s_i[..s]);
    let (eps, tt, w, chi) = (&p.eps[..s * s], &th.t[..s * s], &th.w[..s * s], &p.chi[..s * s]);
    let (mu, alpha, sigma, sigma_d) = (&p.mu[..s * s], &p.alpha[..s * s], &p.sigma[..s * s], &p.sigma_d[..s * s]);
    let (tx, ty, ct, dc) = (&mut tx[..s * s], &mut ty[..s * s], &mut ct[..s * s], &mut dc[..s * s]);
    // The per-row factors below as n_i (or n_i s_i, n_i T_i) times constants of the state.
    let (c_x4, c_x2) = (0.5 * c.b4, C_Q * k2_per_n / 8.0);
    let (c_y4, c_y2) = (0.25 * c.b4 * (d + 2.0), k2_per_n * (d + 2.0) / 8.0);
    let c_density = -c.b3 / d * g * inv_t2 / 8.0;
    for i in 0..s {
        // x_ij = (Π_ij/m_j)(2k⁽⁴⁾ + c_q μ_ji k⁽²⁾) = p_ij (x4 (1−α_ij)(μ_ij − μ_ji) + x2 μ_ji) with
        // p_ij = 8Π_ij/m_j = (1+α_ij)σ_ij^dχ_ij μ_ij, and y_ij likewise (k⁽⁴⁾, k⁽²⁾ ∝ n_i; the
        // factor (d+2)T_i/m_i of y is (d+2)s_i).
        let ns = n[i] * s_i[i];
        let (x4, x2) = (c_x4 * n[i], c_x2 * n[i]);
        let (y4, y2) = (c_y4 * ns, c_y2 * ns);
        // With −1/T², the factor of both density tables, times m_i: the weight of CP1_ij m_j and
        // CT_ij/s_j is (Π_ij/m_j)σ_ij (density_f) n_j m_j/μ_ji = (p_ij/μ_ij) σ_ij (density_f m_i/8) n_j,
        // with n_i s_i m_i = n_i T_i.
        let density_f = c_density * n[i] * t_i[i];
        for j in 0..s {
            let ij = i * s + j;
            let (mu_ij, mu_ji, a) = (mu[ij], mu[j * s + i], alpha[ij]);
            let dmu = mu_ij - mu_ji;
            let am = (1.0 - a) * dmu;
            let pa = (1.0 + a) * sigma_d[ij] * chi[ij];
            let pm = pa * mu_ij;
            let x = pm * (x4 * am + x2 * mu_ji);
            let y = pm * (y4 * am - y2 * (mu_ij + dmu));
            tx[ij] = x;
            ty[ij] = y;
            // Density part: CP1_ij m_j and CT_ij/s_j (2μ_ji − 1 = −(μ_ij − μ_ji)).
            let (e, t, w) = (eps[ij], tt[ij], w[ij]);
            let wg = pa * sigma[ij] * density_f * n[j];
            // 3ε(1+t)(2μ_ji − 1) + 2μ_ji(3t + 1) = 3B + 8μ_ji with B = ε(1+t)(2μ_ji − 1) + 2μ_ji(t − 1).
            let bracket = -e * (1.0 + t) * dmu + 2.0 * mu_ji * (t - 1.0);
            dc[ij] = wg * w * bracket;
            ct[ij] = wg / (w * m[j]) * (3.0 * bracket + 8.0 * mu_ji);
        }
    }
}

/// Whether ω-drive is taken in zero-sum form for s = S species ([`PairTerms`]): for s = 2 only (a
/// compile-time answer: as a run-time flag in the product kernels of s > 5 it cost +1.5k per state
/// at s = 10).
#[inline(always)]
const fn omega_in_zero_sum_form<const S: usize>() -> bool {
    S == 2
}

/// Whether y is taken in zero-sum form for s = S species ([`PairTerms`]): for the compile-time
/// sizes s ≤ 5 (at s = 10, in the kernels of s > 5, it measured +0.7k per state).
#[inline(always)]
const fn y_in_zero_sum_form<const S: usize>() -> bool {
    S > 0
}

/// Whether [`table_sums`] starts the column sums Σ_i x_ij from row 0 (copied) rather than from zero
/// for s = S species: for s = 3 (measured s=3 −11; for every s it cost s=2 +3, s=5 +19).
#[inline(always)]
const fn colsum_from_row_0<const S: usize>() -> bool {
    S == 3
}

/// The sums over the finished tables that the λ system and λ^c need ([`HeatFlux::pair_terms`]),
/// kept out of the pair passes (whose loops they would burden with running sums): the collision
/// sum of r^λ, (1/(dT)) Σ_j K_ij[KST] T_j = T Σ_j kst_ij T_j, added to `rhs` before the kinetic term
/// δ_ij ((d+2)/2) n_is_i/T² enters the diagonal of `kst`; the column sums Σ_i x_ij into `x_colsum`;
/// and the returned part of λ^c, Σ_ij y_ij ρD_j^T/T + T Σ_ij ct_ij T_j. It turns `omega_drive` and
/// `transfer_y` into their zero-sum forms where they are used ([`PairTerms`]: y for s ≤ 5, ω-drive
/// for s = 2) and takes the sums with ρD^T/T (Σ_l D_l^T = 0) in them:
/// Σ_{j<s−1} (y_ij − y_i(s−1)) ρD_j^T/T, and likewise for ω-drive.
#[inline(always)]
fn table_sums<const S: usize>(
    s: usize,
    p: &Pairs,
    th: &Thermal,
    y_lambda: &[f64],
    tb: &mut Tables,
    rhs: &mut [f64],
    x_colsum: &mut [f64],
) -> f64 {
    let temp = p.temperature;
    let h_t2 = (p.c.d + 2.0) / 2.0 / (temp * temp);
    let (n, t_i, s_i, y_lambda) = (&p.n[..s], &th.t_i[..s], &th.s_i[..s], &y_lambda[..s]);
    let (rhs, x_colsum) = (&mut rhs[..s], &mut x_colsum[..s]);
    let (kst, ty) = (&mut tb.kst[..s * s], &mut tb.transfer_y[..s * s]);
    let (tx, ct) = (&tb.transfer_x[..s * s], &tb.c_temperature[..s * s]);
    let omega = &mut tb.omega_drive[..s * s];
    // Σ_i x_ij: for s = 3 row 0 assigned (0 + x = x), the others added ([`colsum_from_row_0`]).
    if colsum_from_row_0::<S>() {
        x_colsum.copy_from_slice(&tx[..s]);
    } else {
        x_colsum.fill(-0.0);
    }
    let (mut lambda_y, mut lambda_t) = (-0.0, -0.0);
    for i in 0..s {
        let r = i * s..(i + 1) * s;
        let (kst_i, tx_i, ty_i, ct_i) = (&mut kst[r.clone()], &tx[r.clone()], &mut ty[r.clone()], &ct[r.clone()]);
        let omega_i = &mut omega[r];
        // The zero-sum forms ([`PairTerms`]): column s − 1 subtracted from the others, then left out.
        let (y_zs, omega_zs) = (y_in_zero_sum_form::<S>(), omega_in_zero_sum_form::<S>());
        let (ty_last, omega_last) = (ty_i[s - 1], omega_i[s - 1]);
        let (mut coll, mut drive) = (-0.0, -0.0);
        for j in 0..s {
            coll += kst_i[j] * t_i[j];
            if !omega_zs || j + 1 < s {
                if omega_zs {
                    omega_i[j] -= omega_last;
                }
                drive += omega_i[j] * y_lambda[j];
            }
            if i > 0 || !colsum_from_row_0::<S>() {
                x_colsum[j] += tx_i[j];
            }
            if !y_zs || j + 1 < s {
                if y_zs {
                    ty_i[j] -= ty_last;
                }
                lambda_y += ty_i[j] * y_lambda[j];
            }
            lambda_t += ct_i[j] * t_i[j];
        }
        rhs[i] += drive + temp * coll;
        kst_i[i] += h_t2 * n[i] * s_i[i];
    }
    lambda_y + lambda_t * temp
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A regular test matrix with off-diagonal entries of both signs.
    fn gamma(s: usize) -> Mat {
        let mut g = Mat::zeros(s, s);
        g.set_with(|i, j| if i == j { 3.0 + i as f64 } else { (1.0 + (i + 2 * j) as f64).recip() - 0.3 });
        g
    }

    /// The adjugate route of s ≤ 3 against the LU route, for one and for s right-hand sides.
    #[test]
    fn shifted_inverse_matches_lu() {
        fn check<const S: usize>() {
            let (g, shift) = (gamma(S), -0.7);
            for m in [1, S] {
                let mut b = Mat::zeros(S, m);
                b.set_with(|i, j| 1.0 + i as f64 - 0.5 * j as f64);
                let mut x_lu = b.clone();
                let mut lu = Lu::new(S);
                lu.load_shifted::<0>(&g, shift);
                lu.factor::<0>("x").unwrap();
                lu.solve::<0>(&mut x_lu, "x").unwrap();
                let inv = ShiftedInverse::<S>::new(g.as_slice(), shift, "x").unwrap();
                if m == 1 {
                    inv.apply::<1>(b.as_mut_slice())
                } else {
                    inv.apply::<S>(b.as_mut_slice())
                }
                for (a, e) in b.as_slice().iter().zip(x_lu.as_slice()) {
                    assert!((a - e).abs() < 1e-14 * e.abs().max(1.0), "s = {S}: {a} vs {e}");
                }
            }
        }
        check::<1>();
        check::<2>();
        check::<3>();
    }

    /// A singular A (a zero determinant through the shift, a zero row) and a non-finite entry are
    /// `Error::Singular` naming the system, as for [`Lu::factor`].
    #[test]
    fn singular_shifted_systems_are_errors() {
        fn check<const S: usize>() {
            let g = gamma(S);
            let mut zero_row = g.clone();
            zero_row.row_mut(S - 1).fill(0.0);
            let mut cases = vec![(zero_row, 0.0)];
            for bad in [f64::NAN, f64::INFINITY, -f64::INFINITY] {
                let mut a = g.clone();
                a[(S - 1, 0)] = bad;
                cases.push((a, 0.0));
                let mut a = g.clone();
                a[(0, 0)] = bad;
                cases.push((a, 0.0));
            }
            // A + shift·I singular for s = 1 and s = 2 (a diagonal 2 × 2 with a zero eigenvalue).
            if S <= 2 {
                let mut a = Mat::zeros(S, S);
                a.set_with(|i, j| if i == j { 1.0 + i as f64 } else { 0.0 });
                cases.push((a, -1.0));
            }
            for (a, shift) in &cases {
                match ShiftedInverse::<S>::new(a.as_slice(), *shift, "x") {
                    Err(Error::Singular { system: "x" }) => {}
                    Err(other) => panic!("s = {S}: {other:?} for {a:?}"),
                    Ok(_) => panic!("s = {S}: no error for {a:?}"),
                }
            }
        }
        check::<1>();
        check::<2>();
        check::<3>();
    }
}
