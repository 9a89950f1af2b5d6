//! Limits on what one scene may make `ocv` read, build or allocate, checked *before* the
//! work or the allocation, so that a small hostile or broken file (a 57-byte PNG claiming
//! 100000×100000 pixels, `$name`s that double, a BSDF chain that references its next link
//! twice, a PLY element count of 10¹⁸) is refused with a message instead of exhausting the
//! machine.
//!
//! Every limit has a name, and the error that reports it says how to raise it
//! (`--limit NAME=VALUE` on the command line, [`Limits::set`] in code). The defaults are
//! far above what real scenes need (the largest of Mitsuba's public scenes use a few
//! percent of them).
//!
//! The loader sets the limits of one load for its thread ([`scoped`]); the readers deep
//! inside plugins (images, meshes) read them with [`current`], so a plugin's `from_props`
//! keeps its one-argument signature.

use std::cell::Cell;
use std::fmt;

/// The limits of one scene load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Element nesting depth in one file.
    pub xml_depth: u64,
    /// Bytes of one scene file.
    pub xml_bytes: u64,
    /// Files read through `<include>` in one load.
    pub includes: u64,
    /// Bytes of one attribute value after `$name` substitution.
    pub value_bytes: u64,
    /// BSDFs and textures that make one material, each `<ref>` counting its target's
    /// whole tree (what evaluating the material costs).
    pub material_nodes: u64,
    /// Pixels of one image texture (width × height, read from its header).
    pub image_pixels: u64,
    /// Pixels of the film (width × height); memory is checked too.
    pub film_pixels: u64,
    /// Elements (vertices, faces, …) of one mesh file, read from its header.
    pub mesh_elements: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// One limit: its name on the command line, what it bounds, where in [`Limits`] it lives.
pub struct LimitInfo {
    /// Name (`--limit NAME=VALUE`).
    pub name: &'static str,
    /// What it bounds.
    pub what: &'static str,
    get: fn(&Limits) -> u64,
    set: fn(&mut Limits, u64),
}

/// Every limit, in the order the help lists them.
pub const LIMITS: &[LimitInfo] = &[
    LimitInfo {
        name: "xml-depth",
        what: "element nesting depth in one scene file",
        get: |l| l.xml_depth,
        set: |l, v| l.xml_depth = v,
    },
    LimitInfo {
        name: "xml-bytes",
        what: "bytes of one scene file",
        get: |l| l.xml_bytes,
        set: |l, v| l.xml_bytes = v,
    },
    LimitInfo {
        name: "includes",
        what: "files read through <include> in one load",
        get: |l| l.includes,
        set: |l, v| l.includes = v,
    },
    LimitInfo {
        name: "value-bytes",
        what: "bytes of one attribute value after $name substitution",
        get: |l| l.value_bytes,
        set: |l, v| l.value_bytes = v,
    },
    LimitInfo {
        name: "material-nodes",
        what: "BSDFs and textures in one material, each <ref> counting its target's whole tree",
        get: |l| l.material_nodes,
        set: |l, v| l.material_nodes = v,
    },
    LimitInfo {
        name: "image-pixels",
        what: "pixels of one image texture or environment map",
        get: |l| l.image_pixels,
        set: |l, v| l.image_pixels = v,
    },
    LimitInfo {
        name: "film-pixels",
        what: "pixels of the film (its memory is checked against the machine's too)",
        get: |l| l.film_pixels,
        set: |l, v| l.film_pixels = v,
    },
    LimitInfo {
        name: "mesh-elements",
        what: "elements (vertices, faces) of one mesh file",
        get: |l| l.mesh_elements,
        set: |l, v| l.mesh_elements = v,
    },
];

impl Limits {
    /// The defaults.
    pub const DEFAULT: Self = Self {
        xml_depth: 100,
        xml_bytes: 1 << 30,
        includes: 10_000,
        value_bytes: 1 << 20,
        material_nodes: 1_000,
        image_pixels: 1 << 28,
        film_pixels: 1 << 27,
        mesh_elements: 1 << 31,
    };

    /// Sets the limit called `name` (as `--limit` names it).
    pub fn set(&mut self, name: &str, value: u64) -> Result<(), String> {
        let info = LIMITS.iter().find(|l| l.name == name).ok_or_else(|| {
            format!(
                "unknown limit \"{name}\"; the limits are: {}",
                LIMITS.iter().map(|l| l.name).collect::<Vec<_>>().join(", ")
            )
        })?;
        if value == 0 {
            return Err(format!("limit {name} must be at least 1"));
        }
        (info.set)(self, value);
        Ok(())
    }

    /// The value of the limit called `name`.
    pub fn get(&self, name: &str) -> Option<u64> {
        LIMITS
            .iter()
            .find(|l| l.name == name)
            .map(|l| (l.get)(self))
    }
}

/// An amount over a limit: the message part of the error, and the hint on raising it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Exceeded {
    /// The limit's name.
    pub name: &'static str,
    /// Its value.
    pub limit: u64,
    /// The amount asked for (`None` when counting stopped at the limit).
    pub amount: Option<u64>,
}

impl Exceeded {
    /// How to raise it.
    pub fn hint(&self) -> String {
        format!(
            "if the input is meant to be this large, raise the limit: --limit {}={} (or more)",
            self.name,
            self.amount
                .map_or_else(|| self.limit.saturating_mul(4), |a| a.max(self.limit + 1))
        )
    }
}

impl fmt::Display for Exceeded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.amount {
            Some(a) => write!(f, "{a} is over the limit {}={}", self.name, self.limit),
            None => write!(f, "over the limit {}={}", self.name, self.limit),
        }
    }
}

thread_local! {
    static CURRENT: Cell<Limits> = const { Cell::new(Limits::DEFAULT) };
}

/// The limits of the load running on this thread (the defaults outside one).
pub fn current() -> Limits {
    CURRENT.with(Cell::get)
}

/// Runs `f` with `limits` as this thread's [`current`] limits, restoring the previous ones
/// after (also when `f` panics).
pub fn scoped<R>(limits: Limits, f: impl FnOnce() -> R) -> R {
    struct Restore(Limits);
    impl Drop for Restore {
        fn drop(&mut self) {
            CURRENT.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(CURRENT.with(|c| c.replace(limits)));
    f()
}

/// Checks `amount` against the limit `name` of the current limits.
pub fn check(name: &'static str, amount: u64) -> Result<(), Exceeded> {
    let limit = current().get(name).unwrap_or(u64::MAX);
    if amount > limit {
        Err(Exceeded {
            name,
            limit,
            amount: Some(amount),
        })
    } else {
        Ok(())
    }
}

/// Bytes of memory the machine can still give (`MemAvailable` of `/proc/meminfo`), when
/// known.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_get_and_scope() {
        let mut l = Limits::DEFAULT;
        l.set("xml-depth", 7).unwrap();
        assert_eq!(l.get("xml-depth"), Some(7));
        assert!(l.set("xml-dpth", 7).unwrap_err().contains("xml-depth"));
        assert!(l.set("includes", 0).is_err());
        assert_eq!(current(), Limits::DEFAULT);
        scoped(l, || {
            assert_eq!(current().xml_depth, 7);
            let e = check("xml-depth", 8).unwrap_err();
            assert_eq!(e.to_string(), "8 is over the limit xml-depth=7");
            assert!(e.hint().contains("--limit xml-depth=8"));
            assert!(check("xml-depth", 7).is_ok());
        });
        assert_eq!(current(), Limits::DEFAULT);
        for info in LIMITS {
            let mut l = Limits::DEFAULT;
            l.set(info.name, 12345).unwrap();
            assert_eq!(l.get(info.name), Some(12345), "{}", info.name);
            assert_ne!(l, Limits::DEFAULT, "{}", info.name);
        }
    }
}
