//! A comparison's plan: every method's passes in the order they were added (`plan.json`
//! in a sweep's report). An equal-time comparison plans its passes from timings, so two
//! runs differ; replaying a recorded plan ([`crate::compare::CompareSpec::replay`],
//! `ocv sweep --replay`) renders exactly the same passes again and so gives the same
//! images, errors and bias, bit for bit, on any machine and with any executor.

use ocv_render::render::Pass;
use serde::{Deserialize, Serialize};

use crate::compare::SceneComparison;

/// Names the format of `plan.json`.
const FORMAT: &str = "ocv-plan-1";

/// Every method's passes in the order they were added: `(label, passes)`.
pub type Plan = Vec<(String, Vec<Pass>)>;

#[derive(Serialize, Deserialize)]
struct File {
    format: String,
    scene: String,
    /// `(label, [[first, spp, count, stream], …])`.
    methods: Vec<(String, Vec<[u64; 4]>)>,
}

/// The plan of `c`'s rendered methods.
pub fn of(c: &SceneComparison) -> Plan {
    c.methods
        .iter()
        .filter(|m| !m.passes.is_empty())
        .map(|m| (m.label().to_string(), m.passes.clone()))
        .collect()
}

/// `plan.json` of `c`.
pub fn to_json(c: &SceneComparison) -> Result<String, String> {
    let f = File {
        format: FORMAT.into(),
        scene: c.name.clone(),
        methods: of(c)
            .into_iter()
            .map(|(l, ps)| {
                let v = ps
                    .iter()
                    .map(|p| {
                        [
                            u64::from(p.first),
                            u64::from(p.spp),
                            u64::from(p.count),
                            p.stream,
                        ]
                    })
                    .collect();
                (l, v)
            })
            .collect(),
    };
    serde_json::to_string_pretty(&f).map_err(|e| e.to_string())
}

/// Reads `plan.json` (`what` names it in errors); returns the scene name and the plan.
pub fn from_json(text: &str, what: &str) -> Result<(String, Plan), String> {
    let f: File = serde_json::from_str(text)
        .map_err(|e| format!("{what}:{}:{}: not an ocv plan: {e}", e.line(), e.column()))?;
    if f.format != FORMAT {
        return Err(format!(
            "{what}: a plan of format \"{}\"; this ocv reads \"{FORMAT}\"",
            f.format
        ));
    }
    let mut plan = Plan::new();
    for (label, passes) in f.methods {
        let mut v = Vec::with_capacity(passes.len());
        for [first, spp, count, stream] in passes {
            let n = |x: u64| u32::try_from(x).ok();
            match (n(first), n(spp), n(count)) {
                (Some(first), Some(spp), Some(count))
                    if spp > 0 && u64::from(first) + u64::from(spp) <= u64::from(count) =>
                {
                    v.push(Pass {
                        first,
                        spp,
                        count,
                        stream,
                        aov: false,
                        last: false,
                    });
                }
                _ => {
                    return Err(format!(
                        "{what}: \"{label}\" has a pass [{first}, {spp}, {count}, {stream}] whose samples first..first+spp do not fit its set of count"
                    ))
                }
            }
        }
        plan.push((label, v));
    }
    Ok((f.scene, plan))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_plans_are_refused_with_where() {
        let e = from_json("{\"format\": 3}", "p.json").expect_err("bad");
        assert!(e.starts_with("p.json:1:"), "{e}");
        let other = r#"{"format":"ocv-plan-0","scene":"s","methods":[]}"#;
        assert!(from_json(other, "p.json")
            .expect_err("old")
            .contains("ocv-plan-1"));
        let bad = r#"{"format":"ocv-plan-1","scene":"s","methods":[["mis",[[3,2,4,0]]]]}"#;
        assert!(from_json(bad, "p.json")
            .expect_err("no fit")
            .contains("\"mis\""));
        let ok = r#"{"format":"ocv-plan-1","scene":"s","methods":[["mis",[[2,2,4,7]]]]}"#;
        let (scene, plan) = from_json(ok, "p.json").expect("fits");
        assert_eq!(scene, "s");
        assert_eq!(plan[0].1[0].stream, 7);
        assert_eq!(plan[0].1[0].first, 2);
    }
}
