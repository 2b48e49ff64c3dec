//! Batch evaluation for CFD-scale use: structure-of-arrays inputs, outputs into caller-owned
//! memory, a status per state, no allocation per state (one [`Workspace`] per thread), rayon
//! parallelism, results bit-for-bit independent of the thread count and equal to [`crate::evaluate`].

use crate::closure::Workspace;
use crate::error::{Error, InputError};
use crate::hcs::SolverOptions;
use crate::linalg::sized;
use crate::mixture::Mixture;
use crate::pair::Pairs;
use rayon::prelude::*;
use serde::Serialize;

/// Per-state status code (stable values, also used by the C ABI).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Every output was computed.
    Ok = 0,
    /// The homogeneous-cooling-state equations were not solved to tolerance.
    NotConverged = 1,
    /// The state is outside the domain of the theory (see the error for the field and value).
    InvalidInput = 2,
    /// A Sonine system was singular.
    Singular = 3,
    /// An output was not finite.
    NonFinite = 4,
    /// Not evaluated (initial value).
    #[default]
    Pending = -1,
}

impl From<&Error> for Status {
    fn from(e: &Error) -> Self {
        match e {
            Error::InvalidInput(_) => Self::InvalidInput,
            Error::NotConverged(_) => Self::NotConverged,
            Error::Singular { .. } => Self::Singular,
            Error::NonFinite { .. } => Self::NonFinite,
        }
    }
}

/// A read-only view of a (state, species) array with explicit strides: a C row-major `[N][s]` array
/// has strides (s, 1); a Fortran column-major `(cell, species)` array with leading dimension `ld`
/// has strides (1, ld), so it passes without a copy.
#[derive(Debug, Clone, Copy)]
pub struct Strided<'a> {
    data: &'a [f64],
    state_stride: usize,
    species_stride: usize,
}

impl<'a> Strided<'a> {
    /// A view of `states × species` values; checks that every index is inside `data`.
    pub fn new(
        data: &'a [f64],
        states: usize,
        species: usize,
        state_stride: usize,
        species_stride: usize,
    ) -> Result<Self, BatchError> {
        let last = if states == 0 || species == 0 {
            0
        } else {
            (states - 1) * state_stride + (species - 1) * species_stride + 1
        };
        if data.len() < last {
            return Err(BatchError::Shape(format!(
                "array of {} values is too short for {states} states × {species} species with strides ({state_stride}, {species_stride})",
                data.len()
            )));
        }
        Ok(Self { data, state_stride, species_stride })
    }

    /// A C row-major `[states][species]` array.
    pub fn row_major(data: &'a [f64], states: usize, species: usize) -> Result<Self, BatchError> {
        Self::new(data, states, species, species, 1)
    }

    #[inline]
    fn get(&self, state: usize, species: usize) -> f64 {
        self.data[state * self.state_stride + species * self.species_stride]
    }

    /// The values of state k for the species 0 … `out.len()` − 1 into `out`: for a species stride of
    /// 1 (row-major) one range check and a block copy, otherwise one checked load per value.
    #[inline(always)]
    fn load(&self, k: usize, out: &mut [f64]) {
        if self.species_stride == 1 {
            let base = k * self.state_stride;
            out.copy_from_slice(&self.data[base..base + out.len()]);
        } else {
            for (i, x) in out.iter_mut().enumerate() {
                *x = self.get(k, i);
            }
        }
    }
}

/// How the densities of a batch are given.
#[derive(Debug, Clone, Copy)]
pub enum Densities<'a> {
    /// n_i per state.
    Number(Strided<'a>),
    /// φ_i per state.
    VolumeFraction(Strided<'a>),
}

/// The inputs of a batch: the species set is the mixture's; densities and temperature per state;
/// optionally masses, diameters and restitution per state.
#[derive(Debug, Clone, Copy)]
pub struct BatchInput<'a> {
    /// Densities per state and species.
    pub densities: Densities<'a>,
    /// T per state.
    pub temperature: &'a [f64],
    /// m_i per state (else the mixture's).
    pub mass: Option<Strided<'a>>,
    /// σ_i per state (else the mixture's).
    pub diameter: Option<Strided<'a>>,
    /// α_ij per state, `[state][i][j]` row-major, s² values per state (else the mixture's).
    pub restitution: Option<&'a [f64]>,
}

/// One output quantity of the per-state record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// γ_i = T_i/T (s).
    TemperatureRatios,
    /// ζ⁽⁰⁾ (1).
    CoolingRate,
    /// p (1).
    Pressure,
    /// ζ_U (1).
    ZetaU,
    /// η (1).
    ShearViscosity,
    /// κ (1).
    BulkViscosity,
    /// D_i^T (s).
    ThermalDiffusion,
    /// D_ij (s², row-major).
    MutualDiffusion,
    /// D_ij^F (s², row-major).
    ForceMobility,
    /// λ (1).
    ThermalConductivity,
    /// D_q,ij (s², row-major).
    Dufour,
    /// L_ij (s², row-major).
    ThermalMobility,
}

impl Quantity {
    /// Every quantity, in record order.
    pub const ALL: [Quantity; 12] = [
        Self::TemperatureRatios,
        Self::CoolingRate,
        Self::Pressure,
        Self::ZetaU,
        Self::ShearViscosity,
        Self::BulkViscosity,
        Self::ThermalDiffusion,
        Self::MutualDiffusion,
        Self::ForceMobility,
        Self::ThermalConductivity,
        Self::Dufour,
        Self::ThermalMobility,
    ];

    /// The key of the quantity in `enskog eval --json`.
    pub fn key(self) -> &'static str {
        match self {
            Self::TemperatureRatios => "temperature_ratios",
            Self::CoolingRate => "cooling_rate",
            Self::Pressure => "pressure",
            Self::ZetaU => "zeta_u",
            Self::ShearViscosity => "shear_viscosity",
            Self::BulkViscosity => "bulk_viscosity",
            Self::ThermalDiffusion => "thermal_diffusion",
            Self::MutualDiffusion => "mutual_diffusion",
            Self::ForceMobility => "force_mobility",
            Self::ThermalConductivity => "thermal_conductivity",
            Self::Dufour => "dufour",
            Self::ThermalMobility => "thermal_mobility",
        }
    }

    pub(crate) fn len(self, s: usize) -> usize {
        match self {
            Self::TemperatureRatios | Self::ThermalDiffusion => s,
            Self::MutualDiffusion | Self::ForceMobility | Self::Dufour | Self::ThermalMobility => s * s,
            _ => 1,
        }
    }
}

/// Where each quantity sits in a state's record of [`Layout::len`] values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    s: usize,
}

impl Layout {
    /// The layout for s species.
    pub fn new(s: usize) -> Self {
        Self { s }
    }

    /// Values per state: the lengths of [`Quantity::ALL`] added up, 6 + 2s + 4s².
    pub fn len(&self) -> usize {
        Quantity::ALL.iter().map(|q| q.len(self.s)).sum()
    }

    /// Always false (a record holds at least the scalars).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// (offset, length) of a quantity within the record.
    pub fn span(&self, q: Quantity) -> (usize, usize) {
        let mut offset = 0;
        for &p in &Quantity::ALL {
            if p == q {
                return (offset, p.len(self.s));
            }
            offset += p.len(self.s);
        }
        unreachable!("every quantity is in Quantity::ALL")
    }
}

/// Options of a batch evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct BatchOptions {
    /// HCS solver options.
    pub solver: SolverOptions,
    /// Worker threads (`None`: rayon's global pool, i.e. all cores).
    pub threads: Option<usize>,
}

/// A problem with the batch as a whole (array shapes), as opposed to a bad state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BatchError {
    /// An array has the wrong length.
    #[error("batch shape: {0}")]
    Shape(String),
    /// The worker pool could not be created.
    #[error("thread pool: {0}")]
    Threads(String),
}

/// The failed states of a batch, with their errors (allocated only for failures).
#[derive(Debug, Clone, Default)]
pub struct BatchReport {
    /// (state index, error) for each state whose status is not `Ok`.
    pub failures: Vec<(usize, Error)>,
}

/// Evaluates every state of a batch. `values` receives N records of [`Layout::len`] values (a failed
/// state's record is filled with NaN and its status says why); `warm_start`, if given, holds N × s
/// temperature ratios used as initial guesses and overwritten with the solutions.
pub fn evaluate_batch(
    mixture: &Mixture,
    input: &BatchInput<'_>,
    values: &mut [f64],
    status: &mut [Status],
    warm_start: Option<&mut [f64]>,
    options: &BatchOptions,
) -> Result<BatchReport, BatchError> {
    let s = mixture.len();
    let n = input.temperature.len();
    let layout = Layout::new(s);
    let rec = layout.len();
    check_len("values", values.len(), n * rec)?;
    check_len("status", status.len(), n)?;
    if let Some(a) = input.restitution {
        check_len("restitution", a.len(), n * s * s)?;
    }
    let strided = [
        Some(match input.densities {
            Densities::Number(v) | Densities::VolumeFraction(v) => v,
        }),
        input.mass,
        input.diameter,
    ];
    for v in strided.into_iter().flatten() {
        Strided::new(v.data, n, s, v.state_stride, v.species_stride)?;
    }
    if let Some(w) = warm_start.as_deref() {
        check_len("warm_start", w.len(), n * s)?;
    }
    let warm = warm_start;
    let batch = Batch { mixture, input, options };
    let failures = match options.threads {
        Some(1) => {
            // One thread: no pool at all, one workspace, one size dispatch for the whole batch.
            let mut ws = Workspace::new(mixture);
            crate::with_size!(s, S => batch.states::<S>(&mut ws, values, status, warm))
        }
        Some(t) => pool(t)?.install(|| parallel(&batch, values, status, warm)),
        None => parallel(&batch, values, status, warm),
    };
    Ok(BatchReport { failures })
}

/// What every state of a batch shares: the mixture, the inputs and the options.
struct Batch<'a> {
    mixture: &'a Mixture,
    input: &'a BatchInput<'a>,
    options: &'a BatchOptions,
}

/// The states of a batch in parallel on the current rayon pool, one workspace per rayon job.
fn parallel(
    batch: &Batch<'_>,
    values: &mut [f64],
    status: &mut [Status],
    warm: Option<&mut [f64]>,
) -> Vec<(usize, Error)> {
    let mixture = batch.mixture;
    let (s, rec) = (mixture.len(), Layout::new(mixture.len()).len());
    let work = values.par_chunks_mut(rec).zip(status.par_iter_mut()).enumerate();
    match warm {
        Some(w) => work
            .zip(w.par_chunks_mut(s))
            .map_init(|| Workspace::new(mixture), |ws, ((k, (r, st)), w)| batch.one_state(ws, k, r, st, Some(w)))
            .flatten()
            .collect(),
        None => work
            .map_init(|| Workspace::new(mixture), |ws, (k, (r, st))| batch.one_state(ws, k, r, st, None))
            .flatten()
            .collect(),
    }
}

/// A rayon pool of `threads` workers, created once per thread count and reused.
fn pool(threads: usize) -> Result<std::sync::Arc<rayon::ThreadPool>, BatchError> {
    use std::collections::HashMap;
    use std::sync::{Arc, Mutex, OnceLock};
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let mut pools = POOLS.get_or_init(Default::default).lock().unwrap_or_else(|e| e.into_inner());
    if let Some(p) = pools.get(&threads) {
        return Ok(p.clone());
    }
    let p = Arc::new(
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| BatchError::Threads(e.to_string()))?,
    );
    pools.insert(threads, p.clone());
    Ok(p)
}

fn check_len(name: &str, got: usize, expected: usize) -> Result<(), BatchError> {
    if got == expected {
        Ok(())
    } else {
        Err(BatchError::Shape(format!("{name} has {got} values, expected {expected}")))
    }
}

impl Batch<'_> {
    /// Every state in turn on one workspace, for s = S known at compile time (S = 0: any s).
    fn states<const S: usize>(
        &self,
        ws: &mut Workspace,
        values: &mut [f64],
        status: &mut [Status],
        warm: Option<&mut [f64]>,
    ) -> Vec<(usize, Error)> {
        // The record length at compile time for S > 0 (values holds N whole records, checked by
        // evaluate_batch, so the exact chunks are all of them).
        let s = sized::<S>(self.mixture.len());
        let rec = Layout::new(s).len();
        let mut failures = Vec::new();
        let mut warm_chunks = warm.map(|w| w.chunks_mut(s));
        for (k, (r, st)) in values.chunks_exact_mut(rec).zip(status.iter_mut()).enumerate() {
            let w = warm_chunks.as_mut().and_then(|c| c.next());
            if let Err(e) = self.one_state_sized::<S>(ws, k, r, st, w) {
                failures.push((k, e));
            }
        }
        failures
    }

    /// Evaluates state k into its record; returns (k, its error) if it failed.
    fn one_state(
        &self,
        ws: &mut Workspace,
        k: usize,
        record: &mut [f64],
        status: &mut Status,
        warm: Option<&mut [f64]>,
    ) -> Option<(usize, Error)> {
        crate::with_size!(self.mixture.len(), S => self.one_state_sized::<S>(ws, k, record, status, warm))
            .err()
            .map(|e| (k, e))
    }

    /// [`Batch::one_state`] for s = S known at compile time (S = 0: any s); returns the error of a
    /// failed state (its record NaN and its status set).
    fn one_state_sized<const S: usize>(
        &self,
        ws: &mut Workspace,
        k: usize,
        record: &mut [f64],
        status: &mut Status,
        warm: Option<&mut [f64]>,
    ) -> Result<(), Error> {
        let result = load_state_sized::<S>(ws, self.mixture, self.input, k).and_then(|t| {
            // The HCS solver itself ignores a warm start that is not positive and finite.
            ws.compute_batch_state::<S>(t, &self.options.solver, warm.as_deref())?;
            if ws.write_record_finite::<S>(record) { Ok(()) } else { Err(non_finite(record, self.mixture.len())) }
        });
        match result {
            Ok(()) => {
                if let Some(w) = warm {
                    w.copy_from_slice(&ws.hcs.hcs.gamma);
                }
                *status = Status::Ok;
                Ok(())
            }
            Err(e) => {
                record.fill(f64::NAN);
                *status = Status::from(&e);
                Err(e)
            }
        }
    }
}

/// The error of a record that is not finite everywhere (see [`Workspace::write_record_finite`]): names
/// the first non-finite quantity.
fn non_finite(record: &[f64], s: usize) -> Error {
    let layout = Layout::new(s);
    let bad = Quantity::ALL.into_iter().find(|&q| {
        let (o, len) = layout.span(q);
        !crate::linalg::all_finite(&record[o..o + len])
    });
    Error::NonFinite { quantity: bad.map_or("record", Quantity::key) }
}

/// Validates state k and loads its mechanics and densities into the workspace's pair table (no
/// allocation unless the state is invalid), for s = S known at compile time (S = 0: any s).
/// Returns T.
///
/// Every input is loaded and the domain conditions are folded into one flag without branching; only
/// when the flag is false does [`state_error`] go over the loaded values again, in the order of the
/// single-state checks, to name the first bad field.
#[inline(always)]
fn load_state_sized<const S: usize>(
    ws: &mut Workspace,
    mixture: &Mixture,
    input: &BatchInput<'_>,
    k: usize,
) -> Result<f64, Error> {
    let t = input.temperature[k];
    let mut ok = is_positive(t);
    if per_state_mechanics(input) {
        ok &= load_mechanics::<S>(&mut ws.pairs, mixture, input, k);
    }
    let phi = load_densities::<S>(&mut ws.pairs, mixture, input, k, &mut ok);
    if ok {
        return Ok(t);
    }
    state_error(ws, input, k, t, phi).map(|()| t)
}

/// Whether the batch gives masses, diameters or restitution per state.
fn per_state_mechanics(input: &BatchInput<'_>) -> bool {
    input.mass.is_some() || input.diameter.is_some() || input.restitution.is_some()
}

/// x > 0 and finite. As unsigned integers, the bits of the positive finite f64 are exactly
/// 1 ..= `f64::MAX.to_bits()` (sign clear, not ±0, exponent not all ones: no ∞, no NaN), so one
/// comparison after subtracting 1 (+0 wraps to u64::MAX).
#[inline(always)]
fn is_positive(x: f64) -> bool {
    x.to_bits().wrapping_sub(1) < f64::MAX.to_bits()
}

/// x ≥ 0 and finite: x + 0 maps −0 to +0 and leaves every other x as it is, and the bits of the
/// non-negative finite f64 are 0 ..= `f64::MAX.to_bits()`.
#[inline(always)]
fn is_non_negative(x: f64) -> bool {
    (x + 0.0).to_bits() <= f64::MAX.to_bits()
}

/// α ∈ (0, 1]: its bits in 1 ..= `1.0f64.to_bits()` (as in [`is_positive`]).
#[inline(always)]
fn is_restitution(alpha: f64) -> bool {
    alpha.to_bits().wrapping_sub(1) < 1.0f64.to_bits()
}

/// Loads m_i, σ_i (and α_ij) of state k and the pair quantities; returns whether m_i, σ_i > 0 and
/// α_ij = α_ji ∈ (0, 1].
fn load_mechanics<const S: usize>(p: &mut Pairs, mixture: &Mixture, input: &BatchInput<'_>, k: usize) -> bool {
    let s = sized::<S>(mixture.len());
    let species = &mixture.species()[..s];
    let (masses, diameters) = (&mut p.m[..s], &mut p.diameter[..s]);
    match input.mass {
        Some(v) => v.load(k, masses),
        None => masses.iter_mut().zip(species).for_each(|(m, x)| *m = x.mass),
    }
    match input.diameter {
        Some(v) => v.load(k, diameters),
        None => diameters.iter_mut().zip(species).for_each(|(sigma, x)| *sigma = x.diameter),
    }
    let mut ok = true;
    for i in 0..s {
        ok &= is_positive(masses[i]) & is_positive(diameters[i]);
    }
    if let Some(a) = input.restitution {
        let a = &a[k * s * s..(k + 1) * s * s];
        p.alpha[..s * s].copy_from_slice(a);
        // Over the pairs j ≤ i: α_ij ∈ (0, 1] and α_ji has the same bits (for such α, bit equality
        // is float equality), which covers every α_ji ∈ (0, 1] as well.
        for i in 0..s {
            for j in 0..=i {
                let v = a[i * s + j];
                ok &= is_restitution(v) & (v.to_bits() == a[j * s + i].to_bits());
            }
        }
    }
    p.set_mechanics_sized::<S, true, true>();
    ok
}

/// Loads n_i of state k (from φ_i = c_d n_i σ_i^d if given so, spec §1) into the pair table's n_i
/// (read there by [`Workspace::compute_batch_state`]); clears `ok` unless every n_i ≥ 0 is finite,
/// some n_i > 0 and φ = Σ_i c_d n_i σ_i^d < 1. Returns φ.
fn load_densities<const S: usize>(
    p: &mut Pairs,
    mixture: &Mixture,
    input: &BatchInput<'_>,
    k: usize,
    ok: &mut bool,
) -> f64 {
    let s = sized::<S>(mixture.len());
    let d = mixture.dimension();
    let c = d.ball_volume_factor();
    let (v, by_fraction) = match input.densities {
        Densities::Number(v) => (v, false),
        Densities::VolumeFraction(v) => (v, true),
    };
    let (diameter, density) = (&p.diameter[..s], &mut p.n[..s]);
    v.load(k, density);
    let (mut phi, mut fine, mut any) = (0.0, true, false);
    for i in 0..s {
        let sigma_d = crate::mixture::power_d(d, diameter[i]);
        let x = density[i];
        let n_i = if by_fraction { x / (c * sigma_d) } else { x };
        fine &= is_non_negative(n_i);
        any |= n_i > 0.0;
        density[i] = n_i;
        phi += c * n_i * sigma_d;
    }
    *ok &= fine & any & (phi < 1.0);
    phi
}

/// The first violated condition of a loaded state k (temperature t, total volume fraction `phi`), in
/// the order of the single-state checks: masses and diameters, restitution, temperature, densities,
/// no particles, packing.
fn state_error(ws: &Workspace, input: &BatchInput<'_>, k: usize, t: f64, phi: f64) -> Result<(), Error> {
    use crate::mixture::{check_alpha, check_non_negative, check_positive};
    let p = &ws.pairs;
    let s = p.s;
    if per_state_mechanics(input) {
        for i in 0..s {
            check_positive(|| format!("state {k}: species[{i}].mass"), p.m[i])?;
            check_positive(|| format!("state {k}: species[{i}].diameter"), p.diameter[i])?;
        }
        if input.restitution.is_some() {
            let a = &p.alpha;
            for i in 0..s {
                for j in 0..s {
                    let v = check_alpha(|| format!("state {k}: restitution[{i}][{j}]"), a[i * s + j])?;
                    if v != a[j * s + i] {
                        return Err(InputError::RestitutionNotSymmetric { i, j, a_ij: v, a_ji: a[j * s + i] }.into());
                    }
                }
            }
        }
    }
    check_positive(|| format!("state {k}: temperature"), t)?;
    let field = match input.densities {
        Densities::Number(_) => "number_density",
        Densities::VolumeFraction(_) => "volume_fraction",
    };
    for (i, &n_i) in p.n.iter().enumerate() {
        check_non_negative(|| format!("state {k}: species[{i}].{field}"), n_i)?;
    }
    if !p.n.iter().any(|&n_i| n_i > 0.0) {
        return Err(InputError::Empty.into());
    }
    if phi >= 1.0 || phi.is_nan() {
        return Err(InputError::Packing { value: phi }.into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dimension::Dimension;
    use crate::mixture::{Restitution, Species};

    /// The integer forms of the domain tests equal their float definitions at every edge.
    #[test]
    fn domain_tests_match_float_definitions() {
        let tiny = f64::from_bits(1);
        let below_one = f64::from_bits(1.0f64.to_bits() - 1);
        let above_one = f64::from_bits(1.0f64.to_bits() + 1);
        let edges = [0.0, -0.0, tiny, -tiny, f64::MIN_POSITIVE, 0.5, below_one, 1.0, above_one, f64::MAX, -f64::MAX];
        let special = [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN, -1.0];
        for x in edges.into_iter().chain(special) {
            assert_eq!(is_positive(x), x.is_finite() && x > 0.0, "{x:e}");
            assert_eq!(is_non_negative(x), x.is_finite() && x >= 0.0, "{x:e}");
            assert_eq!(is_restitution(x), x > 0.0 && x <= 1.0, "{x:e}");
        }
    }

    /// The branch-free validation flags exactly the bad states, and the second pass names the first
    /// bad field of each in the order of the single-state checks.
    #[test]
    fn bad_per_state_mechanics_are_named() {
        let species = (0..2).map(|i| Species { name: format!("S{i}"), mass: 1.0, diameter: 1.0 }).collect();
        let mix = Mixture::new(Dimension::Three, species, &Restitution::Uniform(0.9), None).unwrap();
        let n = 7;
        let mut mass = vec![1.0; 2 * n];
        let mut diameter = vec![1.0; 2 * n];
        let mut alpha = vec![0.9; 4 * n];
        let mut phi = vec![0.1; 2 * n];
        let mut t = vec![1.0; n];
        (mass[3], diameter[3]) = (f64::INFINITY, -1.0); // state 1: mass first
        diameter[4] = 0.0; // state 2
        alpha[4 * 3 + 1] = 0.8; // state 3: α_01 ≠ α_10
        (alpha[4 * 4 + 3], t[4]) = (1.5, f64::NAN); // state 4: range before temperature
        (t[5], phi[11]) = (0.0, -0.1); // state 5: temperature before densities
        phi[12] = 0.95; // state 6: packing
        let input = BatchInput {
            densities: Densities::VolumeFraction(Strided::row_major(&phi, n, 2).unwrap()),
            temperature: &t,
            mass: Some(Strided::row_major(&mass, n, 2).unwrap()),
            diameter: Some(Strided::row_major(&diameter, n, 2).unwrap()),
            restitution: Some(&alpha),
        };
        let rec = Layout::new(2).len();
        let (mut v, mut st) = (vec![0.0; n * rec], vec![Status::Pending; n]);
        let options = BatchOptions { threads: Some(1), ..Default::default() };
        let report = evaluate_batch(&mix, &input, &mut v, &mut st, None, &options).unwrap();
        assert_eq!(st[0], Status::Ok);
        let messages: Vec<String> = report.failures.iter().map(|(_, e)| e.to_string()).collect();
        let expected = [
            "state 1: species[1].mass",
            "state 2: species[0].diameter",
            "restitution[0][1] = 0.8 but restitution[1][0] = 0.9",
            "state 4: restitution[1][1]",
            "state 5: temperature",
            "total volume fraction must be < 1",
        ];
        assert_eq!(messages.len(), expected.len(), "{messages:?}");
        for (m, e) in messages.iter().zip(expected) {
            assert!(m.contains(e), "{m} does not name {e}");
        }
    }
}
