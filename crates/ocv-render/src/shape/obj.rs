//! Wavefront OBJ reader: `v`, `vt`, `vn`, `f` (any polygon, fan-triangulated; `v`,
//! `v/vt`, `v//vn`, `v/vt/vn`; negative indices). Other statements are ignored. Texture v
//! is flipped by default, as in Mitsuba.

use std::collections::HashMap;

use super::mesh::{Mesh, MeshData};
use super::{Geometry, ShapeCommon};
use crate::math::Vec3;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};

/// `obj`: `filename`, `face_normals` (false), `flip_tex_coords` (true), plus `to_world`
/// and `flip_normals`.
pub fn from_props(p: &mut Props<'_>, c: &ShapeCommon) -> SceneResult<Geometry> {
    let face_normals = p.bool("face_normals", false)?;
    let flip_tex = p.bool("flip_tex_coords", true)?;
    let (bytes, shown, loc) = super::mesh::read_file(p, "obj")?;
    let text = String::from_utf8_lossy(&bytes);
    let data = parse(&text, flip_tex)
        .map_err(|(line, m)| SceneError::at(loc, format!("{shown}:{line}: {m}")))?;
    Ok(Geometry::Mesh(Mesh::new(
        data,
        &c.to_world,
        c.flip,
        face_normals,
    )))
}

// Long on purpose: one pass over the lines, one match arm per OBJ statement; splitting it
// would thread the vertex tables through helpers for no clarity.
/// Parses OBJ text; errors carry the 1-based line number.
pub fn parse(text: &str, flip_tex_coords: bool) -> Result<MeshData, (usize, String)> {
    let mut pos = Vec::new();
    let mut tex = Vec::new();
    let mut nrm = Vec::new();
    let mut out = MeshData::default();
    let mut map: HashMap<(usize, usize, usize), u32> = HashMap::new();
    let mut any_normals = false;
    let mut any_uvs = false;
    let mut keys: Vec<(usize, usize, usize)> = Vec::new();
    // A byte-order mark (some Windows exporters write one) would hide the first statement.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (ln, raw) in text.lines().enumerate() {
        let line_no = ln + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut it = line.split_whitespace();
        let Some(tag) = it.next() else { continue };
        let nums =
            |it: std::str::SplitWhitespace<'_>, need: usize| -> Result<Vec<f64>, (usize, String)> {
                let v: Vec<f64> = it
                    .map(|s| {
                        s.parse::<f64>()
                            .map_err(|_| (line_no, format!("\"{s}\" is not a number")))
                    })
                    .collect::<Result<_, _>>()?;
                if v.len() < need || v.iter().any(|x| !x.is_finite()) {
                    return Err((line_no, format!("\"{tag}\" needs {need} finite numbers")));
                }
                Ok(v)
            };
        match tag {
            "v" => {
                let v = nums(it, 3)?;
                pos.push(Vec3::new(v[0], v[1], v[2]));
            }
            "vt" => {
                let v = nums(it, 1)?;
                let t = v.get(1).copied().unwrap_or(0.0);
                tex.push([v[0], if flip_tex_coords { 1.0 - t } else { t }]);
            }
            "vn" => {
                let v = nums(it, 3)?;
                nrm.push(Vec3::new(v[0], v[1], v[2]));
            }
            "f" => {
                let mut corners = Vec::new();
                for c in it {
                    let mut parts = c.split('/');
                    let resolve =
                        |s: Option<&str>, n: usize, what: &str| -> Result<usize, (usize, String)> {
                            match s {
                                None | Some("") => Ok(usize::MAX),
                                Some(s) => {
                                    let i: i64 = s.parse().map_err(|_| {
                                        (line_no, format!("bad {what} index \"{s}\""))
                                    })?;
                                    let idx = if i > 0 { i - 1 } else { n as i64 + i };
                                    if i == 0 || idx < 0 || idx as usize >= n {
                                        return Err((
                                            line_no,
                                            format!("{what} index {i} out of range (have {n})"),
                                        ));
                                    }
                                    Ok(idx as usize)
                                }
                            }
                        };
                    let v = resolve(parts.next(), pos.len(), "vertex")?;
                    if v == usize::MAX {
                        return Err((line_no, "face corner without a vertex index".into()));
                    }
                    let t = resolve(parts.next(), tex.len(), "texture")?;
                    let n = resolve(parts.next(), nrm.len(), "normal")?;
                    corners.push((v, t, n));
                }
                if corners.len() < 3 {
                    return Err((
                        line_no,
                        format!("a face needs at least 3 corners, got {}", corners.len()),
                    ));
                }
                let mut ids = Vec::with_capacity(corners.len());
                for key in corners {
                    let next = keys.len() as u32;
                    let id = *map.entry(key).or_insert_with(|| {
                        keys.push(key);
                        next
                    });
                    any_uvs |= key.1 != usize::MAX;
                    any_normals |= key.2 != usize::MAX;
                    ids.push(id);
                }
                for k in 1..ids.len() - 1 {
                    out.indices.push([ids[0], ids[k], ids[k + 1]]);
                }
            }
            _ => {}
        }
    }
    for &(v, t, n) in &keys {
        out.positions.push(pos[v]);
        if any_uvs {
            out.uvs
                .push(if t == usize::MAX { [0.0, 0.0] } else { tex[t] });
        }
        if any_normals {
            out.normals
                .push(if n == usize::MAX { Vec3::ZERO } else { nrm[n] });
        }
    }
    if out.normals.iter().any(|n| n.length_squared() == 0.0) {
        out.normals.clear();
    }
    if out.indices.is_empty() {
        return Err((text.lines().count().max(1), "the file has no faces".into()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quad_with_uvs_and_normals() {
        let d = parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n", true).unwrap();
        assert_eq!(d.indices, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(d.uvs[2], [1.0, 0.0]); // v flipped
        assert_eq!(d.normals.len(), 4);
        let d = parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 -2 -1\n", false).unwrap();
        assert_eq!(d.indices, vec![[0, 1, 2]]);
        assert!(d.normals.is_empty() && d.uvs.is_empty());
    }

    #[test]
    fn errors_have_lines() {
        assert_eq!(parse("v 0 0 0\nv 1 0\n", false).unwrap_err().0, 2);
        assert_eq!(
            parse("v 0 0 0\nv 1 0 0\nf 1 2 9\n", false).unwrap_err().0,
            3
        );
        assert_eq!(parse("v 0 0 0\nv 1 0 0\nf 1 2\n", false).unwrap_err().0, 3);
        assert_eq!(parse("v x 0 0\n", false).unwrap_err().0, 1);
        // A byte-order mark does not hide the first vertex.
        let d = parse("\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", false).unwrap();
        assert_eq!(d.positions.len(), 3);
        assert!(parse("v 0 0 0\n", false).is_err());
        assert!(parse("v nan 0 0\n", false).is_err());
    }
}
