//! The quantities I_ijℓ of the gradient expansion of the non-uniform contact values
//! (seed Eq. c.7; spec §10.2), for any number of species and either contact model.
//!
//! The seed defines I_ijℓ through the functional derivative of χ_ij of a non-uniform fluid, which a
//! local contact-value model does not provide; they are fixed instead by requiring that the elastic
//! mass flux be driven by the chemical-potential gradients of the equation of state behind χ_ij
//! (spec §10.2). With I_ilj = a_i^(j) − a_l^(j) (antisymmetric, I_iij = 0) this is the weighted
//! Laplacian system Σ_l W_il (a_i − a_l) = R_ij, W_il = n_l σ_il^d χ_il, solvable iff
//! Σ_i n_i R_ij = 0 — which holds exactly when the free energy's pressure equals the virial
//! pressure of χ_ij (docs/theory.md §2); both models here are built so.

use crate::Error;
use crate::contact::{ContactModel, MomentFactors, moments_sized, pair_polynomial};
use crate::linalg::{Lu, Lu2, Mat, reciprocal_pivot, reduced_index, reduced_species, sized};
use crate::pair::Pairs;

/// The name of the I_ijℓ system in `Error::Singular`.
const SYSTEM: &str = "I_ijl Laplacian";

/// From this many species on, the Laplacian system is solved through its low-rank structure
/// ([`Nonuniform::solve_low_rank`], O(s²)) instead of by an (s−1) × (s−1) factorisation (O(s³),
/// cheaper only for the smallest systems); then G_ilj of the built-in contact models is held
/// factored (see [`Nonuniform`]; below, the s³ table built from the rank-2 ∂χ is cheaper).
const LOW_RANK_FROM: usize = 4;

/// From this many species on, the factored gradient sums are evaluated as cubics in σ_j
/// ([`Nonuniform::add_gradient_sums`]); below, with the table a_i^(j) (s = 5: −0.16k instructions
/// against the cubics; s = 10: +4.7k).
const POLYNOMIAL_FROM: usize = 6;

/// The gradient factors of the non-uniform contact values, with their working arrays:
/// G_ilj = ∂ln χ_il/∂n_j + Ĩ_ilj, Ĩ_ilj = I_ilj/n_j — the bracket (n_j∂ln χ_il/∂n_j + I_ilj) of seed
/// Eqs. (c.6)–(c.8) divided by n_j, so that it stays finite for a zero-density species j. This is
/// the combination every first-order source needs (spec §10.1, §13), always in sums
/// Σ_l c_il G_ilj ([`Nonuniform::add_gradient_sums`]).
///
/// From s = 4 on, with the built-in contact models, G_ilj is held factored (O(s) numbers per
/// species, no s³ table): the rank-2 form ∂χ_il/∂n_j = Σ_a F_a,il w_a,j with the monomial weights
/// w_a,j = c_a σ_j^{k_a} ([`crate::contact::MomentFactors`]) and the low-rank potentials
/// a_i^(j) = Σ_q u_iq σ_j^q (q = 0…3, the Woodbury route of spec §10.2 / docs/theory.md §2) make
///
/// G_ilj = Σ_a (F_a,il/χ_il) c_a σ_j^{k_a} + Σ_q (u_iq − u_lq) σ_j^q,
///
/// a cubic polynomial in σ_j (from 6 species on the gradient sums evaluate it as such; for s = 4, 5
/// with the s × s table a_i^(j) expanded from u). Otherwise (s ≤ 3, where a_i^(j) is a general
/// s × s table, or a contact model without the rank-2 form,
/// [`crate::contact::ContactValues::update_dual`]) the table G_ilj itself is built.
#[derive(Debug, Clone)]
pub struct Nonuniform {
    s: usize,
    /// G_ilj, stored `[(j*s + i)*s + l]` (contiguous in l): the general route only.
    gradient: Vec<f64>,
    /// Whether G_ilj is held factored (`dlnchi_dx` with `monomial`, `u`, `sigma`, or below
    /// [`POLYNOMIAL_FROM`] species with `weight`, `a`) rather than in `gradient`.
    factored: bool,
    /// ∂ln χ_il/∂X_a = F_a,il/χ_il, row-major s × s, for the two moments X_a (factored route).
    dlnchi_dx: [Vec<f64>; 2],
    /// (c_a, k_a) of w_a,j = c_a σ_j^{k_a} (factored route).
    monomial: [(f64, usize); 2],
    /// σ_j (factored route).
    sigma: Vec<f64>,
    /// w_a,j over j (factored route below [`POLYNOMIAL_FROM`] species).
    weight: [Vec<f64>; 2],
    /// ∂βμ_i^ex/∂n_j, row-major (scratch of the factorised route).
    dmu: Vec<f64>,
    /// a_i^(j) at `[i*s + j]` (row i: the s values over j); with the factored G only the u_iq.
    a: Vec<f64>,
    /// The (s−1) × (s−1) Laplacian with the reference species dropped, and its right-hand sides
    /// R̃_ij (rows i ≠ r), overwritten by the solutions a_i^(j).
    lu: Lu,
    rhs: Mat,
    /// The 4 × 4 system of the low-rank route, its right-hand sides (overwritten by Z), and the
    /// per-species vectors 1/d_i and u_iq (at `[q*s + i]`).
    lu4: Lu,
    z: Mat,
    inv_d: Vec<f64>,
    u: Vec<f64>,
}

impl Nonuniform {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        let m = s.max(2) - 1;
        Self {
            s,
            gradient: vec![0.0; s * s * s],
            factored: false,
            dlnchi_dx: [vec![0.0; s * s], vec![0.0; s * s]],
            monomial: [(0.0, 0); 2],
            sigma: vec![0.0; s],
            weight: [vec![0.0; s], vec![0.0; s]],
            dmu: vec![0.0; s * s],
            a: vec![0.0; s * s],
            lu: Lu::new(m),
            rhs: Mat::zeros(m, s),
            lu4: Lu::new(4),
            z: Mat::zeros(4, 4),
            inv_d: vec![0.0; s],
            u: vec![0.0; 4 * s],
        }
    }

    /// G_ilj for fixed j and i, the s values over l, when the table is held (`None` for the
    /// built-in contact models, whose G_ilj is held factored: see [`Nonuniform`]).
    #[inline]
    pub fn gradient_row(&self, j: usize, i: usize) -> Option<&[f64]> {
        let start = (j * self.s + i) * self.s;
        (!self.factored).then(|| &self.gradient[start..start + self.s])
    }

    /// Solves the Laplacian system of spec §10.2 for every j at once, then holds G_ilj: factored
    /// for the built-in contact models, as a table otherwise (see [`Nonuniform`]).
    pub fn update(&mut self, p: &Pairs) -> Result<(), Error> {
        let r = p.most_abundant();
        self.update_with_reference(p, r)
    }

    /// [`Nonuniform::update`] with the most abundant species r (`Pairs::most_abundant`, the rule
    /// of the HCS reference `Thermal::reference`) given by the caller, who has it already.
    pub fn update_with_reference(&mut self, p: &Pairs, r: usize) -> Result<(), Error> {
        crate::with_size!(p.s, S => self.update_sized::<S>(p, r))
    }

    /// [`Nonuniform::update`] for s = S known at compile time (S = 0: any s).
    /// Called directly by `Workspace::compute_from_pairs_sized` (one size dispatch per state); never
    /// inlined, so that each size has one copy.
    #[inline(never)]
    pub(crate) fn update_sized<const S: usize>(&mut self, p: &Pairs, r: usize) -> Result<(), Error> {
        debug_assert_eq!(r, p.most_abundant());
        let s = sized::<S>(p.s);
        if s >= LOW_RANK_FROM {
            self.solve_low_rank::<S>(p)?;
        } else if s > 1 {
            self.solve_laplacian::<S>(p, r)?;
        } else {
            self.a.fill(0.0);
        }
        match p.contact.moment_factors() {
            Some(f) if s < LOW_RANK_FROM => {
                self.tabulate_symmetric::<S>(p, f);
                self.factored = false;
            }
            Some(f) => {
                // ∂ln χ_il/∂X_a = F_a,il/χ_il.
                let chi = &p.chi[..s * s];
                for (out, f) in self.dlnchi_dx.iter_mut().zip(f.dchi_dx) {
                    for ((o, &f), &c) in out[..s * s].iter_mut().zip(&f[..s * s]).zip(chi) {
                        *o = f / c;
                    }
                }
                if s < POLYNOMIAL_FROM {
                    self.potentials_from_u::<S>(p);
                    for (w, f) in self.weight.iter_mut().zip(f.weight) {
                        w[..s].copy_from_slice(&f[..s]);
                    }
                } else {
                    self.monomial = f.monomial;
                    self.sigma[..s].copy_from_slice(&p.diameter[..s]);
                }
                self.factored = true;
            }
            None => {
                if s >= LOW_RANK_FROM {
                    self.potentials_from_u::<S>(p);
                }
                let dchi = &p.contact.dchi_values()[..s * s * s];
                self.tabulate::<S>(p, |j, ij| dchi[j * s * s + ij]);
                self.factored = false;
            }
        }
        Ok(())
    }

    /// The table G_ilj = (∂χ_il/∂n_j)/χ_il + a_i^(j) − a_l^(j) (spec §10.2), with
    /// `dchi(j, i*s + l)` = ∂χ_il/∂n_j from the ∂χ table of a general contact model (the
    /// built-in ones: [`Nonuniform::tabulate_symmetric`]).
    #[inline(always)]
    fn tabulate<const S: usize>(&mut self, p: &Pairs, dchi: impl Fn(usize, usize) -> f64) {
        let s = sized::<S>(p.s);
        let chi = &p.chi[..s * s];
        let a = &self.a[..s * s];
        for (j, g_j) in self.gradient[..s * s * s].chunks_exact_mut(s * s).enumerate() {
            for (i, g) in g_j.chunks_exact_mut(s).enumerate() {
                let a_ij = a[i * s + j];
                for (l, g) in g.iter_mut().enumerate() {
                    let dlnchi = dchi(j, i * s + l) / chi[i * s + l];
                    // I_iij = 0 (resolved at compile time when s is).
                    *g = if l == i { dlnchi } else { dlnchi + (a_ij - a[l * s + j]) };
                }
            }
        }
    }

    /// The table of [`Nonuniform::tabulate`] for the built-in contact models, from the rank-2 form
    /// ∂χ_il/∂n_j = Σ_a F_a,il w_a,j: L_ilj = Σ_a F_a,il w_a,j/χ_il is symmetric in (i, l) (F_a and χ
    /// are, bit for bit) and I_ilj = a_ij − a_lj antisymmetric, so each unordered pair i < l gives
    /// G_ilj = L_ilj + d and G_lij = L_ilj − d with d = a_ij − a_lj (the bits of the ordered form:
    /// a_lj − a_ij = −d exactly), and G_iij = L_iij.
    #[inline(always)]
    fn tabulate_symmetric<const S: usize>(&mut self, p: &Pairs, f: MomentFactors<'_>) {
        let s = sized::<S>(p.s);
        let (chi, a) = (&p.chi[..s * s], &self.a[..s * s]);
        let (f0, f1) = (&f.dchi_dx[0][..s * s], &f.dchi_dx[1][..s * s]);
        let (w0, w1) = (&f.weight[0][..s], &f.weight[1][..s]);
        for (j, g_j) in self.gradient[..s * s * s].chunks_exact_mut(s * s).enumerate() {
            for i in 0..s {
                for l in i..s {
                    let il = i * s + l;
                    let dlnchi = (f0[il] * w0[j] + f1[il] * w1[j]) / chi[il];
                    if l == i {
                        g_j[il] = dlnchi;
                    } else {
                        let d = a[i * s + j] - a[l * s + j];
                        g_j[il] = dlnchi + d;
                        g_j[l * s + i] = dlnchi - d;
                    }
                }
            }
        }
    }

    /// out_j += Σ_l c_il G_ilj for every j (the gradient sums of spec §10.1 and §13), for s = S known
    /// at compile time (S = 0: any s). In the factored form (see [`Nonuniform`]), with
    /// b_a = Σ_l c_il ∂ln χ_il/∂X_a, T = Σ_l c_il and e_q = Σ_l c_il u_lq,
    ///
    /// Σ_l c_il G_ilj = Σ_q v_q σ_j^q, v_q = T u_iq − e_q + Σ_a b_a c_a δ_{q,k_a},
    ///
    /// seven dot products over l and one cubic in σ_j per j (Horner): O(s) per entry, no s³ table;
    /// below `POLYNOMIAL_FROM` species as Σ_a b_a w_a,j + T a_i^(j) − Σ_l c_il a_l^(j) with the
    /// table a (one unrolled dot product over l per j); otherwise dot products with the rows of the
    /// table G.
    #[inline(always)]
    pub fn add_gradient_sums<const S: usize>(&self, i: usize, c_i: &[f64], out: &mut [f64]) {
        let s = sized::<S>(self.s);
        let (c_i, out) = (&c_i[..s], &mut out[..s]);
        if !self.factored {
            let table = &self.gradient[..s * s * s];
            for (j, o) in out.iter_mut().enumerate() {
                let g = &table[(j * s + i) * s..][..s];
                *o += c_i.iter().zip(g).map(|(c, g)| c * g).sum::<f64>();
            }
            return;
        }
        let (h0, h1) = (&self.dlnchi_dx[0][..s * s], &self.dlnchi_dx[1][..s * s]);
        let (h0, h1) = (&h0[i * s..][..s], &h1[i * s..][..s]);
        let (mut b0, mut b1, mut total) = (0.0, 0.0, 0.0);
        for l in 0..s {
            b0 += c_i[l] * h0[l];
            b1 += c_i[l] * h1[l];
            total += c_i[l];
        }
        if s < POLYNOMIAL_FROM {
            let a = &self.a[..s * s];
            let (w0, w1, a_i) = (&self.weight[0][..s], &self.weight[1][..s], &a[i * s..(i + 1) * s]);
            for j in 0..s {
                let ca: f64 = (0..s).map(|l| c_i[l] * a[l * s + j]).sum();
                out[j] += ((b0 * w0[j] + b1 * w1[j]) + total * a_i[j]) - ca;
            }
            return;
        }
        let u = &self.u[..4 * s];
        let (u0, rest) = u.split_at(s);
        let (u1, rest) = rest.split_at(s);
        let (u2, u3) = rest.split_at(s);
        let mut e = [-0.0; 4]; // sums from −0 (the first addition folds away)
        for l in 0..s {
            let c = c_i[l];
            e[0] += c * u0[l];
            e[1] += c * u1[l];
            e[2] += c * u2[l];
            e[3] += c * u3[l];
        }
        let u_i = [u0[i], u1[i], u2[i], u3[i]];
        let mut v: [f64; 4] = std::array::from_fn(|q| total * u_i[q] - e[q]);
        for (b, &(c_a, k_a)) in [b0, b1].into_iter().zip(&self.monomial) {
            v[k_a] += b * c_a;
        }
        for (o, &x) in out.iter_mut().zip(&self.sigma[..s]) {
            *o += ((v[3] * x + v[2]) * x + v[1]) * x + v[0];
        }
    }

    /// a_i^(j) of Σ_l W_il (a_i − a_l) = R̃_ij, W_il = n_l σ_il^d χ_il, into `self.a`. The free
    /// constant is fixed by a_r = 0 for the most abundant species r, whose (dependent) equation is
    /// dropped: the remaining (s−1) × (s−1) system in a_{i≠r} is solved for all j with one
    /// factorisation (for s = 2 a division: the MFIX binary formula). Only the s − 1 source rows
    /// i ≠ r are evaluated: for the built-in contact models straight from the moment Hessian
    /// ([`moment_source_row`]), otherwise from the s × s Jacobian ∂βμ_i^ex/∂n_j.
    fn solve_laplacian<const S: usize>(&mut self, p: &Pairs, r: usize) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        let m = s - 1;
        let factors = p.contact.moment_factors();
        let hessian = match factors {
            // (2/V_d) H, the scaled Hessian of `moment_source_row`.
            Some(f) => p.model.scaled_moment_hessian(f.moments, 2.0 / p.c.v_d),
            None => {
                p.model.chemical_potential_jacobian_sized::<S>(&p.diameter, &p.n, &mut self.dmu);
                [[0.0; 4]; 4]
            }
        };
        // s ≤ 3 (compile-time): the source rows go straight to the rows i ≠ r of `a` and are
        // solved there in registers; otherwise in the reduced layout of `rhs`, then copied.
        let in_place = S > 0 && S <= 3;
        let lap = &mut self.lu.matrix().as_mut_slice()[..m * m];
        let rhs = if in_place { &mut self.a[..s * s] } else { &mut self.rhs.as_mut_slice()[..m * s] };
        // d and the exponents k_a of the monomial weights of each model (see
        // `ContactModel::polynomials`); the model resolved outside the row loop.
        match factors {
            Some(f) if p.model == ContactModel::Bmcsl => {
                load_laplacian_rows::<S>(p, r, in_place, lap, rhs, |i, row| {
                    moment_source_row::<S, 3, 3, 2>(p, &hessian, f, i, row)
                })
            }
            Some(f) => load_laplacian_rows::<S>(p, r, in_place, lap, rhs, |i, row| {
                moment_source_row::<S, 2, 1, 2>(p, &hessian, f, i, row)
            }),
            None => load_laplacian_rows::<S>(p, r, in_place, lap, rhs, |i, row| {
                reduced_source_row::<S>(p, &self.dmu, i, row)
            }),
        }
        if in_place {
            let a = &mut self.a[..s * s];
            match m {
                1 => {
                    // s = 2: the 1 × 1 system by one reciprocal (routing it through `Lu` costs
                    // ≈ 110 instructions per state in dispatch and call frames), on the row of the
                    // other species o, with the verdict of `Lu::factor` (`reciprocal_pivot`); the
                    // solution is checked with the outputs, as after `Lu::substitute`.
                    let inv = reciprocal_pivot(lap[0]).ok_or(Error::Singular { system: SYSTEM })?;
                    let o = 1 - r;
                    for x in &mut a[o * s..(o + 1) * s] {
                        *x *= inv;
                    }
                }
                _ => {
                    // s = 3: the 2 × 2 system in registers (`Lu2`: the elimination, verdict and
                    // substitution of `Lu::factor`/`Lu::substitute` for n = 2, the same bits), on
                    // the rows of the species of reduced index 0 and 1.
                    let lap: &[f64; 4] = (&*lap).try_into().expect("2 × 2");
                    let lu = Lu2::factor(*lap).ok_or(Error::Singular { system: SYSTEM })?;
                    let (o0, o1) = (reduced_species(s, r, 0), reduced_species(s, r, 1));
                    for j in 0..s {
                        let [x0, x1] = lu.solve([a[o0 * s + j], a[o1 * s + j]]);
                        (a[o0 * s + j], a[o1 * s + j]) = (x0, x1);
                    }
                }
            }
            a[r * s..(r + 1) * s].fill(0.0);
            return Ok(());
        }
        self.lu.factor_reduced::<S>(SYSTEM)?;
        self.lu.substitute_reduced::<S>(&mut self.rhs);
        let rhs = &self.rhs.as_slice()[..m * s];
        let a = &mut self.a[..s * s];
        a[r * s..(r + 1) * s].fill(0.0);
        for (ii, row) in rhs.chunks_exact(s).enumerate() {
            let i = reduced_species(s, r, ii);
            a[i * s..(i + 1) * s].copy_from_slice(row);
        }
        Ok(())
    }

    /// The same a_i^(j) through the low-rank structure of the system (docs/theory.md §2). Every
    /// pair table in it is σ_il^d times a polynomial of degree d − 1 in D_il = σ_iσ_l/σ_il, i.e.
    /// Σ_ab σ_i^a C_ab σ_l^b with a, b ≤ d ([`pair_polynomial`]); with P_ia = σ_i^a (a = 0…3),
    /// N = diag(n_i) and the moments M = Pᵀn:
    ///
    /// * the Laplacian is L = D − P C Pᵀ N, D = diag(d_i), d_i = Σ_l W_il = (P C M)_i, for
    ///   σ_il^d χ_il ↔ C;
    /// * the sources are R̃ = P Q Pᵀ, Q = (2/V_d)H − 2C − Σ_a (C_a M) ⊗ c_a e_{k_a}, with H the
    ///   moment Hessian (∂βμ_i^ex/∂n_j = (P H Pᵀ)_ij), σ_il^d ∂χ_il/∂X_a ↔ C_a and
    ///   ∂X_a/∂n_j = c_a σ_j^{k_a} (spec §10.2, with the rank-2 ∂χ of [`crate::contact`]).
    ///
    /// L is singular (L1 = 0, nᵀL = 0); L' = L + τ1nᵀ = D − P C' Pᵀ N, C' = C − τe₀e₀ᵀ, is not, and
    /// (as nᵀR̃ = 0) its solution solves L A = R̃ with the gauge nᵀA = 0 (G_ilj holds only
    /// differences a_i − a_l). By the Woodbury identity, with S = Pᵀ N D⁻¹ P
    /// (S_ab = Σ_i n_i σ_i^(a+b)/d_i),
    ///
    /// A = D⁻¹ P Z Pᵀ, (I − C'S) Z = Q,
    ///
    /// one 4 × 4 system. τ = (Mᵀ C M)/M₀² moves the gauge eigenvalue of I − C'S to ≈ 1.
    fn solve_low_rank<const S: usize>(&mut self, p: &Pairs) -> Result<(), Error> {
        match p.d.get() {
            3 => self.solve_low_rank_in::<S, 3>(p),
            _ => self.solve_low_rank_in::<S, 2>(p),
        }
    }

    /// [`Nonuniform::solve_low_rank`] in d = D dimensions (the zero pattern of the 4 × 4 pair
    /// coefficients, [`pair_support`], at compile time).
    #[inline(always)]
    fn solve_low_rank_in<const S: usize, const D: usize>(&mut self, p: &Pairs) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        let (sigma, n) = (&p.diameter[..s], &p.n[..s]);
        let moments = match p.contact.moment_factors() {
            Some(f) => f.moments,
            None => moments_sized::<S>(sigma, n),
        };
        let (c, q) = source_coefficients::<D>(p, moments);
        let z = &mut self.z.as_mut_slice()[..16];
        for (row, q_a) in z.chunks_exact_mut(4).zip(&q) {
            row.copy_from_slice(q_a);
        }
        // d_i = Σ_a σ_i^a (CM)_a, and the power sums t_k = Σ_i n_i σ_i^k/d_i of S_ab = t_(a+b).
        let cm = times::<D>(&c, &moments);
        let inv_d = &mut self.inv_d[..s];
        let mut t = [0.0; 7];
        for ((inv, &x), &n_i) in inv_d.iter_mut().zip(sigma).zip(n) {
            *inv = 1.0 / (((cm[3] * x + cm[2]) * x + cm[1]) * x + cm[0]);
            let mut w = n_i * *inv;
            for t_k in &mut t {
                *t_k += w;
                w *= x;
            }
        }
        let tau = (0..4).map(|a| moments[a] * cm[a]).sum::<f64>() / (moments[0] * moments[0]);
        let mut c_gauge = c;
        c_gauge[0][0] -= tau;
        let lhs = &mut self.lu4.matrix().as_mut_slice()[..16];
        for a in 0..4 {
            for b in 0..4 {
                // C′ = C − τe₀e₀ᵀ: the support of C and (0, 0).
                let cs = (0..4)
                    .filter(|&k| pair_support(D, a, k) || a + k == 0)
                    .fold(0.0, |cs, k| cs + c_gauge[a][k] * t[k + b]);
                lhs[a * 4 + b] = f64::from(u8::from(a == b)) - cs;
            }
        }
        self.lu4.factor::<4>(SYSTEM)?;
        self.lu4.substitute::<4>(&mut self.z);
        // a_i^(j) = Σ_q u_iq σ_j^q, u_iq = Σ_p σ_i^p Z_pq / d_i.
        let z = &self.z.as_slice()[..16];
        let u = &mut self.u[..4 * s];
        for (i, (&x, &inv)) in sigma.iter().zip(inv_d.iter()).enumerate() {
            for q in 0..4 {
                u[q * s + i] = inv * (((z[12 + q] * x + z[8 + q]) * x + z[4 + q]) * x + z[q]);
            }
        }
        Ok(())
    }

    /// a_i^(j) = Σ_q u_iq σ_j^q of the low-rank route (see [`Nonuniform::solve_low_rank`]) into
    /// `self.a`.
    #[inline(always)]
    fn potentials_from_u<const S: usize>(&mut self, p: &Pairs) {
        let s = sized::<S>(p.s);
        let (sigma, u) = (&p.diameter[..s], &self.u[..4 * s]);
        let (u0, rest) = u.split_at(s);
        let (u1, rest) = rest.split_at(s);
        let (u2, u3) = rest.split_at(s);
        for (i, a_i) in self.a[..s * s].chunks_exact_mut(s).enumerate() {
            let (u0, u1, u2, u3) = (u0[i], u1[i], u2[i], u3[i]);
            for (a, &x) in a_i.iter_mut().zip(sigma) {
                *a = ((u3 * x + u2) * x + u1) * x + u0;
            }
        }
    }
}

/// The rows of the reduced Laplacian system of [`Nonuniform::solve_laplacian`]: for each equation
/// i ≠ r, at the reduced index ii(i) = i except that the last species s − 1 takes the index of r,
/// the matrix row (diagonal Σ_{l≠i} W_il, off-diagonal −W_il at ii(l) for l ≠ i, r;
/// W_il = n_l σ_il^d χ_il) and the source row `source(i, ·)` = R̃_ij over j, at row ii(i) of `rhs`
/// ((s−1) × s), or at row i when `full_layout` (s × s, row r untouched). The loops run over the
/// species i and l (compile-time bounds and indices when s is; only ii(s − 1) = r is not).
#[inline(always)]
fn load_laplacian_rows<const S: usize>(
    p: &Pairs,
    r: usize,
    full_layout: bool,
    lap: &mut [f64],
    rhs: &mut [f64],
    mut source: impl FnMut(usize, &mut [f64]),
) {
    let s = sized::<S>(p.s);
    let m = s - 1;
    let (n, sigma_d, chi) = (&p.n[..s], &p.sigma_d[..s * s], &p.chi[..s * s]);
    let (lap, rhs) = (&mut lap[..m * m], &mut rhs[..if full_layout { s * s } else { m * s }]);
    let reduced = |i: usize| reduced_index(s, r, i);
    for i in 0..s {
        if i == r {
            continue;
        }
        let ii = reduced(i);
        let k = if full_layout { i } else { ii };
        source(i, &mut rhs[k * s..(k + 1) * s]);
        let (sd_i, chi_i, row) =
            (&sigma_d[i * s..(i + 1) * s], &chi[i * s..(i + 1) * s], &mut lap[ii * m..(ii + 1) * m]);
        let mut diagonal = -0.0; // a sum from −0 (the first addition folds away)
        for l in 0..s {
            if l != i {
                let w = n[l] * sd_i[l] * chi_i[l];
                diagonal += w;
                if l != r {
                    row[reduced(l)] = -w;
                }
            }
        }
        row[ii] = diagonal;
    }
}

/// Whether C_ab of [`pair_polynomial`] in d dimensions can be non-zero: d ≤ a + b ≤ 2d − 1 and
/// a, b ≤ d (C_ab = c_k binom(d−k, a−k)/2^(d−k) with k = a + b − d in 0…d−1).
#[inline(always)]
const fn pair_support(d: usize, a: usize, b: usize) -> bool {
    a + b >= d && a + b < 2 * d && a <= d && b <= d
}

/// M ↦ C M for a 4 × 4 C of [`pair_polynomial`] in d = D dimensions, summing its support only
/// (from b = 3 down, the order of the dense form).
#[inline(always)]
fn times<const D: usize>(c: &[[f64; 4]; 4], m: &[f64; 4]) -> [f64; 4] {
    std::array::from_fn(|a| (0..4).rev().filter(|&b| pair_support(D, a, b)).fold(0.0, |x, b| x + c[a][b] * m[b]))
}

/// The monomial coefficients (C, Q) of the I_ijℓ system (see [`Nonuniform::solve_low_rank`]) at
/// the moments M = `moments` (those of the contact values when they are factored):
/// σ_il^d χ_il = Σ_ab σ_i^a C_ab σ_l^b and R̃_ij = Σ_ab σ_i^a Q_ab σ_j^b,
/// Q = (2/V_d)H − 2C − Σ_a (C_a M) ⊗ c_a e_{k_a} (spec §10.2: R̃_ij = (2/V_d) ∂βμ_i^ex/∂n_j
/// − 2σ_ij^d χ_ij − Σ_l n_l σ_il^d ∂χ_il/∂n_j, with ∂βμ_i^ex/∂n_j = Σ_ab σ_i^a H_ab σ_j^b and
/// ∂χ_il/∂n_j = Σ_a (∂χ_il/∂X_a) c_a σ_j^{k_a}). The cancellation of R̃ as φ → 0 then happens
/// once per coefficient instead of once per pair.
#[inline(always)]
fn source_coefficients<const D: usize>(p: &Pairs, moments: [f64; 4]) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    debug_assert_eq!(p.d.get(), D);
    let d = D;
    let poly = p.model.polynomials(moments);
    let h = p.model.scaled_moment_hessian(moments, 2.0 / p.c.v_d); // (2/V_d)H
    let c = pair_polynomial(d, &poly.chi);
    let mut q: [[f64; 4]; 4] = std::array::from_fn(|a| std::array::from_fn(|b| h[a][b] - 2.0 * c[a][b]));
    for (f, &(w, k)) in poly.dchi_dx.iter().zip(&poly.weight) {
        let cm_a = times::<D>(&pair_polynomial(d, f), &moments);
        for (q_a, cm) in q.iter_mut().zip(cm_a) {
            q_a[k] -= w * cm;
        }
    }
    (c, q)
}

/// Row i of R̃_ij = R_ij/n_j = (2/V_d) ∂βμ_i^ex/∂n_j − 2σ_ij^d χ_ij − Σ_l n_l σ_il^d ∂χ_il/∂n_j
/// (spec §10.2) into `row`, for s = S known at compile time (S = 0: any s). With the rank-2 form
/// ∂χ_il/∂n_j = Σ_a F_a,il w_a,j of the built-in models the last sum is Σ_a w_a,j Σ_l n_l σ_il^d F_a,il.
#[inline(always)]
fn reduced_source_row<const S: usize>(p: &Pairs, dmu: &[f64], i: usize, row: &mut [f64]) {
    let s = sized::<S>(p.s);
    let c = 2.0 / p.c.v_d;
    let (n, row) = (&p.n[..s], &mut row[..s]);
    let range = i * s..(i + 1) * s;
    let (sd_i, chi_i, dmu_i) = (&p.sigma_d[range.clone()], &p.chi[range.clone()], &dmu[range.clone()]);
    match p.contact.moment_factors() {
        Some(f) => {
            let (b0, b1) = chi_moment_sums(n, sd_i, [&f.dchi_dx[0][range.clone()], &f.dchi_dx[1][range]]);
            let (w0, w1) = (&f.weight[0][..s], &f.weight[1][..s]);
            for j in 0..s {
                row[j] = c * dmu_i[j] - 2.0 * sd_i[j] * chi_i[j] - (w0[j] * b0 + w1[j] * b1);
            }
        }
        None => {
            for j in 0..s {
                let d = p.contact.dchi_row(j, i);
                let chi_term: f64 = (0..s).map(|l| n[l] * sd_i[l] * d[l]).sum();
                row[j] = c * dmu_i[j] - 2.0 * sd_i[j] * chi_i[j] - chi_term;
            }
        }
    }
}

/// b_a = Σ_l n_l σ_il^d F_a,il (a = 0, 1) for row i (`sd_i` = σ_il^d, `f` = the rows F_a,il of the
/// rank-2 form of ∂χ), the part of the ∂χ sum of R̃_ij (spec §10.2) that does not depend on j.
#[inline(always)]
fn chi_moment_sums(n: &[f64], sd_i: &[f64], f: [&[f64]; 2]) -> (f64, f64) {
    let (f0, f1) = (&f[0][..n.len()], &f[1][..n.len()]);
    let (mut b0, mut b1) = (-0.0, -0.0); // sums from −0 (the first addition folds away)
    for l in 0..n.len() {
        let k = n[l] * sd_i[l];
        b0 += k * f0[l];
        b1 += k * f1[l];
    }
    (b0, b1)
}

/// Row i of R̃_ij (spec §10.2, as [`reduced_source_row`]) for a built-in contact model in d = D
/// dimensions, from its moment Hessian scaled by 2/V_d, `h` = (2/V_d)H
/// ([`ContactModel::scaled_moment_hessian`]), and the rank-2 form of ∂χ whose weights w_a,j have the
/// exponents k_a = (K0, K1), for s = S known at compile time (S = 0: any s). With ∂βμ_i^ex/∂n_j = Σ_b w_b σ_j^b
/// ([`ContactModel::chemical_potential_coefficients`]) and w_a,j = c_a σ_j^{k_a}, the two sums that
/// do not involve the pair (i, j) are one polynomial of degree D in σ_j:
///
/// R̃_ij = P_i(σ_j) − 2σ_ij^d χ_ij, P_i(x) = Σ_b v_b x^b, v_b = (2/V_d) w_b − Σ_a b_a c_a δ_{b,k_a},
/// b_a = Σ_l n_l σ_il^d F_a,il ((2/V_d) w_b = Σ_a σ_i^a ((2/V_d)H)_ab, the factor in the Hessian)
///
/// (Horner; only the s − 1 rows i ≠ r of the Laplacian system are evaluated, no s × s Jacobian).
#[inline(always)]
fn moment_source_row<const S: usize, const D: usize, const K0: usize, const K1: usize>(
    p: &Pairs,
    h: &[[f64; 4]; 4],
    f: MomentFactors<'_>,
    i: usize,
    row: &mut [f64],
) {
    let s = sized::<S>(p.s);
    let (n, sigma, row) = (&p.n[..s], &p.diameter[..s], &mut row[..s]);
    let range = i * s..(i + 1) * s;
    let (sd_i, chi_i) = (&p.sigma_d[range.clone()], &p.chi[range.clone()]);
    let (b0, b1) = chi_moment_sums(n, sd_i, [&f.dchi_dx[0][range.clone()], &f.dchi_dx[1][range]]);
    let mut v = ContactModel::chemical_potential_coefficients::<D>(h, sigma[i]);
    debug_assert_eq!(f.monomial.map(|(_, k)| k), [K0, K1]);
    let [(c0, _), (c1, _)] = f.monomial;
    v[K0] -= b0 * c0;
    v[K1] -= b1 * c1;
    for j in 0..s {
        let x = sigma[j];
        let poly = (0..D).rev().fold(v[D], |acc, b| acc * x + v[b]);
        row[j] = poly - 2.0 * sd_i[j] * chi_i[j];
    }
}

/// R̃_ij of spec §10.2 (allocating; the consistency check Σ_i n_i R̃_ij = 0 is a test of the model).
pub fn reduced_source(p: &Pairs) -> Mat {
    let mut dmu = vec![0.0; p.s * p.s];
    p.model.chemical_potential_jacobian_into(&p.diameter, &p.n, &mut dmu);
    let mut out = Mat::zeros(p.s, p.s);
    for i in 0..p.s {
        reduced_source_row::<0>(p, &dmu, i, out.row_mut(i));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dimension::Dimension;
    use crate::mixture::{Mixture, Restitution, Species};

    /// Diameters and density proportions of the test states (the first s of each are used).
    const SIGMA_ALL: [f64; 8] = [1.0, 1.7, 2.3, 0.8, 1.2, 3.1, 0.6, 1.05];
    const X_ALL: [f64; 8] = [0.05, 0.03, 0.01, 0.08, 0.02, 0.004, 0.1, 0.3];

    /// The pair tables of species with diameters `sigma` and masses σ², α = 0.9.
    fn test_pairs(d: Dimension, sigma: &[f64]) -> crate::pair::Pairs {
        let species = sigma.iter().map(|&x| Species { name: "A".into(), mass: x * x, diameter: x }).collect();
        let mix = Mixture::new(d, species, &Restitution::Uniform(0.9), None).unwrap();
        crate::pair::Pairs::for_mixture(&mix)
    }

    /// Number densities in the proportions of [`X_ALL`] at total volume fraction `phi`, with the
    /// middle species emptied when `empty` (and s > 1).
    fn test_densities(d: Dimension, sigma: &[f64], phi: f64, empty: bool) -> Vec<f64> {
        let s = sigma.len();
        let di = d.get() as i32;
        let phi0: f64 = d.ball_volume_factor() * X_ALL[..s].iter().zip(sigma).map(|(x, y)| x * y.powi(di)).sum::<f64>();
        let mut n: Vec<f64> = X_ALL[..s].iter().map(|x| x * phi / phi0).collect();
        if empty && s > 1 {
            n[s / 2] = 0.0;
        }
        n
    }

    /// The gauge-free part of the solution, a_i^(j) − a_l^(j), at `[(j*s + i)*s + l]`.
    fn differences(nu: &Nonuniform) -> Vec<f64> {
        let s = nu.s;
        let mut out = vec![0.0; s * s * s];
        for j in 0..s {
            for i in 0..s {
                for l in 0..s {
                    out[(j * s + i) * s + l] = nu.a[i * s + j] - nu.a[l * s + j];
                }
            }
        }
        out
    }

    /// The monomial coefficients of R̃_ij reproduce the per-pair sources of spec §10.2, and the
    /// low-rank (Woodbury) solution of the I_ijℓ system equals the factorised Laplacian's, for
    /// both models, s = 2…8, dilute and dense states, wide, nearly equal and equal diameters, and a
    /// species of zero density. Both lose ~ε/φ to the cancellation in R̃_ij as φ → 0 (against
    /// 50-digit references the low-rank route was the more accurate: 1e-12 against 1e-11 at
    /// φ = 1e-4), hence the tolerance.
    #[test]
    fn low_rank_route_matches_factorised_laplacian() {
        for d in [Dimension::Two, Dimension::Three] {
            for s in 2..=8 {
                for spread in [1.0, 1e-3, 0.0] {
                    let sigma: Vec<f64> = SIGMA_ALL[..s].iter().map(|x| 1.0 + spread * (x - 1.0)).collect();
                    let mut p = test_pairs(d, &sigma);
                    for (phi, zero) in [(1e-4, false), (0.05, false), (0.3, true), (0.6, false)] {
                        p.update(&test_densities(d, &sigma, phi, zero), 1.0);
                        // The monomial form of R̃_ij against the per-pair formula of spec §10.2, on the
                        // scale of the terms that cancel in it (R̃ = O(φ²) as φ → 0).
                        let moments = moments_sized::<0>(&p.diameter, &p.n);
                        let (_, q) = match d {
                            Dimension::Three => source_coefficients::<3>(&p, moments),
                            Dimension::Two => source_coefficients::<2>(&p, moments),
                        };
                        let direct = reduced_source(&p);
                        let scale = (0..s * s).fold(0.0f64, |m, ij| m.max(2.0 * p.sigma_d[ij] * p.chi[ij]));
                        for i in 0..s {
                            for j in 0..s {
                                let (x, y) = (sigma[i], sigma[j]);
                                let v: f64 = (0..4)
                                    .flat_map(|a| (0..4).map(move |b| (a, b)))
                                    .map(|(a, b)| x.powi(a as i32) * q[a][b] * y.powi(b as i32))
                                    .sum();
                                let tol = 1e-14 * scale;
                                assert!(
                                    (v - direct[(i, j)]).abs() <= tol,
                                    "d={} s={s} φ={phi}: R̃ {v} vs {}",
                                    d.get(),
                                    direct[(i, j)]
                                );
                            }
                        }
                        let mut nu = Nonuniform::new(s);
                        nu.solve_laplacian::<0>(&p, p.most_abundant()).unwrap();
                        let reference = differences(&nu);
                        nu.solve_low_rank::<0>(&p).unwrap();
                        nu.potentials_from_u::<0>(&p);
                        let fast = differences(&nu);
                        // The scale of G_ilj: its ∂ln χ part, or the differences themselves.
                        let dchi = |k: usize| p.contact.dchi((k / s) % s, k % s, k / (s * s));
                        let dlnchi = (0..s * s * s).map(|k| dchi(k) / p.chi[k % (s * s)]);
                        let big = reference.iter().copied().chain(dlnchi).fold(0.0f64, |m, x| m.max(x.abs()));
                        for (a, b) in fast.iter().zip(&reference) {
                            assert!(
                                (a - b).abs() <= (1e-13 + 2e-15 / phi) * big,
                                "d={} s={s} spread={spread} φ={phi}: {a} vs {b} (scale {big})",
                                d.get()
                            );
                        }
                    }
                }
            }
        }
    }

    /// The factored gradient sums (s ≥ 4: with the table a_i^(j) below `POLYNOMIAL_FROM`, as cubics
    /// in σ_j from it) and the tabulated ones of the s ≤ 3 route equal the sums over the G table of
    /// the general route (∂χ/∂n by dual numbers), for both models, s = 1…8, dilute and dense
    /// states and a species of zero density. The sources R̃_ij of both routes lose ~ε/φ to their
    /// cancellation as φ → 0 (see the test above), hence the tolerance (at φ = 1e-3 the
    /// largest deviation is 1.05e-12 of the scale).
    #[test]
    fn factored_gradient_sums_match_the_table() {
        for d in [Dimension::Two, Dimension::Three] {
            for s in 1..=8 {
                let sigma = &SIGMA_ALL[..s];
                let mut p = test_pairs(d, sigma);
                for (phi, zero) in [(1e-3, false), (0.3, true), (0.6, false)] {
                    let n = test_densities(d, sigma, phi, zero);
                    p.update(&n, 1.0);
                    let mut fast = Nonuniform::new(s);
                    fast.update(&p).unwrap();
                    assert_eq!(fast.factored, s >= LOW_RANK_FROM);
                    let mut general = p.clone();
                    match d {
                        Dimension::Three => general.contact.update_dual(&crate::contact::Bmcsl, sigma, &n),
                        Dimension::Two => general.contact.update_dual(&crate::contact::JenkinsMancini, sigma, &n),
                    }
                    let mut table = Nonuniform::new(s);
                    table.update(&general).unwrap();
                    assert!(!table.factored);
                    for i in 0..s {
                        let c_i: Vec<f64> = (0..s).map(|l| 1.0 + 0.3 * l as f64 - 0.2 * i as f64).collect();
                        let (mut a, mut b) = (vec![0.0; s], vec![0.0; s]);
                        fast.add_gradient_sums::<0>(i, &c_i, &mut a);
                        table.add_gradient_sums::<0>(i, &c_i, &mut b);
                        let scale: f64 = (0..s)
                            .flat_map(|j| (0..s).map(move |l| (j, l)))
                            .map(|(j, l)| (c_i[l] * table.gradient_row(j, i).unwrap()[l]).abs())
                            .fold(0.0, f64::max);
                        for (x, y) in a.iter().zip(&b) {
                            assert!(
                                (x - y).abs() <= (1e-12 + 1e-15 / phi) * scale,
                                "d={} s={s} φ={phi} i={i}: {x} vs {y} (scale {scale})",
                                d.get()
                            );
                        }
                    }
                }
            }
        }
    }
}
