//! The README's library example: one Hosek–Wilkie dome with a 1024 × 256 texture,
//! written and verified through the library alone.
//!
//! `cargo run --release --example library` → `out/library_sky.glb`.

use domegen::bake::TextureSpec;
use domegen::pipeline::dome::{generate, DomeSettings};
use domegen::sky::{sun_from_degrees, Conditions, Model, ModelKind};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let model = Model::new(ModelKind::HosekWilkie2012, Conditions::default())?;
    let sky = model.sky(sun_from_degrees(30.0, 90.0))?;
    let settings = DomeSettings::default().with_texture(Some(TextureSpec::new(1024, 256)?))?;
    let path = std::path::Path::new("out/library_sky.glb");
    let report = generate(sky.as_ref(), &settings, path, None)?;
    println!("{} vertices, {} bytes", report.vertices, report.bytes);
    Ok(())
}
