//! PLY reader: ascii, binary_little_endian and binary_big_endian; vertex `x y z` with
//! optional `nx ny nz` and `u v` (or `s t`, `texture_u texture_v`); faces as a list
//! property `vertex_indices` (or `vertex_index`), polygons fan-triangulated. Other
//! elements and properties are skipped.

use super::mesh::{Mesh, MeshData};
use super::{Geometry, ShapeCommon};
use crate::math::Vec3;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};

/// `ply`: `filename`, `face_normals` (false), `flip_tex_coords` (false), plus `to_world`
/// and `flip_normals`.
pub fn from_props(p: &mut Props<'_>, c: &ShapeCommon) -> SceneResult<Geometry> {
    let face_normals = p.bool("face_normals", false)?;
    let flip_tex = p.bool("flip_tex_coords", false)?;
    let (bytes, shown, loc) = super::mesh::read_file(p, "ply")?;
    let mut data = parse(&bytes).map_err(|(w, m)| {
        let at = match w {
            PlyWhere::Line(l) => format!("{shown}:{l}"),
            PlyWhere::Byte(b) => format!("{shown} (byte {b})"),
        };
        SceneError::at(loc, format!("{at}: {m}"))
    })?;
    if flip_tex {
        for uv in &mut data.uvs {
            uv[1] = 1.0 - uv[1];
        }
    }
    Ok(Geometry::Mesh(Mesh::new(
        data,
        &c.to_world,
        c.flip,
        face_normals,
    )))
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }
}

#[derive(Debug, Clone)]
enum Prop {
    Scalar(String, Scalar),
    List(String, Scalar, Scalar),
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Prop>,
    /// Its header line.
    line: usize,
}

impl Element {
    /// The fewest bytes one entry can take: binary, its scalars and list counts; text, a
    /// digit and a separator per property.
    fn min_bytes(&self, format: Format) -> usize {
        match format {
            Format::Ascii => 2 * self.props.len(),
            _ => self
                .props
                .iter()
                .map(|p| match p {
                    Prop::Scalar(_, t) | Prop::List(_, t, _) => t.size(),
                })
                .sum(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Format {
    Ascii,
    Little,
    Big,
}

/// Where a PLY error is: a header line, or a byte offset in the body.
#[derive(Debug, Clone, PartialEq)]
pub enum PlyWhere {
    /// 1-based header line.
    Line(usize),
    /// Byte offset in the file.
    Byte(usize),
}

// Long on purpose: header, then vertex and face elements in file order for three
// encodings; the state (property layouts, offsets) is local to this one pass.
/// Parses a PLY file.
pub fn parse(bytes: &[u8]) -> Result<MeshData, (PlyWhere, String)> {
    let (format, elements, body) = header(bytes)?;
    let mut reader = Reader {
        bytes,
        pos: body,
        format,
    };
    let mut out = MeshData::default();
    for el in &elements {
        // An element without properties takes no bytes, however many it claims.
        if el.props.is_empty() {
            continue;
        }
        // Checked before reading, so that a count of 10^18 is refused at once.
        let left = bytes.len() - reader.pos;
        let fits = left / el.min_bytes(format).max(1);
        if el.count > fits {
            return Err((
                PlyWhere::Line(el.line),
                format!(
                    "element \"{}\" claims {} entries, but the file ends early: the {left} bytes after the header hold at most {fits}",
                    el.name, el.count
                ),
            ));
        }
        let is_vertex = el.name == "vertex";
        let is_face = el.name == "face";
        let names: Vec<&str> = el
            .props
            .iter()
            .map(|p| match p {
                Prop::Scalar(n, _) | Prop::List(n, _, _) => n.as_str(),
            })
            .collect();
        let find = |cands: &[&str]| cands.iter().find_map(|c| names.iter().position(|n| n == c));
        let (ix, iy, iz) = (find(&["x"]), find(&["y"]), find(&["z"]));
        let (inx, iny, inz) = (find(&["nx"]), find(&["ny"]), find(&["nz"]));
        let (iu, iv) = (
            find(&["u", "s", "texture_u", "texture_s"]),
            find(&["v", "t", "texture_v", "texture_t"]),
        );
        if is_vertex && (ix.is_none() || iy.is_none() || iz.is_none()) {
            return Err((
                PlyWhere::Byte(body),
                "the vertex element lacks x, y or z".into(),
            ));
        }
        let face_list = find(&["vertex_indices", "vertex_index"]);
        if is_face && face_list.is_none() {
            return Err((
                PlyWhere::Byte(body),
                "the face element lacks a vertex_indices list".into(),
            ));
        }
        let mut vals = vec![0.0; el.props.len()];
        let mut list = Vec::new();
        let mut idx: Vec<u32> = Vec::new();
        for _ in 0..el.count {
            for (k, p) in el.props.iter().enumerate() {
                match p {
                    Prop::Scalar(_, t) => vals[k] = reader.scalar(*t)?,
                    Prop::List(_, ct, it) => {
                        let start = reader.pos;
                        let n = reader.scalar(*ct)?;
                        if !((0.0..=1e6).contains(&n) && n.fract() == 0.0) {
                            return Err((PlyWhere::Byte(start), format!("bad list length {n}")));
                        }
                        let keep = is_face && Some(k) == face_list;
                        if keep {
                            list.clear();
                        }
                        for _ in 0..n as usize {
                            let v = reader.scalar(*it)?;
                            if keep {
                                list.push(v);
                            }
                        }
                    }
                }
            }
            if is_vertex {
                let g = |i: Option<usize>| i.map_or(0.0, |i| vals[i]);
                out.positions.push(Vec3::new(g(ix), g(iy), g(iz)));
                if inx.is_some() && iny.is_some() && inz.is_some() {
                    out.normals.push(Vec3::new(g(inx), g(iny), g(inz)));
                }
                if iu.is_some() && iv.is_some() {
                    out.uvs.push([g(iu), g(iv)]);
                }
            } else if is_face {
                if list.len() < 3 {
                    return Err((
                        PlyWhere::Byte(reader.pos),
                        format!("a face with {} vertices", list.len()),
                    ));
                }
                let nv = out.positions.len();
                // Into a buffer reused by every face (no allocation per face).
                idx.clear();
                for &v in &list {
                    if !(v >= 0.0 && (v as usize) < nv && v.fract() == 0.0) {
                        return Err((
                            PlyWhere::Byte(reader.pos),
                            format!("face index {v} out of range (have {nv} vertices)"),
                        ));
                    }
                    idx.push(v as u32);
                }
                for k in 1..idx.len() - 1 {
                    out.indices.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
        }
    }
    if out.positions.iter().any(|p| !p.is_finite()) {
        return Err((
            PlyWhere::Byte(body),
            "a vertex position is not finite".into(),
        ));
    }
    if out.indices.is_empty() {
        return Err((PlyWhere::Byte(body), "the file has no faces".into()));
    }
    Ok(out)
}

fn header(bytes: &[u8]) -> Result<(Format, Vec<Element>, usize), (PlyWhere, String)> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .ok_or_else(|| {
                (
                    PlyWhere::Line(line_no + 1),
                    "the header has no end_header line".to_string(),
                )
            })?;
        let line = std::str::from_utf8(&bytes[pos..pos + end])
            .map_err(|_| {
                (
                    PlyWhere::Line(line_no + 1),
                    "the header is not text".to_string(),
                )
            })?
            .trim();
        pos += end + 1;
        line_no += 1;
        let err = |m: String| (PlyWhere::Line(line_no), m);
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["ply"] if line_no == 1 => {}
            _ if line_no == 1 => {
                return Err(err("not a PLY file (the first line must be \"ply\")".into()))
            }
            ["format", f, _] => {
                format = Some(match *f {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::Little,
                    "binary_big_endian" => Format::Big,
                    _ => return Err(err(format!("unknown PLY format \"{f}\""))),
                })
            }
            ["comment", ..] | ["obj_info", ..] | [] => {}
            ["element", name, count] => {
                let count: usize = count
                    .parse()
                    .map_err(|_| err(format!("bad element count \"{count}\"")))?;
                crate::scene::limits::check("mesh-elements", count as u64).map_err(|e| {
                    err(format!(
                        "element \"{name}\" claims too many entries: {e} ({})",
                        e.hint()
                    ))
                })?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                    line: line_no,
                });
            }
            ["property", "list", ct, it, name] => {
                let (Some(ct), Some(it)) = (Scalar::parse(ct), Scalar::parse(it)) else {
                    return Err(err(format!("unknown list types in \"{line}\"")));
                };
                elements
                    .last_mut()
                    .ok_or_else(|| err("a property before any element".into()))?
                    .props
                    .push(Prop::List(name.to_string(), ct, it));
            }
            ["property", t, name] => {
                let t = Scalar::parse(t)
                    .ok_or_else(|| err(format!("unknown property type \"{t}\"")))?;
                elements
                    .last_mut()
                    .ok_or_else(|| err("a property before any element".into()))?
                    .props
                    .push(Prop::Scalar(name.to_string(), t));
            }
            ["end_header"] => break,
            _ => return Err(err(format!("unexpected header line \"{line}\""))),
        }
    }
    let format = format.ok_or_else(|| {
        (
            PlyWhere::Line(line_no),
            "the header has no format line".to_string(),
        )
    })?;
    Ok((format, elements, pos))
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    format: Format,
}

impl Reader<'_> {
    fn scalar(&mut self, t: Scalar) -> Result<f64, (PlyWhere, String)> {
        if self.format == Format::Ascii {
            while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            let start = self.pos;
            while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            if start == self.pos {
                return Err((PlyWhere::Byte(start), "the file ends early".into()));
            }
            let s = std::str::from_utf8(&self.bytes[start..self.pos]).unwrap_or("?");
            return s
                .parse::<f64>()
                .map_err(|_| (PlyWhere::Byte(start), format!("\"{s}\" is not a number")));
        }
        let n = t.size();
        // (`ok_or_else`: the message is formatted only on the error, not once per number.)
        let b = self.bytes.get(self.pos..self.pos + n).ok_or_else(|| {
            (
                PlyWhere::Byte(self.pos),
                format!(
                    "the file ends early (truncated at byte {})",
                    self.bytes.len()
                ),
            )
        })?;
        self.pos += n;
        let mut a = [0u8; 8];
        a[..n].copy_from_slice(b);
        if self.format == Format::Big {
            a[..n].reverse();
        }
        Ok(match t {
            Scalar::I8 => f64::from(a[0] as i8),
            Scalar::U8 => f64::from(a[0]),
            Scalar::I16 => f64::from(i16::from_le_bytes([a[0], a[1]])),
            Scalar::U16 => f64::from(u16::from_le_bytes([a[0], a[1]])),
            Scalar::I32 => f64::from(i32::from_le_bytes([a[0], a[1], a[2], a[3]])),
            Scalar::U32 => f64::from(u32::from_le_bytes([a[0], a[1], a[2], a[3]])),
            Scalar::F32 => f64::from(f32::from_le_bytes([a[0], a[1], a[2], a[3]])),
            Scalar::F64 => f64::from_le_bytes(a),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_and_binary_agree() {
        let ascii = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
        let a = parse(ascii).unwrap();
        assert_eq!(a.indices, vec![[0, 1, 2], [0, 2, 3]]);
        let mut bin = b"ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
        for p in [[0f32, 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]] {
            for c in p {
                bin.extend_from_slice(&c.to_be_bytes());
            }
        }
        bin.push(4);
        for i in [0i32, 1, 2, 3] {
            bin.extend_from_slice(&i.to_be_bytes());
        }
        let b = parse(&bin).unwrap();
        assert_eq!(a.positions, b.positions);
        assert_eq!(a.indices, b.indices);
        // Truncated: an error, not a panic.
        assert!(matches!(
            parse(&bin[..bin.len() - 3]),
            Err((PlyWhere::Byte(_), _))
        ));
    }

    #[test]
    fn header_errors_have_lines() {
        assert_eq!(parse(b"plx\n").unwrap_err().0, PlyWhere::Line(1));
        assert_eq!(
            parse(b"ply\nformat ascii 1.0\nproperty float x\nend_header\n")
                .unwrap_err()
                .0,
            PlyWhere::Line(3)
        );
        assert_eq!(
            parse(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\n")
                .unwrap_err()
                .0,
            PlyWhere::Line(4)
        );
        assert!(parse(b"ply\nformat ascii 1.0\n").is_err());
        assert!(parse(b"").is_err());
    }
}
