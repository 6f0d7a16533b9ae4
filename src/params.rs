//! Physical parameters of the caster wheel and its tyre (paper Table 1), validated once.

use std::fmt;

use crate::variables::RealVar;

/// The parameters of eqs. (1), (4), (5) and (6). Construct with [`Parameters::default`] (Table 1, read from
/// modelDescription.xml) and check with [`Parameters::validate`] before use; the model assumes a validated set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameters {
    /// Mass of the caster-wheel system m, kg.
    pub m: f64,
    /// Moment of inertia about the centre of gravity J_C, kg m².
    pub j_c: f64,
    /// Torsional stiffness at the king pin k_t, N m/rad.
    pub k_t: f64,
    /// Torsional damping at the king pin d_t, N m s/rad.
    pub d_t: f64,
    /// Half-length of the contact patch a, m.
    pub a: f64,
    /// Relaxation length σ, m.
    pub sigma: f64,
    /// Force coefficients of eq. (5): f1 (N/m), f2 (N/m²), f3 (N/m³).
    pub f1: f64,
    /// See [`Parameters::f1`].
    pub f2: f64,
    /// See [`Parameters::f1`].
    pub f3: f64,
    /// Torque coefficients of eq. (6): m1 (N), m2 (N/m), m3 (N/m²), m4 (N/m³).
    pub m1: f64,
    /// See [`Parameters::m1`].
    pub m2: f64,
    /// See [`Parameters::m1`].
    pub m3: f64,
    /// See [`Parameters::m1`].
    pub m4: f64,
    /// Caster length l, m.
    pub l: f64,
    /// Distance from the king pin to the centre of gravity l_C, m.
    pub l_c: f64,
}

/// Why a parameter set was refused: names the variable and the value.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterError {
    /// The XML name of the offending parameter.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// The rule it breaks.
    pub rule: &'static str,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "parameter {} = {} is invalid: {}",
            self.name, self.value, self.rule
        )
    }
}

impl std::error::Error for ParameterError {}

/// The smallest q_crit, m: the three switching surfaces q_L = 0, ±q_crit must lie far apart compared with the
/// event logic's re-arm distance of 1e-12 m, or crossings of one would be taken for crossings of another.
pub const MIN_Q_CRIT: f64 = 1e-9;

/// The start value the XML gives a parameter. The build script guarantees every parameter has one.
fn start(var: RealVar) -> f64 {
    var.start().unwrap_or(f64::NAN)
}

impl Default for Parameters {
    /// Table 1 of the paper with l = l_C = 0.069 m, as the start values of modelDescription.xml.
    fn default() -> Self {
        Parameters {
            m: start(RealVar::m),
            j_c: start(RealVar::J_C),
            k_t: start(RealVar::k_t),
            d_t: start(RealVar::d_t),
            a: start(RealVar::a),
            sigma: start(RealVar::sigma),
            f1: start(RealVar::f1),
            f2: start(RealVar::f2),
            f3: start(RealVar::f3),
            m1: start(RealVar::m1),
            m2: start(RealVar::m2),
            m3: start(RealVar::m3),
            m4: start(RealVar::m4),
            l: start(RealVar::l),
            l_c: start(RealVar::l_C),
        }
    }
}

/// Sign rule a parameter must satisfy.
#[derive(Clone, Copy)]
enum Rule {
    Positive,
    NonNegative,
    Finite,
}

impl Parameters {
    /// Each parameter with its XML name and sign rule, in XML order.
    fn table(&self) -> [(RealVar, f64, Rule); 15] {
        use Rule::*;
        [
            (RealVar::m, self.m, Positive),
            (RealVar::J_C, self.j_c, Positive),
            (RealVar::k_t, self.k_t, NonNegative),
            (RealVar::d_t, self.d_t, NonNegative),
            (RealVar::a, self.a, Positive),
            (RealVar::sigma, self.sigma, Positive),
            (RealVar::f1, self.f1, Positive),
            (RealVar::f2, self.f2, Positive),
            (RealVar::f3, self.f3, Positive),
            (RealVar::m1, self.m1, Positive),
            (RealVar::m2, self.m2, NonNegative),
            (RealVar::m3, self.m3, NonNegative),
            (RealVar::m4, self.m4, NonNegative),
            (RealVar::l, self.l, Finite),
            (RealVar::l_C, self.l_c, Finite),
        ]
    }

    /// Checks every parameter: finite; m, J_C, a, σ, f1, f2, f3, m1 > 0; d_t, k_t, m2, m3, m4 ≥ 0; the
    /// inertia about the king pin J_C + m l_C² of eq. (1) positive; q_crit at least [`MIN_Q_CRIT`].
    pub fn validate(&self) -> Result<(), ParameterError> {
        for (var, value, rule) in self.table() {
            let broken = if !value.is_finite() {
                Some("it must be finite")
            } else {
                match rule {
                    Rule::Positive if value <= 0.0 => Some("it must be > 0"),
                    Rule::NonNegative if value < 0.0 => Some("it must be >= 0"),
                    _ => None,
                }
            };
            if let Some(rule) = broken {
                return Err(ParameterError {
                    name: var.name(),
                    value,
                    rule,
                });
            }
        }
        let inertia = self.inertia();
        if !(inertia.is_finite() && inertia > 0.0) {
            return Err(ParameterError {
                name: RealVar::l_C.name(),
                value: self.l_c,
                rule: "J_C + m l_C^2 must be finite and > 0",
            });
        }
        if self.q_crit().is_nan() || self.q_crit() < MIN_Q_CRIT {
            return Err(ParameterError {
                name: RealVar::f2.name(),
                value: self.f2,
                rule: "q_crit = f2/(3 f3) must be at least 1e-9 m (the switching surfaces must lie apart)",
            });
        }
        Ok(())
    }

    /// The moment of inertia about the king pin J = J_C + m l_C² of eq. (1).
    pub fn inertia(&self) -> f64 {
        self.j_c + self.m * self.l_c * self.l_c
    }

    /// The deformation at which the whole contact patch slides, q_crit = f2 / (3 f3): where the brush-model
    /// polynomial of eq. (5) reaches its maximum with zero slope.
    pub fn q_crit(&self) -> f64 {
        self.f2 / (3.0 * self.f3)
    }

    /// The saturated lateral force μF_z = F(q_crit) of eq. (5), so that F is continuous at ±q_crit.
    pub fn mu_fz(&self) -> f64 {
        let q = self.q_crit();
        ((self.f3 * q - self.f2) * q + self.f1) * q
    }

    /// The value of a parameter by its variable, `None` for variables that are not parameters.
    pub fn get(&self, var: RealVar) -> Option<f64> {
        self.table()
            .iter()
            .find(|(v, _, _)| *v == var)
            .map(|(_, x, _)| *x)
    }

    /// Sets a parameter by its variable; returns false for variables that are not parameters. Does not validate:
    /// the FMI layer validates the whole set when initialization ends.
    pub fn set(&mut self, var: RealVar, value: f64) -> bool {
        let slot = match var {
            RealVar::m => &mut self.m,
            RealVar::J_C => &mut self.j_c,
            RealVar::k_t => &mut self.k_t,
            RealVar::d_t => &mut self.d_t,
            RealVar::a => &mut self.a,
            RealVar::sigma => &mut self.sigma,
            RealVar::f1 => &mut self.f1,
            RealVar::f2 => &mut self.f2,
            RealVar::f3 => &mut self.f3,
            RealVar::m1 => &mut self.m1,
            RealVar::m2 => &mut self.m2,
            RealVar::m3 => &mut self.m3,
            RealVar::m4 => &mut self.m4,
            RealVar::l => &mut self.l,
            RealVar::l_C => &mut self.l_c,
            _ => return false,
        };
        *slot = value;
        true
    }

    /// Checks one value against the rule of its parameter alone (used when it is set, to log the culprit early).
    pub fn check_one(var: RealVar, value: f64) -> Result<(), ParameterError> {
        let mut p = Parameters::default();
        if !p.set(var, value) {
            return Ok(());
        }
        p.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xml_start_values_are_table_1() {
        // The paper's Table 1, typed in from the paper, against what modelDescription.xml carries.
        let p = Parameters::default();
        let table1 = [
            (p.m, 5.236),
            (p.j_c, 0.164),
            (p.k_t, 0.0),
            (p.d_t, 0.61),
            (p.a, 0.04),
            (p.sigma, 0.12),
            (p.f1, 1502.64),
            (p.f2, 4181.35),
            (p.f3, 3878.44),
            (p.m1, 19.78),
            (p.m2, 165.16),
            (p.m3, 459.60),
            (p.m4, 426.30),
            (p.l, 0.069),
            (p.l_c, 0.069),
        ];
        for (got, want) in table1 {
            assert_eq!(got, want);
        }
        p.validate().unwrap();
    }

    #[test]
    fn derived_saturation_matches_model_md() {
        let p = Parameters::default();
        // docs/model.md: q_crit ≈ 0.3594 m, μF_z ≈ 180.0 N, and f2² ≈ 3 f1 f3 to 5e-7 relative.
        assert!((p.q_crit() - 0.3594).abs() < 5e-5, "{}", p.q_crit());
        assert!((p.mu_fz() - 180.0).abs() < 0.05, "{}", p.mu_fz());
        let rel = (p.f2 * p.f2 - 3.0 * p.f1 * p.f3).abs() / (p.f2 * p.f2);
        assert!(rel < 1e-6, "{rel}");
    }

    #[test]
    fn each_rule_names_the_parameter_and_value() {
        for (var, bad) in [
            (RealVar::m, 0.0),
            (RealVar::m, -1.0),
            (RealVar::sigma, f64::NAN),
            (RealVar::d_t, -0.1),
            (RealVar::m4, f64::INFINITY),
            (RealVar::l, f64::NEG_INFINITY),
        ] {
            let err = Parameters::check_one(var, bad).unwrap_err();
            assert_eq!(err.name, var.name());
            assert!(err.value.to_bits() == bad.to_bits());
            assert!(err.to_string().contains(var.name()));
        }
        // Zero is legal where the rule is >= 0, and any finite caster length is.
        for (var, ok) in [(RealVar::k_t, 0.0), (RealVar::m2, 0.0), (RealVar::l, -0.2)] {
            Parameters::check_one(var, ok).unwrap();
        }
        // J_C + m l_C^2 overflows for a huge l_C.
        assert_eq!(
            Parameters::check_one(RealVar::l_C, 1e200).unwrap_err().name,
            "l_C"
        );
    }

    #[test]
    fn switching_surfaces_closer_than_a_nanometre_are_refused() {
        let mut p = Parameters::default();
        p.f2 = 3.0 * p.f3 * 1e-10;
        let e = p.validate().unwrap_err();
        assert_eq!(e.name, "f2");
        assert!(e.rule.contains("q_crit"), "{e}");
        p.f2 = 3.0 * p.f3 * 2e-9;
        assert_eq!(p.validate(), Ok(()));
        assert!(Parameters::check_one(RealVar::f3, 1e30).is_err());
    }
}
