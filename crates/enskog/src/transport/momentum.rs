//! Momentum transport: hydrostatic pressure p, bulk viscosity κ and shear viscosity η
//! (spec §4–§6; seed Eqs. f.17–f.21).

use crate::Error;
use crate::dimension::Angular;
use crate::linalg::{Lu, Mat, sized};
use crate::pair::{Pairs, Thermal};
use crate::transport::cooling::{PairSink, ZetaU};

/// Hydrostatic pressure, seed Eqs. (f.17)–(f.18), spec §4:
/// p = nT + 𝓑₂ Σ_ij μ_ji (1+α_ij) σ_ij^d χ_ij n_i n_j T_i.
pub fn pressure(p: &Pairs, th: &Thermal) -> f64 {
    crate::with_size!(p.s, S => pressure_sized::<S>(p, th))
}

/// [`pressure`] for s = S known at compile time (S = 0: any s), with μ_ji(1+α_ij) = ε_ij.
fn pressure_sized<const S: usize>(p: &Pairs, th: &Thermal) -> f64 {
    let s = sized::<S>(p.s);
    let ss = s * s;
    let (n, t_i) = (&p.n[..s], &th.t_i[..s]);
    let (eps, sigma_d, chi) = (&p.eps[..ss], &p.sigma_d[..ss], &p.chi[..ss]);
    let (mut pc, mut n_total) = (0.0, 0.0);
    for i in 0..s {
        let r = i * s..(i + 1) * s;
        let (eps_i, sd_i, chi_i) = (&eps[r.clone()], &sigma_d[r.clone()], &chi[r]);
        let mut row = 0.0;
        for j in 0..s {
            row += eps_i[j] * sd_i[j] * chi_i[j] * n[j];
        }
        pc += row * n[i] * t_i[i];
        n_total += n[i];
    }
    n_total * p.temperature + p.c.b2 * pc
}

/// Bulk viscosity, seed Eq. (f.21) with Maxwellian f_i⁽⁰⁾ (⟨g⟩ = G_d w_ij), spec §5:
/// κ = (B/d²) Σ_ij m_ij^red (1+α_ij) χ_ij σ_ij^(d+1) n_i n_j w_ij, m_ij^red = m_i μ_ji.
pub fn bulk_viscosity(p: &Pairs, th: &Thermal) -> f64 {
    crate::with_size!(p.s, S => bulk_viscosity_sized::<S>(p, th))
}

/// [`bulk_viscosity`] for s = S known at compile time (S = 0: any s), with μ_ji(1+α_ij) = ε_ij.
fn bulk_viscosity_sized<const S: usize>(p: &Pairs, th: &Thermal) -> f64 {
    let s = sized::<S>(p.s);
    let ss = s * s;
    let (m, n) = (&p.m[..s], &p.n[..s]);
    let (eps, chi, sigma_d, sigma, w) = (&p.eps[..ss], &p.chi[..ss], &p.sigma_d[..ss], &p.sigma[..ss], &th.w[..ss]);
    let mut sum = 0.0;
    for i in 0..s {
        let r = i * s..(i + 1) * s;
        let (eps_i, chi_i, sd_i) = (&eps[r.clone()], &chi[r.clone()], &sigma_d[r.clone()]);
        let (sigma_i, w_i) = (&sigma[r.clone()], &w[r]);
        let mut row = 0.0;
        for j in 0..s {
            row += eps_i[j] * chi_i[j] * sd_i[j] * sigma_i[j] * n[j] * w_i[j];
        }
        sum += row * m[i] * n[i];
    }
    p.c.b / (p.c.d * p.c.d) * sum
}

/// Shear viscosity with its kinetic parts, and the working arrays of its Sonine system.
#[derive(Debug, Clone)]
pub struct ShearViscosity {
    /// η = η^k + η^c.
    pub total: f64,
    /// Partial kinetic viscosities η_i^k (seed Eq. f.19), as an s × 1 matrix.
    pub kinetic_partial: Mat,
    /// η^k = Σ_i η_i^k.
    pub kinetic: f64,
    /// Collisional-transfer part η^c (seed Eq. f.20).
    pub collisional: f64,
    /// The bulk viscosity κ (spec §5), evaluated in the pair pass of η (see [`ShearViscosity::update`]).
    pub bulk: f64,
    /// v_j = Σ_i μ_ij(1+α_ij)χ_ij n_i σ_ij^d, the weights of η_j^k in η^c (the first s), then 6s²
    /// working entries of [`shear_system`].
    weights: Vec<f64>,
    lu: Lu,
    /// The constants of the last dimension d.
    constants: Constants,
}

/// The constants of [`ShearViscosity::update`] and [`shear_system`] in dimension d (they depend on
/// d only; a [`ShearViscosity`] keeps those of the last d).
#[derive(Debug, Clone, Copy)]
struct Constants {
    /// d (NaN: not set).
    d: f64,
    /// 4B/(d(d+2)), of τ.
    c: f64,
    /// √π B/(d(d+2)), of r^η.
    c_r: f64,
    /// 2d + 6 and 2(d+2), of the diagonal of τ.
    k_diag: f64,
    k_t: f64,
    /// B/d², of κ.
    c_kappa: f64,
    /// 2𝓑₂/(d+2) and d/(d+2), of η^c.
    c_coll: f64,
    c_bulk: f64,
}

impl Constants {
    const UNSET: Self =
        Self { d: f64::NAN, c: 0.0, c_r: 0.0, k_diag: 0.0, k_t: 0.0, c_kappa: 0.0, c_coll: 0.0, c_bulk: 0.0 };

    fn new(c: &Angular) -> Self {
        let d = c.d;
        Self {
            d,
            c: 4.0 * c.b / (d * (d + 2.0)),
            c_r: c.sqrt_pi * c.b / (d * (d + 2.0)),
            k_diag: 2.0 * d + 6.0,
            k_t: 2.0 * (d + 2.0),
            c_kappa: c.b / (d * d),
            c_coll: 2.0 * c.b2 / (d + 2.0),
            c_bulk: d / (d + 2.0),
        }
    }
}

impl ShearViscosity {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        Self {
            total: 0.0,
            kinetic_partial: Mat::zeros(s, 1),
            kinetic: 0.0,
            collisional: 0.0,
            bulk: 0.0,
            weights: vec![0.0; s + 6 * s * s],
            lu: Lu::new(s),
            constants: Constants::UNSET,
        }
    }

    /// Shear viscosity, spec §6: Σ_j (τ_ij − ½ζ⁽⁰⁾δ_ij) η_j^k = r_i^η; then seed Eq. (f.20)
    /// η = η^k + (2𝓑₂/(d+2)) Σ_ij μ_ij(1+α_ij)χ_ij n_i σ_ij^d η_j^k + (d/(d+2)) κ
    ///   = η^k + (2𝓑₂/(d+2)) Σ_j v_j η_j^k + (d/(d+2)) κ,
    /// with the bulk viscosity κ of [`bulk_viscosity`] taken in the same pass over the pairs.
    pub fn update(&mut self, p: &Pairs, th: &Thermal, zeta0: f64) -> Result<(), Error> {
        crate::with_size!(p.s, S => self.update_sized::<S>(p, th, zeta0, &mut ()))
    }

    /// [`ShearViscosity::update`] and then [`ZetaU::update`]; for s = 2, 3 in one flat pass over the
    /// pairs, the pair terms of ζ_U evaluated inside the pair pass of η, which loads the same pair
    /// quantities (ε, t, w, α, χ, σ^(d−1), σ^d, n_j) and shares 1 + t, ε(1+t), χσ^(d−1), χσ^d.
    /// The results are those of the two updates (to round-off); η is factorised first, so a singular
    /// η system is the error reported, as when the updates run one after the other.
    pub fn update_with_cooling(
        &mut self,
        zeta_u: &mut ZetaU,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
    ) -> Result<(), Error> {
        crate::with_size!(p.s, S => self.update_with_cooling_sized::<S>(zeta_u, p, th, zeta0))
    }

    /// [`ShearViscosity::update_with_cooling`] for s = S known at compile time (S = 0: any s), for
    /// a caller that has dispatched on s already.
    pub(crate) fn update_with_cooling_sized<const S: usize>(
        &mut self,
        zeta_u: &mut ZetaU,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
    ) -> Result<(), Error> {
        if !fused_with_cooling::<S>() {
            self.update_sized::<S>(p, th, zeta0, &mut ())?;
            zeta_u.update_sized::<S>(p, th, zeta0)
        } else {
            let mut pass = zeta_u.flat_pass::<S>(p);
            self.update_sized::<S>(p, th, zeta0, &mut pass)?;
            zeta_u.finish_flat::<S>(p, th, zeta0)
        }
    }

    /// [`ShearViscosity::update`] for s = S known at compile time (S = 0: any s); `sink` as in
    /// [`shear_system`].
    fn update_sized<const S: usize>(
        &mut self,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
        sink: &mut impl PairSink,
    ) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        if self.constants.d != p.c.d {
            self.constants = Constants::new(&p.c);
        }
        let c = &self.constants;
        let (v, rows) = self.weights[..s + 6 * s * s].split_at_mut(s);
        let (lu, r) = (self.lu.matrix(), &mut self.kinetic_partial);
        let kappa_sum = shear_system::<S>(p, th, zeta0, c, lu, r, v, rows, sink);
        let kappa = c.c_kappa * kappa_sum;
        self.bulk = kappa;
        self.lu.factor_substitute::<S>(&mut self.kinetic_partial, "shear viscosity (η_i^k)")?;
        let eta = &self.kinetic_partial.as_slice()[..s];
        let coll: f64 = v.iter().zip(eta).map(|(v, e)| v * e).sum();
        self.kinetic = eta.iter().sum();
        self.collisional = c.c_coll * coll + c.c_bulk * kappa;
        self.total = self.kinetic + self.collisional;
        Ok(())
    }
}

/// The shear-viscosity system of spec §6.1 in one pass over the pairs, with the weights v_j of η^c
/// (see [`ShearViscosity::update`]) and the sum of the bulk viscosity,
/// Σ_ij m_i n_i n_j (χ_ijσ_ij^d ε_ij) σ_ij w_ij = κ d²/B (spec §5, [`bulk_viscosity`] with
/// m_ij^red(1+α_ij) = m_i ε_ij), which it returns.
///
/// Operator τ_ij − ½ζ⁽⁰⁾δ_ij:
/// τ_ij = δ_ij (4B/(d(d+2))) Σ_k n_kχ_ikσ_ik^(d−1) ε_ik (s_i/w_ik)[2(d+2)t_ik + 2d + 6 − 3ε_ik(1+t_ik)]
///      − (4B/(d(d+2))) n_iχ_ijσ_ij^(d−1) (m_i/m_j)(s_i/w_ij) ε_ij [3ε_ij(1+t_ij) − 2].
///
/// Source r_i^η = n_iT_i − (√π B/(d(d+2))) Σ_j n_in_jχ_ijσ_ij^d T_i ε_ij [4 − 3ε_ij(1+t_ij)].
///
/// The pair terms (see [`shear_terms`]) go elementwise into τ and working tables and the row sums
/// are taken afterwards: for s = 2 … 5 at compile time in one flat pass over the s² pairs (n_j,
/// m_j from per-pair copies), which LLVM vectorises across rows, then the row factors of τ;
/// otherwise one row i at a time (see [`flat_pass`]). In the flat pass, `sink` receives the inputs
/// `[ε, t, w, α, χσ^(d−1), χσ^d, n_j]` of every pair k = i s + j (the ζ_U terms of
/// [`ShearViscosity::update_with_cooling`]; `()` otherwise); the pairs go four at a time through
/// [`flat_pairs`] (then two, then one for the rest of s²).
#[allow(clippy::too_many_arguments)]
fn shear_system<const S: usize>(
    p: &Pairs,
    th: &Thermal,
    zeta0: f64,
    constants: &Constants,
    tau: &mut Mat,
    r: &mut Mat,
    weights: &mut [f64],
    rows: &mut [f64],
    sink: &mut impl PairSink,
) -> f64 {
    let s = sized::<S>(p.s);
    let ss = s * s;
    let Constants { c, c_r, k_diag, k_t, .. } = *constants;
    let (m, n, t_i, s_i) = (&p.m[..s], &p.n[..s], &th.t_i[..s], &th.s_i[..s]);
    let (chi, sigma_dm1, sigma_d) = (&p.chi[..ss], &p.sigma_dm1[..ss], &p.sigma_d[..ss]);
    let (eps, mu, alpha, t, w) = (&p.eps[..ss], &p.mu[..ss], &p.alpha[..ss], &th.t[..ss], &th.w[..ss]);
    let sigma = &p.sigma[..ss];
    let tau = &mut tau.as_mut_slice()[..ss];
    let src = &mut r.as_mut_slice()[..s];
    let weights = &mut weights[..s];
    // Sums start from −0, the exact identity of IEEE addition ((−0) + x = x), so that the first
    // addition folds away (from +0 it cannot: (+0) + (−0) = +0); only an all-(−0) sum changes sign.
    weights.fill(-0.0);
    let mut kappa = -0.0;
    if flat_pass::<S>() {
        let (n_col, rest) = rows[..6 * ss].split_at_mut(ss);
        let (m_col, rest) = rest.split_at_mut(ss);
        let (diag, rest) = rest.split_at_mut(ss);
        let (coll, rest) = rest.split_at_mut(ss);
        let (wt, kp) = rest.split_at_mut(ss);
        for (n_row, m_row) in n_col.chunks_exact_mut(s).zip(m_col.chunks_exact_mut(s)) {
            n_row.copy_from_slice(n);
            m_row.copy_from_slice(m);
        }
        // τ_ij/(−c s_i n_i m_i), then the row factors.
        let mut tables = FlatTables {
            inputs: [eps, t, w, chi, sigma_dm1, sigma_d, sigma, mu, alpha, n_col, m_col],
            outputs: [diag, tau, coll, kp, wt],
        };
        let mut k = 0;
        while k + 4 <= ss {
            flat_pairs::<4>(&mut tables, k, k_t, k_diag, sink);
            k += 4;
        }
        if k + 2 <= ss {
            flat_pairs::<2>(&mut tables, k, k_t, k_diag, sink);
            k += 2;
        }
        if k < ss {
            flat_pairs::<1>(&mut tables, k, k_t, k_diag, sink);
        }
        let [diag, tau, coll, kp, wt] = tables.outputs;
        for i in 0..s {
            let r = i * s..(i + 1) * s;
            let (ni, ci) = (n[i], c * s_i[i]);
            let cm = -ci * ni * m[i];
            let tau_i = &mut tau[r.clone()];
            for x in tau_i.iter_mut() {
                *x *= cm;
            }
            tau_i[i] += ci * diag[r.clone()].iter().sum::<f64>() - 0.5 * zeta0;
            src[i] = ni * t_i[i] * (1.0 - c_r * coll[r.clone()].iter().sum::<f64>());
            kappa += m[i] * ni * kp[r.clone()].iter().sum::<f64>();
            for (v, &x) in weights.iter_mut().zip(&wt[r]) {
                *v += ni * x;
            }
        }
    } else {
        // Row i's terms go into tables of s (a scalar sum inside the loop over j would keep LLVM from
        // vectorising it for a run-time s: measured +1.4k instructions/state at s = 10).
        let (diag, rest) = rows[..3 * s].split_at_mut(s);
        let (coll, kp) = rest.split_at_mut(s);
        for i in 0..s {
            let r = i * s..(i + 1) * s;
            let (chi_i, sdm1_i, sd_i) = (&chi[r.clone()], &sigma_dm1[r.clone()], &sigma_d[r.clone()]);
            let (eps_i, mu_i, alpha_i, t_row, w_i) =
                (&eps[r.clone()], &mu[r.clone()], &alpha[r.clone()], &t[r.clone()], &w[r.clone()]);
            let sigma_i = &sigma[r.clone()];
            let tau_i = &mut tau[r];
            let ni = n[i];
            let ci = c * s_i[i];
            let cm = -ci * ni * m[i];
            for j in 0..s {
                let cs = chi_i[j] * sd_i[j];
                let [dg, tu, cl, kb] =
                    shear_terms(eps_i[j], t_row[j], w_i[j], chi_i[j] * sdm1_i[j], cs, sigma_i[j], k_t, k_diag);
                (diag[j], tau_i[j], coll[j], kp[j]) = (n[j] * dg, cm * tu / m[j], n[j] * cl, n[j] * kb);
                // μ_ij(1+α_ij) = ε_ji, the same bits (see Pairs::set_mechanics_sized); loaded from
                // the transpose when s is known at compile time (s = 2: −25 instructions/state),
                // recomputed otherwise (the strided load keeps the loop from vectorising: +2k at s = 10).
                let mu_alpha = if S > 0 { eps[j * s + i] } else { mu_i[j] * (1.0 + alpha_i[j]) };
                weights[j] += mu_alpha * cs * ni;
            }
            kappa += m[i] * ni * kp.iter().sum::<f64>();
            tau_i[i] += ci * diag.iter().sum::<f64>() - 0.5 * zeta0;
            src[i] = ni * t_i[i] * (1.0 - c_r * coll.iter().sum::<f64>());
        }
    }
    kappa
}

/// The tables of the flat pass of [`shear_system`] (flat index k = i s + j): the pair inputs
/// [ε, t, w, χ, σ^(d−1), σ^d, σ, μ, α, n_j, m_j] and the outputs [diagonal terms, τ_ij, source
/// terms, κ terms, v_j terms].
struct FlatTables<'a> {
    inputs: [&'a [f64]; 11],
    outputs: [&'a mut [f64]; 5],
}

/// The pairs k … k + L − 1 of the flat pass of [`shear_system`] (and of `sink`): every input of the L
/// pairs loaded, the terms of every pair evaluated ([`shear_terms`], `sink.terms`), then stored, so
/// that the L pairs are independent lanes of the same operations (LLVM packs L = 2 into vector
/// operations; stores between the lanes' loads would keep it from that).
#[inline(always)]
fn flat_pairs<const L: usize>(tables: &mut FlatTables<'_>, k: usize, k_t: f64, k_diag: f64, sink: &mut impl PairSink) {
    let lanes = |x: &[f64]| -> [f64; L] { x[k..k + L].try_into().expect("L pairs") };
    let [eps, t, w, chi, sdm1, sd, sigma, mu, alpha, n_j, m_j] = tables.inputs;
    let (eps, t, w, chi, sdm1, sd) = (lanes(eps), lanes(t), lanes(w), lanes(chi), lanes(sdm1), lanes(sd));
    let (sigma, mu, alpha, n_j, m_j) = (lanes(sigma), lanes(mu), lanes(alpha), lanes(n_j), lanes(m_j));
    let mut out = [[0.0; L]; 5];
    let mut terms = [Default::default(); L];
    for l in 0..L {
        let (cs1, cs) = (chi[l] * sdm1[l], chi[l] * sd[l]);
        let [dg, tu, cl, kb] = shear_terms(eps[l], t[l], w[l], cs1, cs, sigma[l], k_t, k_diag);
        let wt = mu[l] * (1.0 + alpha[l]) * cs;
        [out[0][l], out[1][l], out[2][l], out[3][l], out[4][l]] =
            [n_j[l] * dg, tu / m_j[l], n_j[l] * cl, n_j[l] * kb, wt];
        terms[l] = sink.terms([eps[l], t[l], w[l], alpha[l], cs1, cs, n_j[l]]);
    }
    for (table, values) in tables.outputs.iter_mut().zip(&out) {
        table[k..k + L].copy_from_slice(values);
    }
    sink.store(k, terms);
}

/// The pair terms of [`shear_system`] (spec §6.1, §5) for the pair (i, j), without the factors n_j
/// (diagonal sum, source, κ) and −c s_i n_i m_i/m_j (τ_ij), for cs₁ = χσ^(d−1), cs = χσ^d: with
/// g = cs₁ε/w and x₃ = 3ε(1+t), [g(2(d+2)t + 2d + 6 − x₃), g(x₃ − 2), cs ε(4 − x₃), cs ε σ w].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn shear_terms(e: f64, tij: f64, wij: f64, cs1: f64, cs: f64, sigma: f64, k_t: f64, k_diag: f64) -> [f64; 4] {
    let x3 = 3.0 * (e * (1.0 + tij));
    let g = cs1 * e / wij;
    let ce = cs * e;
    [g * (k_t * tij + k_diag - x3), g * (x3 - 2.0), ce * (4.0 - x3), ce * sigma * wij]
}

/// Whether the pair pass of η for s = S species runs as one flat pass over the s² pairs (s = 2 … 5
/// at compile time) rather than row by row (see [`shear_system`]). Measured per s (instructions
/// per state of the batch closure): flat at s = 3 saves ≈ 33; at s = 2 alone it costs ≈ 9, but it
/// is the pass that the ζ_U terms join there (see [`fused_with_cooling`]); row by row is better for
/// a run-time s.
#[inline(always)]
const fn flat_pass<const S: usize>() -> bool {
    S == 2 || S == 3 || S == 4 || S == 5
}

/// Whether [`ShearViscosity::update_with_cooling`] runs the pair terms of ζ_U inside the flat pass of
/// η for s = S species (s = 2, 3 at compile time), rather than the two updates one after the other.
/// Measured (instructions per state of the batch closure): fused at s = 3 saves ≈ 150 (against η
/// flat and ζ_U row by row), at s = 2 ≈ 12 (against η row by row and ζ_U flat); at s = 5 it costs
/// ≈ 340 (one loop body too large for the registers).
#[inline(always)]
const fn fused_with_cooling<const S: usize>() -> bool {
    S == 2 || S == 3
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dimension::Dimension;
    use crate::mixture::{Mixture, Restitution, Species};

    /// κ from the pair pass of η equals [`bulk_viscosity`] to round-off, on both pass shapes (row by
    /// row for s = 7; flat for s = 2, 3, 5) and in both dimensions; η and ζ_U of the closure's
    /// [`ShearViscosity::update_with_cooling`] equal those of the separate updates.
    #[test]
    fn bulk_viscosity_of_the_shear_pass() {
        for d in [Dimension::Two, Dimension::Three] {
            for s in [2, 3, 5, 7] {
                let species = (0..s)
                    .map(|i| Species {
                        name: format!("S{i}"),
                        mass: 1.0 + 0.7 * i as f64,
                        diameter: 1.0 + 0.1 * i as f64,
                    })
                    .collect();
                let mix = Mixture::new(d, species, &Restitution::Uniform(0.8), None).unwrap();
                let phi: Vec<f64> = (0..s).map(|i| 0.2 / s as f64 * (1.0 + 0.3 * i as f64)).collect();
                let state = mix.state_from_volume_fractions(&phi, 1.3).unwrap();
                let mut ws = crate::Workspace::new(&mix);
                ws.evaluate(state.number_density(), state.temperature(), &Default::default(), None).unwrap();
                let reference = bulk_viscosity(&ws.pairs, &ws.thermal);
                assert!((ws.bulk_viscosity - reference).abs() <= 1e-14 * reference, "d = {d:?}, s = {s}");
                // The two updates one after the other (ζ_U row by row for s = 3, 7) give the values
                // of the closure's update_with_cooling (fused for s = 2, 3) to round-off.
                let (mut shear, mut zeta_u) = (ShearViscosity::new(s), ZetaU::new(s));
                let (p, th, zeta0) = (&ws.pairs, &ws.thermal, ws.hcs.hcs.zeta0);
                shear.update(p, th, zeta0).unwrap();
                zeta_u.update(p, th, zeta0).unwrap();
                assert!((shear.total - ws.shear.total).abs() <= 1e-14 * shear.total, "d = {d:?}, s = {s}");
                let tol = 1e-12 * (zeta_u.value.abs() + 1e-300);
                assert!((zeta_u.value - ws.zeta_u.value).abs() <= tol, "d = {d:?}, s = {s}");
            }
        }
    }
}
