//! A stable content hash of a resolved scene description (FNV-1a, 64 bits): element tags,
//! attributes in order, children, and the bytes of every file a `filename` property names
//! (meshes, bitmaps) with its file name, not its folder. Locations are left out, so
//! reformatting comments or moving the scene does not change it, but any change of a
//! value or of a referenced file does.

use super::xml::Node;

/// FNV-1a over bytes, continuing from `h`.
pub fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The FNV-1a offset basis.
pub const FNV_START: u64 = 0xcbf2_9ce4_8422_2325;

/// Hash of `root` and the files it names.
pub fn hash_tree(root: &Node) -> u64 {
    let mut h = FNV_START;
    walk(root, &mut h);
    h
}

/// Every file the scene was read from: the scene file, the files it includes, and the
/// meshes and images its `filename` properties name (made absolute by the resolver).
pub fn input_files(root: &Node) -> Vec<std::path::PathBuf> {
    fn walk(n: &Node, out: &mut Vec<std::path::PathBuf>) {
        if !out.contains(&n.loc.source.path) {
            out.push(n.loc.source.path.clone());
        }
        if n.tag == "string" && n.attr("name").is_some_and(|a| a.value == "filename") {
            if let Some(v) = n.attr("value") {
                out.push(n.loc.dir().join(&v.value));
            }
        }
        for c in &n.children {
            walk(c, out);
        }
    }
    let mut out = Vec::new();
    walk(root, &mut out);
    out.sort();
    out.dedup();
    out
}

fn field(h: &mut u64, s: &str) {
    *h = fnv1a(*h, &(s.len() as u64).to_le_bytes());
    *h = fnv1a(*h, s.as_bytes());
}

fn walk(n: &Node, h: &mut u64) {
    field(h, &n.tag);
    let file = n.tag == "string" && n.attr("name").is_some_and(|a| a.value == "filename");
    for a in &n.attrs {
        field(h, &a.name);
        // A file's resolved (absolute) name depends on where the scene sits; its bytes
        // and its own name are what matter.
        if file && a.name == "value" {
            field(
                h,
                &std::path::Path::new(&a.value)
                    .file_name()
                    .map_or(String::new(), |f| f.to_string_lossy().into_owned()),
            );
        } else {
            field(h, &a.value);
        }
    }
    if file {
        if let Some(v) = n.attr("value") {
            // An unreadable file, or one that is not a regular file (a pipe or a device
            // would never end), is an error later, when the loader reads it.
            let path = n.loc.dir().join(&v.value);
            let regular = std::fs::metadata(&path).is_ok_and(|m| m.is_file());
            let bytes = if regular {
                std::fs::read(&path).unwrap_or_default()
            } else {
                Vec::new()
            };
            *h = fnv1a(*h, &(bytes.len() as u64).to_le_bytes());
            *h = fnv1a(*h, &bytes);
        }
    }
    field(h, "{");
    for c in &n.children {
        walk(c, h);
    }
    field(h, "}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::xml::parse_str;
    use std::path::Path;

    fn h(text: &str) -> u64 {
        hash_tree(&parse_str(Path::new("t.xml"), text.to_string()).unwrap())
    }

    #[test]
    fn values_change_the_hash_and_comments_do_not() {
        let a = h(r#"<scene version="3.0.0"><float name="x" value="1"/></scene>"#);
        let b = h(r#"<scene version="3.0.0"><!-- c --><float name="x" value="1"/></scene>"#);
        let c = h(r#"<scene version="3.0.0"><float name="x" value="2"/></scene>"#);
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
