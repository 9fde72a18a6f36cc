//! OpenSceneGraph native ASCII scenes (`.osgt`) for users of OSG 3.6, whose Debian build has
//! no glTF reader.
//!
//! [`write_osgt`] writes one `osg::Geode` holding one `osg::Geometry`: a `Vec3Array`
//! `VertexArray`, an optional `Vec3Array` `NormalArray` and an optional `Vec4Array`
//! `ColorArray` (all `BIND_PER_VERTEX`), and one `osg::DrawElementsUInt` with mode `TRIANGLES`.
//! The geode's `StateSet` turns `GL_LIGHTING` off, so the vertex colours show unlit, and culls
//! back faces (`GL_CULL_FACE` with `osg::CullFace` BACK; OSG's front faces are
//! counter-clockwise, as in glTF), so the dome is single-sided exactly like the `.glb`.
//! OSG 3.6's own tools read it: `osgconv dome.osgt dome.osgb` (or `.obj`, `.ive`) and
//! `osgviewer dome.osgt`.
//!
//! # Geometry and frame
//! Coordinates are written exactly as given: pass the `.glb`'s positions and the `.osgt` holds
//! the same dome in the glTF frame (+Y up, north = −Z, east = +X). OSG's own convention, which
//! its manipulators (`osgviewer`'s trackball home view) and its OBJ/PLY readers assume, is
//! +Z up; convert each position and normal with [`y_up_to_z_up`] before calling to get
//! north = +Y, east = +X, up = +Z (the same mapping Blender's glTF importer applies). That
//! mapping is a rotation, so the triangles stay counter-clockwise seen from the centre.
//!
//! # Colour
//! `colors` are the `.glb`'s `COLOR_0` sRGB-encoded (alpha 1; the scene is built by
//! `pipeline::baked::osgt_scene`). OSG applies **no** sRGB encoding by default: its
//! fixed-function and default shader paths send vertex colours straight to a non-sRGB
//! framebuffer (`osgviewer` does not enable `GL_FRAMEBUFFER_SRGB`), so encoded colours show
//! as three.js and Blender show the `.glb`. Measured with Debian's `osgviewer` 3.6.5 (Mesa,
//! under Xvfb): the stored value × 255 is the pixel, ± 1. Do not enable
//! `GL_FRAMEBUFFER_SRGB` on these scenes: it would encode them twice.
//!
//! The writer has no dependencies beyond `std` and streams its output; wrap a `File` in a
//! `BufWriter`.

use crate::error::{Format, FormatError};
use std::io::{self, Write};

/// Maps a glTF-frame vector (+Y up, north = −Z) to OSG's usual Z-up frame (north = +Y):
/// `(x, y, z) → (x, −z, y)`, a +90° rotation about X (determinant +1, so winding and the
/// inward direction of normals are preserved).
pub fn y_up_to_z_up(v: [f32; 3]) -> [f32; 3] {
    [v[0], -v[2], v[1]]
}

/// Writes a triangle mesh as an OSG 3.6 native ASCII scene (`.osgt`, `#Version 161`).
///
/// * `positions`: one entry per vertex, written verbatim (see the module docs on the frame).
/// * `normals`: empty, or one per vertex (domegen's point toward the centre).
/// * `colors`: empty, or one RGB triple per vertex, each channel in [0, 1], as OSG is to
///   show it (sRGB-encoded; OSG shows vertex colours without encoding); written as a
///   `Vec4Array` with alpha 1, unchanged.
/// * `indices`: triangles, three per face, counter-clockwise seen from the side meant to be
///   visible; each must be less than `positions.len()`.
///
/// Numbers use Rust's shortest round-trip formatting, so OSG reads back the same `f32`s.
///
/// # Errors
/// `io::ErrorKind::InvalidInput` (nothing is written) when `normals` or `colors` is
/// neither empty nor as long as `positions`, when `indices.len()` is not a multiple of 3 or an
/// index is out of range, when any value is not finite, or when a colour lies outside [0, 1];
/// otherwise any error of `out`.
pub fn write_osgt(
    out: &mut impl Write,
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    colors: &[[f32; 3]],
    indices: &[u32],
) -> io::Result<()> {
    validate(positions, normals, colors, indices)?;
    let mut id = 0u32;
    let mut next_id = || {
        id += 1;
        id
    };
    writeln!(out, "#Ascii Scene")?;
    writeln!(out, "#Version 161")?;
    writeln!(out, "#Generator domegen {}", env!("CARGO_PKG_VERSION"))?;
    writeln!(out)?;
    writeln!(out, "osg::Geode {{")?;
    writeln!(out, "  UniqueID {}", next_id())?;
    writeln!(out, "  Name \"sky_dome\"")?;
    writeln!(out, "  StateSet TRUE {{")?;
    writeln!(out, "    osg::StateSet {{")?;
    writeln!(out, "      UniqueID {}", next_id())?;
    writeln!(out, "      ModeList 2 {{")?;
    writeln!(out, "        GL_CULL_FACE ON")?;
    writeln!(out, "        GL_LIGHTING OFF")?;
    writeln!(out, "      }}")?;
    writeln!(out, "      AttributeList 1 {{")?;
    writeln!(out, "        osg::CullFace {{")?;
    writeln!(out, "          UniqueID {}", next_id())?;
    writeln!(out, "          Mode BACK")?;
    writeln!(out, "        }}")?;
    writeln!(out, "        Value OFF")?;
    writeln!(out, "      }}")?;
    writeln!(out, "    }}")?;
    writeln!(out, "  }}")?;
    writeln!(out, "  Drawables 1 {{")?;
    writeln!(out, "    osg::Geometry {{")?;
    writeln!(out, "      UniqueID {}", next_id())?;
    writeln!(out, "      Name \"sky_dome\"")?;
    writeln!(out, "      PrimitiveSetList 1 {{")?;
    writeln!(out, "        osg::DrawElementsUInt {{")?;
    writeln!(out, "          UniqueID {}", next_id())?;
    writeln!(out, "          Mode TRIANGLES")?;
    writeln!(out, "          vector {} {{", indices.len())?;
    for t in indices.chunks(3) {
        writeln!(out, "            {} {} {}", t[0], t[1], t[2])?;
    }
    writeln!(out, "          }}")?;
    writeln!(out, "        }}")?;
    writeln!(out, "      }}")?;
    write_vec3_array(out, "VertexArray", next_id(), positions)?;
    if !normals.is_empty() {
        write_vec3_array(out, "NormalArray", next_id(), normals)?;
    }
    if !colors.is_empty() {
        writeln!(out, "      ColorArray TRUE {{")?;
        writeln!(out, "        osg::Vec4Array {{")?;
        writeln!(out, "          UniqueID {}", next_id())?;
        writeln!(out, "          Binding BIND_PER_VERTEX")?;
        writeln!(out, "          vector {} {{", colors.len())?;
        for c in colors {
            writeln!(out, "            {} {} {} 1", c[0], c[1], c[2])?;
        }
        writeln!(out, "          }}")?;
        writeln!(out, "        }}")?;
        writeln!(out, "      }}")?;
    }
    writeln!(out, "    }}")?;
    writeln!(out, "  }}")?;
    writeln!(out, "}}")?;
    Ok(())
}

fn write_vec3_array(out: &mut impl Write, field: &str, id: u32, v: &[[f32; 3]]) -> io::Result<()> {
    writeln!(out, "      {field} TRUE {{")?;
    writeln!(out, "        osg::Vec3Array {{")?;
    writeln!(out, "          UniqueID {id}")?;
    writeln!(out, "          Binding BIND_PER_VERTEX")?;
    writeln!(out, "          vector {} {{", v.len())?;
    for p in v {
        writeln!(out, "            {} {} {}", p[0], p[1], p[2])?;
    }
    writeln!(out, "          }}")?;
    writeln!(out, "        }}")?;
    writeln!(out, "      }}")
}

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

fn validate(
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    colors: &[[f32; 3]],
    indices: &[u32],
) -> io::Result<()> {
    let n = positions.len();
    if !normals.is_empty() && normals.len() != n {
        return Err(invalid(format!(
            "osgt: {} normals for {n} positions",
            normals.len()
        )));
    }
    if !colors.is_empty() && colors.len() != n {
        return Err(invalid(format!(
            "osgt: {} colours for {n} positions",
            colors.len()
        )));
    }
    if !indices.chunks_exact(3).remainder().is_empty() {
        return Err(invalid(format!(
            "osgt: {} indices is not a whole number of triangles",
            indices.len()
        )));
    }
    if let Some((k, &i)) = indices.iter().enumerate().find(|&(_, &i)| i as usize >= n) {
        return Err(invalid(format!(
            "osgt: index {k} is {i}, but there are only {n} vertices"
        )));
    }
    for (what, arr) in [
        ("position", positions),
        ("normal", normals),
        ("colour", colors),
    ] {
        if let Some(k) = arr.iter().position(|v| v.iter().any(|c| !c.is_finite())) {
            return Err(invalid(format!(
                "osgt: {what} {k} is not finite: {:?}",
                arr[k]
            )));
        }
    }
    if let Some(k) = colors
        .iter()
        .position(|c| c.iter().any(|&x| !(0.0..=1.0).contains(&x)))
    {
        return Err(invalid(format!(
            "osgt: colour {k} is outside [0, 1]: {:?}",
            colors[k]
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Positions, normals, colours and indices of a test mesh.
    type Mesh = (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>);

    fn quad() -> Mesh {
        let p = vec![
            [0.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 0.0, -1.0],
            [0.1, 0.2, 0.3],
        ];
        let n = p.iter().map(|v| [-v[0], -v[1], -v[2]]).collect();
        let c = vec![
            [0.16027894, 0.25695428, 0.498689],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        (p, n, c, vec![0, 1, 2, 0, 2, 3])
    }

    fn text(p: &[[f32; 3]], n: &[[f32; 3]], c: &[[f32; 3]], i: &[u32]) -> String {
        let mut buf = Vec::new();
        write_osgt(&mut buf, p, n, c, i).unwrap();
        String::from_utf8(buf).unwrap()
    }

    /// The rows of the `vector N { ... }` block that follows `field` in the text.
    fn rows<'a>(t: &'a str, field: &str) -> Vec<Vec<&'a str>> {
        let start = t.find(field).unwrap_or_else(|| panic!("no {field}"));
        let mut lines = t[start..]
            .lines()
            .skip_while(|l| !l.trim_start().starts_with("vector"));
        let head = lines.next().unwrap();
        let count: usize = head.split_whitespace().nth(1).unwrap().parse().unwrap();
        let body: Vec<Vec<&str>> = lines
            .take_while(|l| l.trim() != "}")
            .map(|l| l.split_whitespace().collect())
            .collect();
        let items: usize = body
            .iter()
            .map(|r| {
                if field == "DrawElementsUInt" {
                    r.len()
                } else {
                    1
                }
            })
            .sum();
        assert_eq!(
            items, count,
            "{field}: vector count does not match its rows"
        );
        body
    }

    #[test]
    fn header_and_structure() {
        let (p, n, c, i) = quad();
        let t = text(&p, &n, &c, &i);
        assert!(t.starts_with("#Ascii Scene\n#Version 161\n#Generator domegen "));
        for needle in [
            "osg::Geode {",
            "osg::Geometry {",
            "GL_LIGHTING OFF",
            "GL_CULL_FACE ON",
            "osg::CullFace {",
            "Mode BACK",
            "Mode TRIANGLES",
            "Binding BIND_PER_VERTEX",
        ] {
            assert!(t.contains(needle), "missing {needle}");
        }
        assert_eq!(
            t.matches('{').count(),
            t.matches('}').count(),
            "unbalanced braces"
        );
        let ids: Vec<&str> = t
            .lines()
            .filter_map(|l| l.trim().strip_prefix("UniqueID "))
            .collect();
        let mut dedup = ids.clone();
        dedup.sort();
        dedup.dedup();
        assert_eq!(ids.len(), dedup.len(), "UniqueIDs repeat");
    }

    #[test]
    fn arrays_round_trip_exactly() {
        let (p, n, c, i) = quad();
        let t = text(&p, &n, &c, &i);
        let v = rows(&t, "VertexArray");
        assert_eq!(v.len(), p.len());
        for (row, want) in v.iter().zip(&p) {
            let got: Vec<f32> = row.iter().map(|s| s.parse().unwrap()).collect();
            assert_eq!(got, want.to_vec());
        }
        let cols = rows(&t, "ColorArray");
        for (row, want) in cols.iter().zip(&c) {
            let got: Vec<f32> = row.iter().map(|s| s.parse().unwrap()).collect();
            assert_eq!(
                got,
                vec![want[0], want[1], want[2], 1.0],
                "colours must be written unchanged (linear), alpha 1"
            );
        }
        assert_eq!(rows(&t, "NormalArray").len(), n.len());
        let tris: Vec<u32> = rows(&t, "DrawElementsUInt")
            .concat()
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        assert_eq!(tris, i);
    }

    #[test]
    fn optional_arrays_are_left_out() {
        let (p, _, _, i) = quad();
        let t = text(&p, &[], &[], &i);
        assert!(!t.contains("NormalArray") && !t.contains("ColorArray"));
        assert!(t.contains("VertexArray"));
    }

    #[test]
    fn rejects_bad_input_and_writes_nothing() {
        let (p, n, c, i) = quad();
        let cases: Vec<Mesh> = vec![
            (p.clone(), n[..2].to_vec(), c.clone(), i.clone()),
            (p.clone(), n.clone(), c[..3].to_vec(), i.clone()),
            (p.clone(), n.clone(), c.clone(), vec![0, 1]),
            (p.clone(), n.clone(), c.clone(), vec![0, 1, 4]),
            (
                vec![[f32::NAN, 0.0, 0.0]; 4],
                n.clone(),
                c.clone(),
                i.clone(),
            ),
            (p.clone(), n.clone(), vec![[1.5, 0.0, 0.0]; 4], i.clone()),
        ];
        for (k, (p, n, c, i)) in cases.into_iter().enumerate() {
            let mut buf = Vec::new();
            let e = write_osgt(&mut buf, &p, &n, &c, &i).expect_err(&format!("case {k} accepted"));
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "case {k}");
            assert!(buf.is_empty(), "case {k} wrote {} bytes", buf.len());
        }
    }

    #[test]
    fn z_up_is_a_rotation_keeping_north_and_east() {
        // glTF north (−Z) → +Y, east (+X) → +X, up (+Y) → +Z.
        assert_eq!(y_up_to_z_up([0.0, 0.0, -1.0]), [0.0, 1.0, 0.0]);
        assert_eq!(y_up_to_z_up([1.0, 0.0, 0.0]), [1.0, 0.0, 0.0]);
        assert_eq!(y_up_to_z_up([0.0, 1.0, 0.0]), [0.0, -0.0, 1.0]);
        // Determinant +1: the triple product of the mapped basis is +1.
        let (a, b, c) = (
            y_up_to_z_up([1.0, 0.0, 0.0]),
            y_up_to_z_up([0.0, 1.0, 0.0]),
            y_up_to_z_up([0.0, 0.0, 1.0]),
        );
        let det = glam::Vec3::from(a).dot(glam::Vec3::from(b).cross(c.into()));
        assert_eq!(det, 1.0);
    }

    #[test]
    fn io_errors_propagate() {
        struct Full;
        impl Write for Full {
            fn write(&mut self, _: &[u8]) -> io::Result<usize> {
                Err(io::Error::new(io::ErrorKind::StorageFull, "full"))
            }
            fn flush(&mut self) -> io::Result<()> {
                Ok(())
            }
        }
        let (p, n, c, i) = quad();
        assert_eq!(
            write_osgt(&mut Full, &p, &n, &c, &i).unwrap_err().kind(),
            io::ErrorKind::StorageFull
        );
    }
}

/// A triangle mesh for an `.osgt` file, with its encoder and read-back check.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// Vertex positions, as [`write_osgt`] takes them.
    pub positions: Vec<[f32; 3]>,
    /// Per-vertex normals (or empty).
    pub normals: Vec<[f32; 3]>,
    /// Per-vertex colours in [0, 1] (or empty).
    pub colors: Vec<[f32; 3]>,
    /// Triangle list.
    pub indices: Vec<u32>,
}

impl Scene {
    /// The `.osgt` text ([`write_osgt`]).
    pub fn encode(&self) -> io::Result<Vec<u8>> {
        let mut out = Vec::new();
        write_osgt(
            &mut out,
            &self.positions,
            &self.normals,
            &self.colors,
            &self.indices,
        )?;
        Ok(out)
    }

    /// Re-parses `bytes` ([`read_osgt`]) and checks they hold exactly this scene.
    pub fn verify(&self, bytes: &[u8]) -> Result<(), FormatError> {
        self.verify_text(bytes)
            .map_err(FormatError::mismatch(Format::Osgt))
    }

    /// [`Self::verify`] with its failure as text.
    fn verify_text(&self, bytes: &[u8]) -> Result<(), String> {
        let read = read_osgt(bytes)?;
        let check = |what: &str, ok: bool| {
            if ok {
                Ok(())
            } else {
                Err(format!("the re-parsed {what} differ from what was written"))
            }
        };
        check("triangle indices", read.indices == self.indices)?;
        check("vertex positions", read.positions == self.positions)?;
        check("normals", read.normals == self.normals)?;
        check("colours", read.colors == self.colors)
    }
}

/// Parses the arrays of a single-geometry `.osgt` file as [`write_osgt`] writes it
/// (`DrawElementsUInt` indices, `VertexArray`, `NormalArray`, `ColorArray` with alpha
/// dropped). A reader for domegen's own files, not a general OSG parser.
pub fn read_osgt(bytes: &[u8]) -> Result<Scene, FormatError> {
    read_osgt_text(bytes).map_err(FormatError::mismatch(Format::Osgt))
}

/// [`read_osgt`] with its failure as text.
fn read_osgt_text(bytes: &[u8]) -> Result<Scene, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("not UTF-8 text: {e}"))?;
    if !text.starts_with("#Ascii Scene") {
        return Err("missing the #Ascii Scene header".into());
    }
    let mut scene = Scene::default();
    let mut lines = text.lines();
    let mut field: Option<&str> = None;
    while let Some(line) = lines.next() {
        let t = line.trim();
        for name in ["VertexArray", "NormalArray", "ColorArray"] {
            if t.starts_with(name) {
                field = Some(name);
            }
        }
        if t.starts_with("osg::DrawElementsUInt") {
            field = Some("Indices");
        }
        let Some(rest) = t.strip_prefix("vector ") else {
            continue;
        };
        let count: usize = rest
            .trim_end_matches('{')
            .trim()
            .parse()
            .map_err(|_| format!("bad vector count in {t:?}"))?;
        let kind = field.take().ok_or("a vector outside a known array")?;
        let per_line = match kind {
            "Indices" => 3,
            "ColorArray" => 4,
            _ => 3,
        };
        let rows = if kind == "Indices" { count / 3 } else { count };
        let mut values: Vec<Vec<f64>> = Vec::with_capacity(rows);
        for _ in 0..rows {
            let l = lines.next().ok_or("the file ends inside a vector")?;
            let v: Vec<f64> = l
                .split_whitespace()
                .map(|w| w.parse::<f64>().map_err(|_| format!("bad number {w:?}")))
                .collect::<Result<_, _>>()?;
            if v.len() != per_line {
                return Err(format!("expected {per_line} numbers, found {l:?}"));
            }
            values.push(v);
        }
        let vec3 = |v: &Vec<f64>| [v[0] as f32, v[1] as f32, v[2] as f32];
        match kind {
            "Indices" => scene.indices = values.iter().flatten().map(|&x| x as u32).collect(),
            "VertexArray" => scene.positions = values.iter().map(vec3).collect(),
            "NormalArray" => scene.normals = values.iter().map(vec3).collect(),
            _ => scene.colors = values.iter().map(vec3).collect(),
        }
    }
    Ok(scene)
}
