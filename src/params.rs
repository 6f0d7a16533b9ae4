//! Physical parameters of the caster wheel and its tyre (paper Table 1), validated once.

use std::fmt;

use tyre::Brush;

/// The parameters of eqs. (1), (4), (5) and (6). Construct with [`Parameters::default`] (Table 1; the FMU's
/// modelDescription.xml declares the same start values, which a test checks) and check with
/// [`Parameters::validate`] before use; the model assumes a validated set. Parameters are named as in the paper
/// and the XML (`J_C`, `sigma`, `l_C`, ...).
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

/// Why a parameter set was refused: names every parameter the broken rule involves, with its value.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterError {
    /// The parameters involved and their values: one for a rule on a single value, all of them for a rule on
    /// several (the first is the one a message names first).
    pub involved: Vec<(&'static str, f64)>,
    /// The rule broken.
    pub rule: &'static str,
}

impl ParameterError {
    fn single(name: &'static str, value: f64, rule: &'static str) -> ParameterError {
        ParameterError {
            involved: vec![(name, value)],
            rule,
        }
    }

    /// The name of the (first) offending parameter.
    pub fn name(&self) -> &'static str {
        self.involved[0].0
    }

    /// Its value.
    pub fn value(&self) -> f64 {
        self.involved[0].1
    }

    /// The parameters involved, as `name = value` joined by commas.
    pub fn values(&self) -> String {
        self.involved
            .iter()
            .map(|&(name, value)| format!("{name} = {}", readable(value)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A value as a message shows it: plain where that is short, else in exponent form (1e200, not 201 digits).
pub fn readable(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-4..1e7).contains(&magnitude) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.involved.len() {
            1 => write!(f, "parameter {} is invalid: {}", self.values(), self.rule),
            _ => write!(
                f,
                "parameters {} are invalid together: {}",
                self.values(),
                self.rule
            ),
        }
    }
}

impl std::error::Error for ParameterError {}

/// The smallest q_crit, m: the three switching surfaces q_L = 0, ±q_crit must lie far apart compared with the
/// event logic's re-arm distance of 1e-12 m, or crossings of one would be taken for crossings of another.
pub const MIN_Q_CRIT: f64 = 1e-9;

impl Default for Parameters {
    /// Table 1 of the paper with l = l_C = 0.069 m (docs/model.md).
    fn default() -> Self {
        Parameters {
            m: 5.236,
            j_c: 0.164,
            k_t: 0.0,
            d_t: 0.61,
            a: 0.04,
            sigma: 0.12,
            f1: 1502.64,
            f2: 4181.35,
            f3: 3878.44,
            m1: 19.78,
            m2: 165.16,
            m3: 459.60,
            m4: 426.30,
            l: 0.069,
            l_c: 0.069,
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
    /// The names of the parameters in Table 1's order, as [`ParameterError`] names them (modelDescription.xml
    /// names them alike).
    const NAMES: [&'static str; 15] = [
        "m", "J_C", "k_t", "d_t", "a", "sigma", "f1", "f2", "f3", "m1", "m2", "m3", "m4", "l",
        "l_C",
    ];

    /// The parameters' sign rules, in the order of `Parameters::NAMES`.
    const RULES: [Rule; 15] = {
        use Rule::*;
        [
            Positive,
            Positive,
            NonNegative,
            NonNegative,
            Positive,
            Positive,
            Positive,
            Positive,
            Positive,
            Positive,
            NonNegative,
            NonNegative,
            NonNegative,
            Finite,
            Finite,
        ]
    };

    /// The fields, in the order of `Parameters::NAMES`.
    fn fields(&mut self) -> [&mut f64; 15] {
        [
            &mut self.m,
            &mut self.j_c,
            &mut self.k_t,
            &mut self.d_t,
            &mut self.a,
            &mut self.sigma,
            &mut self.f1,
            &mut self.f2,
            &mut self.f3,
            &mut self.m1,
            &mut self.m2,
            &mut self.m3,
            &mut self.m4,
            &mut self.l,
            &mut self.l_c,
        ]
    }

    /// Each parameter with its name and sign rule.
    fn table(&self) -> impl Iterator<Item = (&'static str, f64, Rule)> {
        let mut copy = *self;
        let values = copy.fields().map(|v| *v);
        Self::NAMES
            .into_iter()
            .zip(values)
            .zip(Self::RULES)
            .map(|((name, value), rule)| (name, value, rule))
    }

    /// Checks every parameter: each value on its own ([`Parameters::check_each`]), then the rules that
    /// involve several: the inertia about the king pin J_C + m l_C² of eq. (1) finite and positive, and q_crit =
    /// f2/(3 f3) at least [`MIN_Q_CRIT`].
    pub fn validate(&self) -> Result<(), ParameterError> {
        self.check_each()?;
        self.check_combined()
    }

    /// The rules on single values: finite; m, J_C, a, σ, f1, f2, f3, m1 > 0; d_t, k_t, m2, m3, m4 ≥ 0.
    pub fn check_each(&self) -> Result<(), ParameterError> {
        for (name, value, rule) in self.table() {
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
                return Err(ParameterError::single(name, value, rule));
            }
        }
        Ok(())
    }

    /// The rules on several values together, for a set whose values each pass [`Parameters::check_each`]: they
    /// are checked on the whole set (FMI: at the end of Initialization Mode), since the order in which an
    /// importer sets the values must not matter.
    pub fn check_combined(&self) -> Result<(), ParameterError> {
        let inertia = self.inertia();
        if !(inertia.is_finite() && inertia > 0.0) {
            return Err(ParameterError {
                involved: vec![("l_C", self.l_c), ("m", self.m), ("J_C", self.j_c)],
                rule: "the inertia about the king pin J_C + m l_C^2 must be finite and > 0",
            });
        }
        if self.q_crit().is_nan() || self.q_crit() < MIN_Q_CRIT {
            return Err(ParameterError {
                involved: vec![("f2", self.f2), ("f3", self.f3)],
                rule: "q_crit = f2/(3 f3) must be at least 1e-9 m (the switching surfaces must lie apart)",
            });
        }
        Ok(())
    }

    /// These parameters with the tyre of `brush`: its a and σ, and f1–m4 from its coefficients (eqs. 5–6 with the
    /// brush model's, docs/model.md "The brush parameterisation").
    pub fn with_brush(self, brush: &Brush) -> Parameters {
        let ([f1, f2, f3], [m1, m2, m3, m4]) = brush.coefficients();
        Parameters {
            a: brush.a,
            sigma: brush.sigma,
            f1,
            f2,
            f3,
            m1,
            m2,
            m3,
            m4,
            ..self
        }
    }

    /// The moment of inertia about the king pin J = J_C + m l_C² of eq. (1).
    pub fn inertia(&self) -> f64 {
        self.j_c + self.m * self.l_c * self.l_c
    }

    /// The deformation at which the whole contact patch slides, q_crit = f2 / (3 f3): where the brush-model
    /// polynomial of eq. (5) reaches its maximum with zero slope.
    pub fn q_crit(&self) -> f64 {
        tyre::q_crit(self.f2, self.f3)
    }

    /// The saturated lateral force μF_z = F(q_crit) of eq. (5), so that F is continuous at ±q_crit.
    pub fn mu_fz(&self) -> f64 {
        tyre::mu_fz([self.f1, self.f2, self.f3])
    }

    /// The tyre characteristic of these coefficients (eqs. 5-6).
    pub fn tyre(&self) -> tyre::Tyre {
        tyre::Tyre::new(
            [self.f1, self.f2, self.f3],
            [self.m1, self.m2, self.m3, self.m4],
        )
    }

    /// The parameters in Table 1's order (m, J_C, k_t, d_t, a, σ, f1, f2, f3, m1–m4, l, l_C): how they are
    /// persisted.
    pub fn to_array(&self) -> [f64; 15] {
        let mut copy = *self;
        copy.fields().map(|v| *v)
    }

    /// The parameters from [`Parameters::to_array`]'s order. Does not validate.
    pub fn from_array(values: [f64; 15]) -> Parameters {
        let mut p = Parameters::default();
        for (field, value) in p.fields().into_iter().zip(values) {
            *field = value;
        }
        p
    }

    /// Checks one value against the rules on single values (used when it is set, to name the culprit at once;
    /// the rules on several values wait for the whole set, [`Parameters::check_combined`]): `set` changes the one
    /// parameter of the defaults.
    pub fn check_one(set: impl FnOnce(&mut Parameters)) -> Result<(), ParameterError> {
        let mut p = Parameters::default();
        set(&mut p);
        p.check_each()
    }
}

/// The names of the coefficients of eqs. (5)-(6), which the brush model replaces.
const COEFFICIENTS: [&str; 7] = ["f1", "f2", "f3", "m1", "m2", "m3", "m4"];

/// The memory tyre's default resolution (docs/memory.md, "Resolution").
pub const DEFAULT_PATCH_CELLS: u32 = 40;

/// The range of `patch_cells`: fewer than 2 cells cannot hold the patch's shape, more than 2000 cost more than
/// any accuracy needs (the cost grows as the square of the cells).
pub const PATCH_CELLS_RANGE: (u32, u32) = (2, 2000);

/// How the tyre's coefficients are given: the FMU's Integer parameter `tyre_input`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TyreInput {
    /// f1–f3 and m1–m4 as set (Table 1 by default).
    Coefficients = 0,
    /// From the brush model's cornering stiffness, sliding force, a and σ ([`Brush`]); f1–m4 are then unused.
    Brush = 1,
    /// The brush tyre with contact memory (`tyre::memory`, docs/memory.md): C_alpha, F_slide and a, resolved in
    /// `patch_cells` cells; a rigid carcass, so σ and f1–m4 are unused. Co-Simulation only.
    Memory = 2,
}

impl TyreInput {
    /// The input with the FMU's code.
    pub fn from_code(code: i32) -> Option<TyreInput> {
        match code {
            0 => Some(TyreInput::Coefficients),
            1 => Some(TyreInput::Brush),
            2 => Some(TyreInput::Memory),
            _ => None,
        }
    }
}

/// The parameters as an importer sets them: the model's own, and the brush model's, which replace f1–m4 when
/// [`TyreInput::Brush`] is chosen. [`Settings::resolved`] makes the model's parameters of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The model's parameters, f1–m4 as set.
    pub params: Parameters,
    /// Which gives the tyre's coefficients.
    pub tyre_input: TyreInput,
    /// The brush model's cornering stiffness C, N/rad.
    pub c_alpha: f64,
    /// The brush model's sliding force μF_z, N.
    pub f_slide: f64,
    /// The memory tyre's resolution: cells along the patch ([`TyreInput::Memory`]).
    pub patch_cells: u32,
    /// The nominal load F_z0 of the load law, N: where C_alpha, F_slide, a and sigma are given (docs/load.md).
    pub f_z0: f64,
    /// The load law's p_Ky2 ([`tyre::LoadLaw::peak_load_ratio`]).
    pub peak_load_ratio: f64,
    /// The caster's own loads, off by default ([`crate::pitch`]).
    pub pitch: crate::pitch::Pitch,
}

/// The CasterWheel's nominal load by default, N: μ = F_slide / F_z0 = 1 with Table 1's μF_z = 180 N.
pub const DEFAULT_NOMINAL_LOAD: f64 = 180.0;

/// The model the settings give at a vertical load: its parameters, and whether the wheel has lifted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Loaded {
    /// The parameters at the load (at the nominal load for a lifted wheel, whose tyre passes nothing).
    pub params: Parameters,
    /// Below [`tyre::load::LIFT_FRACTION`] of the nominal load: F = M = 0 and q_L held.
    pub lifted: bool,
}

impl Default for Settings {
    /// Table 1, and the brush model's C = f1 σ and μF_z = F(q_crit) of Table 1 (180.3 N/rad, 180.0 N).
    fn default() -> Settings {
        Settings {
            params: Parameters::default(),
            tyre_input: TyreInput::Coefficients,
            c_alpha: 180.3,
            f_slide: 180.0,
            patch_cells: DEFAULT_PATCH_CELLS,
            f_z0: DEFAULT_NOMINAL_LOAD,
            peak_load_ratio: tyre::load::DEFAULT_PEAK_LOAD_RATIO,
            pitch: crate::pitch::Pitch::default(),
        }
    }
}

impl Settings {
    /// The brush model these settings give.
    pub fn brush(&self) -> Brush {
        Brush {
            cornering_stiffness: self.c_alpha,
            sliding_force: self.f_slide,
            a: self.params.a,
            sigma: self.params.sigma,
        }
    }

    /// The model's parameters: those set, with f1–m4 from the brush model where it is chosen.
    pub fn resolved(&self) -> Parameters {
        match self.tyre_input {
            TyreInput::Coefficients => self.params,
            TyreInput::Brush | TyreInput::Memory => self.params.with_brush(&self.brush()),
        }
    }

    /// These settings with the tyre at vertical load `f_z` by `law`, the brush parameters (C_alpha, F_slide, a,
    /// sigma) taken as given at its nominal load (docs/load.md). The coefficients f1–m4 of
    /// [`TyreInput::Coefficients`] are a characteristic measured at one load: they do not follow it. At the
    /// nominal load the settings are these, bit for bit.
    pub fn at_load(&self, law: &tyre::LoadLaw, f_z: f64) -> Settings {
        let at = law.brush_at(&self.brush(), f_z);
        Settings {
            params: Parameters {
                a: at.a,
                sigma: at.sigma,
                ..self.params
            },
            c_alpha: at.cornering_stiffness,
            f_slide: at.sliding_force,
            ..*self
        }
    }

    /// The load law of these settings: nominal load `F_z0`, peak-load ratio `p_Ky2`.
    pub fn load_law(&self) -> tyre::LoadLaw {
        tyre::LoadLaw {
            nominal_load: self.f_z0,
            peak_load_ratio: self.peak_load_ratio,
        }
    }

    /// The model at vertical load `f_z` (docs/load.md): the brush tyres (1 and 2) at the load by the load law, the
    /// coefficients f1–m4 (0) as set; a wheel below the lift threshold lifted, whatever the tyre. At the nominal
    /// load (the input's start value) the parameters are [`Settings::resolved`]'s, bit for bit.
    pub fn resolved_at(&self, f_z: f64) -> Loaded {
        let law = self.load_law();
        let lifted = law.lifted(f_z);
        let params = match self.tyre_input {
            TyreInput::Brush | TyreInput::Memory if !lifted && f_z != self.f_z0 => {
                self.at_load(&law, f_z).resolved()
            }
            _ => self.resolved(),
        };
        Loaded { params, lifted }
    }

    /// The memory tyre at vertical load `f_z` by the settings' load law (docs/load.md): the yaw equation's
    /// parameters and the brush there, none for a lifted wheel. At the nominal load, those of the settings.
    pub fn memory_at(&self, f_z: f64) -> Option<(Parameters, tyre::memory::MemoryBrush)> {
        let law = self.load_law();
        if law.lifted(f_z) {
            return None;
        }
        let at = self.at_load(&law, f_z);
        Some((at.resolved(), at.memory_brush()))
    }

    /// The memory tyre these settings give ([`TyreInput::Memory`]).
    pub fn memory_brush(&self) -> tyre::memory::MemoryBrush {
        tyre::memory::MemoryBrush::new(&self.brush(), self.patch_cells as usize)
    }

    /// The rules on single values ([`Parameters::check_each`]; C and μF_z positive and finite).
    pub fn check_each(&self) -> Result<(), ParameterError> {
        self.params.check_each()?;
        for (name, value) in [("C_alpha", self.c_alpha), ("F_slide", self.f_slide)] {
            if !value.is_finite() {
                return Err(ParameterError::single(name, value, "it must be finite"));
            }
            if value <= 0.0 {
                return Err(ParameterError::single(name, value, "it must be > 0"));
            }
        }
        self.load_law().check().map_err(|_| {
            let (name, value) = if self.f_z0.is_finite() && self.f_z0 > 0.0 {
                ("p_Ky2", self.peak_load_ratio)
            } else {
                ("F_z0", self.f_z0)
            };
            let rule = if value.is_finite() {
                "it must be > 0"
            } else {
                "it must be finite"
            };
            ParameterError::single(name, value, rule)
        })?;
        let pitch = &self.pitch;
        for (name, value) in [("h_C", pitch.h_c), ("h_H", pitch.h_h), ("g", pitch.gravity)] {
            if !value.is_finite() {
                return Err(ParameterError::single(name, value, "it must be finite"));
            }
            if value < 0.0 {
                return Err(ParameterError::single(name, value, "it must be >= 0"));
            }
        }
        let (lo, hi) = PATCH_CELLS_RANGE;
        if !(lo..=hi).contains(&self.patch_cells) {
            return Err(ParameterError::single(
                "patch_cells",
                self.patch_cells.into(),
                "it must lie in 2..=2000",
            ));
        }
        Ok(())
    }

    /// The single-value rules on the defaults with one value changed by `set` (what `fmi2SetReal` checks).
    pub fn check_one(set: impl FnOnce(&mut Settings)) -> Result<(), ParameterError> {
        let mut s = Settings::default();
        set(&mut s);
        s.check_each()
    }

    /// Checks the whole set and gives the model's parameters. A rule broken by the coefficients the brush model
    /// made names the brush model's parameters, which the importer set, not f1–m4.
    pub fn validate(&self) -> Result<Parameters, ParameterError> {
        self.check_each()?;
        let p = self.resolved();
        p.validate().map_err(|e| match self.tyre_input {
            TyreInput::Brush | TyreInput::Memory if e.involved.iter().any(|(n, _)| COEFFICIENTS.contains(n)) => {
                ParameterError {
                    involved: vec![
                        ("C_alpha", self.c_alpha),
                        ("F_slide", self.f_slide),
                        ("a", p.a),
                        ("sigma", p.sigma),
                    ],
                    rule: "the brush model's coefficients (tyre_input = 1) break a rule: q_crit = \
                           3 F_slide sigma / C_alpha must be at least 1e-9 m, and every coefficient finite",
                }
            }
            _ => e,
        })?;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_its_nominal_load_the_tyre_is_the_one_set_and_the_coefficients_follow_the_load_law() {
        let law = tyre::LoadLaw {
            nominal_load: 200.0,
            peak_load_ratio: tyre::load::DEFAULT_PEAK_LOAD_RATIO,
        };
        let brush = Settings {
            tyre_input: TyreInput::Brush,
            ..Settings::default()
        };
        assert_eq!(brush.at_load(&law, 200.0), brush);
        assert_eq!(brush.at_load(&law, 200.0).resolved(), brush.resolved());
        // At 1.5 nominal loads: f1 = C/σ is C_Fy at every load; q_crit = 3 μF_z σ / C grows with the load.
        let (p0, p1) = (brush.resolved(), brush.at_load(&law, 300.0).resolved());
        assert!((p1.f1 - p0.f1).abs() < 1e-12 * p0.f1);
        let q_crit = |s: &Settings| 3.0 * s.f_slide * s.params.sigma / s.c_alpha;
        let k = law.factors(300.0);
        assert!(
            (q_crit(&brush.at_load(&law, 300.0)) - q_crit(&brush) * k.sliding_force).abs()
                < 1e-12 * q_crit(&brush)
        );
        assert!((p1.q_crit() - q_crit(&brush.at_load(&law, 300.0))).abs() < 1e-9 * p1.q_crit());
    }

    /// With the caster's C = f1 σ and μF_z = F(q_crit) of Table 1, the brush model gives Table 1 back: the force
    /// coefficients to 2e-5 (Table 1's own rounding), the torque's within 1.4% (the paper's m_i are 1.3% below
    /// the brush model's a f1/3 …, a constant factor: its pneumatic trail is a little shorter than a/3).
    #[test]
    fn with_the_caster_s_stiffness_and_sliding_force_the_brush_model_gives_table_1() {
        let p = Parameters::default();
        let b = tyre::Brush {
            cornering_stiffness: p.f1 * p.sigma,
            sliding_force: p.mu_fz(),
            a: p.a,
            sigma: p.sigma,
        };
        let (f, m) = b.coefficients();
        let rel = |got: f64, want: f64| (got - want).abs() / want;
        for (got, want) in f.iter().zip([p.f1, p.f2, p.f3]) {
            assert!(rel(*got, want) < 2e-5, "{got} against {want}");
        }
        let ratios: Vec<f64> = m
            .iter()
            .zip([p.m1, p.m2, p.m3, p.m4])
            .map(|(got, want)| got / want)
            .collect();
        for r in &ratios {
            assert!((r - 1.0).abs() < 0.014, "{ratios:?}");
            assert!((r - ratios[0]).abs() < 2e-3, "{ratios:?}");
        }
    }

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
        type Set = fn(&mut Parameters, f64);
        let (m, sigma, d_t, m4, l): (Set, Set, Set, Set, Set) = (
            |p, x| p.m = x,
            |p, x| p.sigma = x,
            |p, x| p.d_t = x,
            |p, x| p.m4 = x,
            |p, x| p.l = x,
        );
        for (var, set, bad) in [
            ("m", m, 0.0),
            ("m", m, -1.0),
            ("sigma", sigma, f64::NAN),
            ("d_t", d_t, -0.1),
            ("m4", m4, f64::INFINITY),
            ("l", l, f64::NEG_INFINITY),
        ] {
            let err = Parameters::check_one(|p| set(p, bad)).unwrap_err();
            assert_eq!(err.name(), var);
            assert!(err.value().to_bits() == bad.to_bits());
            assert!(err.to_string().contains(var));
        }
        // Zero is legal where the rule is >= 0, and any finite caster length is.
        Parameters::check_one(|p| p.k_t = 0.0).unwrap();
        Parameters::check_one(|p| p.m2 = 0.0).unwrap();
        Parameters::check_one(|p| p.l = -0.2).unwrap();
        // J_C + m l_C^2 overflows for a huge l_C: a rule on three values, which the whole set is checked for.
        Parameters::check_one(|p| p.l_c = 1e200).unwrap();
        let e = Parameters {
            l_c: 1e200,
            ..Parameters::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(
            e.involved.iter().map(|(n, _)| *n).collect::<Vec<_>>(),
            ["l_C", "m", "J_C"]
        );
        assert!(
            e.to_string()
                .contains("l_C = 1e200, m = 5.236, J_C = 0.164"),
            "{e}"
        );
    }

    #[test]
    fn switching_surfaces_closer_than_a_nanometre_are_refused() {
        let mut p = Parameters::default();
        p.f2 = 3.0 * p.f3 * 1e-10;
        let e = p.validate().unwrap_err();
        assert_eq!(e.name(), "f2");
        assert!(e.rule.contains("q_crit"), "{e}");
        assert!(
            e.to_string().contains("f2 = ") && e.to_string().contains("f3 = "),
            "{e}"
        );
        p.f2 = 3.0 * p.f3 * 2e-9;
        assert_eq!(p.validate(), Ok(()));
    }

    /// Rules on several values hold for the set, not for one value against the defaults of the others: a pair
    /// valid only together passes the single-value checks in either order of setting, and so does a pair invalid
    /// only together, which the whole set then refuses.
    #[test]
    fn rules_on_several_values_judge_the_set_in_either_order() {
        type Set = fn(&mut Parameters);
        let check = |first: Set, second: Set| {
            // What an importer's two calls see (each against the defaults), then the set they make.
            let single = Parameters::check_one(first).and(Parameters::check_one(second));
            let mut p = Parameters::default();
            first(&mut p);
            second(&mut p);
            (single, p.validate())
        };
        // f2 = f3 = 1e-6: q_crit = 0.33 m, legal, though either alone against the defaults is not.
        let (f2_small, f3_small): (Set, Set) = (|p| p.f2 = 1e-6, |p| p.f3 = 1e-6);
        for (a, b) in [(f2_small, f3_small), (f3_small, f2_small)] {
            assert_eq!(check(a, b), (Ok(()), Ok(())));
        }
        // f2 = 1e-6 with f3 = 1e6: each value legal alone, q_crit = 3.3e-13 m together.
        let f3_large: Set = |p| p.f3 = 1e6;
        for (a, b) in [(f2_small, f3_large), (f3_large, f2_small)] {
            let (single, whole) = check(a, b);
            assert_eq!(single, Ok(()));
            let e = whole.unwrap_err();
            assert_eq!(e.involved, [("f2", 1e-6), ("f3", 1e6)]);
        }
        // A huge f3 alone is legal: with the default f2 it makes q_crit too small, which only the set shows.
        assert!(Parameters::check_one(|p| p.f3 = 1e30).is_ok());
        assert!(Parameters {
            f3: 1e30,
            ..Parameters::default()
        }
        .validate()
        .is_err());
        // l_C = 1e154 overflows J_C + m l_C^2 with m = 5.236 but not with m = 1e-300.
        let (l_huge, m_tiny): (Set, Set) = (|p| p.l_c = 1e154, |p| p.m = 1e-300);
        for (a, b) in [(l_huge, m_tiny), (m_tiny, l_huge)] {
            assert_eq!(check(a, b), (Ok(()), Ok(())));
        }
        let mut p = Parameters::default();
        l_huge(&mut p);
        assert_eq!(p.validate().unwrap_err().name(), "l_C");
    }
}
