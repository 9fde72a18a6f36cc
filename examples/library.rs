//! The README's library example: one Hosek–Wilkie dome with a 1024 × 256 texture and
//! its preview chart, written and verified through the library alone.
//!
//! `cargo run --release --example library` → `out/library_sky.glb`, `out/library_sky.png`.

use domegen::{sun_from_degrees, Conditions, DomeSettings, Model, ModelKind};
use domegen::{PreviewOutput, Run, TextureSpec};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let model = Model::new(ModelKind::HosekWilkie2012, Conditions::default())?;
    let sky = model.sky(sun_from_degrees(30.0, 90.0))?;
    let settings = DomeSettings::default().with_texture(Some(TextureSpec::new(1024, 256)?))?;
    let preview = PreviewOutput {
        path: "out/library_sky.png".into(),
        side: 512,
    };
    let run = Run::dome("out/library_sky.glb").with(preview);
    let report = domegen::write(sky.as_ref(), &settings, &run)?;
    println!("{} vertices, {} bytes", report.vertices, report.bytes);
    Ok(())
}
