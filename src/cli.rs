//! Command-line flags: parsed raw by clap, then turned once into validated library
//! types. Nothing below this module sees a flag string.

use clap::Parser;
use domegen::bake::{ColourEncoding, Precision, TextureSpec};
use domegen::colour::Tonemap;
use domegen::dome::DomeSpec;
use domegen::generate::{self, DomeSettings, PreviewRequest};
use domegen::sky::{self, Preetham1999};
use domegen::{Error, Parameter, ParameterError};
use std::path::PathBuf;

const AFTER_HELP: &str = "\
Frame: glTF +Y up, metres; north = -Z, east = +X. --sun 30,90 puts the sun 30° from the
zenith (60° above the horizon) due east.

Valid domain of the Preetham et al. 1999 fit: 1.7 <= T <= 10 and 0 <= THETA <= 90.
Below T = 1.7 the fit gives negative luminance (and divides by zero at T = 1.643); above
T = 10 it was never fitted and turns negative with a low sun; a sun below the horizon is
outside the model. Such values are refused with exit code 2.

Output: one .glb with one unlit mesh. Without --texture the sky is in COLOR_0 (linear,
clamped to [0, 1]); with --texture it is an sRGB PNG in baseColorTexture and COLOR_0 is
left out, so the sky never shows as texture x COLOR_0. The file is read back and verified
before it is renamed into place; a failed run leaves no file.

Exit codes: 0 written, 2 bad input (nothing written), 1 failure while writing.";

/// Bakes a Preetham 1999 daylight sky into a hemisphere sky-dome glTF binary (.glb).
#[derive(Debug, Parser)]
#[command(name = "domegen", version, after_help = AFTER_HELP)]
pub struct RawArgs {
    /// Output .glb file (its folder must exist).
    #[arg(default_value = "out/sky.glb", value_name = "OUT.glb")]
    pub output: PathBuf,

    /// Vertices around each ring, 3 to 65536. More segments resolve the sun's glow
    /// and the horizon band better; see the README's accuracy table.
    #[arg(long, default_value_t = 64, value_name = "M")]
    pub segments: u32,

    /// Bands from the zenith to the horizon, 1 to 16384 [default: round(M/4), min 1,
    /// which makes the cells at the horizon about square].
    #[arg(long, value_name = "N")]
    pub rings: Option<u32>,

    /// Sun position in degrees: zenith angle THETA (0 = overhead, 90 = on the horizon)
    /// and compass azimuth PHI (0 = north, 90 = east, -360 to 360).
    #[arg(
        long,
        default_value = "45,180",
        value_name = "THETA,PHI",
        allow_hyphen_values = true
    )]
    pub sun: String,

    /// Atmospheric turbidity T, 1.7 to 10 (2 = very clear, 3 = clear, 6 = light haze,
    /// 10 = hazy).
    #[arg(
        long,
        default_value_t = 3.0,
        value_name = "T",
        allow_hyphen_values = true
    )]
    pub turbidity: f64,

    /// Dome radius in metres, 0.001 to 1e7 (500 fits three.js's and Blender's default
    /// far clip planes).
    #[arg(
        long,
        default_value_t = 500.0,
        value_name = "METRES",
        allow_hyphen_values = true
    )]
    pub radius: f64,

    /// Also bake the sky into a WxH sRGB texture (or N for NxN), 1 to 8192 per side,
    /// evaluated per texel: u = azimuth/360 from north toward east, v = zenith angle/90
    /// (top row = zenith). The texture replaces COLOR_0 in the file.
    #[arg(long, value_name = "WxH|N")]
    pub texture: Option<String>,

    /// How COLOR_0 is stored: float (32-bit, exact), unorm16 or unorm8 (normalized
    /// integers, smaller). Values are linear in every case.
    #[arg(long = "color-format", default_value = "float", value_name = "FORMAT", value_parser = ["float", "unorm16", "unorm8"])]
    pub color_format: String,

    /// Arithmetic of the sky evaluation: f32 (the vectorised kernel, within 2e-6 of f64
    /// in linear RGB) or f64 (the reference path, about 8x slower).
    #[arg(long, default_value = "f32", value_name = "PRECISION", value_parser = ["f32", "f64"])]
    pub precision: String,

    /// Also write an all-sky chart PNG of what the file shows: zenith at the centre,
    /// horizon on the rim, north at the top, east on the left (as seen looking up).
    #[arg(long, value_name = "FILE.png")]
    pub preview: Option<PathBuf>,

    /// Side of the preview image in pixels, 16 to 8192.
    #[arg(long = "preview-size", default_value_t = 512, value_name = "PIXELS")]
    pub preview_size: u32,
}

/// Validated arguments.
#[derive(Debug)]
pub struct Args {
    pub sky: Preetham1999,
    pub settings: DomeSettings,
    pub output: PathBuf,
    pub preview: Option<PreviewRequest>,
}

/// Why parsing stopped.
pub enum Exit {
    /// clap's own error or --help/--version output.
    Clap(clap::Error),
    /// A value clap accepted but the domain refuses; the message names the flag.
    Usage(String),
}

/// The flag a user changes for each library parameter.
fn flag(p: Parameter) -> &'static str {
    match p {
        Parameter::Turbidity => "--turbidity",
        Parameter::SunZenith => "--sun (zenith angle THETA, degrees)",
        Parameter::SunAzimuth => "--sun (azimuth PHI, degrees)",
        Parameter::Segments => "--segments",
        Parameter::Rings => "--rings",
        Parameter::Radius => "--radius",
        Parameter::VertexCount => "--segments/--rings (vertex count)",
        Parameter::TextureWidth => "--texture (width)",
        Parameter::TextureHeight => "--texture (height)",
        Parameter::PreviewSize => "--preview-size",
    }
}

/// A parameter error phrased for the command line.
pub fn usage(e: &ParameterError) -> String {
    format!(
        "{} {} is outside the allowed range {}: {}",
        flag(e.parameter),
        e.value,
        e.allowed,
        e.why
    )
}

/// An error phrased for the command line.
pub fn describe(e: &Error) -> String {
    match e {
        Error::Parameter(p) => usage(p),
        other => other.to_string(),
    }
}

fn parse_sun(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || {
        format!("--sun '{s}' is not THETA,PHI: expected two numbers in degrees, the sun's zenith angle (0 to 90) and compass azimuth (-360 to 360), e.g. --sun 30,90")
    };
    if parts.len() != 2 {
        return Err(bad());
    }
    let theta: f64 = parts[0].parse().map_err(|_| bad())?;
    let phi: f64 = parts[1].parse().map_err(|_| bad())?;
    Ok((theta, phi))
}

fn parse_texture(s: &str) -> Result<(u32, u32), String> {
    let bad = || {
        format!("--texture '{s}' is not WxH or N: expected whole numbers of texels from 1 to 8192, e.g. --texture 2048x512")
    };
    let num = |t: &str| t.trim().parse::<u32>().map_err(|_| bad());
    match s.split_once(['x', 'X']) {
        Some((w, h)) => Ok((num(w)?, num(h)?)),
        None => {
            let n = num(s)?;
            Ok((n, n))
        }
    }
}

fn validate(raw: RawArgs) -> Result<Args, String> {
    let (theta, phi) = parse_sun(&raw.sun)?;
    let sky = Preetham1999::new(raw.turbidity, sky::sun_from_degrees(theta, phi))
        .map_err(|e| usage(&e))?;
    let texture = raw
        .texture
        .as_deref()
        .map(parse_texture)
        .transpose()?
        .map(|(w, h)| TextureSpec::new(w, h))
        .transpose()
        .map_err(|e| usage(&e))?;
    let dome = DomeSpec::new(raw.segments, raw.rings, raw.radius, texture.is_some())
        .map_err(|e| usage(&e))?;
    let colour_encoding = match raw.color_format.as_str() {
        "float" => ColourEncoding::Float,
        "unorm16" => ColourEncoding::Unorm16,
        "unorm8" => ColourEncoding::Unorm8,
        other => {
            return Err(format!(
                "--color-format '{other}' is not one of float, unorm16, unorm8"
            ))
        }
    };
    let preview = raw.preview.map(|path| PreviewRequest {
        path,
        side: raw.preview_size,
    });
    if let Some(p) = &preview {
        let (lo, hi) = domegen::bake::PREVIEW_SIDE_RANGE;
        if !(lo..=hi).contains(&p.side) {
            return Err(usage(&ParameterError::new(
                Parameter::PreviewSize,
                p.side,
                "16 ≤ side ≤ 8192 pixels",
                "smaller shows nothing, larger only costs memory",
            )));
        }
        if p.path == raw.output {
            return Err("--preview must not be the same file as the .glb output".into());
        }
    }
    Ok(Args {
        sky,
        settings: DomeSettings {
            dome,
            texture,
            colour_encoding,
            tonemap: Tonemap::Seed,
            precision: if raw.precision == "f64" {
                Precision::F64
            } else {
                Precision::F32
            },
        },
        output: raw.output,
        preview,
    })
}

/// Parses and validates the process's arguments.
pub fn parse() -> Result<Args, Exit> {
    let raw = RawArgs::try_parse().map_err(Exit::Clap)?;
    validate(raw).map_err(Exit::Usage)
}

/// Runs the job; returns the one line to print.
pub fn run(args: &Args) -> Result<String, Error> {
    let r = generate::generate(
        &args.sky,
        &args.settings,
        &args.output,
        args.preview.as_ref(),
    )?;
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    let what = match r.texture {
        Some((w, h)) => format!("{w}x{h} texture, "),
        None => String::new(),
    };
    let preview = match &args.preview {
        Some(p) => format!(", preview {}", p.path.display()),
        None => String::new(),
    };
    Ok(format!(
        "wrote {}: {} vertices, {} triangles, {what}{} bytes in {:.1} ms (tessellate {:.1}, evaluate {:.1}, encode {:.1}, verify {:.1} ms){preview}",
        r.path.display(),
        r.vertices,
        r.triangles,
        r.bytes,
        ms(r.timings.total()),
        ms(r.timings.tessellate),
        ms(r.timings.evaluate),
        ms(r.timings.encode),
        ms(r.timings.verify),
    ))
}
