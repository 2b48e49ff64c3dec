//! The general route for caller-supplied contact values (dual-number ∂χ/∂n, O(s³) contractions in
//! ∂p/∂n_j, I_ijℓ and the transport modules) against the built-in models' moment form: the same
//! contact values loaded through `ContactValues::update_dual` must give the same closure.

use enskog::contact::{Bmcsl, JenkinsMancini};
use enskog::{Dimension, Mixture, Restitution, SolverOptions, Species, Workspace};

fn mixture(d: Dimension, s: usize) -> Mixture {
    let species = (0..s)
        .map(|i| {
            let sigma = 1.0 + 0.37 * i as f64;
            Species { name: format!("s{i}"), mass: sigma.powi(3) * (1.0 + 0.2 * i as f64), diameter: sigma }
        })
        .collect();
    Mixture::new(d, species, &Restitution::Uniform(0.8), None).unwrap()
}

/// Largest |a − b| / max|a| over one output block.
fn block_error(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
    a.iter().zip(b).map(|(x, y)| (x - y).abs() / scale).fold(0.0, f64::max)
}

#[test]
fn dual_number_route_matches_the_moment_form() {
    let opts = SolverOptions::default();
    for d in [Dimension::Two, Dimension::Three] {
        for s in [1, 2, 3, 4, 6] {
            let mix = mixture(d, s);
            for phi in [1e-3, 0.1, 0.4] {
                let fractions: Vec<f64> = (0..s).map(|i| phi * (1.0 + i as f64) / (s * (s + 1) / 2) as f64).collect();
                let state = mix.state_from_volume_fractions(&fractions, 1.3).unwrap();
                let mut fast = Workspace::new(&mix);
                fast.evaluate(state.number_density(), state.temperature(), &opts, None).unwrap();

                let mut general = Workspace::new(&mix);
                general.pairs.update(state.number_density(), state.temperature());
                let (sigma, n) = (general.pairs.diameter.clone(), general.pairs.n.clone());
                match d {
                    Dimension::Three => general.pairs.contact.update_dual(&Bmcsl, &sigma, &n),
                    _ => general.pairs.contact.update_dual(&JenkinsMancini, &sigma, &n),
                }
                assert!(general.pairs.contact.moment_factors().is_none(), "the general route is taken");
                general.evaluate_from_pairs(&opts, None).unwrap();

                let (a, b) = (fast.transport(&mix), general.transport(&mix));
                let blocks: [(&str, Vec<f64>, Vec<f64>); 7] = [
                    (
                        "p, η, λ",
                        vec![a.pressure, a.shear_viscosity, a.thermal_conductivity],
                        vec![b.pressure, b.shear_viscosity, b.thermal_conductivity],
                    ),
                    ("D^T", a.thermal_diffusion.clone(), b.thermal_diffusion.clone()),
                    ("D_ij", a.mutual_diffusion.concat(), b.mutual_diffusion.concat()),
                    ("D^F", a.force_mobility.concat(), b.force_mobility.concat()),
                    ("D_q", a.dufour.concat(), b.dufour.concat()),
                    ("L", a.thermal_mobility.concat(), b.thermal_mobility.concat()),
                    ("ζ_U", vec![a.zeta_u], vec![b.zeta_u]),
                ];
                for (name, x, y) in blocks {
                    let e = block_error(&x, &y);
                    assert!(e < 1e-11, "{d:?} s={s} φ={phi}: {name} differs by {e:e}");
                }
            }
        }
    }
}
