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
use crate::linalg::{Lu, Mat, sized};
use crate::pair::Pairs;

/// The gradient factors of the non-uniform contact values, with their working arrays:
/// G_ilj = ∂ln χ_il/∂n_j + Ĩ_ilj, Ĩ_ilj = I_ilj/n_j — the bracket (n_j∂ln χ_il/∂n_j + I_ilj) of seed
/// Eqs. (c.6)–(c.8) divided by n_j, so that it stays finite for a zero-density species j. This is
/// the combination every first-order source needs (spec §10.1, §13).
#[derive(Debug, Clone)]
pub struct Nonuniform {
    s: usize,
    /// G_ilj, stored `[(j*s + i)*s + l]` (contiguous in l).
    gradient: Vec<f64>,
    /// ∂βμ_i^ex/∂n_j, row-major.
    pub dmu: Vec<f64>,
    /// a_i^(j) at `[j*s + i]` (contiguous in i, for the table).
    a_by_j: Vec<f64>,
    /// The (s−1) × (s−1) Laplacian with the reference species dropped, and its right-hand sides
    /// R̃_ij (rows i ≠ r), overwritten by the solutions a_i^(j).
    lu: Lu,
    rhs: Mat,
}

impl Nonuniform {
    /// Buffers for s species.
    pub fn new(s: usize) -> Self {
        let m = s.max(2) - 1;
        Self {
            s,
            gradient: vec![0.0; s * s * s],
            dmu: vec![0.0; s * s],
            a_by_j: vec![0.0; s * s],
            lu: Lu::new(m),
            rhs: Mat::zeros(m, s),
        }
    }

    /// G_ilj for fixed j and i: the s values over l.
    #[inline]
    pub fn gradient_row(&self, j: usize, i: usize) -> &[f64] {
        let start = (j * self.s + i) * self.s;
        &self.gradient[start..start + self.s]
    }

    /// Solves the Laplacian system of spec §10.2 for every j at once (one factorisation), then
    /// tabulates G_ilj.
    pub fn update(&mut self, p: &Pairs) -> Result<(), Error> {
        crate::with_size!(p.s, S => self.update_sized::<S>(p))
    }

    /// [`Nonuniform::update`] for s = S known at compile time (S = 0: any s):
    /// G_ilj = (∂χ_il/∂n_j)/χ_il + a_i^(j) − a_l^(j).
    fn update_sized<const S: usize>(&mut self, p: &Pairs) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        if s > 1 {
            self.solve_laplacian::<S>(p)?;
        } else {
            self.a_by_j.fill(0.0);
        }
        let a_by_j = &self.a_by_j[..s * s];
        let chi = &p.chi[..s * s];
        let dchi = &p.contact.dchi_values()[..s * s * s];
        let gradient = &mut self.gradient[..s * s * s];
        for j in 0..s {
            let a_j = &a_by_j[j * s..][..s];
            for i in 0..s {
                let at = (j * s + i) * s;
                let (g, d, c) = (&mut gradient[at..][..s], &dchi[at..][..s], &chi[i * s..][..s]);
                let a_ij = a_j[i];
                for l in 0..s {
                    g[l] = d[l] / c[l] + (a_ij - a_j[l]);
                }
            }
        }
        Ok(())
    }

    /// a_i^(j) of Σ_l W_il (a_i − a_l) = R̃_ij, W_il = n_l σ_il^d χ_il, into `self.a_by_j`. The free
    /// constant is fixed by a_r = 0 for the most abundant species r, whose (dependent) equation is
    /// dropped: the remaining (s−1) × (s−1) system in a_{i≠r} is solved for all j with one
    /// factorisation.
    fn solve_laplacian<const S: usize>(&mut self, p: &Pairs) -> Result<(), Error> {
        let s = sized::<S>(p.s);
        let m = s - 1;
        p.model.chemical_potential_jacobian_sized::<S>(&p.diameter, &p.n, &mut self.dmu);
        let r = p.most_abundant();
        let (n, sigma_d, chi) = (&p.n[..s], &p.sigma_d[..s * s], &p.chi[..s * s]);
        let lap = &mut self.lu.matrix().as_mut_slice()[..m * m];
        let rhs = &mut self.rhs.as_mut_slice()[..m * s];
        // Equation i ≠ r at reduced index i − [i > r] (and the column of a_r dropped).
        let reduced = |i: usize| i - usize::from(i > r);
        for i in (0..s).filter(|&i| i != r) {
            let ii = reduced(i);
            reduced_source_row::<S>(p, &self.dmu, i, &mut rhs[ii * s..(ii + 1) * s]);
            let (sd_i, chi_i) = (&sigma_d[i * s..(i + 1) * s], &chi[i * s..(i + 1) * s]);
            let w = |l: usize| n[l] * sd_i[l] * chi_i[l];
            let row = &mut lap[ii * m..(ii + 1) * m];
            for l in 0..r {
                row[l] = -w(l);
            }
            for l in r + 1..s {
                row[l - 1] = -w(l);
            }
            row[ii] = (0..s).filter(|&l| l != i).fold(0.0, |sum, l| sum + w(l));
        }
        self.lu.factor("I_ijl Laplacian")?;
        self.lu.solve(&mut self.rhs, "I_ijl Laplacian")?;
        let rhs = &self.rhs.as_slice()[..m * s];
        let a_by_j = &mut self.a_by_j[..s * s];
        for j in 0..s {
            a_by_j[j * s + r] = 0.0;
        }
        for i in (0..s).filter(|&i| i != r) {
            let row = &rhs[reduced(i) * s..(reduced(i) + 1) * s];
            for j in 0..s {
                a_by_j[j * s + i] = row[j];
            }
        }
        Ok(())
    }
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
            let (f0, f1) = (&f.dchi_dx[0][range.clone()], &f.dchi_dx[1][range]);
            let (mut b0, mut b1) = (0.0, 0.0);
            for l in 0..s {
                let k = n[l] * sd_i[l];
                b0 += k * f0[l];
                b1 += k * f1[l];
            }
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
