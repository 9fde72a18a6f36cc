//! The `timelapse` subcommand (a sequence): its flags validated into a sequence, and its run.

use super::*;

/// `90s`, `10m`, `1h` or plain seconds.
pub(super) fn parse_step(s: &str) -> Result<f64, String> {
    let bad = || {
        format!("--step '{s}' is not a time step: seconds, or a number with s, m or h (e.g. 90s, 10m, 1h)")
    };
    let t = s.trim();
    let (num, unit) = match t.char_indices().last() {
        Some((i, 's')) => (&t[..i], 1.0),
        Some((i, 'm')) => (&t[..i], 60.0),
        Some((i, 'h')) => (&t[..i], 3600.0),
        _ => (t, 1.0),
    };
    let v: f64 = num.trim().parse().map_err(|_| bad())?;
    Ok(v * unit)
}

pub(super) fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || {
        format!("--shard '{s}' is not K/N: two whole numbers with 1 <= K <= N <= 100000, e.g. --shard 1/4")
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    Ok((
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    ))
}

/// The elevation range of `--elevation`, metres: below the Dead Sea (−430 m) to above
/// Everest (8849 m), as the terrain heights.
const ELEVATION_RANGE_M: (f64, f64) = (-1000.0, 10000.0);

pub(super) fn validate_timelapse(
    t: TimelapseFlags,
    m: &clap::ArgMatches,
) -> Result<TimelapseArgs, String> {
    refuse_idle_flags(m, &t.dome, false)?;
    let max_error = t
        .dome
        .max_error
        .map(domegen::pipeline::max_error::MaxError::new)
        .transpose()
        .map_err(|e| usage(&e))?;
    let (model, settings) = dome_settings(&t.dome, t.elevation.max(0.0))?;
    let (lo, hi) = ELEVATION_RANGE_M;
    if !(lo..=hi).contains(&t.elevation) {
        return Err(format!(
            "--elevation {} is outside the allowed range -1000 to 10000 m: below the Dead Sea to above Everest, where the standard atmosphere sets the refraction",
            domegen::error::shown(t.elevation)
        ));
    }
    let parallelism = std::thread::available_parallelism().map_or(1, |n| n.get());
    if t.jobs > 4 * parallelism {
        return Err(format!(
            "--jobs {} is outside the allowed range 0 to {} (4 x the {parallelism} available cores; 0 = all cores): more threads only add memory",
            t.jobs,
            4 * parallelism
        ));
    }
    let observer =
        Observer::with_standard_atmosphere(t.lat, t.lon, t.elevation).map_err(|e| usage(&e))?;
    let offset = UtcDateTime::parse_utc_offset(t.utc_offset.trim()).map_err(|e| usage(&e))?;
    let step = parse_step(&t.step)?;
    let sequence = timelapse::Sequence::new(
        observer,
        t.date.trim(),
        t.start.trim(),
        t.end.trim(),
        step,
        offset,
    )
    .map_err(|e| usage(&e))?;
    let workers = if t.jobs == 0 { parallelism } else { t.jobs } as u64;
    let mut est = domegen::pipeline::budget::Estimate::default();
    {
        use domegen::pipeline::budget as b;
        let v = settings.dome.vertex_count();
        est.add(format!("mesh {v} vertices"), v * b::MESH_BYTES_PER_VERTEX);
        let texels = settings
            .texture
            .map_or(0, |t| t.width() as u64 * t.height() as u64);
        est.add(
            format!("{workers} workers x one frame"),
            workers.saturating_mul(
                v * b::FRAME_BYTES_PER_VERTEX + texels * b::TEXTURE_BYTES_PER_TEXEL,
            ),
        );
    }
    check_memory(&est, memory_limit(&t.dome.max_memory)?)?;
    let shard = match t.shard.as_deref() {
        Some(s) => {
            let (k, n) = parse_shard(s)?;
            timelapse::Shard::new(k, n).map_err(|e| usage(&e))?
        }
        None => timelapse::Shard::default(),
    };
    // Checked here, created only when the run starts: validation has no side effects.
    let out_dir = t.out_dir;
    if out_dir.exists() && !out_dir.is_dir() {
        return Err(format!(
            "--out-dir {}: exists and is not a folder; give a folder for the frames",
            out_dir.display()
        ));
    }
    if !out_dir.exists() {
        let parent = domegen::export::stage::parent_dir(&out_dir);
        if !parent.is_dir() {
            return Err(format!(
                "--out-dir {}: does not exist, and its parent {} is not a folder to create it in",
                out_dir.display(),
                parent.display()
            ));
        }
    }
    Ok(TimelapseArgs {
        sequence,
        model,
        settings,
        options: timelapse::RunOptions {
            out_dir,
            resume: t.resume,
            shard,
            progress: !t.no_progress,
            threads: t.jobs,
            sun_light: t.dome.sun_light,
            sun_disc: t.dome.sun_disc,
            night: t.night,
            overwrite: t.overwrite,
        },
        max_error,
    })
}

pub(super) fn run_timelapse(t: &TimelapseArgs) -> Result<String, Error> {
    use timelapse::FrameStatus as S;
    if !t.options.out_dir.is_dir() {
        std::fs::create_dir(&t.options.out_dir).map_err(|source| Error::Io {
            context: format!("creating --out-dir {}", t.options.out_dir.display()),
            source,
        })?;
    }
    let r = match t.max_error {
        Some(b) => timelapse::run_max_error(&t.sequence, &t.model, &t.settings, &t.options, b)?,
        None => timelapse::run(&t.sequence, &t.model, &t.settings, &t.options)?,
    };
    let chosen = match &r.max_error {
        Some(c) => format!(
            "; one mesh for every frame: {} segments x {} rings ({} vertices), worst frame max ΔE00 {:.3} (bound {}), {} frames searched in {} passes",
            c.segments,
            c.rings,
            c.vertices,
            c.worst_de00,
            t.max_error.map_or(0.0, |b| b.get()),
            c.searched.len(),
            c.passes
        ),
        None => String::new(),
    };
    Ok(format!(
        "wrote {} of {} frames to {} in {:.2} s ({} kept, {} below the horizon, {} left to other shards); manifest {}{chosen}",
        r.count(S::Written),
        r.statuses.len(),
        t.options.out_dir.display(),
        r.elapsed.as_secs_f64(),
        r.count(S::Present),
        r.count(S::BelowHorizon) + r.count(S::Night),
        r.count(S::Missing),
        r.manifest.display()
    ))
}
