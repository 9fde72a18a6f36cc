"""Converts the Yale Bright Star Catalogue, 5th revised edition (Hoffleit & Warren 1991,
VizieR/ADC catalogue V/50, file `catalog`, fixed-width; public domain) to
src/celestial/data/bsc5.csv.

    python3 tests/reference/convert_bsc5.py bsc5.dat > src/celestial/data/bsc5.csv

Columns (byte ranges of V/50's ReadMe, 1-based): HR 1-4; RA J2000 76-83 (h, m, s.s);
Dec J2000 84-90 (sign, d, m, s); V 103-107; B-V 110-114; pmRA 149-154 and pmDE 155-160,
arcsec/yr, J2000, FK5. pmRA is the motion along the great circle (mu_alpha cos delta):
HR 77 (zeta Tuc, dec -65 deg) has +1.705, Hipparcos +1.708 for mu_alpha cos delta.
Entries without a J2000 position (novae, galaxies and clusters of the original HR list)
are dropped; a missing B-V is left empty.
"""
import sys


def field(line, a, b):
    return line[a - 1 : b].strip()


def main(path):
    out = sys.stdout
    out.write("hr,ra_deg,dec_deg,pm_ra_cosdec_arcsec_yr,pm_dec_arcsec_yr,v_mag,b_v\n")
    kept = dropped = 0
    with open(path, encoding="latin-1") as f:
        for raw in f:
            line = raw.rstrip("\n").ljust(197)
            hr = int(field(line, 1, 4))
            rah, ram, ras = field(line, 76, 77), field(line, 78, 79), field(line, 80, 83)
            if not rah:
                dropped += 1
                continue
            sign = -1.0 if line[83] == "-" else 1.0
            ded, dem, des = field(line, 85, 86), field(line, 87, 88), field(line, 89, 90)
            ra = 15.0 * (int(rah) + int(ram) / 60.0 + float(ras) / 3600.0)
            dec = sign * (int(ded) + int(dem) / 60.0 + int(des) / 3600.0)
            v = field(line, 103, 107)
            bv = field(line, 110, 114)
            pmra = field(line, 149, 154) or "0"
            pmde = field(line, 155, 160) or "0"
            if not v:
                dropped += 1
                continue
            out.write(f"{hr},{ra:.6f},{dec:.6f},{float(pmra):.3f},{float(pmde):.3f},{float(v):.2f},{bv and f'{float(bv):.2f}'}\n")
            kept += 1
    print(f"kept {kept}, dropped {dropped}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1])
