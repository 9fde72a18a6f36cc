//! Writes a dome through the library alone, without the CLI: a late-afternoon sky
//! in the west with light haze, vertex colours, and its preview chart.
//!
//! `cargo run --release --example write_dome` → `out/example_dome.glb`, `out/example_dome.png`.

use domegen::bake::ColourEncoding;
use domegen::colour::Tonemap;
use domegen::geometry::dome::DomeSpec;
use domegen::sky::Preetham1999;
use domegen::{sun_from_degrees, DomeSettings, PreviewOutput, Run};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let sky = Preetham1999::new(4.5, sun_from_degrees(70.0, 250.0))?;
    let settings = DomeSettings {
        dome: DomeSpec::new(96, None, 500.0, false)?,
        texture: None,
        colour_encoding: ColourEncoding::Float,
        tonemap: Tonemap::Seed,
        exposure_ev: 0.0,
        precision: Default::default(),
    };
    let preview = PreviewOutput {
        path: "out/example_dome.png".into(),
        side: 384,
    };
    let run = Run::dome("out/example_dome.glb").with(preview);
    let report = domegen::write(&sky, &settings, &run)?;
    println!(
        "wrote {}: {} vertices, {} triangles, {} bytes; zenith Y = {:.3} kcd/m²",
        report.path.display(),
        report.vertices,
        report.triangles,
        report.bytes,
        sky.zenith().luminance
    );
    Ok(())
}
