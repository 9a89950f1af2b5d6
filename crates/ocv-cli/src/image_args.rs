//! Image arguments of `ocv metrics` and `ocv compare --images`: EXR files made by any
//! renderer, each its own row, or `LABEL=A.exr,B.exr,...` for independent renders of one
//! method (different seeds), scored together.

use std::path::{Path, PathBuf};

use ocv_render::image::Image;

/// The rows one argument names: `(label, files)` each. `A.exr,B.exr` is two rows labelled
/// by their file stems; `LABEL=A.exr,B.exr` one row of two renders. A `=` counts as a
/// label's only when the whole argument is not an existing file and nothing before it looks
/// like a path.
pub fn parse_images(arg: &str) -> Result<Vec<(String, Vec<PathBuf>)>, String> {
    let split = |files: &str| -> Vec<PathBuf> {
        files
            .split(',')
            .filter(|f| !f.is_empty())
            .map(PathBuf::from)
            .collect()
    };
    if let Some((label, files)) = arg.split_once('=') {
        if !Path::new(arg).exists() && !label.contains(['/', '\\']) && !label.is_empty() {
            let files = split(files);
            if files.is_empty() {
                return Err(format!("`{arg}` names no files after `{label}=`"));
            }
            return Ok(vec![(label.to_string(), files)]);
        }
    }
    let files = if Path::new(arg).exists() {
        vec![PathBuf::from(arg)]
    } else {
        split(arg)
    };
    if files.is_empty() {
        return Err(format!("`{arg}` names no files"));
    }
    Ok(files
        .into_iter()
        .map(|p| {
            let label = p.file_stem().map_or_else(
                || p.display().to_string(),
                |s| s.to_string_lossy().into_owned(),
            );
            (label, vec![p])
        })
        .collect())
}

/// Every row the arguments name, with its images read: `(label, images)`.
pub fn read_all(args: &[String]) -> Result<Vec<(String, Vec<Image>)>, String> {
    let mut rows = Vec::new();
    for arg in args {
        for (label, files) in parse_images(arg)? {
            let images = files
                .iter()
                .map(|f| read(f, "the image"))
                .collect::<Result<Vec<_>, _>>()?;
            rows.push((label, images));
        }
    }
    Ok(rows)
}

/// Reads an EXR, refusing other files with a message that names `what`.
pub fn read(path: &Path, what: &str) -> Result<Image, String> {
    if !path.exists() {
        return Err(format!("{what} {} does not exist", path.display()));
    }
    let is_exr = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if !is_exr {
        return Err(format!(
            "{what} {} is not an EXR: metrics are computed on linear images; pass the EXR \
             the renderer wrote, not its PNG",
            path.display()
        ));
    }
    Image::read_exr(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(arg: &str) -> Vec<(String, Vec<PathBuf>)> {
        parse_images(arg).unwrap()
    }

    #[test]
    fn files_labelled_lists_and_comma_lists() {
        assert_eq!(
            rows("out/a.exr"),
            vec![("a".into(), vec![PathBuf::from("out/a.exr")])]
        );
        assert_eq!(
            rows("mitsuba=m_0.exr,m_1.exr"),
            vec![(
                "mitsuba".into(),
                vec![PathBuf::from("m_0.exr"), PathBuf::from("m_1.exr")]
            )]
        );
        assert_eq!(
            rows("a.exr,b/c.exr"),
            vec![
                ("a".into(), vec![PathBuf::from("a.exr")]),
                ("c".into(), vec![PathBuf::from("b/c.exr")])
            ]
        );
        // A path with `=` in a folder name stays a path.
        assert_eq!(rows("runs/a=b/x.exr")[0].1.len(), 1);
        assert!(parse_images("label=").is_err());
        assert!(parse_images(",").is_err());
    }
}
