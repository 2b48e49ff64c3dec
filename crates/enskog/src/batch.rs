//! Batch evaluation for CFD-scale use: structure-of-arrays inputs, outputs into caller-owned
//! memory, a status per state, no allocation per state (one [`Workspace`] per thread), rayon
//! parallelism, results bit-for-bit independent of the thread count and equal to [`crate::evaluate`].

use crate::closure::Workspace;
use crate::error::{Error, InputError};
use crate::hcs::SolverOptions;
use crate::mixture::Mixture;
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
    let failures = match options.threads {
        Some(1) => {
            // One thread: no pool at all, one workspace.
            let mut ws = Workspace::new(mixture);
            let mut failures = Vec::new();
            let mut warm_chunks = warm.map(|w| w.chunks_mut(s));
            for (k, (r, st)) in values.chunks_mut(rec).zip(status.iter_mut()).enumerate() {
                let w = warm_chunks.as_mut().and_then(|c| c.next());
                failures.extend(one_state(&mut ws, mixture, input, k, r, st, w, options));
            }
            failures
        }
        Some(t) => pool(t)?.install(|| parallel(mixture, input, values, status, warm, options)),
        None => parallel(mixture, input, values, status, warm, options),
    };
    Ok(BatchReport { failures })
}

/// The states of a batch in parallel on the current rayon pool, one workspace per rayon job.
fn parallel(
    mixture: &Mixture,
    input: &BatchInput<'_>,
    values: &mut [f64],
    status: &mut [Status],
    warm: Option<&mut [f64]>,
    options: &BatchOptions,
) -> Vec<(usize, Error)> {
    let (s, rec) = (mixture.len(), Layout::new(mixture.len()).len());
    let work = values.par_chunks_mut(rec).zip(status.par_iter_mut()).enumerate();
    match warm {
        Some(w) => work
            .zip(w.par_chunks_mut(s))
            .map_init(
                || Workspace::new(mixture),
                |ws, ((k, (r, st)), w)| one_state(ws, mixture, input, k, r, st, Some(w), options),
            )
            .flatten()
            .collect(),
        None => work
            .map_init(
                || Workspace::new(mixture),
                |ws, (k, (r, st))| one_state(ws, mixture, input, k, r, st, None, options),
            )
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

/// Evaluates state k into its record; returns its error if it failed.
fn one_state(
    ws: &mut Workspace,
    mixture: &Mixture,
    input: &BatchInput<'_>,
    k: usize,
    record: &mut [f64],
    status: &mut Status,
    warm: Option<&mut [f64]>,
    options: &BatchOptions,
) -> Option<(usize, Error)> {
    let result = load_state(ws, mixture, input, k).and_then(|t| {
        // The HCS solver itself ignores a warm start that is not positive and finite.
        ws.compute_loaded(t, &options.solver, warm.as_deref())?;
        ws.write_record(record);
        check_record(record, mixture.len())
    });
    match result {
        Ok(()) => {
            if let Some(w) = warm {
                w.copy_from_slice(&ws.hcs.hcs.gamma);
            }
            *status = Status::Ok;
            None
        }
        Err(e) => {
            record.fill(f64::NAN);
            *status = Status::from(&e);
            Some((k, e))
        }
    }
}

/// The finiteness guard of the batch path, on the written record (one pass over contiguous values);
/// names the first non-finite quantity.
fn check_record(record: &[f64], s: usize) -> Result<(), Error> {
    if crate::linalg::all_finite(record) {
        return Ok(());
    }
    let layout = Layout::new(s);
    let bad = Quantity::ALL.into_iter().find(|&q| {
        let (o, len) = layout.span(q);
        !crate::linalg::all_finite(&record[o..o + len])
    });
    Err(Error::NonFinite { quantity: bad.map_or("record", Quantity::key) })
}

/// Validates state k and loads its mechanics and densities into the workspace (no allocation unless
/// the state is invalid). Returns T.
fn load_state(ws: &mut Workspace, mixture: &Mixture, input: &BatchInput<'_>, k: usize) -> Result<f64, Error> {
    let s = mixture.len();
    let p = &mut ws.pairs;
    if input.mass.is_some() || input.diameter.is_some() || input.restitution.is_some() {
        for i in 0..s {
            let m = input.mass.map_or(mixture.species()[i].mass, |v| v.get(k, i));
            let sigma = input.diameter.map_or(mixture.species()[i].diameter, |v| v.get(k, i));
            crate::mixture::check_positive(|| format!("state {k}: species[{i}].mass"), m)?;
            crate::mixture::check_positive(|| format!("state {k}: species[{i}].diameter"), sigma)?;
            p.m[i] = m;
            p.diameter[i] = sigma;
        }
        if let Some(a) = input.restitution {
            let a = &a[k * s * s..(k + 1) * s * s];
            for i in 0..s {
                for j in 0..s {
                    let v = a[i * s + j];
                    if !(v > 0.0 && v <= 1.0) {
                        return Err(InputError::RestitutionOutOfRange {
                            field: format!("state {k}: restitution[{i}][{j}]"),
                            value: v,
                        }
                        .into());
                    }
                    if v != a[j * s + i] {
                        return Err(InputError::RestitutionNotSymmetric { i, j, a_ij: v, a_ji: a[j * s + i] }.into());
                    }
                }
            }
            p.set_mechanics(Some(a));
        } else {
            p.set_mechanics(None);
        }
    }
    let t = input.temperature[k];
    crate::mixture::check_positive(|| format!("state {k}: temperature"), t)?;
    let d = mixture.dimension();
    let c = d.ball_volume_factor();
    let mut phi = 0.0;
    let mut any = false;
    for i in 0..s {
        let sigma_d = crate::mixture::power_d(d, p.diameter[i]);
        let (n_i, field) = match input.densities {
            Densities::Number(v) => (v.get(k, i), "number_density"),
            Densities::VolumeFraction(v) => (v.get(k, i) / (c * sigma_d), "volume_fraction"),
        };
        crate::mixture::check_non_negative(|| format!("state {k}: species[{i}].{field}"), n_i)?;
        ws.density[i] = n_i;
        phi += c * n_i * sigma_d;
        any |= n_i > 0.0;
    }
    if !any {
        return Err(InputError::Empty.into());
    }
    if phi >= 1.0 || phi.is_nan() {
        return Err(InputError::Packing { value: phi }.into());
    }
    Ok(t)
}
