//! Evaluating any sky model on a grid of rows through the seam ([`SkyModel`]): dome
//! rings, texture rows and environment-map rows all go through [`eval_rows`]. Rows are
//! independent and evaluated in parallel (rayon); per-column values are computed once
//! per grid and shared by every row.

use crate::colour::{xyz_to_display_linear_srgb, Display, DisplayF32};
use crate::frame::SkyAngles;
use crate::sky::SkyModel;
use rayon::prelude::*;

use super::sun_disc::DiscOverlay;
use super::{Precision, Srgb8Encoder};

/// One row of a grid: its zenith angle (radians) and the output slots of its columns
/// (the first `out.len()` of the grid's azimuths).
#[derive(Debug)]
pub struct GridRow<'a> {
    /// Zenith angle θ of the row, radians.
    pub zenith: f64,
    /// Display linear sRGB per column, written by [`eval_rows`].
    pub out: &'a mut [[f32; 3]],
}

/// Splits `out` into consecutive rows of the given lengths and zenith angles.
pub fn rows_of<'a>(
    out: &'a mut [[f32; 3]],
    rows: impl IntoIterator<Item = (f64, usize)>,
) -> Vec<GridRow<'a>> {
    let mut rest = out;
    let mut v = Vec::new();
    for (zenith, len) in rows {
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(len);
        v.push(GridRow { zenith, out: head });
        rest = tail;
    }
    v
}

/// The solar disc for a grid whose texels span `d_zenith` × `d_azimuth` radians.
#[derive(Debug, Clone, Copy)]
pub struct GridDisc<'a> {
    /// The disc.
    pub overlay: &'a DiscOverlay,
    /// Texel height, radians of zenith angle.
    pub d_zenith: f64,
    /// Texel width, radians of azimuth.
    pub d_azimuth: f64,
}

/// Evaluates the sky's display colour (linear sRGB after `display`) on every row, the
/// solar disc (when given) added to the sky's XYZ before the display transform.
///
/// `azimuths` are the compass azimuths (radians) of the grid's columns; a row uses
/// the first `out.len()` of them. In f32 the model's [`SkyModel::row_f32`] gives XYZ
/// and [`DisplayF32`] maps it; in f64 each direction goes through [`SkyModel::xyz`].
pub fn eval_rows(
    sky: &dyn SkyModel,
    display: Display,
    precision: Precision,
    azimuths: &[f64],
    rows: Vec<GridRow<'_>>,
    disc: Option<GridDisc<'_>>,
) {
    let grid = Grid::new(sky, display, precision, azimuths, disc);
    rows.into_par_iter()
        .for_each(|row| grid.eval_row(row.zenith, row.out));
}

/// Evaluates the grid straight into 8-bit sRGB ([`Srgb8Encoder`]) without keeping the
/// linear values: `out` holds one row of `3 · azimuths.len()` bytes (R, G, B per
/// column) per entry of `zeniths`. Rows run in parallel, each through a per-thread
/// linear row buffer, so the memory touched is the output alone.
pub fn eval_rows_srgb8(
    sky: &dyn SkyModel,
    display: Display,
    precision: Precision,
    azimuths: &[f64],
    zeniths: &[f64],
    disc: Option<GridDisc<'_>>,
    out: &mut [u8],
) {
    let w = azimuths.len();
    assert_eq!(out.len(), 3 * w * zeniths.len(), "one sRGB row per zenith");
    if w == 0 {
        return;
    }
    let grid = Grid::new(sky, display, precision, azimuths, disc);
    let encoder = Srgb8Encoder::shared();
    out.par_chunks_mut(3 * w).zip(zeniths).for_each_init(
        || vec![[0.0f32; 3]; w],
        |linear, (line, &zenith)| {
            grid.eval_row(zenith, linear);
            encoder.encode_slice(linear.as_flattened(), 1.0, line);
        },
    );
}

/// What every row of one grid shares: the per-column values (computed once), the
/// display transform and the disc.
struct Grid<'a> {
    sky: &'a dyn SkyModel,
    display: Display,
    precision: Precision,
    azimuths: &'a [f64],
    /// [`SkyModel::column_f32`] per azimuth (f32 only).
    columns: Vec<f32>,
    map: DisplayF32,
    disc: Option<GridDisc<'a>>,
}

impl<'a> Grid<'a> {
    fn new(
        sky: &'a dyn SkyModel,
        display: Display,
        precision: Precision,
        azimuths: &'a [f64],
        disc: Option<GridDisc<'a>>,
    ) -> Self {
        let columns = match precision {
            Precision::F32 => azimuths.iter().map(|&a| sky.column_f32(a)).collect(),
            Precision::F64 => Vec::new(),
        };
        Self {
            sky,
            display,
            precision,
            azimuths,
            columns,
            map: DisplayF32::new(display),
            disc,
        }
    }

    fn add_disc(&self, zenith: f64, out: &mut [[f32; 3]]) {
        if let Some(d) = &self.disc {
            let n = out.len();
            d.overlay
                .add_to_row(zenith, d.d_zenith, d.d_azimuth, &self.azimuths[..n], out);
        }
    }

    /// Display linear sRGB of the first `out.len()` columns of the row at `zenith`.
    fn eval_row(&self, zenith: f64, out: &mut [[f32; 3]]) {
        let (sky, display, azimuths) = (self.sky, self.display, self.azimuths);
        match self.precision {
            Precision::F32 => {
                let n = out.len();
                sky.row_f32(zenith, &self.columns[..n], out);
                self.add_disc(zenith, out);
                self.map.apply(out);
            }
            Precision::F64 if self.disc.is_some() => {
                let mut xyz = vec![[0.0f64; 3]; out.len()];
                for (x, &azimuth) in xyz.iter_mut().zip(azimuths) {
                    *x = sky.xyz(SkyAngles { zenith, azimuth }.direction());
                }
                // The disc's share in f32, added to the f64 sky.
                let mut disc_part = vec![[0.0f32; 3]; out.len()];
                self.add_disc(zenith, &mut disc_part);
                for ((c, x), d) in out.iter_mut().zip(&xyz).zip(&disc_part) {
                    let total: [f64; 3] = std::array::from_fn(|k| x[k] + d[k] as f64);
                    *c = xyz_to_display_linear_srgb(total, display).map(|v| v as f32);
                }
            }
            Precision::F64 => {
                for (c, &azimuth) in out.iter_mut().zip(azimuths) {
                    let d = SkyAngles { zenith, azimuth }.direction();
                    *c = xyz_to_display_linear_srgb(sky.xyz(d), display).map(|v| v as f32);
                }
            }
        }
    }
}

/// The display colour toward one unit direction, f64.
pub fn display_linear_rgb(
    sky: &dyn SkyModel,
    display: impl Into<Display>,
    view: [f64; 3],
) -> [f64; 3] {
    xyz_to_display_linear_srgb(sky.xyz(view), display)
}
