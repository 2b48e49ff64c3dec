//! The mixture (species set, restitution, contact model: fixed per call) and the thermodynamic state
//! (number densities and temperature: per state), with validation of both.

use crate::contact::ContactModel;
use crate::dimension::Dimension;
use crate::error::InputError;
use serde::{Deserialize, Serialize};

/// One species of smooth hard spheres (d = 3) or disks (d = 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Species {
    /// Label used in output.
    pub name: String,
    /// Particle mass m_i > 0.
    pub mass: f64,
    /// Hard-core diameter σ_i > 0.
    pub diameter: f64,
}

/// Coefficients of normal restitution α_ij = α_ji ∈ (0, 1].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Restitution {
    /// One value for every pair.
    Uniform(f64),
    /// A full symmetric s × s matrix, rows `[i][j]`.
    Matrix(Vec<Vec<f64>>),
}

/// Fixed mechanical description of a mixture: dimension, species, α_ij, contact-value model.
#[derive(Debug, Clone, PartialEq)]
pub struct Mixture {
    dimension: Dimension,
    species: Vec<Species>,
    /// α_ij, row-major s × s.
    restitution: Vec<f64>,
    contact: ContactModel,
}

/// Volume fraction beyond which the revised Enskog theory is outside its tested range
/// (fluid–solid coexistence of monodisperse hard spheres starts at φ ≈ 0.494, of disks at φ ≈ 0.70).
pub fn enskog_validity_limit(d: Dimension) -> f64 {
    match d {
        Dimension::Three => 0.5,
        Dimension::Two => 0.7,
    }
}

/// σ^d by multiplication (no `powi` call with a run-time exponent).
#[inline]
pub(crate) fn power_d(d: Dimension, sigma: f64) -> f64 {
    match d {
        Dimension::Two => sigma * sigma,
        Dimension::Three => sigma * sigma * sigma,
    }
}

pub(crate) fn check_positive(field: impl FnOnce() -> String, value: f64) -> Result<f64, InputError> {
    if value.is_finite() && value > 0.0 { Ok(value) } else { Err(InputError::NotPositive { field: field(), value }) }
}

pub(crate) fn check_non_negative(field: impl FnOnce() -> String, value: f64) -> Result<f64, InputError> {
    if value.is_finite() && value >= 0.0 { Ok(value) } else { Err(InputError::Negative { field: field(), value }) }
}

pub(crate) fn check_alpha(field: impl FnOnce() -> String, value: f64) -> Result<f64, InputError> {
    if value > 0.0 && value <= 1.0 {
        Ok(value)
    } else {
        Err(InputError::RestitutionOutOfRange { field: field(), value })
    }
}

impl Mixture {
    /// Validates and builds a mixture. `contact = None` picks the default model of the dimension
    /// (BMCSL for d = 3, the Jenkins–Mancini form of spec §2.2 for d = 2).
    pub fn new(
        dimension: Dimension,
        species: Vec<Species>,
        restitution: &Restitution,
        contact: Option<ContactModel>,
    ) -> Result<Self, InputError> {
        let s = species.len();
        if s == 0 {
            return Err(InputError::NoSpecies);
        }
        for (k, sp) in species.iter().enumerate() {
            check_positive(|| format!("species[{k}].mass"), sp.mass)?;
            check_positive(|| format!("species[{k}].diameter"), sp.diameter)?;
        }
        let alpha = match restitution {
            Restitution::Uniform(a) => vec![check_alpha(|| "restitution".into(), *a)?; s * s],
            Restitution::Matrix(rows) => Self::restitution_matrix(rows, s)?,
        };
        let contact = contact.unwrap_or(ContactModel::default_for(dimension));
        contact.check_dimension(dimension)?;
        Ok(Self { dimension, species, restitution: alpha, contact })
    }

    fn restitution_matrix(rows: &[Vec<f64>], s: usize) -> Result<Vec<f64>, InputError> {
        let shape_error = |got: String| InputError::Shape {
            field: "restitution".into(),
            expected: format!("{s}×{s} matrix (one row per species)"),
            got,
        };
        if rows.len() != s {
            return Err(shape_error(format!("{} rows", rows.len())));
        }
        let mut alpha = Vec::with_capacity(s * s);
        for (i, row) in rows.iter().enumerate() {
            if row.len() != s {
                return Err(shape_error(format!("row {i} of length {}", row.len())));
            }
            for (j, &a) in row.iter().enumerate() {
                alpha.push(check_alpha(|| format!("restitution[{i}][{j}]"), a)?);
            }
        }
        for i in 0..s {
            for j in 0..i {
                let (a_ij, a_ji) = (alpha[i * s + j], alpha[j * s + i]);
                if a_ij != a_ji {
                    return Err(InputError::RestitutionNotSymmetric { i, j, a_ij, a_ji });
                }
            }
        }
        Ok(alpha)
    }

    /// Number of species s.
    pub fn len(&self) -> usize {
        self.species.len()
    }

    /// Always false: a mixture has at least one species.
    pub fn is_empty(&self) -> bool {
        self.species.is_empty()
    }

    /// Spatial dimension d.
    pub fn dimension(&self) -> Dimension {
        self.dimension
    }

    /// The species.
    pub fn species(&self) -> &[Species] {
        &self.species
    }

    /// α_ij.
    pub fn restitution(&self, i: usize, j: usize) -> f64 {
        self.restitution[i * self.len() + j]
    }

    /// The contact-value model χ_ij.
    pub fn contact_model(&self) -> ContactModel {
        self.contact
    }

    /// True when every α_ij = 1 (elastic mixture: ζ⁽⁰⁾ = 0, T_i = T).
    pub fn is_elastic(&self) -> bool {
        self.restitution.iter().all(|&a| a == 1.0)
    }

    /// Number density of species i from its volume fraction, n_i = φ_i/(c_d σ_i^d) (spec §1).
    pub fn number_density_from_volume_fraction(&self, i: usize, phi_i: f64) -> f64 {
        phi_i / (self.dimension.ball_volume_factor() * power_d(self.dimension, self.species[i].diameter))
    }

    /// Volume fraction φ_i = c_d n_i σ_i^d of species i (spec §1).
    pub fn volume_fraction(&self, i: usize, n_i: f64) -> f64 {
        self.dimension.ball_volume_factor() * n_i * power_d(self.dimension, self.species[i].diameter)
    }

    /// Validates a thermodynamic state: n_i ≥ 0 not all zero, T > 0, total φ < 1.
    pub fn state(&self, number_density: Vec<f64>, temperature: f64) -> Result<State, InputError> {
        let s = self.len();
        if number_density.len() != s {
            return Err(InputError::Shape {
                field: "number_density".into(),
                expected: format!("{s} values (one per species)"),
                got: format!("{} values", number_density.len()),
            });
        }
        check_positive(|| "temperature".into(), temperature)?;
        for (k, &n) in number_density.iter().enumerate() {
            check_non_negative(|| format!("species[{k}].number_density"), n)?;
        }
        if number_density.iter().all(|&n| n == 0.0) {
            return Err(InputError::Empty);
        }
        let phi: f64 = (0..s).map(|i| self.volume_fraction(i, number_density[i])).sum();
        if phi >= 1.0 || phi.is_nan() {
            return Err(InputError::Packing { value: phi });
        }
        Ok(State { number_density, temperature })
    }

    /// Validates a state given by volume fractions φ_i.
    pub fn state_from_volume_fractions(&self, phi: &[f64], temperature: f64) -> Result<State, InputError> {
        for (k, &p) in phi.iter().enumerate() {
            check_non_negative(|| format!("species[{k}].volume_fraction"), p)?;
        }
        let n = phi.iter().enumerate().map(|(i, &p)| self.number_density_from_volume_fraction(i, p)).collect();
        self.state(n, temperature)
    }
}

/// Per-state hydrodynamic fields: number densities n_i and temperature T (energy units, k_B = 1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct State {
    number_density: Vec<f64>,
    temperature: f64,
}

impl State {
    /// n_i.
    pub fn number_density(&self) -> &[f64] {
        &self.number_density
    }

    /// T.
    pub fn temperature(&self) -> f64 {
        self.temperature
    }

    /// n = Σ n_i.
    pub fn total_number_density(&self) -> f64 {
        self.number_density.iter().sum()
    }
}
