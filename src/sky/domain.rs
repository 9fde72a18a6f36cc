//! A model's valid domain as data: each bounded input with its range, the text shown
//! to users, and why the range ends where it does. The CLI's `--help` ranges and every
//! refusal message come from here.

use crate::error::{Parameter, ParameterError};
use crate::frame::SkyAngles;
use crate::sky::Conditions;

/// One bounded input: `min ≤ value ≤ max` in library units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// Which input.
    pub parameter: Parameter,
    /// Smallest allowed value (library units: radians for angles).
    pub min: f64,
    /// Largest allowed value (library units).
    pub max: f64,
    /// Factor from library units to the units users see (180/π for angles, else 1).
    pub shown_per_unit: f64,
    /// The range as users read it, e.g. `1.7 ≤ T ≤ 10`.
    pub allowed: &'static str,
    /// Why values below `min` are refused.
    pub below: &'static str,
    /// Why values above `max` are refused.
    pub above: &'static str,
}

impl Bound {
    /// Checks `value` (library units); the error shows it in user units, with the digits
    /// it takes to show it outside the range ([`crate::error::shown_outside`]).
    pub fn check(&self, value: f64) -> Result<f64, ParameterError> {
        if (self.min..=self.max).contains(&value) {
            return Ok(value);
        }
        let why = if !value.is_finite() {
            "the value must be a finite number"
        } else if value < self.min {
            self.below
        } else {
            self.above
        };
        Err(ParameterError::new(
            self.parameter,
            crate::error::shown_outside(value * self.shown_per_unit, |v| {
                (self.min * self.shown_per_unit..=self.max * self.shown_per_unit).contains(&v)
            }),
            self.allowed,
            why,
        ))
    }
}

/// The inputs a model accepts, each with its range: a list of [`Bound`]s keyed by
/// [`Parameter`]. An input the list does not name is not used by the model, so a flag
/// that sets it has no effect there (the CLI refuses such flags).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Domain {
    bounds: &'static [Bound],
}

impl Domain {
    /// A domain of these bounds (one per parameter).
    pub const fn new(bounds: &'static [Bound]) -> Self {
        Self { bounds }
    }

    /// Every bounded input, in the order the model lists them.
    pub fn bounds(&self) -> &'static [Bound] {
        self.bounds
    }

    /// The bound of `parameter`, if the model uses it.
    pub fn bound(&self, parameter: Parameter) -> Option<&'static Bound> {
        self.bounds.iter().find(|b| b.parameter == parameter)
    }

    /// Whether the model reads `parameter`.
    pub fn uses(&self, parameter: Parameter) -> bool {
        self.bound(parameter).is_some()
    }

    /// Checks `value` against the bound of `parameter`; a parameter the model does not
    /// use is not checked.
    pub fn check(&self, parameter: Parameter, value: f64) -> Result<f64, ParameterError> {
        match self.bound(parameter) {
            Some(b) => b.check(value),
            None => Ok(value),
        }
    }

    /// The largest sun zenith angle (radians) the model accepts (π/2, the horizon, for a
    /// model that lists none).
    pub fn sun_zenith_max(&self) -> f64 {
        self.bound(Parameter::SunZenith)
            .map_or(std::f64::consts::FRAC_PI_2, |b| b.max)
    }

    /// Checks the conditions that are constant over a sequence: every input of
    /// `conditions` the model uses.
    pub fn check_conditions(&self, c: &Conditions) -> Result<(), ParameterError> {
        for b in self.bounds {
            if let Some(value) = c.value(b.parameter) {
                b.check(value)?;
            }
        }
        Ok(())
    }

    /// Checks a sun position (zenith against the model; azimuth one turn either way).
    pub fn check_sun(&self, sun: SkyAngles) -> Result<(), ParameterError> {
        self.check(Parameter::SunZenith, sun.zenith)?;
        SUN_AZIMUTH.check(sun.azimuth)?;
        Ok(())
    }
}

/// The compass azimuth accepted by every model: one turn either way, wrapped into
/// [0, 2π) after the check.
pub const SUN_AZIMUTH: Bound = Bound {
    parameter: Parameter::SunAzimuth,
    min: -std::f64::consts::TAU,
    max: std::f64::consts::TAU,
    shown_per_unit: 180.0 / std::f64::consts::PI,
    allowed: "-360 ≤ φs ≤ 360 (degrees, compass bearing from north toward east)",
    below: "a compass bearing is one turn at most either way (0 = north, 90 = east)",
    above: "a compass bearing is one turn at most either way (0 = north, 90 = east)",
};

/// Ground albedo: a reflectance, between black and white.
pub const GROUND_ALBEDO: Bound = Bound {
    parameter: Parameter::GroundAlbedo,
    min: 0.0,
    max: 1.0,
    shown_per_unit: 1.0,
    allowed: "0 ≤ ρ ≤ 1",
    below: "a reflectance cannot be negative",
    above: "a Lambertian ground cannot reflect more light than it receives",
};
