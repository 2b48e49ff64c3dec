//! Spatial dimension and the angular constants of the collision integrals.
//!
//! Every constant here is a closed form in Γ-functions of half-integer argument, evaluated exactly
//! by [`gamma_half`]; the d = 3 values are quoted in brackets in the doc comments.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Spatial dimension d: hard disks (2) or hard spheres (3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "u8", into = "u8")]
pub enum Dimension {
    /// d = 2, hard disks.
    Two,
    /// d = 3, hard spheres.
    Three,
}

impl TryFrom<u8> for Dimension {
    type Error = String;
    fn try_from(d: u8) -> Result<Self, String> {
        match d {
            2 => Ok(Self::Two),
            3 => Ok(Self::Three),
            _ => Err(format!("dimension must be 2 or 3, got {d}")),
        }
    }
}

impl From<Dimension> for u8 {
    fn from(d: Dimension) -> u8 {
        d.get() as u8
    }
}

/// Γ(k/2) for a positive integer k, by the recurrence Γ(x+1) = xΓ(x) from Γ(1/2) = √π, Γ(1) = 1.
pub fn gamma_half(k: u32) -> f64 {
    assert!(k > 0, "gamma_half(0) is a pole");
    let (mut x, mut g) = if k.is_multiple_of(2) { (1.0, 1.0) } else { (0.5, PI.sqrt()) };
    while 2.0 * x < k as f64 {
        g *= x;
        x += 1.0;
    }
    g
}

/// The d-dependent constants of the collision integrals, evaluated once (spec §1; seed Eq. 6.6d).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Angular {
    /// d.
    pub d: f64,
    /// B = π^((d−1)/2)/Γ(d/2).
    pub b: f64,
    /// 𝓑₂.
    pub b2: f64,
    /// 𝓑₃.
    pub b3: f64,
    /// 𝓑₄.
    pub b4: f64,
    /// G_d = Γ((d+1)/2)/Γ(d/2).
    pub g_d: f64,
    /// V_d = π^(d/2)/Γ(d/2+1).
    pub v_d: f64,
    /// √π.
    pub sqrt_pi: f64,
}

impl Dimension {
    /// All angular constants of this dimension.
    pub fn angular(self) -> Angular {
        Angular {
            d: self.f(),
            b: self.b(),
            b2: self.b_k(2),
            b3: self.b_k(3),
            b4: self.b_k(4),
            g_d: self.g_d(),
            v_d: self.v_d(),
            sqrt_pi: PI.sqrt(),
        }
    }

    /// d as a number.
    pub fn get(self) -> usize {
        match self {
            Self::Two => 2,
            Self::Three => 3,
        }
    }

    /// d as a float.
    pub fn f(self) -> f64 {
        self.get() as f64
    }

    /// B = π^((d−1)/2)/Γ(d/2) [2√π] — spec §1.
    pub fn b(self) -> f64 {
        PI.powf((self.f() - 1.0) / 2.0) / gamma_half(self.get() as u32)
    }

    /// Seed Eq. (6.6d): 𝓑_k = π^((d−1)/2) Γ((k+1)/2)/Γ((k+d)/2) [𝓑₂ = 2π/3, 𝓑₃ = π/2, 𝓑₄ = 2π/5].
    pub fn b_k(self, k: u32) -> f64 {
        PI.powf((self.f() - 1.0) / 2.0) * gamma_half(k + 1) / gamma_half(k + self.get() as u32)
    }

    /// G_d = Γ((d+1)/2)/Γ(d/2) [2/√π] — spec §1.
    pub fn g_d(self) -> f64 {
        let d = self.get() as u32;
        gamma_half(d + 1) / gamma_half(d)
    }

    /// Volume of the unit-diameter d-ball, π^(d/2)/(2^d Γ(d/2+1)) [π/6]: φ = this × Σ n_i σ_i^d (spec §1).
    /// (π/4 for d = 2, π/6 for d = 3; the Γ-form is checked in the tests.)
    pub fn ball_volume_factor(self) -> f64 {
        match self {
            Self::Two => PI / 4.0,
            Self::Three => PI / 6.0,
        }
    }

    /// V_d = π^(d/2)/Γ(d/2+1) [4π/3], the volume of the unit-radius d-ball (spec §1).
    pub fn v_d(self) -> f64 {
        let d = self.get() as u32;
        PI.powf(self.f() / 2.0) / gamma_half(d + 2)
    }

    /// Reference viscosity η₀ = (d+2)Γ(d/2)/(8π^((d−1)/2)) σ^(1−d) √(mT): the dilute elastic
    /// first-Sonine shear viscosity of a one-component gas [spec §14.3, d = 3: 5/(16σ²)√(mT/π)].
    pub fn eta0(self, mass: f64, diameter: f64, temperature: f64) -> f64 {
        let d = self.f();
        (d + 2.0) / (8.0 * self.b()) * diameter.powf(1.0 - d) * (mass * temperature).sqrt()
    }

    /// Reference conductivity λ₀ = d(d+2)²Γ(d/2)/(16(d−1)π^((d−1)/2)) σ^(1−d) √(T/m)
    /// [spec §14.3, d = 3: 75/(64σ²)√(T/(πm))].
    pub fn lambda0(self, mass: f64, diameter: f64, temperature: f64) -> f64 {
        let d = self.f();
        d * (d + 2.0).powi(2) / (16.0 * (d - 1.0) * self.b()) * diameter.powf(1.0 - d) * (temperature / mass).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-15 * b.abs().max(1.0)
    }

    #[test]
    fn gamma_half_values() {
        assert!(close(gamma_half(1), PI.sqrt()));
        assert!(close(gamma_half(2), 1.0));
        assert!(close(gamma_half(3), PI.sqrt() / 2.0));
        assert!(close(gamma_half(5), 0.75 * PI.sqrt()));
        assert!(close(gamma_half(6), 2.0));
        assert!(close(gamma_half(7), 15.0 / 8.0 * PI.sqrt()));
    }

    #[test]
    fn three_dimensional_constants_match_spec() {
        let d = Dimension::Three;
        assert!(close(d.b(), 2.0 * PI.sqrt()));
        assert!(close(d.b_k(2), 2.0 * PI / 3.0));
        assert!(close(d.b_k(3), PI / 2.0));
        assert!(close(d.b_k(4), 2.0 * PI / 5.0));
        assert!(close(d.g_d(), 2.0 / PI.sqrt()));
        assert!(close(d.ball_volume_factor(), PI / 6.0));
        assert!(close(d.v_d(), 4.0 * PI / 3.0));
        assert!(close(d.eta0(1.0, 1.0, 1.0), 5.0 / 16.0 / PI.sqrt()));
        assert!(close(d.lambda0(1.0, 1.0, 1.0), 75.0 / 64.0 / PI.sqrt()));
    }

    #[test]
    fn two_dimensional_constants() {
        let d = Dimension::Two;
        assert!(close(d.b(), PI.sqrt()));
        assert!(close(d.b_k(2), PI / 2.0)); // π^(1/2) Γ(3/2)/Γ(2)
        assert!(close(d.ball_volume_factor(), PI / 4.0));
        assert!(close(d.v_d(), PI));
        // the closed values of ball_volume_factor are π^(d/2)/(2^d Γ(d/2+1)), both dimensions
        for dim in [Dimension::Two, Dimension::Three] {
            let k = dim.get() as u32;
            assert!(close(
                dim.ball_volume_factor(),
                PI.powf(dim.f() / 2.0) / (2f64.powi(k as i32) * gamma_half(k + 2))
            ));
        }
        // identity √π B = d 𝓑₂ (spec §1), both dimensions
        for dim in [Dimension::Two, Dimension::Three] {
            assert!(close(PI.sqrt() * dim.b(), dim.f() * dim.b_k(2)));
        }
    }
}
