//! Conversion of fitted values to the paper's reporting units.
//!
//! The fit works in the units fixed by its input: time `t` in **Iter** (the
//! unit of the x column: the paper's iterations, our accepted proposals),
//! energy in **pN·nm** (the y column times the energy scale) and strain rate
//! in **nm/Iter**. Then stiffnesses come out in pN/nm, viscosities in
//! pN·Iter/nm, forces in pN and τ_r in Iter.
//!
//! With a characteristic length `L` (10 µm in the paper, the size of a
//! cell) and `m` minutes per Iter (the scenario's `minutes_per_acceptance`,
//! 1.5 by default):
//!
//! ```text
//! μ [Pa]      = μ [pN/nm] · 10⁻³ N/m per pN/nm / L[m]            (= 100 μ at L = 10 µm)
//! η [Pa·min]  = η [pN·Iter/nm] · 10⁻³ · m / L[m]                 (= 150 η at L = 10 µm, m = 1.5)
//! η [µN·Iter/nm] = η [pN·Iter/nm] · 10⁻⁶,  η [nN·Iter/nm] = η [pN·Iter/nm] · 10⁻³
//! F [Pa]      = F [pN] · 10⁻¹² / L[m]²                           (stress of F over L²)
//! τ_r [hours] = τ_r [Iter] · m / 60
//! ```

use crate::model::Quantity;

/// The physical scales of a conversion.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct UnitSystem {
    /// Characteristic length `L`, µm (the paper: 10 µm).
    pub length_um: f64,
    /// Minutes per Iter, `m` (the scenario's `minutes_per_acceptance`; 1.5).
    pub minutes_per_iter: f64,
}

impl Default for UnitSystem {
    fn default() -> Self {
        UnitSystem {
            length_um: 10.0,
            minutes_per_iter: 1.5,
        }
    }
}

impl UnitSystem {
    /// The conversions of one quantity: `(unit, factor)` with
    /// `value_in_unit = factor · value_in_fit_unit`.
    pub fn factors(&self, q: Quantity) -> Vec<(&'static str, f64)> {
        let l_m = self.length_um * 1e-6;
        match q {
            Quantity::Stiffness => vec![("Pa", 1e-3 / l_m)],
            Quantity::Viscosity => vec![
                ("µN·Iter/nm", 1e-6),
                ("nN·Iter/nm", 1e-3),
                ("Pa·min", 1e-3 * self.minutes_per_iter / l_m),
            ],
            Quantity::Force => vec![("Pa", 1e-12 / (l_m * l_m))],
        }
    }

    /// Hours per Iter.
    pub fn hours_per_iter(&self) -> f64 {
        self.minutes_per_iter / 60.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn factor(u: &UnitSystem, q: Quantity, unit: &str) -> f64 {
        u.factors(q).into_iter().find(|(n, _)| *n == unit).unwrap().1
    }

    #[test]
    fn paper_orders_of_magnitude() {
        // The paper converts its Maxwell fits with L = 10 µm and finds μ in
        // 10¹–10⁴ Pa, η in 10⁵–10⁷ Pa·min and τ_r in 10¹–10² hours. Its
        // Supplementary Table 1 (baseline, area rule) gives μ = 8.218 pN/nm
        // and η = 1.165e4 pN·Iter/nm (τ_r = η/μ = 1418 Iter; its Table 3 has
        // 1130 ± 213 Iter for the mean over runs, consistent with η in
        // pN·Iter/nm, not µN·Iter/nm).
        let u = UnitSystem::default();
        let mu = 8.218 * factor(&u, Quantity::Stiffness, "Pa");
        let eta = 1.165e4 * factor(&u, Quantity::Viscosity, "Pa·min");
        let tau_h = 1.165e4 / 8.218 * u.hours_per_iter();
        assert!((mu - 821.8).abs() < 1e-9, "{mu}");
        assert!((eta - 1.7475e6).abs() < 1e-6, "{eta}");
        assert!((1e1..1e4).contains(&mu) && (1e5..1e7).contains(&eta) && (1e1..1e2).contains(&tau_h));
        assert_eq!(factor(&u, Quantity::Viscosity, "µN·Iter/nm"), 1e-6);
        // 1 pN over (10 µm)² is 10⁻² Pa.
        assert!((factor(&u, Quantity::Force, "Pa") - 1e-2).abs() < 1e-15);
    }
}
