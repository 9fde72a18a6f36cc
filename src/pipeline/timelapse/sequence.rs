//! A sequence: its frame times in UTC and local time, the observer, and shards.

use super::*;

/// Most frames in one sequence, and so most shards a sequence splits into.
pub const FRAMES_MAX: usize = 100_000;

/// The time step's range, seconds: at most one frame per second, at least one per day.
pub const STEP_RANGE_S: (f64, f64) = (1.0, 86_400.0);

/// Most worker threads a sequence runs per available core: more only add memory.
pub const THREADS_PER_CORE_MAX: usize = 4;

/// The frames of a sequence: a place, a local date, a span of local times and a step.
#[derive(Debug, Clone, PartialEq)]
pub struct Sequence {
    observer: Observer,
    frames: Vec<FrameTime>,
    pub(super) description: serde_json::Value,
}

/// One frame's time.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameTime {
    /// Position in the sequence, from 0.
    pub index: usize,
    /// The instant, UTC.
    pub utc: UtcDateTime,
    /// Local civil time, ISO 8601 with its offset (e.g. `2003-10-17T12:30:30-07:00`).
    pub local: String,
}

/// Formats a UTC offset in minutes as `±HH:MM`.
pub fn format_utc_offset(minutes: i32) -> String {
    let sign = if minutes < 0 { '-' } else { '+' };
    let m = minutes.unsigned_abs();
    format!("{sign}{:02}:{:02}", m / 60, m % 60)
}

pub(super) fn local_iso(utc: &UtcDateTime, offset_minutes: i32) -> String {
    let local = utc
        .plus_seconds(60.0 * offset_minutes as f64)
        .expect("a valid UTC time shifted by at most 18 h stays in range");
    let iso = local.to_iso8601();
    format!(
        "{}{}",
        iso.trim_end_matches('Z'),
        format_utc_offset(offset_minutes)
    )
}

/// A duration in whole seconds as the help states it: "90 s", "10 min", "24 h".
pub fn duration_text(seconds: f64) -> String {
    if seconds >= 3600.0 && seconds % 3600.0 == 0.0 {
        format!("{} h", seconds / 3600.0)
    } else if seconds >= 60.0 && seconds % 60.0 == 0.0 {
        format!("{} min", seconds / 60.0)
    } else {
        format!("{seconds} s")
    }
}

pub(super) fn bad(
    parameter: Parameter,
    value: impl std::fmt::Display,
    allowed: impl Into<std::borrow::Cow<'static, str>>,
    why: impl Into<std::borrow::Cow<'static, str>>,
) -> ParameterError {
    ParameterError::new(parameter, value, allowed, why)
}

impl Sequence {
    /// Builds the sequence from local date `date` ("YYYY-MM-DD"), local `start` and `end`
    /// ("HH:MM[:SS]", end inclusive; an end before the start runs past midnight), a
    /// step in seconds, and the UTC offset (local − UTC) in minutes.
    pub fn new(
        observer: Observer,
        date: &str,
        start: &str,
        end: &str,
        step_s: f64,
        utc_offset_minutes: i32,
    ) -> Result<Self, ParameterError> {
        // Its own refusal says what is wrong: the form, the month, the day, or the
        // supported years.
        let (y, mo, d) = UtcDateTime::parse_date(date)?;
        let parse_time = |t: &str, p: Parameter| {
            UtcDateTime::parse_time(t).map_err(|_| {
                bad(
                    p,
                    t,
                    "HH:MM or HH:MM:SS, 00:00 to 23:59:59",
                    "a local clock time",
                )
            })
        };
        let (sh, sm, ss) = parse_time(start, Parameter::StartTime)?;
        let (eh, em, es) = parse_time(end, Parameter::EndTime)?;
        let steps = STEP_RANGE_S.0..=STEP_RANGE_S.1;
        if !steps.contains(&step_s) {
            return Err(bad(
                Parameter::Step,
                crate::error::shown_outside(step_s, |s| steps.contains(&s)),
                format!(
                    "{} to {}",
                    duration_text(STEP_RANGE_S.0),
                    duration_text(STEP_RANGE_S.1)
                ),
                "at least one frame per day and at most one per second",
            ));
        }
        // Blames the offset or, for a UTC time outside the supported years, the date.
        let first = UtcDateTime::from_local(y, mo, d, sh, sm, ss, utc_offset_minutes)?;
        let start_s = (sh * 3600 + sm * 60) as f64 + ss;
        let mut end_s = (eh * 3600 + em * 60) as f64 + es;
        if end_s < start_s {
            end_s += 86_400.0; // runs past midnight
        }
        let count = ((end_s - start_s) / step_s + 1e-9).floor() as usize + 1;
        if count > FRAMES_MAX {
            return Err(bad(
                Parameter::Step,
                crate::error::shown(step_s),
                format!("at most {FRAMES_MAX} frames per sequence"),
                "use a longer step or a shorter span",
            ));
        }
        let frames = (0..count)
            .map(|i| {
                let utc = first.plus_seconds(i as f64 * step_s).map_err(|_| {
                    bad(
                        Parameter::Date,
                        date,
                        "YYYY-MM-DD, years 1583 to 5999",
                        "the sequence's frames leave the supported years in UTC (local time minus the UTC offset)",
                    )
                })?;
                Ok(FrameTime {
                    index: i,
                    local: local_iso(&utc, utc_offset_minutes),
                    utc,
                })
            })
            .collect::<Result<Vec<_>, ParameterError>>()?;
        let description = serde_json::json!({
            "latitude_deg": observer.latitude_deg(),
            "longitude_deg": observer.longitude_deg(),
            "elevation_m": observer.elevation_m(),
            "date_local": date,
            "start_local": start,
            "end_local": end,
            "step_s": step_s,
            "utc_offset": format_utc_offset(utc_offset_minutes),
            "sun_position": "NREL SPA (Reda & Andreas 2004), topocentric, refraction for a standard atmosphere; delta T by Espenak & Meeus",
        });
        Ok(Self {
            observer,
            frames,
            description,
        })
    }

    /// The frames.
    pub fn frames(&self) -> &[FrameTime] {
        &self.frames
    }

    /// The observer.
    pub fn observer(&self) -> &Observer {
        &self.observer
    }

    /// The sun seen at a frame's time.
    pub fn sun_at(&self, frame: &FrameTime) -> solar::SolarPosition {
        solar::spa_with_estimated_delta_t(&frame.utc, &self.observer)
    }

    /// Digits in zero-padded frame numbers (at least 4).
    pub fn digits(&self) -> usize {
        self.frames.len().saturating_sub(1).to_string().len().max(4)
    }

    /// The file name of a frame: `frame-0000.glb`, zero-padded and sortable.
    pub fn file_name(&self, frame: &FrameTime) -> String {
        format!("frame-{:0width$}.glb", frame.index, width = self.digits())
    }
}

/// Which part of a sequence this run renders: frames with `index % count == index_k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    k: usize,
    n: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { k: 1, n: 1 }
    }
}

impl Shard {
    /// Shard `k` of `n`, counted from 1 as `split -n K/N`, Playwright and Jest do:
    /// 1 ≤ k ≤ n ≤ [`FRAMES_MAX`]. Shards `1/n` … `n/n` together make one run.
    pub fn new(k: usize, n: usize) -> Result<Self, ParameterError> {
        let why = if n == 0 {
            "N is the number of shards and must be at least 1".into()
        } else if n > FRAMES_MAX {
            format!("N may be at most {FRAMES_MAX}, the most frames a sequence has")
        } else if k == 0 {
            "shards count from 1 (1/N is the first, N/N the last), as split -n K/N does".into()
        } else if k > n {
            "K names one of the N shards, so K may be at most N".into()
        } else {
            return Ok(Self { k, n });
        };
        Err(bad(
            Parameter::Shard,
            format!("{k}/{n}"),
            format!("K/N with 1 ≤ K ≤ N ≤ {FRAMES_MAX}"),
            why,
        ))
    }
    /// Whether this shard renders frame `index` (counted from 0): shard K of N renders
    /// frames K − 1, K − 1 + N, K − 1 + 2N, …
    pub fn owns(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }

    /// K and N, counted from 1.
    pub fn parts(&self) -> (usize, usize) {
        (self.k, self.n)
    }
}
