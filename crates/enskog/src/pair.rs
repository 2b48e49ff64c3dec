//! Pair quantities of one state (spec §1): everything the collision integrals need, computed once
//! per state into reusable buffers.

use crate::contact::{ContactModel, ContactValues};
use crate::dimension::{Angular, Dimension};
use crate::hcs::CoolingTables;
use crate::linalg::sized;
use crate::mixture::{Mixture, State};

/// Species-pair quantities that do not depend on the partial temperatures.
///
/// Index convention: `x[i * s + j]` is the quantity of the pair (i, j). The mechanical fields (m, σ,
/// α, μ, ε) are fixed by the mixture; n, T and χ are refreshed per state by [`Pairs::update`].
#[derive(Debug, Clone)]
pub struct Pairs {
    /// Number of species s.
    pub s: usize,
    /// Dimension d.
    pub d: Dimension,
    /// Angular constants of d.
    pub c: Angular,
    /// The contact-value model.
    pub model: ContactModel,
    /// Temperature T.
    pub temperature: f64,
    /// m_i.
    pub m: Vec<f64>,
    /// σ_i.
    pub diameter: Vec<f64>,
    /// n_i.
    pub n: Vec<f64>,
    /// σ_ij = (σ_i + σ_j)/2.
    pub sigma: Vec<f64>,
    /// σ_ij^(d−1).
    pub sigma_dm1: Vec<f64>,
    /// σ_ij^d.
    pub sigma_d: Vec<f64>,
    /// μ_ij = m_i/(m_i + m_j).
    pub mu: Vec<f64>,
    /// α_ij.
    pub alpha: Vec<f64>,
    /// ε_ij = μ_ji(1 + α_ij) (spec §1; ε_ij ≠ ε_ji).
    pub eps: Vec<f64>,
    /// χ_ij and ∂χ_ij/∂n_k.
    pub contact: ContactValues,
    /// χ_ij (copy of `contact` for the hot loops).
    pub chi: Vec<f64>,
}

impl Pairs {
    /// Buffers for a mixture; call [`Pairs::update`] before use.
    pub fn for_mixture(mixture: &Mixture) -> Self {
        let s = mixture.len();
        let d = mixture.dimension();
        let mut p = Self {
            s,
            d,
            c: d.angular(),
            model: mixture.contact_model(),
            temperature: 0.0,
            m: mixture.species().iter().map(|x| x.mass).collect(),
            diameter: mixture.species().iter().map(|x| x.diameter).collect(),
            n: vec![0.0; s],
            sigma: vec![0.0; s * s],
            sigma_dm1: vec![0.0; s * s],
            sigma_d: vec![0.0; s * s],
            mu: vec![0.0; s * s],
            alpha: (0..s * s).map(|ij| mixture.restitution(ij / s, ij % s)).collect(),
            eps: vec![0.0; s * s],
            contact: ContactValues::new(s),
            chi: vec![0.0; s * s],
        };
        p.set_mechanics(None);
        p
    }

    /// The pair table of one validated state (allocating convenience).
    pub fn new(mixture: &Mixture, state: &State) -> Self {
        let mut p = Self::for_mixture(mixture);
        p.update(state.number_density(), state.temperature());
        p
    }

    /// Refreshes the per-state fields: n_i, T and χ_ij with its derivatives.
    pub fn update(&mut self, n: &[f64], temperature: f64) {
        crate::with_size!(self.s, S => self.update_sized::<S>(n, temperature))
    }

    /// [`Pairs::update`] for s = S known at compile time (S = 0: any s).
    fn update_sized<const S: usize>(&mut self, n: &[f64], temperature: f64) {
        let s = sized::<S>(self.s);
        self.n[..s].copy_from_slice(&n[..s]);
        self.update_loaded_sized::<S>(temperature);
    }

    /// [`Pairs::update`] at the n_i already in `self.n` (loaded there by a batch), for s = S known
    /// at compile time (S = 0: any s).
    #[inline(always)]
    pub(crate) fn update_loaded_sized<const S: usize>(&mut self, temperature: f64) {
        let s = sized::<S>(self.s);
        self.temperature = temperature;
        self.contact.update_sized::<S>(self.model, &self.diameter, &self.n);
        self.chi[..s * s].copy_from_slice(&self.contact.chi_values()[..s * s]);
    }

    /// Recomputes the pair quantities from the current m_i and σ_i (and α_ij, if given row-major;
    /// symmetric, as validated), for batches with per-state species properties ([`Pairs::set_diameters`] and
    /// [`Pairs::set_masses`] in one pass).
    pub fn set_mechanics(&mut self, alpha: Option<&[f64]>) {
        if let Some(a) = alpha {
            self.alpha.copy_from_slice(a);
        }
        crate::with_size!(self.s, S => self.set_mechanics_sized::<S, true, true>())
    }

    /// Recomputes σ_ij, σ_ij^(d−1) and σ_ij^d from the current σ_i (when only the diameters vary).
    pub fn set_diameters(&mut self) {
        crate::with_size!(self.s, S => self.set_mechanics_sized::<S, true, false>())
    }

    /// Recomputes μ_ij and ε_ij from the current m_i (and α_ij, if given row-major), when only the
    /// masses and/or the restitution vary.
    pub fn set_masses(&mut self, alpha: Option<&[f64]>) {
        if let Some(a) = alpha {
            self.alpha.copy_from_slice(a);
        }
        crate::with_size!(self.s, S => self.set_mechanics_sized::<S, false, true>())
    }

    /// From σ_i (if `DIAMETERS`): σ_ij, σ_ij^(d−1), σ_ij^d; from m_i and α_ij (if `MASSES`):
    /// μ_ij and ε_ij = μ_ji(1 + α_ij); for s = S known at compile time (S = 0: any s).
    ///
    /// One pass over the unordered pairs j ≤ i, writing (i, j) and (j, i): σ_ij and its powers are
    /// symmetric, and with the α_ij = α_ji of a validated state and M = m_i + m_j of the pair,
    /// μ_ij = m_i/M, μ_ji = m_j/M (each correctly rounded, μ_ii = 1/2 exactly),
    /// ε_ij = μ_ji(1 + α_ij), ε_ji = μ_ij(1 + α_ij).
    pub(crate) fn set_mechanics_sized<const S: usize, const DIAMETERS: bool, const MASSES: bool>(&mut self) {
        let s = sized::<S>(self.s);
        let ss = s * s;
        let (m, diameter) = (&self.m[..s], &self.diameter[..s]);
        let (sigma, sigma_dm1, sigma_d) = (&mut self.sigma[..ss], &mut self.sigma_dm1[..ss], &mut self.sigma_d[..ss]);
        let (mu, alpha, eps) = (&mut self.mu[..ss], &self.alpha[..ss], &mut self.eps[..ss]);
        let three = self.d == Dimension::Three;
        for i in 0..s {
            for j in 0..=i {
                let (ij, ji) = (i * s + j, j * s + i);
                if DIAMETERS {
                    let x = 0.5 * (diameter[i] + diameter[j]);
                    let (x_dm1, x_d) = if three { (x * x, x * x * x) } else { (x, x * x) };
                    (sigma[ij], sigma_dm1[ij], sigma_d[ij]) = (x, x_dm1, x_d);
                    (sigma[ji], sigma_dm1[ji], sigma_d[ji]) = (x, x_dm1, x_d);
                }
                if MASSES {
                    let m_pair = m[i] + m[j];
                    let (mu_ij, mu_ji, a) = (m[i] / m_pair, m[j] / m_pair, 1.0 + alpha[ij]);
                    (mu[ij], eps[ij]) = (mu_ij, mu_ji * a);
                    (mu[ji], eps[ji]) = (mu_ji, mu_ij * a);
                }
            }
        }
    }

    /// Sets α_ij (and ε_ij) from a row-major matrix.
    pub fn set_restitution(&mut self, alpha: &[f64]) {
        self.alpha.copy_from_slice(alpha);
        self.update_eps();
    }

    /// ε_ij = μ_ji(1 + α_ij) from the current μ and α.
    fn update_eps(&mut self) {
        let s = self.s;
        for ij in 0..s * s {
            self.eps[ij] = self.mu[(ij % s) * s + ij / s] * (1.0 + self.alpha[ij]);
        }
    }

    /// Flat index of the pair (i, j).
    #[inline]
    pub fn ij(&self, i: usize, j: usize) -> usize {
        i * self.s + j
    }

    /// Reduced mass m_i m_j/(m_i + m_j).
    #[inline]
    pub fn reduced_mass(&self, i: usize, j: usize) -> f64 {
        self.m[i] * self.mu[self.ij(j, i)]
    }

    /// Total number density n.
    pub fn n_total(&self) -> f64 {
        self.n.iter().sum()
    }

    /// Mass density ρ = Σ m_i n_i.
    pub fn rho(&self) -> f64 {
        self.m.iter().zip(&self.n).map(|(m, n)| m * n).sum()
    }

    /// True when every α_ij = 1.
    pub fn is_elastic(&self) -> bool {
        self.alpha.iter().all(|&a| a == 1.0)
    }

    /// The species of largest n_i (the reference of the HCS equations and of I_ijℓ).
    pub fn most_abundant(&self) -> usize {
        first_max(self.n.iter().copied())
    }

    /// The species of largest mass density (whose equation the mass-flux constraint replaces).
    pub fn heaviest_component(&self) -> usize {
        first_max(self.m.iter().zip(&self.n).map(|(m, n)| m * n))
    }
}

/// The index of the first strictly largest value (0 if none is larger than the first): the rule of
/// [`Pairs::most_abundant`] and [`Pairs::heaviest_component`], for every caller that needs it over
/// a table cut to its compile-time length (always inlined, so that the comparisons unroll).
#[inline(always)]
pub(crate) fn first_max(mut values: impl Iterator<Item = f64>) -> usize {
    let mut best = (0, values.next().unwrap_or(0.0));
    for (i, v) in values.enumerate() {
        if v > best.1 {
            best = (i + 1, v);
        }
    }
    best.0
}

/// Pair quantities that depend on the partial temperatures T_i (spec §1).
#[derive(Debug, Clone)]
pub struct Thermal {
    /// T_i.
    pub t_i: Vec<f64>,
    /// s_i = T_i/m_i.
    pub s_i: Vec<f64>,
    /// t_ij = s_j/s_i.
    pub t: Vec<f64>,
    /// w_ij = √(2(s_i + s_j)), the thermal speed of the relative velocity.
    pub w: Vec<f64>,
    /// The pair sums of ζ⁽⁰⁾ and its density derivatives at these temperatures, filled by the HCS
    /// solver ([`crate::hcs::HcsSolver::solve`]) and read by [`crate::hcs::HcsDerivatives`].
    pub cooling: CoolingTables,
    /// For s = 2: the Newton slope M = ∂(ζ_o − ζ_r)/∂ln T_o at these temperatures (r the most
    /// abundant species, o the other), left by the HCS solver from its last evaluation and read by
    /// [`crate::hcs::HcsDerivatives`]; NaN until then.
    pub slope: f64,
    /// For s > 2: the Newton matrix M_ab = ∂(ζ_k − ζ_r)/∂ln T_l at these temperatures, row-major
    /// (s − 1) × (s − 1), in the solver's cyclic order from r: row a is species k = (r + a + 1) mod s,
    /// column b species l = (r + b + 1) mod s; left by the HCS solver from the Jacobian of its last
    /// evaluation (rescaled by homogeneity) and read by [`crate::hcs::HcsDerivatives`].
    pub newton: Vec<f64>,
    /// The reference species r of the HCS equations ([`Pairs::most_abundant`]), left by the HCS
    /// solver for [`crate::hcs::HcsDerivatives`].
    pub reference: usize,
}

impl Thermal {
    /// Buffers for s species.
    pub fn with_species(s: usize) -> Self {
        Self {
            t_i: vec![0.0; s],
            s_i: vec![0.0; s],
            t: vec![0.0; s * s],
            w: vec![0.0; s * s],
            cooling: CoolingTables::new(s),
            slope: f64::NAN,
            newton: vec![f64::NAN; (s.max(2) - 1).pow(2)],
            reference: 0,
        }
    }

    /// Recomputes the pair variables at partial temperatures `t_i`.
    pub fn update(&mut self, pairs: &Pairs, t_i: &[f64]) {
        crate::with_size!(pairs.s, S => self.update_sized::<S>(pairs, t_i))
    }

    /// [`Thermal::update`] for s = S known at compile time (S = 0: any s): t_ij = s_j (1/s_i) (one
    /// division per species; t_ii = 1 exactly), and w_ij = w_ji over unordered pairs (one square root
    /// per pair; w_ii = √(4 s_i) = 2√s_i, exactly).
    #[inline(always)]
    pub(crate) fn update_sized<const S: usize>(&mut self, pairs: &Pairs, t_i: &[f64]) {
        let s = sized::<S>(pairs.s);
        let (m, t_in) = (&pairs.m[..s], &t_i[..s]);
        let (ti, si) = (&mut self.t_i[..s], &mut self.s_i[..s]);
        for i in 0..s {
            ti[i] = t_in[i];
            si[i] = t_in[i] / m[i];
        }
        let (t, w) = (&mut self.t[..s * s], &mut self.w[..s * s]);
        for i in 0..s {
            let s_i = si[i];
            let u_i = 1.0 / s_i;
            for (t_ij, s_j) in t[i * s..(i + 1) * s].iter_mut().zip(si.iter()) {
                *t_ij = s_j * u_i;
            }
            t[i * s + i] = 1.0;
            w[i * s + i] = 2.0 * s_i.sqrt();
            for j in i + 1..s {
                let w_ij = (2.0 * (s_i + si[j])).sqrt();
                (w[i * s + j], w[j * s + i]) = (w_ij, w_ij);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mixture::{Restitution, Species};

    /// [`Pairs::set_diameters`] + [`Pairs::set_masses`] equal [`Pairs::set_mechanics`] and the
    /// tables of [`Pairs::for_mixture`] bit for bit.
    #[test]
    fn partial_mechanics_updates_match_full_tables() {
        let alpha = vec![vec![0.9, 0.7, 0.8], vec![0.7, 0.6, 0.95], vec![0.8, 0.95, 1.0]];
        let species = [(1.0, 1.0), (2.7, 1.6), (0.4, 0.7)]
            .map(|(mass, diameter)| Species { name: "A".into(), mass, diameter })
            .to_vec();
        let mix = Mixture::new(Dimension::Three, species, &Restitution::Matrix(alpha.clone()), None).unwrap();
        let reference = Pairs::for_mixture(&mix);
        let mut p = Pairs::for_mixture(
            &Mixture::new(
                Dimension::Three,
                (0..3).map(|_| Species { name: "B".into(), mass: 1.0, diameter: 1.0 }).collect(),
                &Restitution::Uniform(0.5),
                None,
            )
            .unwrap(),
        );
        p.m.copy_from_slice(&reference.m);
        p.diameter.copy_from_slice(&reference.diameter);
        let mut q = p.clone();
        p.set_diameters();
        p.set_masses(Some(&alpha.concat()));
        q.set_mechanics(Some(&alpha.concat()));
        for t in [&p, &q] {
            assert_eq!(t.sigma, reference.sigma);
            assert_eq!(t.sigma_dm1, reference.sigma_dm1);
            assert_eq!(t.sigma_d, reference.sigma_d);
            assert_eq!(t.mu, reference.mu);
            assert_eq!(t.eps, reference.eps);
        }
    }
}
