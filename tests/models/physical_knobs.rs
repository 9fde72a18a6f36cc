//! `--knobs`: the physical model's accuracy knobs one by one over a `--quality` preset.
//! Each key sets exactly its own knob, out-of-range values are refused naming the value,
//! the range and the key (never clamped silently), and the knobs used are recorded in
//! the dome's extras.

use crate::common::{domegen, domegen_ok};
use domegen::sky::physical::{Knobs, Quality};

#[test]
fn each_key_sets_its_own_knob() {
    let base = Quality::Default.knobs();
    assert_eq!(base.with_overrides("").unwrap(), base);
    let k = base
        .with_overrides("bins=24, transmittance=300x70,transmittance-steps=99,multiple=20x10,multiple-directions=40,multiple-steps=7,sky-view=40x50x12,sky-view-steps=33")
        .unwrap();
    let mut want: Knobs = base;
    want.bins = 24;
    (
        want.transmittance_mu,
        want.transmittance_r,
        want.transmittance_steps,
    ) = (300, 70, 99);
    (want.multiple.mu_s, want.multiple.r) = (20, 10);
    (want.multiple.directions, want.multiple.steps) = (40, 7);
    (want.sky_view.azimuth, want.sky_view.up, want.sky_view.down) = (40, 50, 12);
    want.sky_view.steps = 33;
    assert_eq!(k, want);
}

#[test]
fn out_of_range_and_unknown_knobs_are_refused() {
    let base = Quality::Draft.knobs();
    for (list, says) in [
        ("bins=11", "11 is outside 12 to 48"),
        ("bins=49", "49 is outside 12 to 48"),
        ("transmittance=1x64", "1 is outside 2 to 8192"),
        ("sky-view=32x48", "takes 3 number(s)"),
        ("multiple-directions=3", "3 is outside 4 to 8192"),
        ("multiple-steps=0", "0 is outside 1 to 8192"),
        ("steps=4", "unknown knob"),
        ("bins", "key=value"),
        ("bins=x", "whole number"),
    ] {
        let e = base.with_overrides(list).unwrap_err();
        assert!(e.why.contains(says), "{list}: {e}");
        assert!(
            e.value.contains(list.split(',').next().unwrap()),
            "{list}: {e}"
        );
    }
}

/// The preset `--help` documents is the code's, and the extras record what ran.
#[test]
fn the_cli_records_the_knobs_and_refuses_them_for_the_fits() {
    let dir = tempfile::tempdir().unwrap();
    let help = String::from_utf8(domegen_ok(&["--help"], dir.path()).stdout).unwrap();
    let d = Quality::Default.knobs();
    let documented = format!(
        "bins=16, transmittance={}x{}, transmittance-steps={}, multiple={}x{}, multiple-directions={}, multiple-steps={}, sky-view={}x{}x{}, sky-view-steps={}",
        d.transmittance_mu, d.transmittance_r, d.transmittance_steps, d.multiple.mu_s, d.multiple.r,
        d.multiple.directions, d.multiple.steps, d.sky_view.azimuth, d.sky_view.up, d.sky_view.down,
        d.sky_view.steps
    );
    assert_eq!(d.bins, 16);
    let flat = help.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat.contains(&documented),
        "--help does not document {documented}"
    );
    domegen_ok(
        &[
            "--model",
            "physical",
            "--segments",
            "8",
            "--knobs",
            "bins=12,sky-view=16x24x8",
            "k.glb",
        ],
        dir.path(),
    );
    let bytes = std::fs::read(dir.path().join("k.glb")).unwrap();
    let n = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + n]).unwrap();
    let extras = &json["meshes"][0]["extras"];
    assert_eq!(extras["wavelength_bins"], 12, "{extras}");
    let out = domegen(&["--knobs", "bins=12", "p.glb"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--knobs"));
    let out = domegen(
        &["--model", "physical", "--knobs", "bins=99", "p.glb"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--knobs") && err.contains("bins=99") && err.contains("12 to 48"),
        "{err}"
    );
    assert!(!dir.path().join("p.glb").exists());
}

/// Each table's build is bounded, in texels and in work (texels × samples per ray, ×
/// directions for the multiple scattering), so that the largest accepted knobs finish
/// in the time `--help` states: knobs beyond a bound are refused naming the table's
/// knobs, the bound and the reason; the presets, the tests' values and the bounds
/// themselves are accepted.
#[test]
fn table_builds_beyond_their_bounds_are_refused() {
    use domegen::Parameter;
    let base = Quality::Default.knobs();
    for (list, value, allowed) in [
        (
            "sky-view=8192x8192x8192",
            "sky-view=8192x8192x8192",
            "32768",
        ),
        (
            "sky-view=4096x4096x4096",
            "sky-view=4096x4096x4096",
            "32768",
        ),
        (
            "multiple=8192x8192,multiple-directions=8192,multiple-steps=8192",
            "multiple=8192x8192",
            "16384",
        ),
        (
            "transmittance=8192x8192,bins=48",
            "transmittance=8192x8192",
            "262144",
        ),
        // One texel, or one sample, over each bound.
        ("transmittance=512x513", "transmittance=512x513", "262144"),
        (
            "transmittance=256x256,transmittance-steps=513",
            "transmittance-steps=513",
            "33554432",
        ),
        ("multiple=128x129", "multiple=128x129", "16384"),
        (
            "multiple=64x65,multiple-directions=8192,multiple-steps=1",
            "multiple=64x65,multiple-directions=8192",
            "33554432",
        ),
        ("sky-view=4x4096x4097", "sky-view=4x4096x4097", "32768"),
        (
            "sky-view=64x128x128,sky-view-steps=129",
            "sky-view-steps=129",
            "2097152",
        ),
    ] {
        let e = base.with_overrides(list).unwrap_err();
        assert_eq!(e.parameter, Parameter::Knobs, "{list}: {e}");
        assert!(e.value.contains(value), "{list}: value {:?}", e.value);
        assert!(
            e.allowed.contains(allowed),
            "{list}: allowed {:?}",
            e.allowed
        );
        assert!(
            e.why.contains("2-core") && e.why.contains(" s "),
            "{list}: the reason states the time: {:?}",
            e.why
        );
    }
    for q in Quality::ALL {
        assert_eq!(q.knobs().with_overrides("").unwrap(), q.knobs(), "{q}");
    }
    let largest = "bins=48,transmittance=256x256,transmittance-steps=512,multiple=128x128,multiple-directions=2048,multiple-steps=1,sky-view=64x256x256,sky-view-steps=64";
    base.with_overrides(largest).unwrap();
    for list in [
        "transmittance=512x512,transmittance-steps=128",
        "multiple=64x64,multiple-directions=8192,multiple-steps=1",
        "sky-view=2x8192x8192,sky-view-steps=64",
    ] {
        base.with_overrides(list).unwrap();
    }
    Quality::Reference
        .knobs()
        .with_overrides("multiple-steps=64")
        .unwrap();
}
