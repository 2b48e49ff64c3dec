//! The whole closure at one state, evaluated into reusable buffers: the order of spec §1
//! (contact values → HCS → exact density derivatives → I_ijℓ → p, κ, η, ζ_U → mass flux → heat flux).
//!
//! A [`Workspace`] is built once per mixture (species set) and then evaluates any number of states
//! without allocating; [`crate::evaluate`] wraps it for single states.

use crate::Error;
use crate::hcs::{HcsDerivatives, HcsSolver, SolverOptions};
use crate::mixture::Mixture;
use crate::nonuniform::Nonuniform;
use crate::output::{Reduced, ReferenceScales, Transport};
use crate::pair::{Pairs, Thermal};
use crate::transport::cooling::ZetaU;
use crate::transport::heat::HeatFlux;
use crate::transport::mass::MassFlux;
use crate::transport::momentum::ShearViscosity;

/// Buffers and results of the closure for one mixture.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Pair quantities of the current state.
    pub pairs: Pairs,
    /// Pair variables at the HCS temperatures.
    pub thermal: Thermal,
    /// HCS solver and solution.
    pub hcs: HcsSolver,
    /// ∂T_l/∂n_j, ∂ζ⁽⁰⁾/∂n_j.
    pub derivatives: HcsDerivatives,
    /// I_ijℓ.
    pub nonuniform: Nonuniform,
    /// p.
    pub pressure: f64,
    /// κ.
    pub bulk_viscosity: f64,
    /// η.
    pub shear: ShearViscosity,
    /// ζ_U.
    pub zeta_u: ZetaU,
    /// D^T, D^F, D_ij.
    pub mass: MassFlux,
    /// λ, D_q, L.
    pub heat: HeatFlux,
    /// n_i of the state of [`Workspace::evaluate_loaded`] (a batch loads its states' n_i into the
    /// pair table directly).
    pub density: Vec<f64>,
}

impl Workspace {
    /// Buffers for the species set of `mixture`.
    pub fn new(mixture: &Mixture) -> Self {
        let s = mixture.len();
        Self {
            pairs: Pairs::for_mixture(mixture),
            thermal: Thermal::with_species(s),
            hcs: HcsSolver::new(s),
            derivatives: HcsDerivatives::new(s),
            nonuniform: Nonuniform::new(s),
            pressure: 0.0,
            bulk_viscosity: 0.0,
            shear: ShearViscosity::new(s),
            zeta_u: ZetaU::new(s),
            mass: MassFlux::new(s),
            heat: HeatFlux::new(s),
            density: vec![0.0; s],
        }
    }

    /// Evaluates every output at densities `n` (validated: n_i ≥ 0, not all 0, φ < 1) and
    /// temperature T > 0. `warm_start` are previous temperature ratios γ_i.
    pub fn evaluate(
        &mut self,
        n: &[f64],
        temperature: f64,
        options: &SolverOptions,
        warm_start: Option<&[f64]>,
    ) -> Result<(), Error> {
        self.density.copy_from_slice(n);
        self.evaluate_loaded(temperature, options, warm_start)
    }

    /// [`Workspace::evaluate`] at the densities already in `self.density`.
    pub fn evaluate_loaded(
        &mut self,
        temperature: f64,
        options: &SolverOptions,
        warm_start: Option<&[f64]>,
    ) -> Result<(), Error> {
        self.compute_loaded(temperature, options, warm_start)?;
        self.check_finite()
    }

    /// [`Workspace::evaluate_loaded`] without the finiteness guard.
    fn compute_loaded(
        &mut self,
        temperature: f64,
        options: &SolverOptions,
        warm_start: Option<&[f64]>,
    ) -> Result<(), Error> {
        self.pairs.update(&self.density, temperature);
        self.compute_from_pairs(options, warm_start)
    }

    /// The batch path's evaluation for s = S known at compile time (S = 0: any s), at the n_i that
    /// the batch has loaded into `self.pairs.n` (not `self.density`), without the finiteness guard
    /// (the batch checks the written record instead).
    #[inline(always)]
    pub(crate) fn compute_batch_state<const S: usize>(
        &mut self,
        temperature: f64,
        options: &SolverOptions,
        warm_start: Option<&[f64]>,
    ) -> Result<(), Error> {
        self.pairs.update_loaded_sized::<S>(temperature);
        self.compute_from_pairs_sized::<S>(options, warm_start)
    }

    /// Evaluates every output from the pair table already in `self.pairs` (after
    /// [`Pairs::update`](crate::pair::Pairs::update)), with the finiteness guard. This is the hook
    /// for contact values set by the caller, e.g. a user-supplied [`crate::ContactValue`] model
    /// loaded with [`ContactValues::update_dual`](crate::contact::ContactValues::update_dual): the
    /// modules then use the general O(s³) contractions instead of the built-in models' moment form.
    pub fn evaluate_from_pairs(&mut self, options: &SolverOptions, warm_start: Option<&[f64]>) -> Result<(), Error> {
        self.compute_from_pairs(options, warm_start)?;
        self.check_finite()
    }

    /// [`Workspace::evaluate_from_pairs`] without the finiteness guard.
    fn compute_from_pairs(&mut self, options: &SolverOptions, warm_start: Option<&[f64]>) -> Result<(), Error> {
        crate::with_size!(self.pairs.s, S => self.compute_from_pairs_sized::<S>(options, warm_start))
    }

    /// [`Workspace::compute_from_pairs`] for s = S known at compile time (S = 0: any s): every module
    /// is called through its `_sized::<S>` entry point, so that the caller's size dispatch (one per
    /// state, or per batch) is the only one. Always inlined: a few calls, whose frame would cost more
    /// than its body.
    #[inline(always)]
    fn compute_from_pairs_sized<const S: usize>(
        &mut self,
        options: &SolverOptions,
        warm_start: Option<&[f64]>,
    ) -> Result<(), Error> {
        let (p, th) = (&self.pairs, &mut self.thermal);
        self.hcs.solve_sized::<S>(p, th, options, warm_start)?;
        let th = &self.thermal;
        let zeta0 = self.hcs.hcs.zeta0;
        self.shear.update_with_cooling_sized::<S>(&mut self.zeta_u, p, th, zeta0)?;
        self.bulk_viscosity = self.shear.bulk;
        self.derivatives.update_sized::<S>(p, th, zeta0)?;
        self.nonuniform.update_sized::<S>(p, th.reference)?;
        self.mass.update_sized::<S>(p, th, zeta0, &self.derivatives, &self.nonuniform)?;
        // p = Σ_i p_i (spec §8.2), the partial pressures the mass flux has just evaluated; the same
        // value as transport::momentum::pressure up to rounding.
        self.pressure = self.mass.partial_pressure[..crate::linalg::sized::<S>(p.s)].iter().sum();
        self.heat.update_sized::<S>(p, th, zeta0, &self.mass, &self.derivatives, &self.nonuniform)
    }

    /// Guards against a silent NaN/∞ in any output: one branch-free pass over every output, and only
    /// when it fails a second pass to name the quantity.
    fn check_finite(&self) -> Result<(), Error> {
        match self.outputs().into_iter().find(|(_, v)| !crate::linalg::all_finite(v)) {
            None => Ok(()),
            Some((quantity, _)) => Err(Error::NonFinite { quantity }),
        }
    }

    /// Every output of the last evaluation as (name, values), for the finiteness guard.
    fn outputs(&self) -> [(&'static str, &[f64]); 16] {
        let (m, h, hcs) = (&self.mass, &self.heat, &self.hcs.hcs);
        [
            ("cooling_rate", std::slice::from_ref(&hcs.zeta0)),
            ("pressure", std::slice::from_ref(&self.pressure)),
            ("zeta_u", std::slice::from_ref(&self.zeta_u.value)),
            ("shear_viscosity", std::slice::from_ref(&self.shear.total)),
            ("bulk_viscosity", std::slice::from_ref(&self.bulk_viscosity)),
            ("thermal_conductivity", std::slice::from_ref(&h.conductivity_collisional)),
            ("thermal_conductivity", h.conductivity_partial.as_slice()),
            ("shear_viscosity_partial", self.shear.kinetic_partial.as_slice()),
            ("thermal_diffusion", m.thermal_diffusion.as_slice()),
            ("mutual_diffusion", m.mutual_diffusion.as_slice()),
            ("force_mobility", m.force_mobility.as_slice()),
            ("dufour", h.dufour_kinetic.as_slice()),
            ("dufour", h.dufour_collisional.as_slice()),
            ("thermal_mobility", h.mobility_kinetic.as_slice()),
            ("thermal_mobility", h.mobility_collisional.as_slice()),
            ("temperature_ratios", hcs.gamma.as_slice()),
        ]
    }

    /// Writes the last result into a batch record laid out by [`crate::batch::Layout`] (the order of
    /// [`crate::batch::Quantity::ALL`]).
    pub fn write_record(&self, record: &mut [f64]) {
        crate::with_size!(self.pairs.s, S => self.write_record_sized::<S>(record));
    }

    /// [`Workspace::write_record`] for s = S known at compile time (S = 0: any s), then whether every
    /// value written is finite (the batch path's finiteness guard, over the record's compile-time
    /// length for s ≤ 5).
    #[inline(always)]
    pub(crate) fn write_record_finite<const S: usize>(&self, record: &mut [f64]) -> bool {
        let len = self.write_record_sized::<S>(record);
        crate::linalg::all_finite(&record[..len])
    }

    /// [`Workspace::write_record`] with compile-time lengths for s = S (0: any s), so that the
    /// copies are inline moves rather than `memcpy` calls.
    /// Returns the record length 6 + 2s + 4s².
    fn write_record_sized<const S: usize>(&self, record: &mut [f64]) -> usize {
        let s = crate::linalg::sized::<S>(self.pairs.s);
        let (m, h, hcs) = (&self.mass, &self.heat, &self.hcs.hcs);
        let scalars = [hcs.zeta0, self.pressure, self.zeta_u.value, self.shear.total, self.bulk_viscosity];
        let len = 6 + 2 * s + 4 * s * s;
        // The record's length checked once: every append below is then within it.
        let mut out = Record(&mut record[..len]);
        out.put(&hcs.gamma[..s]);
        out.put(&scalars);
        out.put(&m.thermal_diffusion.as_slice()[..s]);
        out.put(&m.mutual_diffusion.as_slice()[..s * s]);
        out.put(&m.force_mobility.as_slice()[..s * s]);
        out.put(&[h.conductivity_sized::<S>()]);
        out.put_sum(&h.dufour_kinetic.as_slice()[..s * s], &h.dufour_collisional.as_slice()[..s * s]);
        out.put_sum(&h.mobility_kinetic.as_slice()[..s * s], &h.mobility_collisional.as_slice()[..s * s]);
        len
    }

    /// The reference scales of the reduced forms (output.rs).
    pub fn scales(&self, mixture: &Mixture) -> ReferenceScales {
        let p = &self.pairs;
        let d = mixture.dimension();
        let s = p.s as f64;
        let (t, n) = (p.temperature, p.n_total());
        let m_bar = p.m.iter().sum::<f64>() / s;
        let sigma_bar = p.diameter.iter().sum::<f64>() / s;
        let eta0 = d.eta0(m_bar, sigma_bar, t);
        ReferenceScales {
            mass: m_bar,
            diameter: sigma_bar,
            eta0,
            nu0: n * t / eta0,
            lambda0: d.lambda0(m_bar, sigma_bar, t),
            v0: (2.0 * t / m_bar).sqrt(),
            diffusion0: d.f() / (4.0 * d.b()) * (t / m_bar).sqrt() / (n * sigma_bar.powi(d.get() as i32 - 1)),
        }
    }

    /// The full result of the last evaluation (allocating).
    pub fn transport(&self, mixture: &Mixture) -> Transport {
        let p = &self.pairs;
        let (t, n) = (p.temperature, p.n_total());
        let scales = self.scales(mixture);
        let (m, h, hcs) = (&self.mass, &self.heat, &self.hcs.hcs);
        // Vectors and matrices as reported, an exact zero as +0 (x + 0 turns −0 into +0 and leaves
        // every other value as it is; the sign of a zero, e.g. of a tracer's coefficients, is not
        // physical), as in `Mat::to_rows`.
        let column =
            |x: &crate::linalg::Mat, f: f64| -> Vec<f64> { (0..x.rows()).map(|i| x[(i, 0)] * f + 0.0).collect() };
        let sum_rows = |a: &crate::linalg::Mat, b: &crate::linalg::Mat, f: f64| -> Vec<Vec<f64>> {
            (0..a.rows()).map(|i| (0..a.cols()).map(|j| (a[(i, j)] + b[(i, j)]) * f + 0.0).collect()).collect()
        };
        let volume_fraction: Vec<f64> = (0..p.s).map(|i| mixture.volume_fraction(i, p.n[i])).collect();
        let total_volume_fraction: f64 = volume_fraction.iter().sum();
        let mut warnings = Vec::new();
        let limit = crate::mixture::enskog_validity_limit(mixture.dimension());
        if total_volume_fraction > limit {
            warnings.push(format!(
                "total volume fraction {total_volume_fraction:.4} exceeds {limit}, beyond which the revised Enskog theory is untested (fluid-solid transition)"
            ));
        }
        let lambda = h.conductivity();
        let reduced = Reduced {
            pressure: self.pressure / (n * t),
            cooling_rate: hcs.zeta0 / scales.nu0,
            zeta_u: self.zeta_u.value,
            shear_viscosity: self.shear.total / scales.eta0,
            shear_viscosity_kinetic: self.shear.kinetic / scales.eta0,
            bulk_viscosity: self.bulk_viscosity / scales.eta0,
            thermal_diffusion: column(&m.thermal_diffusion, 1.0 / scales.diffusion0),
            mutual_diffusion: m.mutual_diffusion.to_rows(1.0 / (n * scales.diffusion0)),
            force_mobility: m.force_mobility.to_rows(scales.nu0 / n),
            thermal_conductivity: lambda / scales.lambda0,
            thermal_conductivity_kinetic: h.conductivity_partial.sum() / scales.lambda0,
            dufour: sum_rows(&h.dufour_kinetic, &h.dufour_collisional, t / scales.lambda0),
            thermal_mobility: sum_rows(&h.mobility_kinetic, &h.mobility_collisional, 1.0 / scales.lambda0),
            scales,
        };
        Transport {
            status: "ok",
            dimension: mixture.dimension().get(),
            species: mixture.species().iter().map(|x| x.name.clone()).collect(),
            number_density: p.n.clone(),
            volume_fraction,
            total_volume_fraction,
            temperature: t,
            contact_values: p.contact.rows(),
            temperature_ratios: hcs.gamma.clone(),
            cooling_rate: hcs.zeta0,
            pressure: self.pressure,
            zeta_u: self.zeta_u.value,
            shear_viscosity: self.shear.total,
            shear_viscosity_kinetic: self.shear.kinetic,
            shear_viscosity_collisional: self.shear.collisional,
            shear_viscosity_partial: column(&self.shear.kinetic_partial, 1.0),
            bulk_viscosity: self.bulk_viscosity,
            thermal_diffusion: column(&m.thermal_diffusion, 1.0),
            mutual_diffusion: m.mutual_diffusion.to_rows(1.0),
            force_mobility: m.force_mobility.to_rows(1.0),
            thermal_conductivity: lambda,
            thermal_conductivity_kinetic: h.conductivity_partial.sum(),
            thermal_conductivity_collisional: h.conductivity_collisional,
            thermal_conductivity_partial: column(&h.conductivity_partial, 1.0),
            dufour: sum_rows(&h.dufour_kinetic, &h.dufour_collisional, 1.0),
            dufour_kinetic: h.dufour_kinetic.to_rows(1.0),
            dufour_collisional: h.dufour_collisional.to_rows(1.0),
            thermal_mobility: sum_rows(&h.mobility_kinetic, &h.mobility_collisional, 1.0),
            thermal_mobility_kinetic: h.mobility_kinetic.to_rows(1.0),
            thermal_mobility_collisional: h.mobility_collisional.to_rows(1.0),
            reduced,
            solver: hcs.report,
            warnings,
        }
    }
}

/// A batch record being filled front to back.
struct Record<'a>(&'a mut [f64]);

impl Record<'_> {
    /// Appends `values`.
    #[inline(always)]
    fn put(&mut self, values: &[f64]) {
        let (head, tail) = std::mem::take(&mut self.0).split_at_mut(values.len());
        head.copy_from_slice(values);
        self.0 = tail;
    }

    /// Appends a + b, element-wise.
    #[inline(always)]
    fn put_sum(&mut self, a: &[f64], b: &[f64]) {
        let (head, tail) = std::mem::take(&mut self.0).split_at_mut(a.len());
        for ((o, x), y) in head.iter_mut().zip(a).zip(b) {
            *o = x + y;
        }
        self.0 = tail;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::Layout;
    use crate::dimension::Dimension;
    use crate::mixture::{Restitution, Species};

    /// The record length that `write_record_sized` returns (and over which the batch path checks
    /// finiteness) is the whole record of [`Layout`], at compile-time and run-time sizes.
    #[test]
    fn record_length_is_the_layout_length() {
        for s in 1..=7 {
            let species = (0..s).map(|k| Species { name: format!("S{k}"), mass: 1.0, diameter: 1.0 }).collect();
            let mixture = Mixture::new(Dimension::Three, species, &Restitution::Uniform(0.9), None).unwrap();
            let ws = Workspace::new(&mixture);
            let len = Layout::new(s).len();
            let mut record = vec![0.0; len];
            assert_eq!(ws.write_record_sized::<0>(&mut record), len);
            let sized = crate::with_size!(s, S => ws.write_record_sized::<S>(&mut record));
            assert_eq!(sized, len);
        }
    }
}
