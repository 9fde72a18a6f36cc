//! Accuracy knobs of the physical model: table sizes, samples per ray and the number
//! of wavelength bins, with three presets. `examples/physical_frontier.rs` measures what
//! each knob costs and buys.

use super::multiple::MultipleScatteringSize;
use super::skyview::SkyViewSize;
use super::spectrum::{MAX_BINS, MIN_BINS};
use std::fmt;
use std::str::FromStr;

/// A preset of the accuracy knobs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Quality {
    /// Fast previews of daylight: about 3 % in luminance from `reference` (measured
    /// 2.4–3.2 %); with the sun more than 3° below the horizon it does not converge.
    Draft,
    /// The default: tables sized for a 64-segment dome in well under 50 ms per sky.
    #[default]
    Default,
    /// For comparisons and tests: every knob about doubled or more, all 48 wavelength cells.
    Reference,
}

impl Quality {
    /// Every preset, in `--help` order.
    pub const ALL: &'static [Quality] = &[Quality::Draft, Quality::Default, Quality::Reference];

    /// The preset's name (`draft`, `default`, `reference`).
    pub fn name(self) -> &'static str {
        match self {
            Quality::Draft => "draft",
            Quality::Default => "default",
            Quality::Reference => "reference",
        }
    }

    /// The preset's knobs.
    pub fn knobs(self) -> Knobs {
        match self {
            Quality::Draft => Knobs {
                bins: 12,
                transmittance_mu: 128,
                transmittance_r: 32,
                transmittance_steps: 64,
                multiple: MultipleScatteringSize {
                    mu_s: 16,
                    r: 16,
                    directions: 32,
                    steps: 12,
                },
                sky_view: SkyViewSize {
                    azimuth: 16,
                    up: 24,
                    down: 8,
                    steps: 20,
                },
            },
            Quality::Default => Knobs {
                bins: 16,
                transmittance_mu: 256,
                transmittance_r: 64,
                transmittance_steps: 128,
                multiple: MultipleScatteringSize {
                    mu_s: 64,
                    r: 16,
                    directions: 64,
                    steps: 20,
                },
                sky_view: SkyViewSize {
                    azimuth: 32,
                    up: 48,
                    down: 16,
                    steps: 40,
                },
            },
            Quality::Reference => Knobs {
                bins: 48,
                transmittance_mu: 512,
                transmittance_r: 128,
                transmittance_steps: 256,
                multiple: MultipleScatteringSize {
                    mu_s: 64,
                    r: 64,
                    directions: 128,
                    steps: 40,
                },
                sky_view: SkyViewSize {
                    azimuth: 64,
                    up: 128,
                    down: 32,
                    steps: 128,
                },
            },
        }
    }
}

impl fmt::Display for Quality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Quality {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Quality::ALL
            .iter()
            .copied()
            .find(|q| q.name() == s)
            .ok_or_else(|| format!("unknown quality {s:?}: use draft, default or reference"))
    }
}

/// The accuracy knobs. Values are clamped into their working ranges by
/// [`Knobs::clamped`] (tables at least 2 texels a side, at least one sample per ray,
/// 12 … 48 wavelength bins).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Knobs {
    /// Wavelength bins (12 … 48): groups of the 48 cells of 10 nm from 360 to 840 nm.
    pub bins: usize,
    /// Transmittance table texels along `μ`.
    pub transmittance_mu: usize,
    /// Transmittance table texels along `r`.
    pub transmittance_r: usize,
    /// Samples per ray of the transmittance table.
    pub transmittance_steps: usize,
    /// The multiple-scattering table (Hillaire 2020 §5.5).
    pub multiple: MultipleScatteringSize,
    /// The sky-view table (Hillaire 2020 §5.3), built per sun.
    pub sky_view: SkyViewSize,
}

impl Knobs {
    /// The knobs in their working ranges.
    pub fn clamped(self) -> Self {
        let c = |v: usize, lo: usize| v.clamp(lo, 8192);
        Knobs {
            bins: self.bins.clamp(MIN_BINS, MAX_BINS),
            transmittance_mu: c(self.transmittance_mu, 2),
            transmittance_r: c(self.transmittance_r, 2),
            transmittance_steps: c(self.transmittance_steps, 1),
            multiple: MultipleScatteringSize {
                mu_s: c(self.multiple.mu_s, 2),
                r: c(self.multiple.r, 2),
                directions: c(self.multiple.directions, 4),
                steps: c(self.multiple.steps, 1),
            },
            sky_view: SkyViewSize {
                azimuth: c(self.sky_view.azimuth, 2),
                up: c(self.sky_view.up, 2),
                down: c(self.sky_view.down, 2),
                steps: c(self.sky_view.steps, 1),
            },
        }
    }

    /// Every table size and sample count doubled (bins doubled up to 48): the
    /// convergence test's step.
    pub fn doubled(self) -> Self {
        Knobs {
            bins: (self.bins * 2).min(MAX_BINS),
            transmittance_mu: self.transmittance_mu * 2,
            transmittance_r: self.transmittance_r * 2,
            transmittance_steps: self.transmittance_steps * 2,
            multiple: MultipleScatteringSize {
                mu_s: self.multiple.mu_s * 2,
                r: self.multiple.r * 2,
                directions: self.multiple.directions * 2,
                steps: self.multiple.steps * 2,
            },
            sky_view: SkyViewSize {
                azimuth: self.sky_view.azimuth * 2,
                up: self.sky_view.up * 2,
                down: self.sky_view.down * 2,
                steps: self.sky_view.steps * 2,
            },
        }
    }
}

/// The keys of [`Knobs::with_overrides`], as `--knobs` lists them.
pub const KNOB_KEYS: &str = "bins=N (12-48), transmittance=MUxR, transmittance-steps=N, multiple=MU_SxR, multiple-directions=N, multiple-steps=N, sky-view=AZIMUTHxUPxDOWN, sky-view-steps=N (sizes 2-8192, directions 4-8192, steps 1-8192)";

impl Knobs {
    /// These knobs with some replaced from a list `key=value,…` (keys in [`KNOB_KEYS`]);
    /// each value is checked against its range (the same as [`Knobs::clamped`]'s),
    /// never clamped silently.
    pub fn with_overrides(self, list: &str) -> Result<Self, crate::error::ParameterError> {
        use crate::error::{Parameter, ParameterError};
        let bad =
            |item: &str, why: String| ParameterError::new(Parameter::Knobs, item, KNOB_KEYS, why);
        let mut k = self;
        for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (key, value) = item
                .split_once('=')
                .ok_or_else(|| bad(item, "each knob is key=value".into()))?;
            let numbers = |n: usize, lo: usize, hi: usize| -> Result<Vec<usize>, ParameterError> {
                let v: Vec<usize> = value
                    .split('x')
                    .map(|p| p.trim().parse::<usize>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| {
                        bad(item, format!("{key} takes {n} whole number(s) joined by x"))
                    })?;
                if v.len() != n {
                    return Err(bad(item, format!("{key} takes {n} number(s) joined by x")));
                }
                if let Some(x) = v.iter().find(|&&x| !(lo..=hi).contains(&x)) {
                    return Err(bad(item, format!("{x} is outside {lo} to {hi} for {key}")));
                }
                Ok(v)
            };
            const SIZE: (usize, usize) = (2, 8192);
            match key.trim() {
                "bins" => k.bins = numbers(1, MIN_BINS, MAX_BINS)?[0],
                "transmittance" => {
                    let v = numbers(2, SIZE.0, SIZE.1)?;
                    (k.transmittance_mu, k.transmittance_r) = (v[0], v[1]);
                }
                "transmittance-steps" => k.transmittance_steps = numbers(1, 1, 8192)?[0],
                "multiple" => {
                    let v = numbers(2, SIZE.0, SIZE.1)?;
                    (k.multiple.mu_s, k.multiple.r) = (v[0], v[1]);
                }
                "multiple-directions" => k.multiple.directions = numbers(1, 4, 8192)?[0],
                "multiple-steps" => k.multiple.steps = numbers(1, 1, 8192)?[0],
                "sky-view" => {
                    let v = numbers(3, SIZE.0, SIZE.1)?;
                    (k.sky_view.azimuth, k.sky_view.up, k.sky_view.down) = (v[0], v[1], v[2]);
                }
                "sky-view-steps" => k.sky_view.steps = numbers(1, 1, 8192)?[0],
                other => return Err(bad(item, format!("unknown knob {other:?}"))),
            }
        }
        Ok(k)
    }
}
