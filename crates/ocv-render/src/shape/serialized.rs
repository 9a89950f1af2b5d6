//! `serialized`: Mitsuba's compressed binary mesh format (versions 3 and 4, what Mitsuba
//! 0.6 and the public scene conversions write), one or several meshes per file.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `filename` | string | required |
//! | `shape_index` | integer: which mesh of the file | 0 |
//! | `face_normals` | boolean: drop the stored normals, shade with face normals | false |
//! | `to_world`, `flip_normals` | as for every shape | |
//!
//! Layout (little endian): a `u16` format id `0x041C` and a `u16` version; then a zlib
//! stream holding a `u32` flag word (`0x1` vertex normals, `0x2` texture coordinates,
//! `0x8` vertex colours, `0x1000` single, `0x2000` double precision), in version 4 the
//! mesh's null-terminated name, `u64` vertex and triangle counts, the positions, normals,
//! uvs and colours (each `count × dim` floats or doubles) and `u32` triangle indices.
//! Further meshes follow, each with its own header; the file ends with the offset of
//! every mesh (`u64` in version 4, `u32` in version 3) and a `u32` mesh count. Colours are
//! read and dropped (no plugin here uses them). Version 5 (Mitsuba ≥ 3.7's own writer)
//! is refused with a message.
//!
//! ```xml
//! <shape type="serialized"><string name="filename" value="meshes.serialized"/><integer name="shape_index" value="2"/></shape>
//! ```

use std::io::Read;

use super::mesh::{Mesh, MeshData};
use super::{Geometry, ShapeCommon};
use crate::math::Vec3;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};

const FORMAT: u16 = 0x041C;
const HAS_NORMALS: u32 = 0x0001;
const HAS_TEXCOORDS: u32 = 0x0002;
const HAS_COLORS: u32 = 0x0008;
const DOUBLE: u32 = 0x2000;

/// `serialized`: `filename`, `shape_index` (0), `face_normals` (false), plus `to_world` and
/// `flip_normals`.
pub fn from_props(p: &mut Props<'_>, c: &ShapeCommon) -> SceneResult<Geometry> {
    let index = p.int("shape_index", 0, 0, i64::from(u32::MAX))? as usize;
    let face_normals = p.bool("face_normals", false)?;
    let (bytes, shown, loc) = super::mesh::read_file(p, "serialized")?;
    let mut data =
        parse(&bytes, index).map_err(|m| SceneError::at(loc, format!("{shown}: {m}")))?;
    if face_normals {
        data.normals.clear();
    }
    Ok(Geometry::Mesh(Mesh::new(
        data,
        &c.to_world,
        c.flip,
        face_normals,
    )))
}

fn u16_at(b: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_le_bytes(b.get(at..at + 2)?.try_into().ok()?))
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
}

/// Mesh `index` of a serialized file.
pub fn parse(bytes: &[u8], index: usize) -> Result<MeshData, String> {
    let (format, version) = (u16_at(bytes, 0), u16_at(bytes, 2));
    if format != Some(FORMAT) {
        return Err("not a Mitsuba serialized mesh (the file does not start with 0x041C)".into());
    }
    let version = version.unwrap_or(0);
    if version == 5 {
        return Err("serialized version 5 (written by Mitsuba ≥ 3.7) is not supported; re-export as version 4 or PLY".into());
    }
    if version != 3 && version != 4 {
        return Err(format!(
            "unsupported serialized version {version} (3 and 4 are read)"
        ));
    }
    let offset = if index == 0 {
        0
    } else {
        let n = bytes.len();
        let count = n
            .checked_sub(4)
            .and_then(|at| u32_at(bytes, at))
            .ok_or("the file ends before its mesh count")? as usize;
        if index >= count {
            return Err(format!(
                "shape_index {index} is out of range: the file holds {count} mesh(es), 0..{}",
                count.saturating_sub(1)
            ));
        }
        let entry = if version == 4 { 8 } else { 4 };
        let at = n
            .checked_sub(4 + entry * (count - index))
            .ok_or("the file is too short for its table of mesh offsets")?;
        let off = if version == 4 {
            u64_at(bytes, at).and_then(|o| usize::try_from(o).ok())
        } else {
            u32_at(bytes, at).map(|o| o as usize)
        };
        off.filter(|&o| o + 4 <= n)
            .ok_or_else(|| format!("mesh {index}'s offset points outside the file"))?
    };
    if u16_at(bytes, offset) != Some(FORMAT) {
        return Err(format!(
            "mesh {index} does not start with the format id 0x041C"
        ));
    }
    let mut z = flate2::read::ZlibDecoder::new(&bytes[offset + 4..]);
    let mut read = |n: usize, what: &str| -> Result<Vec<u8>, String> {
        let mut buf = vec![0u8; n];
        z.read_exact(&mut buf)
            .map_err(|e| format!("mesh {index}: the compressed stream ends in its {what} ({e})"))?;
        Ok(buf)
    };
    let flags = u32::from_le_bytes(read(4, "flags")?.try_into().unwrap_or_default());
    if version == 4 {
        // The shape's null-terminated name.
        for _ in 0..65_536 {
            if read(1, "name")?[0] == 0 {
                break;
            }
        }
    }
    let counts = read(16, "counts")?;
    let vertices = u64_at(&counts, 0).unwrap_or(0);
    let triangles = u64_at(&counts, 8).unwrap_or(0);
    // Bounded by the compressed size (zlib expands at most ~1032×) so that a corrupt count
    // cannot exhaust memory.
    let limit = (bytes.len() as u64).saturating_mul(1100) + 1024;
    let scalar = if flags & DOUBLE != 0 { 8 } else { 4 };
    if vertices.saturating_mul(3 * scalar) > limit || triangles.saturating_mul(12) > limit {
        return Err(format!(
            "mesh {index} claims {vertices} vertices and {triangles} triangles, more than the file can hold"
        ));
    }
    if vertices > u64::from(u32::MAX) {
        return Err(format!(
            "mesh {index} has {vertices} vertices (at most 2³² are supported)"
        ));
    }
    let (nv, nt) = (vertices as usize, triangles as usize);
    let mut floats = |dim: usize, what: &str| -> Result<Vec<f64>, String> {
        let raw = read(nv * dim * scalar as usize, what)?;
        Ok(if scalar == 8 {
            raw.chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap_or_default()))
                .collect()
        } else {
            raw.chunks_exact(4)
                .map(|c| f64::from(f32::from_le_bytes(c.try_into().unwrap_or_default())))
                .collect()
        })
    };
    let vec3s = |v: Vec<f64>| -> Vec<Vec3> {
        v.chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect()
    };
    let positions = vec3s(floats(3, "positions")?);
    let normals = if flags & HAS_NORMALS != 0 {
        vec3s(floats(3, "normals")?)
    } else {
        Vec::new()
    };
    let uvs = if flags & HAS_TEXCOORDS != 0 {
        floats(2, "texture coordinates")?
            .chunks_exact(2)
            .map(|c| [c[0], c[1]])
            .collect()
    } else {
        Vec::new()
    };
    if flags & HAS_COLORS != 0 {
        floats(3, "colours")?;
    }
    let raw = read(nt * 12, "triangles")?;
    let mut indices = Vec::with_capacity(nt);
    for (t, c) in raw.chunks_exact(12).enumerate() {
        let tri = [0, 4, 8].map(|k| u32::from_le_bytes(c[k..k + 4].try_into().unwrap_or_default()));
        if let Some(bad) = tri.iter().find(|&&i| i as usize >= nv) {
            return Err(format!(
                "mesh {index}: triangle {t} names vertex {bad}, but there are {nv}"
            ));
        }
        indices.push(tri);
    }
    if positions.iter().any(|p| !p.is_finite()) {
        return Err(format!("mesh {index} has a non-finite vertex position"));
    }
    Ok(MeshData {
        positions,
        normals,
        uvs,
        indices,
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;
    use std::io::Write;

    /// One mesh: positions and triangles.
    type TestMesh = (Vec<[f64; 3]>, Vec<[u32; 3]>);

    /// A file of `meshes` in `version`, double precision when asked.
    pub(crate) fn write(meshes: &[TestMesh], version: u16, double: bool) -> Vec<u8> {
        let mut out = Vec::new();
        let mut offsets = Vec::new();
        for (k, (pos, tris)) in meshes.iter().enumerate() {
            offsets.push(out.len() as u64);
            out.extend_from_slice(&FORMAT.to_le_bytes());
            out.extend_from_slice(&version.to_le_bytes());
            let mut body = Vec::new();
            let flags = HAS_TEXCOORDS | if double { DOUBLE } else { 0x1000 };
            body.extend_from_slice(&flags.to_le_bytes());
            if version == 4 {
                body.extend_from_slice(format!("mesh{k}\0").as_bytes());
            }
            body.extend_from_slice(&(pos.len() as u64).to_le_bytes());
            body.extend_from_slice(&(tris.len() as u64).to_le_bytes());
            let mut put = |v: f64| {
                if double {
                    body.extend_from_slice(&v.to_le_bytes());
                } else {
                    body.extend_from_slice(&(v as f32).to_le_bytes());
                }
            };
            for p in pos {
                p.iter().for_each(|&x| put(x));
            }
            for p in pos {
                put(p[0]);
                put(p[1]);
            }
            for t in tris {
                for i in t {
                    body.extend_from_slice(&i.to_le_bytes());
                }
            }
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
            z.write_all(&body).unwrap();
            out.extend_from_slice(&z.finish().unwrap());
        }
        for o in &offsets {
            if version == 4 {
                out.extend_from_slice(&o.to_le_bytes());
            } else {
                out.extend_from_slice(&(*o as u32).to_le_bytes());
            }
        }
        out.extend_from_slice(&(meshes.len() as u32).to_le_bytes());
        out
    }

    #[test]
    fn reads_every_mesh_of_versions_3_and_4() {
        let a = (
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
        );
        let b = (
            vec![
                [0.0, 0.0, 1.0],
                [2.0, 0.0, 1.0],
                [2.0, 2.0, 1.0],
                [0.0, 2.0, 1.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        for (version, double) in [(3, false), (4, false), (4, true)] {
            let f = write(&[a.clone(), b.clone()], version, double);
            let m0 = parse(&f, 0).unwrap();
            let m1 = parse(&f, 1).unwrap();
            assert_eq!(m0.positions.len(), 3);
            assert_eq!(m1.indices, vec![[0, 1, 2], [0, 2, 3]]);
            assert_eq!(m1.positions[2], Vec3::new(2.0, 2.0, 1.0));
            assert_eq!(m1.uvs[2], [2.0, 2.0]);
            assert!(m0.normals.is_empty());
            let e = parse(&f, 2).unwrap_err();
            assert!(e.contains("out of range"), "{e}");
        }
    }

    #[test]
    fn corrupt_files_are_errors_not_panics() {
        let a = (
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
        );
        let good = write(std::slice::from_ref(&a), 4, false);
        assert!(parse(b"nope", 0)
            .unwrap_err()
            .contains("not a Mitsuba serialized"));
        // Every truncation and every single-byte corruption fails cleanly or parses.
        for n in 0..good.len() {
            let _ = parse(&good[..n], 0);
            let _ = parse(&good[..n], 1);
        }
        for i in 0..good.len() {
            let mut bad = good.clone();
            bad[i] ^= 0x5a;
            let _ = parse(&bad, 0);
        }
        // An index out of range inside the stream.
        let bad = write(&[(a.0, vec![[0, 1, 7]])], 4, false);
        assert!(parse(&bad, 0).unwrap_err().contains("names vertex 7"));
    }
}
