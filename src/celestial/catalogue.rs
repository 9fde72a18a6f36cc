//! The Yale Bright Star Catalogue, 5th revised edition (Hoffleit & Warren 1991, V/50),
//! 9096 stars with a position, from `data/bsc5.csv` (provenance in `data/README.md`).

use std::sync::OnceLock;

/// One star of the catalogue: its J2000 (FK5) place, proper motion and photometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CatalogueStar {
    /// Harvard Revised number.
    pub hr: u16,
    /// Right ascension, J2000, degrees.
    pub ra_deg: f64,
    /// Declination, J2000, degrees.
    pub dec_deg: f64,
    /// Proper motion in right ascension along the great circle, μα cos δ, arcsec/yr.
    pub pm_ra_cosdec_arcsec_yr: f64,
    /// Proper motion in declination, arcsec/yr.
    pub pm_dec_arcsec_yr: f64,
    /// Johnson V magnitude.
    pub v_mag: f64,
    /// B−V colour index, where the catalogue gives one.
    pub b_v: Option<f64>,
}

const CSV: &str = include_str!("data/bsc5.csv");

/// Every star of the catalogue in HR order (parsed once, on first use).
pub fn stars() -> &'static [CatalogueStar] {
    static STARS: OnceLock<Vec<CatalogueStar>> = OnceLock::new();
    STARS.get_or_init(|| CSV.lines().skip(1).map(parse_row).collect())
}

/// The star with Harvard Revised number `hr`, if the catalogue has a position for it.
pub fn star_by_hr(hr: u16) -> Option<&'static CatalogueStar> {
    let all = stars();
    all.binary_search_by_key(&hr, |s| s.hr)
        .ok()
        .map(|i| &all[i])
}

fn parse_row(line: &str) -> CatalogueStar {
    let f: Vec<&str> = line.split(',').collect();
    let num = |i: usize| -> f64 { f[i].parse().expect("bsc5.csv holds numbers") };
    CatalogueStar {
        hr: f[0].parse().expect("bsc5.csv holds HR numbers"),
        ra_deg: num(1),
        dec_deg: num(2),
        pm_ra_cosdec_arcsec_yr: num(3),
        pm_dec_arcsec_yr: num(4),
        v_mag: num(5),
        b_v: f.get(6).filter(|s| !s.is_empty()).map(|_| num(6)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalogue_reads_whole_and_sorted() {
        let all = stars();
        assert_eq!(all.len(), 9096);
        assert!(all.windows(2).all(|w| w[0].hr < w[1].hr));
        let sirius = star_by_hr(2491).unwrap();
        assert_eq!(sirius.v_mag, -1.46);
        assert!((sirius.ra_deg - 101.287_083).abs() < 1e-6);
        assert!(star_by_hr(92).is_none());
        assert!(all
            .iter()
            .all(|s| s.dec_deg.abs() <= 90.0 && (0.0..360.0).contains(&s.ra_deg)));
    }
}
