//! Mass flux: thermal diffusion D_i^T, mobility D_ij^F and ordinary diffusion D_ij
//! (seed Eq. 4.6, j_0i = −Σ_j (m_i m_j n_j/ρ) D_ij ∇ln n_j − ρ D_i^T ∇ln T − Σ_j D_ij^F F_j;
//! spec §8–§10), each solved under Σ_i j_0i = 0 (spec §14.1).

use crate::Error;
use crate::contact::MomentFactors;
use crate::hcs::HcsDerivatives;
use crate::linalg::{Lu, Lu2, Mat, reciprocal_pivot, reduced_species, sized};
use crate::nonuniform::Nonuniform;
use crate::pair::{Pairs, Thermal, first_max};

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
    /// K_il = ν_il − ν_ir of the reduced constrained systems for s = 4, 5, (s−1) × (s−1) (see
    /// [`load_reduced_operator`]), and the factorisation buffers of the reduced and the s × s
    /// constrained systems.
    reduced_nu: Mat,
    lu: Lu,
}

/// Per-pair factors of one state, filled by [`pair_pass`] and used by [`diffusion_rhs`] (s × s
/// row-major, pair (i, l) at `i * s + l`): `half_a` = ½A_il/d and `c` = C_il/d + δ_il n_i (A, C of
/// [`diffusion_rhs`]; the δ_il n_i carries the term n_i ∂T_i/∂n_j of the source into the product
/// with ∂T/∂n); per species `w` = ρ/m_j, `z` = (ρ²/m_j) ∂ζ⁽⁰⁾/∂n_j and the mass fractions
/// `x` = ρ_j/ρ (written in [`MassFlux::update`]).
#[derive(Debug, Clone)]
struct PairTables {
    /// `half_a`, `c`, `w`, `z`, `x` one after the other (cut by [`PairTables::split`]).
    buf: Vec<f64>,
}

impl PairTables {
    fn new(s: usize) -> Self {
        Self { buf: vec![0.0; 2 * s * s + 3 * s] }
    }

    /// The tables [`half_a`, `c`, `w`, `z`, `x`] for s = S known at compile time (S = 0: any s),
    /// cut from the one buffer (one length check for all five).
    #[inline(always)]
    fn split<const S: usize>(&mut self, s: usize) -> [&mut [f64]; 5] {
        let s = sized::<S>(s);
        let ss = s * s;
        let (half_a, rest) = self.buf[..2 * ss + 3 * s].split_at_mut(ss);
        let (c, rest) = rest.split_at_mut(ss);
        let (w, rest) = rest.split_at_mut(s);
        let (z, x) = rest.split_at_mut(s);
        [half_a, c, w, z, x]
    }
}

impl MassFlux {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        let m = s.max(2) - 1;
        Self {
            thermal_diffusion: Mat::zeros(s, 1),
            force_mobility: Mat::zeros(s, s),
            mutual_diffusion: Mat::zeros(s, s),
            nu: Mat::zeros(s, s),
            partial_pressure: vec![0.0; s],
            dp: vec![0.0; s],
            tables: PairTables::new(s),
            reduced_nu: Mat::zeros(m, m),
            lu: Lu::new(if s <= COMPILE_TIME_SIZES { m } else { s }),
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
    /// Called directly by `Workspace::compute_from_pairs_sized` (one size dispatch per state); never
    /// inlined, so that each size has one copy.
    #[inline(never)]
    pub(crate) fn update_sized<const S: usize>(
        &mut self,
        p: &Pairs,
        th: &Thermal,
        zeta0: f64,
        der: &HcsDerivatives,
        nonuniform: &Nonuniform,
    ) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        // The pair pass, with the rank-2 form of ∂χ/∂n folded in when the model has one (two
        // inlined copies, so that the branch is resolved outside the pair loop).
        let factors = p.contact.moment_factors();
        // The tables cut once for the whole update.
        let [half_a, c_il, w, z, x] = self.tables.split::<S>(s);
        let (pi, dp, md) = (&mut self.partial_pressure, &mut self.dp, &mut self.mutual_diffusion);
        let tab = [&mut *half_a, &mut *c_il];
        match factors {
            Some(f) => {
                let q = pair_pass::<S>(p, th, der, Some(f), &mut self.nu, pi, dp, tab, md);
                pressure_derivatives::<S>(p, th, Some((f, q)), dp);
            }
            None => {
                pair_pass::<S>(p, th, der, None, &mut self.nu, pi, dp, tab, md);
                pressure_derivatives::<S>(p, th, None, dp);
            }
        }
        let (m, n) = (&p.m[..s], &p.n[..s]);
        // ρ = Σ_i ρ_i (as `Pairs::rho`), the mass fractions x_i = ρ_i/ρ (of every right-hand side)
        // and the species of largest ρ_i (as `Pairs::heaviest_component`), whose equation the
        // constraint Σ_i X_i = 0 replaces, over the s entries.
        for ((x, &mi), &ni) in x.iter_mut().zip(m).zip(n) {
            *x = mi * ni;
        }
        let rho: f64 = x.iter().sum();
        let c = Constraint::new::<S>(first_max(x.iter().copied()), s);
        for x in x.iter_mut() {
            *x /= rho;
        }
        let x = &*x;
        let p_i = &self.partial_pressure[..s];
        let pressure: f64 = p_i.iter().sum();
        // K of the reduced systems: for s ≤ 3 in registers (shared by the three shifts), else in
        // the `reduced_nu` buffer.
        let k = if c.in_place() { c.small_operator(&self.nu) } else { [0.0; 4] };
        if c.reduced && !c.in_place() {
            load_reduced_operator::<S>(&mut self.reduced_nu, &self.nu, c.r);
        }
        let (lu, operator) = (&mut self.lu, if c.reduced { &self.reduced_nu } else { &self.nu });

        // Thermal diffusion, spec §8.2: Σ_j (ν_ij − ζ⁽⁰⁾δ_ij) D_j^T = b_i^T, b_i^T = (p_i − (ρ_i/ρ)p)/ρ.
        let b_t = &mut self.thermal_diffusion.as_mut_slice()[..s];
        for ((b, &pi), &x_i) in b_t.iter_mut().zip(p_i).zip(x) {
            *b = (pi - x_i * pressure) / rho;
        }
        c.compact_rows::<1>(b_t);
        let system = "thermal diffusion (D_i^T)";
        c.solve::<S, 1>(lu, &k, operator, -zeta0, &mut self.thermal_diffusion, system)?;

        // Mobility, spec §9: Σ_l (ν_il + ½ζ⁽⁰⁾δ_il) D_lj^F = −(ρ_i/m_j)(δ_ij − ρ_j/ρ)
        // = (ρ_i/ρ) n_j − δ_ij n_i, for the rows i ≠ r (row r is replaced by the constraint).
        let df = &mut self.force_mobility.as_mut_slice()[..s * s];
        for (i, df_i) in df.chunks_exact_mut(s).enumerate().filter(|&(i, _)| i != c.r) {
            for (v, &nj) in df_i.iter_mut().zip(n) {
                *v = x[i] * nj;
            }
            df_i[i] -= n[i];
        }
        c.compact_rows::<S>(df);
        c.solve::<S, S>(lu, &k, operator, 0.5 * zeta0, &mut self.force_mobility, "mobility (D_ij^F)")?;

        // Ordinary diffusion, spec §10.1, with X_lj = m_l D_lj:
        // Σ_l (ν_il − ½ζ⁽⁰⁾δ_il) X_lj = (ρ²/m_j) ∂ζ⁽⁰⁾/∂n_j D_i^T − (ρ/(d m_j)) M̃_ij, Σ_l X_lj = 0.
        diffusion_rhs::<S>(
            p,
            der,
            &self.dp,
            nonuniform,
            [half_a, c_il, x],
            [w, z],
            self.thermal_diffusion.as_slice(),
            rho,
            c.r,
            &mut self.mutual_diffusion,
        );
        c.compact_rows::<S>(self.mutual_diffusion.as_mut_slice());
        let system = "ordinary diffusion (D_ij)";
        c.solve::<S, S>(lu, &k, operator, -0.5 * zeta0, &mut self.mutual_diffusion, system)?;
        let x = &mut self.mutual_diffusion.as_mut_slice()[..s * s];
        for (x_l, &ml) in x.chunks_exact_mut(s).zip(m) {
            for v in x_l {
                *v /= ml;
            }
        }
        Ok(())
    }
}

/// The species counts that `with_size!` gives a compile-time size (1…5).
const COMPILE_TIME_SIZES: usize = 5;

/// The constraint Σ_i X_i = 0 of the mass-flux systems (spec §14.1), imposed in place of equation r
/// (the species of largest ρ_i, so n_r > 0), and the layout of the right-hand sides it implies.
#[derive(Debug, Clone, Copy)]
struct Constraint {
    r: usize,
    s: usize,
    /// Whether the systems are solved in the reduced (s−1) × (s−1) form of
    /// [`load_reduced_operator`]: for the compile-time sizes s ≤ 5 (at s = 10 the reduced
    /// one-column system measured +1.2k instructions per state, in the run-time-size kernels);
    /// otherwise as s × s systems with equation r replaced by the constraint row.
    reduced: bool,
}

impl Constraint {
    #[inline(always)]
    fn new<const S: usize>(r: usize, s: usize) -> Self {
        debug_assert_eq!(S > 0, s <= COMPILE_TIME_SIZES);
        Self { r, s: sized::<S>(s), reduced: S > 0 }
    }

    /// Whether the reduced systems are solved in registers on the rows of the full layout
    /// (s ≤ 3, see [`Constraint::solve`]), so that no rows move.
    #[inline(always)]
    fn in_place(&self) -> bool {
        self.reduced && self.s <= 3
    }

    /// The species at reduced index ii ([`reduced_species`]: ii itself, except that the last species
    /// s − 1 takes the index of the eliminated r).
    #[inline(always)]
    fn species(&self, ii: usize) -> usize {
        reduced_species(self.s, self.r, ii)
    }

    /// The reduced layout of the right-hand sides has s − 1 rows: row i for each i ≠ r, except
    /// that the last species s − 1 takes the row of the eliminated r (so that going between the
    /// layouts moves one row). This moves right-hand sides written in the full layout (rows
    /// i = 0…s−1, `C` columns, 0: any; row r is not used) into the reduced layout (s ≥ 4; for
    /// s ≤ 3 the solve reads the full layout, [`Constraint::in_place`]).
    #[inline(always)]
    fn compact_rows<const C: usize>(&self, x: &mut [f64]) {
        let (r, s) = (self.r, self.s);
        let cols = sized::<C>(x.len() / s);
        if self.reduced && !self.in_place() && r != s - 1 {
            for j in 0..cols {
                x[r * cols + j] = x[(s - 1) * cols + j];
            }
        }
    }

    /// K of [`load_reduced_operator`] for s ≤ 3 ([`Constraint::in_place`]), row-major
    /// (s−1) × (s−1) in the first entries: K_ab = ν_{o_a o_b} − ν_{o_a r} with o_a the species of
    /// reduced index a ([`Constraint::species`]), straight from ν (no buffer, no index mapping per
    /// entry).
    #[inline(always)]
    fn small_operator(&self, nu: &Mat) -> [f64; 4] {
        let (r, s) = (self.r, self.s);
        let m = s - 1;
        let nu = &nu.as_slice()[..s * s];
        let mut k = [0.0; 4];
        for a in 0..m.min(2) {
            let nu_a = row(nu, self.species(a), s);
            for b in 0..m.min(2) {
                k[a * m + b] = nu_a[self.species(b)] - nu_a[r];
            }
        }
        k
    }

    /// Solves the constrained system with operator ν + shift·I for the `C` columns (0: any) of `b`,
    /// whose rows hold B_i (i ≠ r) in the reduced layout (s ≥ 4) or in the full layout (s ≤ 3),
    /// overwriting them with the full solution X. In the reduced form K of
    /// [`load_reduced_operator`] is `k` for s ≤ 3 ([`Constraint::small_operator`]), else
    /// `operator`; in the full form `operator` is ν.
    /// Reduced: for s = 2 the 1 × 1 system is one multiplication by the reciprocal pivot (through
    /// `Lu` it would cost the run-time dispatch of a 1 × 1 factorisation), for s = 3 the 2 × 2
    /// system by [`Lu2`] in registers, both on the rows i ≠ r of `b` where they stand, for s = 1
    /// the constraint alone gives X = 0; then X_r = −Σ_{i≠r} X_i (summed in the reduced order).
    /// Full: ν + shift·I with row r replaced by ones (and B_r = 0).
    #[inline(always)]
    fn solve<const S: usize, const C: usize>(
        &self,
        lu: &mut Lu,
        k: &[f64; 4],
        operator: &Mat,
        shift: f64,
        b: &mut Mat,
        system: &'static str,
    ) -> Result<(), Error> {
        let (r, s, cols) = (self.r, sized::<S>(self.s), sized::<C>(b.cols()));
        if !self.reduced {
            lu.load_shifted::<S>(operator, shift);
            row_mut(&mut lu.matrix().as_mut_slice()[..s * s], r, s).fill(1.0);
            lu.factor::<S>(system)?;
            b.as_mut_slice()[r * cols..(r + 1) * cols].fill(0.0);
            lu.substitute::<S>(b);
            return Ok(());
        }
        let m = s - 1;
        match s {
            1 => {
                b.fill(0.0);
                return Ok(());
            }
            2 => {
                // The verdict of `Lu::factor` (`reciprocal_pivot`); the solution itself is checked
                // with the outputs (`Lu::substitute`).
                let inv = reciprocal_pivot(k[0] + shift).ok_or(Error::Singular { system })?;
                let x = &mut b.as_mut_slice()[..2 * cols];
                let o = 1 - r;
                for j in 0..cols {
                    let v = x[o * cols + j] * inv;
                    x[o * cols + j] = v;
                    x[r * cols + j] = -v;
                }
                return Ok(());
            }
            3 => {
                // The 2 × 2 reduced systems factorised in registers (`Lu2`: the elimination,
                // verdict and substitution of `Lu::factor`/`Lu::substitute` for n = 2, the same bits).
                let lu = Lu2::factor([k[0] + shift, k[1], k[2], k[3] + shift]).ok_or(Error::Singular { system })?;
                let (o0, o1) = (self.species(0), self.species(1));
                let x = &mut b.as_mut_slice()[..3 * cols];
                for j in 0..cols {
                    let [x0, x1] = lu.solve([x[o0 * cols + j], x[o1 * cols + j]]);
                    (x[o0 * cols + j], x[o1 * cols + j]) = (x0, x1);
                    x[r * cols + j] = -(x0 + x1);
                }
                return Ok(());
            }
            _ => {
                lu.load_shifted_reduced::<S>(operator, shift);
                lu.factor_reduced::<S>(system)?;
                lu.substitute_reduced::<S>(b);
            }
        }
        // Back to the full layout: X_r = −Σ_{i≠r} X_i over the reduced rows, the row of r to row
        // s − 1 (a no-op for r = s − 1), then X_r.
        let x = &mut b.as_mut_slice()[..s * cols];
        for j in 0..cols {
            let sum: f64 = (0..m).map(|ii| x[ii * cols + j]).sum();
            x[m * cols + j] = x[r * cols + j];
            x[r * cols + j] = -sum;
        }
        Ok(())
    }
}

/// The constrained mass-flux operators with the unknown X_r eliminated (spec §14.1): the systems
/// Σ_l (ν_il + shift·δ_il) X_l = B_i (i ≠ r) with Σ_l X_l = 0 (which replaces equation r) are,
/// substituting X_r = −Σ_{l≠r} X_l, the (s−1) × (s−1) systems
/// Σ_{l≠r} (K_il + shift·δ_il) X_l = B_i (i, l ≠ r), K_il = ν_il − ν_ir,
/// one K for all three shifts (−ζ⁽⁰⁾, ½ζ⁽⁰⁾, −½ζ⁽⁰⁾). The operators ν + shift·I have column sums
/// shift (Σ_i ν_ij = 0), so the equations imply the constraint when shift ≠ 0 and are singular at
/// ζ⁽⁰⁾ = 0; the constrained (and so the reduced) system is equivalent and regular for every α
/// (given Σ_i B_i = 0). Loads K into `k` (row-major (s−1) × (s−1), rows and columns in the reduced
/// layout of [`Constraint::compact_rows`]).
#[inline(always)]
fn load_reduced_operator<const S: usize>(k: &mut Mat, nu: &Mat, r: usize) {
    let s = sized::<S>(nu.rows());
    let m = s - 1;
    if m == 0 {
        return; // s = 1: the constraint alone (see `Constraint::solve`)
    }
    // Reduced index ii ↔ species ii, except that s − 1 takes the index of r.
    let species = |ii: usize| reduced_species(s, r, ii);
    let (nu, k) = (&nu.as_slice()[..s * s], &mut k.as_mut_slice()[..m * m]);
    for (ii, k_i) in k.chunks_exact_mut(m).enumerate() {
        let nu_i = row(nu, species(ii), s);
        let nu_ir = nu_i[r];
        for (ll, x) in k_i.iter_mut().enumerate() {
            *x = nu_i[species(ll)] - nu_ir;
        }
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

/// out += a x for rows of length s (a separate function so that `out` is known not to alias `x`).
#[inline(always)]
fn axpy<const S: usize>(out: &mut [f64], a: f64, x: &[f64]) {
    let s = sized::<S>(x.len());
    for (o, &v) in out[..s].iter_mut().zip(&x[..s]) {
        *o += a * v;
    }
}

/// out += Σ_l c_l x_l over the rows x_l (length s) of the row-major s × s `x`, two rows per pass
/// over `out`.
#[inline(always)]
fn add_combination<const S: usize>(out: &mut [f64], c: &[f64], x: &[f64]) {
    let s = sized::<S>(c.len());
    let out = &mut out[..s];
    let (c2, x2) = (c[..s].chunks_exact(2), x[..s * s].chunks_exact(2 * s));
    if let (&[c_l], Some(x_l)) = (c2.remainder(), x2.remainder().get(..s)) {
        axpy::<S>(out, c_l, x_l);
    }
    for (c, x) in c2.zip(x2) {
        let (x0, x1) = x.split_at(s);
        for ((o, &a), &b) in out.iter_mut().zip(x0).zip(x1) {
            *o += c[0] * a + c[1] * b;
        }
    }
}

/// One pass over the ordered pairs (i, l): the collision matrix, the partial pressures, the tables
/// of [`PairTables`], the local part of the diffusion source (into `source`, see [`diffusion_rhs`]),
/// the T-derivative part of ∂p/∂n_j (into `dp`, see [`pressure_derivatives`]) and, given the rank-2
/// form ∂χ_il/∂n_j = Σ_c F_c,il w_c,j, the weights Q_c = Σ_il q_il F_c,il (returned). With
/// g_il = (1+α_il)σ_il^dχ_il and ε_il = μ_li(1+α_il) (α is symmetric): μ_li g_il = ε_il σ_il^dχ_il,
/// μ_il g_il = ε_li σ_il^dχ_il.
///
/// Mass-flux collision matrix, spec §8.1:
/// ν_ij = (2B/d)[δ_ij Σ_k n_kχ_ikσ_ik^(d−1)μ_ki(1+α_ik)w_ik − n_iχ_ijσ_ij^(d−1)μ_ij(1+α_ij)w_ij].
/// Its column sums vanish, Σ_i ν_ij = 0 (χ, σ, α and w are symmetric: the k = i term of the
/// diagonal sum of column j is the term i of its off-diagonal entries), so for the compile-time
/// sizes (s ≤ 5; a run-time s keeps the direct form, which vectorises with the row) the diagonal is
/// evaluated as ν_jj = −Σ_{i≠j} ν_ij = (2B/d) Σ_{i≠j} n_iχ_ijσ_ij^(d−1)μ_ij(1+α_ij)w_ij, a sum of
/// non-negative terms (the direct form cancels its k = j term against the off-diagonal formula at
/// i = j).
///
/// Partial pressures p_i = n_iT_i + 𝓑₂ Σ_j n_in_jχ_ijσ_ij^d μ_ij(1+α_ij) T_j = n_iT_i + Σ_j (C_ij/d) T_j
/// (Σ_i p_i = p; spec §8.2).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_pass<const S: usize>(
    p: &Pairs,
    th: &Thermal,
    der: &HcsDerivatives,
    factors: Option<MomentFactors<'_>>,
    nu: &mut Mat,
    pi: &mut [f64],
    dp: &mut [f64],
    tab: [&mut [f64]; 2],
    source: &mut Mat,
) -> [f64; 2] {
    let s = sized::<S>(p.s);
    let ss = s * s;
    let (n, t_i) = (&p.n[..s], &th.t_i[..s]);
    let (chi, eps) = (&p.chi[..ss], &p.eps[..ss]);
    let (sigma_d, sigma_dm1, w) = (&p.sigma_d[..ss], &p.sigma_dm1[..ss], &th.w[..ss]);
    let dt = &der.dt.as_slice()[..ss];
    let nu = &mut nu.as_mut_slice()[..ss];
    let source = &mut source.as_mut_slice()[..ss];
    let (pi, dp) = (&mut pi[..s], &mut dp[..s]);
    let [half_a, c_il] = tab;
    let (half_a, c_il) = (&mut half_a[..ss], &mut c_il[..ss]);
    let f = factors.map(|f| [&f.dchi_dx[0][..ss], &f.dchi_dx[1][..ss]]);
    let c_nu = 2.0 * p.c.b / p.c.d;
    let b2 = p.c.b2;
    // Sums from −0, the exact identity of IEEE addition (the first addition folds away).
    dp.fill(-0.0);
    let mut q = [-0.0; 2];
    // ½n_l once per species for the compile-time sizes, so that ½A_il/d = (A_il/(d n_l))·(½n_l)
    // is one product per pair (the same bits as ½·(A_il/(d n_l))·n_l: the factor ½ is exact).
    let mut half_n = [0.0; COMPILE_TIME_SIZES];
    if S > 0 {
        for (h, &nl) in half_n.iter_mut().zip(n) {
            *h = 0.5 * nl;
        }
    }
    for i in 0..s {
        let (chi_i, eps_i) = (row(chi, i, s), row(eps, i, s));
        let (sd_i, sdm1_i, w_i) = (row(sigma_d, i, s), row(sigma_dm1, i, s), row(w, i, s));
        let nu_i = row_mut(nu, i, s);
        let (ha_i, c_i, src_i) = (row_mut(half_a, i, s), row_mut(c_il, i, s), row_mut(source, i, s));
        let (ni, ti) = (n[i], t_i[i]);
        let (niti, b2ni, cni) = (ni * ti, b2 * ni, c_nu * ni);
        // h_i = Σ_l μ_li g_il n_l.
        let (mut diag, mut hi, mut pc, mut q0, mut q1) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let f_i = f.map(|[f0, f1]| [row(f0, i, s), row(f1, i, s)]);
        for l in 0..s {
            let (nl, tl) = (n[l], t_i[l]);
            let (e_il, e_li) = (eps_i[l], eps[l * s + i]);
            if S == 0 {
                // The direct diagonal for a run-time s (see below).
                let gv = chi_i[l] * sdm1_i[l] * w_i[l];
                diag += nl * e_il * gv;
                nu_i[l] = -cni * e_li * gv;
            } else if l != i {
                nu_i[l] = -cni * e_li * (chi_i[l] * sdm1_i[l] * w_i[l]);
            }
            let es = e_il * sd_i[l];
            let g_li = es * chi_i[l];
            let g_il = e_li * sd_i[l] * chi_i[l];
            let (u, bg) = (niti * g_li, b2ni * g_il);
            let v = bg * tl;
            let a_over_n = b2 * u + v;
            src_i[l] = a_over_n;
            ha_i[l] = a_over_n * if S > 0 { half_n[l] } else { 0.5 * nl };
            c_i[l] = bg * nl;
            pc += v * nl;
            hi += g_li * nl;
            // Σ_a μ_la g_al n_aT_a (the δ_bj term of ∂p/∂n_j).
            dp[l] += u;
            if let Some([f0_i, f1_i]) = f_i {
                // q_il/(n_iT_i) = μ_li(1+α_il)σ_il^d n_l.
                let k = es * nl;
                q0 += k * f0_i[l];
                q1 += k * f1_i[l];
            }
        }
        // The diagonal: from the column sums below for the compile-time sizes; for a run-time s
        // the direct form, whose accumulator vectorises with the row (the column sums measured
        // +0.3k instructions at s = 10).
        if S == 0 {
            nu_i[i] += c_nu * diag;
        } else {
            nu_i[i] = 0.0;
        }
        pi[i] = niti + pc;
        c_i[i] += ni;
        src_i[i] += ti;
        q[0] += niti * q0;
        q[1] += niti * q1;
        // T_i h_i (the δ_aj term) and n_i h_i ∂T_i/∂n_j, over the contiguous row i of ∂T/∂n.
        dp[i] += ti * hi;
        axpy::<S>(dp, ni * hi, row(dt, i, s));
    }
    // ν_jj = −Σ_{i≠j} ν_ij (the column sums of ν vanish; every −ν_ij ≥ 0), over the whole column
    // with the zero left on the diagonal (a filtered sum measured +0.1k at s = 5).
    for j in (0..s).filter(|_| S > 0) {
        let diagonal = (0..s).fold(0.0, |d, i| d - nu[i * s + j]);
        nu[j * s + j] = diagonal;
    }
    q
}

/// Density derivatives of the pressure at constant T (spec §3.3):
/// ∂p/∂n_j = T + 𝓑₂ Σ_ab μ_ba(1+α_ab)σ_ab^d [∂χ_ab/∂n_j n_an_bT_a + χ_ab(δ_aj n_bT_a + n_aδ_bj T_a +
/// n_an_b ∂T_a/∂n_j)] = T + 𝓑₂ [Σ_ab q_ab ∂χ_ab/∂n_j + T_j h_j + Σ_a μ_ja g_aj n_aT_a +
/// Σ_a n_a h_a ∂T_a/∂n_j], with q_ab = μ_ba(1+α_ab)σ_ab^d n_aT_an_b, h_a = Σ_b μ_ba g_ab n_b and
/// g_ab = (1+α_ab)σ_ab^dχ_ab.
///
/// `out` holds on entry the last three terms (from [`pair_pass`]). With the rank-2 form
/// ∂χ_ab/∂n_j = Σ_c F_c,ab w_c,j the first sum is Σ_c Q_c w_c,j, Q_c = Σ_ab q_ab F_c,ab (O(s²);
/// `moments` = the factors with Q from [`pair_pass`]); otherwise it is summed over the table (O(s³)).
#[inline(always)]
fn pressure_derivatives<const S: usize>(
    p: &Pairs,
    th: &Thermal,
    moments: Option<(MomentFactors<'_>, [f64; 2])>,
    out: &mut [f64],
) {
    let s = sized::<S>(p.s);
    let out = &mut out[..s];
    let (t, b2) = (p.temperature, p.c.b2);
    match moments {
        Some((f, [q0, q1])) => {
            let (w0, w1) = (&f.weight[0][..s], &f.weight[1][..s]);
            for j in 0..s {
                out[j] = t + b2 * (out[j] + q0 * w0[j] + q1 * w1[j]);
            }
        }
        None => {
            let (n, t_i) = (&p.n[..s], &th.t_i[..s]);
            let (eps, sigma_d) = (&p.eps[..s * s], &p.sigma_d[..s * s]);
            for (j, o) in out.iter_mut().enumerate() {
                let mut sum = 0.0;
                for a in 0..s {
                    let (e_a, sd_a, dchi_a) = (row(eps, a, s), row(sigma_d, a, s), p.contact.dchi_row(j, a));
                    let q_a: f64 = (0..s).map(|b| e_a[b] * sd_a[b] * n[b] * dchi_a[b]).sum();
                    sum += n[a] * t_i[a] * q_a;
                }
                *o = t + b2 * (*o + sum);
            }
        }
    }
}

/// The right-hand side of the ordinary-diffusion equations, spec §10.1:
/// B_ij = (ρ²/m_j) ∂ζ⁽⁰⁾/∂n_j D_i^T − (ρ/(d m_j)) M̃_ij, with the source M̃_ij = M_ij/n_j (divided by
/// n_j so that it is finite for a zero-density species j):
/// M̃_ij = −d ∂(n_iT_i)/∂n_j + d (ρ_i/ρ) ∂p/∂n_j
///        − Σ_l { A_il [δ_jl/n_j + ½(∂ln χ_il/∂n_j + Ĩ_ilj)] + ∂T_l/∂n_j C_il }
/// (the bracket ∂ln χ_il/∂n_j + Ĩ_ilj is G_ilj of [`Nonuniform`]),
/// A_il = d𝓑₂ n_in_l(1+α_il)σ_il^dχ_il(μ_li T_i + μ_il T_l), C_il = d𝓑₂ n_in_l μ_il(1+α_il)σ_il^dχ_il,
/// so that −M̃_ij/d = δ_ijT_i + n_i ∂T_i/∂n_j − (ρ_i/ρ)∂p/∂n_j + A_ij/(d n_j) + Σ_l (½A_il G_ilj
/// + C_il ∂T_l/∂n_j)/d.
///
/// On entry `out` holds the local part δ_ijT_i + A_ij/(d n_j) (from [`pair_pass`]); n_i ∂T_i/∂n_j
/// enters the product with ∂T/∂n through the diagonal of `tab.c`. Only the rows i ≠ r are
/// evaluated (r: the species whose equation the constraint replaces, [`Constraint`]; row r keeps
/// what it holds, which no solve reads).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn diffusion_rhs<const S: usize>(
    p: &Pairs,
    der: &HcsDerivatives,
    dp: &[f64],
    nonuniform: &Nonuniform,
    tab: [&[f64]; 3],
    tab_j: [&mut [f64]; 2],
    thermal_diffusion: &[f64],
    rho: f64,
    r: usize,
    out: &mut Mat,
) {
    let s = sized::<S>(p.s);
    let ss = s * s;
    let m = &p.m[..s];
    let (dp, dzeta0, d_t) = (&dp[..s], &der.dzeta0[..s], &thermal_diffusion[..s]);
    let dt = &der.dt.as_slice()[..ss];
    let [half_a, c_il, x] = tab;
    let (half_a, c_il, x) = (&half_a[..ss], &c_il[..ss], &x[..s]);
    let [w, z] = tab_j;
    let (w, z) = (&mut w[..s], &mut z[..s]);
    let out = &mut out.as_mut_slice()[..ss];
    // ρ/m_j and (ρ²/m_j) ∂ζ⁽⁰⁾/∂n_j.
    for j in 0..s {
        w[j] = rho / m[j];
        z[j] = rho * w[j] * dzeta0[j];
    }
    // Row r is skipped: its equation is replaced by the constraint, so no solve reads it.
    for i in (0..s).filter(|&i| i != r) {
        let out_i = row_mut(out, i, s);
        // Σ_l (C_il/d + δ_il n_i) ∂T_l/∂n_j over contiguous rows of ∂T/∂n.
        add_combination::<S>(out_i, row(c_il, i, s), dt);
        // + Σ_l ½A_il G_ilj/d (O(s²) per row for the built-in contact models, see [`Nonuniform`]).
        nonuniform.add_gradient_sums::<S>(i, row(half_a, i, s), out_i);
        // B_ij from −M̃_ij/d.
        let (x_i, d_ti) = (x[i], d_t[i]);
        for j in 0..s {
            out_i[j] = z[j] * d_ti + w[j] * (out_i[j] - x_i * dp[j]);
        }
    }
}
