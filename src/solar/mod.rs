//! Sun position from date, time and place: the NREL Solar Position Algorithm (SPA).
//!
//! The SPA is I. Reda and A. Andreas, "Solar Position Algorithm for Solar Radiation
//! Applications", NREL/TP-560-34302 (2003, revised January 2008; Solar Energy 76(5),
//! 2004), called "the paper" below; equation numbers are the paper's. It quotes ±0.0003°
//! in zenith and azimuth for the years −2000 to 6000. The algorithm itself, its tables,
//! the refraction formula (equation 42) and the ΔT fits come from the `solar-positioning`
//! crate (MIT); civil dates, times and fixed UTC offsets from `chrono`. What stays here:
//!
//! - [`UtcDateTime`] (`civil.rs`): the strict text formats the CLI accepts (date, time of
//!   day, UTC offset, ISO 8601) with typed errors, and the supported years;
//! - [`Observer`] (`observer.rs`): validated place and air, and the ISO 2533 standard
//!   atmosphere that gives pressure and temperature from the elevation (the crate has none);
//! - [`spa`] and friends (`position.rs`): the calls into the crate, with the apparent and
//!   the geometric zenith side by side, and a ΔT estimate that covers every supported
//!   year (the crate's stops at 3000).
//!
//! Conventions: angles are degrees (`_deg`), distances metres (`_m`); longitude is
//! positive **east** of Greenwich (the paper's σ); azimuths are **compass bearings**
//! (from north toward east, [0°, 360°) — the sense of `crate::frame`'s φ); times are UTC
//! (more exactly UT1; the sub-second UT1 − UTC difference is ignored) and ΔT = TT − UT1
//! in seconds is an explicit input of [`spa`]. Every error is a
//! [`crate::error::ParameterError`] naming the parameter, its value, the allowed range
//! and why.

mod civil;
mod observer;
mod position;

pub use civil::{is_leap_year, UtcDateTime, MAX_YEAR, MIN_YEAR};
pub use observer::{Observer, ELEVATION_RANGE_M, LATITUDE_RANGE_DEG, LONGITUDE_RANGE_DEG};
pub use position::{
    delta_t_estimate, geocentric, refraction_deg, spa, spa_with_estimated_delta_t, Geocentric,
    SolarPosition, DEFAULT_ATMOS_REFRACT_DEG, SUN_RADIUS_DEG,
};
