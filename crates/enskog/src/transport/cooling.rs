//! First-order cooling rate ζ_U, the coefficient of ∇·U in ζ (seed Eqs. 4.5, 6.6c; spec §7).
//!
//! The first-order distribution driven by ∇·U is taken in the leading Sonine form
//! 𝒟_i = e_i f_i⁽⁰⁾ S₂(c_i²), c_i² = m_iV²/(2T_i), S₂(x) = x² − (d+2)x + d(d+2)/4, and the
//! coefficients e_i solve Σ_j (Ψ_ij − (3/2)ζ⁽⁰⁾δ_ij) e_j = b_i^Y. The general-d pair integrals Z₁,
//! Z₂ (UNCONFIRMED in the spec) are derived in docs/theory.md §5; at d = 3 they equal MFIX's.
//! Like the spec and MFIX, the first-order partial temperatures T_i⁽¹⁾ are neglected.

use crate::Error;
use crate::dimension::Angular;
use crate::linalg::{Lu, Mat, sized};
use crate::pair::{Pairs, Thermal};

/// ζ_U with the working arrays of its Sonine system.
#[derive(Debug, Clone)]
pub struct ZetaU {
    /// ζ_U = ζ_U0 + ζ_U1.
    pub value: f64,
    /// e_i (s × 1).
    pub e: Mat,
    /// v_j = Σ_i (1−α_ij²) m_ij^red χ_ij σ_ij^(d−1) n_i n_j/w_ij, the weights of e_j s_j² in ζ_U1
    /// (the first s), then 5s² working entries of [`system`].
    rows: Vec<f64>,
    lu: Lu,
    /// The constants of the last dimension d.
    constants: Constants,
}

impl ZetaU {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        let (rows, lu) = (vec![0.0; s + 5 * s * s], Lu::new(s));
        Self { value: 0.0, e: Mat::zeros(s, 1), rows, lu, constants: Constants::UNSET }
    }

    /// ζ_U = ζ_U0 + ζ_U1 (spec §7).
    pub fn update(&mut self, p: &Pairs, th: &Thermal, zeta0: f64) -> Result<(), Error> {
        crate::with_size!(p.s, S => self.update_sized::<S>(p, th, zeta0))
    }

    /// [`ZetaU::update`] for s = S known at compile time (S = 0: any s).
    pub(crate) fn update_sized<const S: usize>(&mut self, p: &Pairs, th: &Thermal, zeta0: f64) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        self.refresh_constants(p);
        let c = &self.constants;
        let (v, rows) = self.rows[..s + 5 * s * s].split_at_mut(s);
        let (zeta_u0, n_total) = system::<S>(p, th, zeta0, c, self.lu.matrix(), &mut self.e, v, rows);
        self.solve::<S>(p, th, zeta_u0, n_total)
    }

    /// The constants of the dimension of `p`, if they are not those of the last call.
    #[inline(always)]
    fn refresh_constants(&mut self, p: &Pairs) {
        if self.constants.d != p.c.d {
            self.constants = Constants::new(&p.c);
        }
    }

    /// The pair pass of [`system`] for s = S at compile time handed to a caller that runs it inside
    /// its own pass over the same pairs (the shear viscosity's, which shares the loads and the common
    /// factors; see [`crate::transport::momentum::ShearViscosity::update_with_cooling`]): the
    /// per-pair entries through [`PairSink`], then [`ZetaU::finish_flat`].
    #[inline(always)]
    pub(crate) fn flat_pass<const S: usize>(&mut self, p: &Pairs) -> FlatPass<'_> {
        let ss = S * S;
        self.refresh_constants(p);
        let (z1, rest) = self.rows[S..S + 5 * ss].split_at_mut(ss);
        let (src, rest) = rest.split_at_mut(ss);
        let (u0, rest) = rest.split_at_mut(ss);
        let vw = &mut rest[..ss];
        let psi = &mut self.lu.matrix().as_mut_slice()[..ss];
        FlatPass { z1, psi, src, u0, vw, c: &self.constants }
    }

    /// The row sums of [`system`] from the tables of a [`ZetaU::flat_pass`], then ζ_U.
    #[inline(always)]
    pub(crate) fn finish_flat<const S: usize>(&mut self, p: &Pairs, th: &Thermal, zeta0: f64) -> Result<(), Error> {
        let ss = S * S;
        let (v, rows) = self.rows[..S + 5 * ss].split_at_mut(S);
        let (z1, rest) = rows.split_at_mut(ss);
        let (src, rest) = rest.split_at_mut(ss);
        let (u0, vw) = rest.split_at_mut(ss);
        let (psi, b) = (&mut self.lu.matrix().as_mut_slice()[..ss], &mut self.e.as_mut_slice()[..S]);
        let (zeta_u0, n_total) = row_sums::<S>(p, th, zeta0, &self.constants, psi, b, v, [z1, src, u0, vw]);
        self.solve::<S>(p, th, zeta_u0, n_total)
    }

    /// Factorises the e_i system held, solves it, and sets ζ_U = ζ_U0 + ζ_U1.
    #[inline(always)]
    fn solve<const S: usize>(&mut self, p: &Pairs, th: &Thermal, zeta_u0: f64, n_total: f64) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        let c = &self.constants;
        let v = &self.rows[..s];
        self.lu.factor_substitute::<S>(&mut self.e, "first-order cooling rate (e_i)")?;
        let (e, s_i) = (&self.e.as_slice()[..s], &th.s_i[..s]);
        let sum: f64 = v.iter().zip(e).zip(s_i).map(|((v, e), s)| v * e * s * s).sum();
        let zeta_u1 = c.b3 / (p.c.d * n_total * p.temperature) * sum;
        self.value = zeta_u0 + zeta_u1;
        Ok(())
    }
}

/// The constants of [`system`] in dimension d (they depend on d only; a [`ZetaU`] keeps those of
/// the last d).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Constants {
    /// d (NaN: not set).
    d: f64,
    /// −(2/(d(d+2))) B/4, the factor of the Z₁ sums of Ψ; and 3 times it, of the Z₂ terms.
    c_psi: f64,
    c_psi3: f64,
    /// (2/(d²(d+2)))(−3/4)√π B, the factor of b_i^Y.
    c_b: f64,
    /// The coefficients of the Z₁ bracket (see [`system`]).
    k1: [f64; 3],
    k0: [f64; 4],
    /// 3B, of ζ_U1.
    b3: f64,
}

impl Constants {
    const UNSET: Self = Self { d: f64::NAN, c_psi: 0.0, c_psi3: 0.0, c_b: 0.0, k1: [0.0; 3], k0: [0.0; 4], b3: 0.0 };

    fn new(c: &Angular) -> Self {
        let d = c.d;
        let c_psi = -2.0 / (d * (d + 2.0)) * c.b / 4.0;
        // The Z₁ bracket as the cubic 30X³ + k₂X² + k₁X + k₀ in X, its coefficients expanded in t:
        // k₂ = −24(4t+5), k₁ = 3(32t²+88t+53) + 12d(1+t)², k₀ = −8d(1+t)²(2t+3) − 2(16t³+80t²+100t+39).
        Self {
            d,
            c_psi,
            c_psi3: 3.0 * c_psi,
            c_b: 2.0 / (d * d * (d + 2.0)) * (-0.75) * c.sqrt_pi * c.b,
            k1: [159.0 + 12.0 * d, 264.0 + 24.0 * d, 96.0 + 12.0 * d],
            k0: [-(78.0 + 24.0 * d), -(200.0 + 64.0 * d), -(160.0 + 56.0 * d), -(32.0 + 16.0 * d)],
            b3: 3.0 * c.b,
        }
    }
}

/// The pair terms of [`system`] (spec §7; docs/theory.md §5) for ε, t, w of the pair and
/// cs = n_jχσ^(d−1), csd = n_jχσ^d: the Z₁ term, the Z₂ term of Ψ without its constant, and the
/// source term.
#[inline(always)]
fn pair_terms(e: f64, tij: f64, wij: f64, cs: f64, csd: f64, k1: &[f64; 3], k0: &[f64; 4]) -> [f64; 3] {
    let tp = 1.0 + tij;
    let x = e * tp;
    let k2 = -(96.0 * tij + 120.0);
    let k1 = (k1[2] * tij + k1[1]) * tij + k1[0];
    let k0 = ((k0[3] * tij + k0[2]) * tij + k0[1]) * tij + k0[0];
    let p1 = ((30.0 * x + k2) * x + k1) * x + k0;
    let p2 = ((10.0 * x - 8.0) * x - 3.0) * x - 2.0;
    let g = cs * e * wij / (tp * tp * tp);
    [g * p1, g * tij * tij * p2, csd * e * e * (x - 2.0) * (5.0 * x - 6.0)]
}

/// The e_i system and ζ_U0 in one pass over the pairs (i, j); also the weights v_j of ζ_U1.
///
/// Operator Ψ_ij − (3/2)ζ⁽⁰⁾δ_ij with
/// Ψ_ij = −(2/(d(d+2)))[δ_ij Σ_k n_kχ_ikσ_ik^(d−1) Z₁_ik + n_jχ_ijσ_ij^(d−1) Z₂_ij]
/// (spec §7; docs/theory.md §5), X = ε(1+t) for the pair (i, j):
/// Z₁ = Bεw/(4(1+t)³) [30X³ − 24(4t+5)X² + 3(32t²+88t+53)X + 12d(1+t)²X − 8d(1+t)²(2t+3)
///      − 2(16t³+80t²+100t+39)],
/// Z₂ = 3Bεt²w/(4(1+t)³) [10X³ − 8X² − 3X − 2].
///
/// Source b_i^Y = (2/(d²(d+2))) Σ_j n_jχ_ijσ_ij^d KYD_ij, KYD = −(3/4)√π B ε²(X−2)(5X−6) (spec §7;
/// the collisional-transfer source, seed Eq. c.12, projected on S₂).
///
/// ζ_U0 = −((d+2)/(d nT)) 𝓑₄ Σ_ij (1−α_ij²) μ_ji χ_ij σ_ij^d n_i n_j T_i (seed Eq. 6.6c, first line).
///
/// ζ_U1 = (3B/(d nT)) Σ_ij (1−α_ij²) m_ij^red χ_ij σ_ij^(d−1) n_i n_j e_j s_j²/w_ij = (3B/(d nT)) Σ_j v_j e_j s_j²
/// (seed Eq. 6.6c, second line, with ∫∫ f_i f_j S₂(c_j²) g³ = (3/2)G_d(d+1) n_in_j s_j²/w_ij and
/// 𝓑₃G_d(d+1) = 2B; m_ij^red = m_i μ_ji).
///
/// The pair terms (see [`pair_terms`]) go elementwise into working tables and the sums are taken
/// afterwards: for s = 2, 4, 5 at compile time in one flat pass over the s² pairs (n_j from a per-pair
/// copy; [`FlatPass`] two pairs at a time, then [`row_sums`]), which LLVM vectorises across rows (for s = 2, 3 the batch
/// closure runs the same flat pass inside that of η, see [`ZetaU::flat_pass`]); otherwise one row i at
/// a time (see [`flat_pass`]),
/// with the species sums of ζ_U0 and of v_j accumulated per column j and weighted by n_j at the
/// end. (1−α_ij²)μ_ji = (1−α_ij)ε_ij. Returns (ζ_U0, n); `v` receives v_j, `rows` (5s²) is scratch.
#[allow(clippy::too_many_arguments)]
fn system<const S: usize>(
    p: &Pairs,
    th: &Thermal,
    zeta0: f64,
    c: &Constants,
    psi: &mut Mat,
    b: &mut Mat,
    v: &mut [f64],
    rows: &mut [f64],
) -> (f64, f64) {
    let s = sized::<S>(p.s);
    let ss = s * s;
    let d = p.c.d;
    let (c_psi, c_psi3, c_b, k1, k0) = (c.c_psi, c.c_psi3, c.c_b, &c.k1, &c.k0);
    let (m, n, t_i) = (&p.m[..s], &p.n[..s], &th.t_i[..s]);
    let (chi, sigma_dm1, sigma_d) = (&p.chi[..ss], &p.sigma_dm1[..ss], &p.sigma_d[..ss]);
    let (eps, alpha, t, w) = (&p.eps[..ss], &p.alpha[..ss], &th.t[..ss], &th.w[..ss]);
    let psi = &mut psi.as_mut_slice()[..ss];
    let b = &mut b.as_mut_slice()[..s];
    let v = &mut v[..s];
    if flat_pass::<S>() {
        // One flat pass over the pairs into tables, then the sums over the rows of the tables.
        let (n_col, rest) = rows[..5 * ss].split_at_mut(ss);
        let (z1, rest) = rest.split_at_mut(ss);
        let (src, rest) = rest.split_at_mut(ss);
        let (u0, vw) = rest.split_at_mut(ss);
        for n_row in n_col.chunks_exact_mut(s) {
            n_row.copy_from_slice(n);
        }
        let mut pass = FlatPass { z1, psi, src, u0, vw, c };
        let inputs = [eps, t, w, alpha, chi, sigma_dm1, sigma_d, &*n_col];
        let mut k = 0;
        while k + 2 <= ss {
            pass.pairs::<2>(k, inputs);
            k += 2;
        }
        if k < ss {
            pass.pairs::<1>(k, inputs);
        }
        let FlatPass { z1, psi, src, u0, vw, .. } = pass;
        return row_sums::<S>(p, th, zeta0, c, psi, b, v, [z1, src, u0, vw]);
    }
    let (mut u0_sum, mut n_total) = (0.0, 0.0);
    v.fill(0.0);
    // One row i at a time: the Z₁ and source terms of row i, and per column j the sums over i
    // of ζ_U0 and of v_j (weighted by n_j at the end).
    let (u0, rest) = rows[..3 * s].split_at_mut(s);
    let (z1, src) = rest.split_at_mut(s);
    u0.fill(0.0);
    for i in 0..s {
        let r = i * s..(i + 1) * s;
        let (chi_i, sdm1_i, sd_i) = (&chi[r.clone()], &sigma_dm1[r.clone()], &sigma_d[r.clone()]);
        let (eps_i, alpha_i, t_row, w_i) = (&eps[r.clone()], &alpha[r.clone()], &t[r.clone()], &w[r.clone()]);
        let psi_i = &mut psi[r];
        let (mi, niti) = (m[i] * n[i], n[i] * t_i[i]);
        for j in 0..s {
            let (cs, csd, nj) = (chi_i[j] * sdm1_i[j], chi_i[j] * sd_i[j], n[j]);
            let [z, ps, sr] = pair_terms(eps_i[j], t_row[j], w_i[j], nj * cs, nj * csd, k1, k0);
            (z1[j], psi_i[j], src[j]) = (z, c_psi3 * ps, sr);
            let inel = (1.0 - alpha_i[j]) * eps_i[j];
            u0[j] += niti * inel * csd;
            v[j] += mi * inel * cs / w_i[j];
        }
        psi[i * s + i] += c_psi * z1.iter().sum::<f64>() - 1.5 * zeta0;
        b[i] = c_b * src.iter().sum::<f64>();
    }
    for j in 0..s {
        u0_sum += u0[j] * n[j];
        v[j] *= n[j];
        n_total += n[j];
    }
    (-(d + 2.0) / (d * n_total * p.temperature) * p.c.b4 * u0_sum, n_total)
}

/// The per-pair tables of the flat pass of [`system`] (flat index k = i s + j): the Z₁ terms, Ψ_ij
/// without its diagonal sum (in the factorisation buffer), the source terms, the ζ_U0 terms and the
/// v_j terms without n_in_j m_i.
pub(crate) struct FlatPass<'a> {
    z1: &'a mut [f64],
    psi: &'a mut [f64],
    src: &'a mut [f64],
    u0: &'a mut [f64],
    vw: &'a mut [f64],
    c: &'a Constants,
}

/// A consumer of the pair inputs of a flat pass over the s² pairs run by another kernel (η's, see
/// [`crate::transport::momentum::ShearViscosity::update_with_cooling`]): [`PairSink::terms`] of the
/// pair inputs `[ε, t, w, α, χσ^(d−1), χσ^d, n_j]` (no memory written), then [`PairSink::store`] of
/// them for the pair k, so that the caller can evaluate the terms of several pairs before it stores
/// any (independent lanes, which LLVM packs into vector operations).
pub(crate) trait PairSink {
    /// The per-pair terms.
    type Terms: Copy + Default;
    /// The terms of one pair.
    fn terms(&self, x: [f64; 7]) -> Self::Terms;
    /// Writes the terms of the pairs k … k + L − 1.
    fn store<const L: usize>(&mut self, k: usize, terms: [Self::Terms; L]);
}

/// No terms (η alone).
impl PairSink for () {
    type Terms = ();
    #[inline(always)]
    fn terms(&self, _: [f64; 7]) {}
    #[inline(always)]
    fn store<const L: usize>(&mut self, _: usize, _: [(); L]) {}
}

impl FlatPass<'_> {
    /// The pairs k … k + L − 1 from the tables [ε, t, w, α, χ, σ^(d−1), σ^d, n_j]: every input of
    /// the L pairs loaded, their terms evaluated, then stored (independent lanes, as in the flat
    /// pass of η).
    #[inline(always)]
    fn pairs<const L: usize>(&mut self, k: usize, inputs: [&[f64]; 8]) {
        let lanes = |x: &[f64]| -> [f64; L] { x[k..k + L].try_into().expect("L pairs") };
        let [eps, t, w, alpha, chi, sdm1, sd, n_j] = inputs;
        let (eps, t, w, alpha) = (lanes(eps), lanes(t), lanes(w), lanes(alpha));
        let (chi, sdm1, sd, n_j) = (lanes(chi), lanes(sdm1), lanes(sd), lanes(n_j));
        let mut terms = [[0.0; 5]; L];
        for (l, x) in terms.iter_mut().enumerate() {
            *x = self.terms([eps[l], t[l], w[l], alpha[l], chi[l] * sdm1[l], chi[l] * sd[l], n_j[l]]);
        }
        self.store(k, terms);
    }
}

impl PairSink for FlatPass<'_> {
    type Terms = [f64; 5];

    /// The entries of a pair from ε_ij, t_ij, w_ij, α_ij, cs = χ_ijσ_ij^(d−1), csd = χ_ijσ_ij^d
    /// and n_j (see [`system`]; (1−α_ij²)μ_ji = (1−α_ij)ε_ij): Z₁, Ψ, source, ζ_U0 and v_j terms.
    #[inline(always)]
    fn terms(&self, [e, t, w, alpha, cs, csd, nj]: [f64; 7]) -> [f64; 5] {
        let [z, ps, sr] = pair_terms(e, t, w, nj * cs, nj * csd, &self.c.k1, &self.c.k0);
        let inel = (1.0 - alpha) * e;
        [z, self.c.c_psi3 * ps, sr, nj * inel * csd, inel * cs / w]
    }

    #[inline(always)]
    fn store<const L: usize>(&mut self, k: usize, terms: [[f64; 5]; L]) {
        let tables = [&mut *self.z1, &mut *self.psi, &mut *self.src, &mut *self.u0, &mut *self.vw];
        for (q, table) in tables.into_iter().enumerate() {
            for (x, t) in table[k..k + L].iter_mut().zip(&terms) {
                *x = t[q];
            }
        }
    }
}

/// The sums over the rows of the flat-pass tables `[z1, src, u0, vw]` (see [`FlatPass`]): the
/// diagonal of Ψ − (3/2)ζ⁽⁰⁾, b_i^Y and v_j; returns (ζ_U0, n) as [`system`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn row_sums<const S: usize>(
    p: &Pairs,
    th: &Thermal,
    zeta0: f64,
    c: &Constants,
    psi: &mut [f64],
    b: &mut [f64],
    v: &mut [f64],
    [z1, src, u0, vw]: [&mut [f64]; 4],
) -> (f64, f64) {
    let s = sized::<S>(p.s);
    let (m, n, t_i) = (&p.m[..s], &p.n[..s], &th.t_i[..s]);
    // Sums from −0 (see momentum.rs's `shear_system`).
    let (mut u0_sum, mut n_total) = (-0.0, -0.0);
    v.fill(-0.0);
    for i in 0..s {
        let r = i * s..(i + 1) * s;
        psi[i * s + i] += c.c_psi * z1[r.clone()].iter().sum::<f64>() - 1.5 * zeta0;
        b[i] = c.c_b * src[r.clone()].iter().sum::<f64>();
        u0_sum += n[i] * t_i[i] * u0[r.clone()].iter().sum::<f64>();
        let mi = m[i] * n[i];
        for (v, &x) in v.iter_mut().zip(&vw[r]) {
            *v += mi * x;
        }
        n_total += n[i];
    }
    for (v, &nj) in v.iter_mut().zip(n) {
        *v *= nj;
    }
    let d = p.c.d;
    (-(d + 2.0) / (d * n_total * p.temperature) * p.c.b4 * u0_sum, n_total)
}

/// Whether the pair pass of ζ_U for s = S species runs as one flat pass over the s² pairs (s = 2,
/// 4, 5 at compile time) rather than row by row (see [`system`]). Measured per s (instructions per
/// state of the batch closure): flat at s = 2 saves ≈ 23, at s = 3 costs ≈ 20; row by row is
/// better for a run-time s.
#[inline(always)]
const fn flat_pass<const S: usize>() -> bool {
    S == 2 || S == 4 || S == 5
}
