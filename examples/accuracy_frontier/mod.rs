//! The `--max-error` frontier, shared by `examples/accuracy.rs` (its report
//! and plot) and `examples/max_error_frontier.rs` (the table alone): on the accuracy
//! report's eight skies (θs = 20°, 50°, 80°, 90° at φs = 200°, turbidity 2 and 6;
//! Preetham 1999, seed tone map), for each ΔE00 bound, the fewest vertices meeting it
//! with the library's adapted placement ([`Placement::Adapted`]: rings by curvature, a
//! ring and a column through the sun) against the smallest uniform M × round(M/4) dome
//! meeting it ([`Placement::Uniform`]), both judged on the same probes
//! ([`domegen::max_error::Probes`]); the figures are those of the probes twice
//! as dense on which each winner is re-judged.

use domegen::colour::Tonemap;
use domegen::max_error::{cheapest, MaxError, Placement, Tessellation};
use domegen::sky::{sun_from_degrees, Preetham1999, SkyModel};
use std::fmt::Write as _;
use std::time::Instant;

/// One winner: its shape and what it achieves on the dense probes.
#[derive(Debug, Clone, Copy)]
pub struct Winner {
    pub segments: u32,
    pub rings: u32,
    pub vertices: usize,
    pub max: f64,
    pub mean: f64,
    /// The narrowest band (degrees), adapted placement only.
    pub narrowest_deg: f64,
}

impl Winner {
    fn of(t: &Tessellation) -> Self {
        let mut prev = 0.0;
        let mut narrowest = f64::INFINITY;
        for &z in &t.ring_zeniths {
            narrowest = narrowest.min(z - prev);
            prev = z;
        }
        Self {
            segments: t.mesh.spec().segments(),
            rings: t.mesh.spec().rings(),
            vertices: t.mesh.vertex_count(),
            max: t.achieved.max_delta_e00,
            mean: t.achieved.mean_delta_e00,
            narrowest_deg: narrowest.to_degrees(),
        }
    }
}

/// One sky at one bound.
#[derive(Debug, Clone, Copy)]
pub struct FrontierRow {
    pub bound: f64,
    pub sun_zenith_deg: f64,
    pub turbidity: f64,
    pub adapted: Option<Winner>,
    pub uniform: Option<Winner>,
    /// Seconds the adapted search took.
    pub search_s: f64,
}

impl FrontierRow {
    /// 1 − adapted / uniform vertices.
    pub fn saving(&self) -> Option<f64> {
        match (self.adapted, self.uniform) {
            (Some(a), Some(u)) => Some(1.0 - a.vertices as f64 / u.vertices as f64),
            _ => None,
        }
    }
}

/// The eight skies (θs, T), in the accuracy report's order.
pub fn skies() -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    for t in [2.0, 6.0] {
        for zs in [20.0, 50.0, 80.0, 90.0] {
            v.push((zs, t));
        }
    }
    v
}

/// Runs both searches for every sky and bound, printing each row as it finishes.
pub fn frontier(bounds: &[f64]) -> Vec<FrontierRow> {
    let mut rows = Vec::new();
    for &b in bounds {
        let bound = MaxError::new(b).expect("bound in range");
        for (zs, t) in skies() {
            let sky = Preetham1999::new(t, sun_from_degrees(zs, 200.0)).expect("in the domain");
            let skies: [&dyn SkyModel; 1] = [&sky];
            let search = |p| cheapest(&skies, Tonemap::Seed.into(), 500.0, bound, p);
            let t0 = Instant::now();
            let adapted = search(Placement::Adapted).as_ref().map(Winner::of);
            let search_s = t0.elapsed().as_secs_f64();
            let uniform = search(Placement::Uniform).as_ref().map(Winner::of);
            let row = FrontierRow {
                bound: b,
                sun_zenith_deg: zs,
                turbidity: t,
                adapted,
                uniform,
                search_s,
            };
            print!("{}", table_line(&row));
            rows.push(row);
        }
    }
    rows
}

/// The table's header.
pub fn table_header() -> String {
    "| bound | θs | T | adapted M × N | vertices | max ΔE00 | mean | narrowest band | uniform M × N | vertices | max ΔE00 | saving | search s |\n\
     |---:|---:|---:|---|---:|---:|---:|---:|---|---:|---:|---:|---:|\n"
        .into()
}

fn table_line(r: &FrontierRow) -> String {
    let cell = |w: &Option<Winner>| match w {
        Some(w) => (
            format!("{} × {}", w.segments, w.rings),
            w.vertices.to_string(),
            format!("{:.3}", w.max),
            format!("{:.3}", w.mean),
            format!("{:.2}°", w.narrowest_deg),
        ),
        None => (
            "none ≤ 2048".into(),
            "–".into(),
            "–".into(),
            "–".into(),
            "–".into(),
        ),
    };
    let (am, av, amax, amean, narrow) = cell(&r.adapted);
    let (um, uv, umax, _, _) = cell(&r.uniform);
    let saving = r
        .saving()
        .map_or("–".into(), |s| format!("{:.0} %", s * 100.0));
    format!(
        "| {} | {}° | {} | {am} | {av} | {amax} | {amean} | {narrow} | {um} | {uv} | {umax} | {saving} | {:.1} |\n",
        r.bound, r.sun_zenith_deg, r.turbidity, r.search_s
    )
}

/// The report section: what was searched, the table, and the smallest saving per bound.
pub fn markdown(rows: &[FrontierRow]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Preetham 1999, seed tone map, f32 vertex colours, the eight skies above. *adapted*: \
         `--max-error`'s search (rings by curvature, a ring and a column through the sun; \
         segment counts on a ladder of ratio 2^¼, the fewest rings by bisection). *uniform*: \
         the smallest M × round(M/4) dome (every integer M below the first passing rung) \
         meeting the same bound on the same probes: a 0.5° grid, the horizon and a 0.1° cap \
         around the sun (133 k directions); the figures are those of the 2× denser probes \
         (0.25°, 0.05°; 531 k) each winner is re-judged on.\n"
    );
    s += &table_header();
    for r in rows {
        s += &table_line(r);
    }
    let mut bounds: Vec<f64> = rows.iter().map(|r| r.bound).collect();
    bounds.dedup();
    for b in bounds {
        let savings: Vec<f64> = rows
            .iter()
            .filter(|r| r.bound == b)
            .filter_map(FrontierRow::saving)
            .collect();
        let lo = savings.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = savings.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let _ = writeln!(
            s,
            "\nBound {b}: {} of 8 skies compared; saving {:.0} % to {:.0} % (target ≥ 30 %).",
            savings.len(),
            lo * 100.0,
            hi * 100.0
        );
    }
    s
}

/// Draws the frontier panel: achieved max ΔE00 against vertices, per sky, for the
/// adapted and the uniform winners at each bound (dashed lines), beside `uniform_line`
/// (the accuracy report's uniform M × M/4 domes: vertices, worst max ΔE00 of 8 skies).
#[allow(dead_code)] // max_error_frontier.rs draws nothing
pub fn draw(
    area: &plotters::drawing::DrawingArea<
        plotters::prelude::BitMapBackend<'_>,
        plotters::coord::Shift,
    >,
    rows: &[FrontierRow],
    uniform_line: &[(f64, f64)],
) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    let adapted_c = RGBColor(148, 103, 189);
    let uniform_c = RGBColor(31, 119, 180);
    let points = |pick: fn(&FrontierRow) -> Option<Winner>| -> Vec<(f64, f64)> {
        rows.iter()
            .filter_map(pick)
            .map(|w| (w.vertices as f64, w.max))
            .collect()
    };
    let adapted = points(|r| r.adapted);
    let uniform = points(|r| r.uniform);
    let all: Vec<&(f64, f64)> = adapted.iter().chain(&uniform).chain(uniform_line).collect();
    let x0 = all.iter().map(|p| p.0).fold(f64::INFINITY, f64::min) / 1.5;
    let x1 = all.iter().map(|p| p.0).fold(0.0, f64::max) * 1.5;
    let y0 = all.iter().map(|p| p.1).fold(f64::INFINITY, f64::min) / 1.6;
    let y1 = all.iter().map(|p| p.1).fold(0.0, f64::max) * 1.6;
    let mut chart = ChartBuilder::on(area)
        .caption(
            "--max-error frontier: vertices needed per sky (Preetham, 8 skies)",
            ("sans-serif", 26),
        )
        .margin(18)
        .x_label_area_size(60)
        .y_label_area_size(80)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("vertices")
        .y_desc("max ΔE00 on the dense probes")
        .axis_desc_style(("sans-serif", 18))
        .label_style(("sans-serif", 16))
        .x_label_formatter(&|x| format!("{x}"))
        .y_label_formatter(&|y| format!("{y}"))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()?;
    let mut bounds: Vec<f64> = rows.iter().map(|r| r.bound).collect();
    bounds.dedup();
    for (k, b) in bounds.iter().enumerate() {
        let drawn = chart.draw_series(DashedLineSeries::new(
            [(x0, *b), (x1, *b)],
            6,
            5,
            BLACK.mix(0.5).stroke_width(1),
        ))?;
        if k == 0 {
            drawn
                .label("the bounds searched (ΔE00)")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], BLACK.mix(0.5)));
        }
    }
    chart
        .draw_series(LineSeries::new(
            uniform_line.to_vec(),
            RGBColor(120, 120, 120).stroke_width(2),
        ))?
        .label("uniform M × M/4 domes, worst of 8 skies (the table above)")
        .legend(|(x, y)| {
            PathElement::new(
                [(x, y), (x + 24, y)],
                RGBColor(120, 120, 120).stroke_width(2),
            )
        });
    chart
        .draw_series(
            uniform
                .iter()
                .map(|&p| Circle::new(p, 6, uniform_c.stroke_width(2))),
        )?
        .label("smallest uniform M × M/4 meeting the bound, per sky")
        .legend(move |(x, y)| Circle::new((x + 12, y), 6, uniform_c.stroke_width(2)));
    chart
        .draw_series(
            adapted
                .iter()
                .map(|&p| Circle::new(p, 5, adapted_c.filled())),
        )?
        .label("--max-error: the cheapest adapted dome meeting it, per sky")
        .legend(move |(x, y)| Circle::new((x + 12, y), 5, adapted_c.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(180, 180, 180))
        .label_font(("sans-serif", 14))
        .draw()?;
    Ok(())
}
