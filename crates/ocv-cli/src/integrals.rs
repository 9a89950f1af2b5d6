//! `ocv integrals`: every estimator on the testbed's known-answer integrals.
//!
//! For each problem, `--estimates` independent estimates of `--samples` samples each are
//! drawn with common random numbers (every estimator sees the same samples), and the
//! table reports, per estimator: the relative error of the mean of the estimates (bias
//! plus noise), its z-score against the exact answer, the variance of one estimate, and
//! that variance relative to balance MIS (below 1: better than MIS). The pooled
//! estimators (`ocv-carry`, `ocv-pool`, `ocv-shrink`) carry their slopes over `--pool` consecutive
//! estimates (16: as over the camera samples of a pixel), then start afresh.

use std::fmt::Write as _;

use clap::ValueEnum;
use ocv_estimators::testbed::{problems, run_pooled, Problem};
use ocv_estimators::{Estimator, EstimatorKind, EstimatorOptions, OcvOptions, ESTIMATORS};

/// Arguments of `ocv integrals`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Samples per estimate (N), shared by the components as the problem's mixture says.
    #[arg(long, short = 'n', default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    samples: u32,
    /// Independent estimates per estimator.
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u64).range(2..))]
    estimates: u64,
    /// Estimates per pool of the pooled estimators (ocv-carry, ocv-pool, ocv-shrink): their slopes
    /// carry over this many consecutive estimates, as over the camera samples of one pixel.
    #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u64).range(1..))]
    pool: u64,
    /// Seed of the random numbers.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Only the problem with this name (see the table for names).
    #[arg(long)]
    problem: Option<String>,
    /// OCV ridge penalty λ (finite, ≥ 0).
    #[arg(long, default_value_t = 1.0, value_parser = parse_lambda)]
    lambda: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Markdown)]
    format: Format,
}

fn parse_lambda(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .parse()
        .map_err(|e| format!("{s:?} is not a number: {e}"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!(
            "the ridge penalty lambda must be finite and >= 0, got {s}"
        ))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    Markdown,
    Csv,
}

struct Row {
    problem: &'static str,
    estimator: &'static str,
    rel_error: f64,
    z: f64,
    variance: f64,
    vs_mis: f64,
}

/// Every registered estimator, balance MIS first (the variance reference). The
/// one-technique estimators (`single`, `cs`) use only their technique's samples of the
/// problem's layout (the correlated problem's technique for `cs`, component 0 for `single`),
/// so their variance is not at equal samples. Estimators that need a correlated function run
/// only on problems that have one.
fn kinds(problem: &Problem, lambda: f64) -> Vec<(EstimatorKind, Option<[f64; 3]>)> {
    let mut options = EstimatorOptions {
        ocv: OcvOptions {
            lambda,
            penalise_intercept: false,
            penalised_cv: false,
        },
        technique: 0,
    };
    let mis = ESTIMATORS.iter().filter(|e| e.name == "mis");
    let others = ESTIMATORS.iter().filter(|e| e.name != "mis");
    mis.chain(others)
        .filter_map(|info| {
            if !info.needs_control {
                options.technique = 0;
                return Some((info.make(&options), None));
            }
            let c = problem.control?;
            options.technique = c.technique;
            Some((info.make(&options), Some(c.integral)))
        })
        .collect()
}

/// Runs the comparison and prints the table.
pub fn run(args: &Args) -> Result<(), String> {
    let all = problems();
    let selected: Vec<&Problem> = match &args.problem {
        Some(name) => {
            let p = all.iter().find(|p| p.name == name).ok_or_else(|| {
                let names: Vec<_> = all.iter().map(|p| p.name).collect();
                format!(
                    "no problem called {name:?}; choose one of {}",
                    names.join(", ")
                )
            })?;
            vec![p]
        }
        None => all.iter().collect(),
    };
    let mut rows = Vec::new();
    for problem in selected {
        let layout = problem
            .layout(args.samples as usize)
            .map_err(|e| format!("problem {}: {e}", problem.name))?;
        let mut kinds = kinds(problem, args.lambda);
        let mut estimators = Vec::new();
        let mut skipped = Vec::new();
        kinds.retain(|(k, integral)| match Estimator::new(*k, &layout) {
            Ok(mut e) => {
                if let Some(i) = integral {
                    e.set_control_integral(*i);
                }
                estimators.push(e);
                true
            }
            Err(e) => {
                skipped.push(format!("{}: {e}", k.name()));
                false
            }
        });
        for s in skipped {
            eprintln!("{}: skipping {s}", problem.name);
        }
        eprintln!(
            "{}: {} estimates × {} samples (counts {:?}) — {}",
            problem.name,
            args.estimates,
            layout.samples(),
            layout.counts(),
            problem.description
        );
        let stats = run_pooled(
            problem,
            &layout,
            &mut estimators,
            args.estimates,
            args.seed,
            args.pool,
        )
        .map_err(|e| format!("problem {}: {e}", problem.name))?;
        let mis_variance = stats[0].total_variance();
        for ((k, _), s) in kinds.iter().zip(&stats) {
            let (m, se) = (s.mean(), s.std_error());
            let truth = problem.truth;
            let rel_error = (0..3)
                .map(|c| (m[c] - truth[c]).abs() / truth[c].abs())
                .fold(0.0, f64::max);
            let z = (0..3)
                .map(|c| {
                    let d = (m[c] - truth[c]).abs();
                    // An estimator can be exact on a channel (zero spread): rounding only.
                    if d <= 1e-12 * truth[c].abs() {
                        0.0
                    } else {
                        d / se[c].max(f64::MIN_POSITIVE)
                    }
                })
                .fold(0.0, f64::max);
            rows.push(Row {
                problem: problem.name,
                estimator: k.name(),
                rel_error,
                z,
                variance: s.total_variance(),
                vs_mis: s.total_variance() / mis_variance,
            });
        }
    }
    print!("{}", render(&rows, args.format));
    Ok(())
}

fn render(rows: &[Row], format: Format) -> String {
    let mut s = String::new();
    match format {
        Format::Markdown => {
            s.push_str("| problem | estimator | rel. error of mean | max \\|z\\| | Var(estimate) | Var / Var(MIS) |\n");
            s.push_str("|---|---|---|---|---|---|\n");
            for r in rows {
                let _ = writeln!(
                    s,
                    "| {} | {} | {:.2e} | {:.1} | {:.3e} | {:.3} |",
                    r.problem, r.estimator, r.rel_error, r.z, r.variance, r.vs_mis
                );
            }
        }
        Format::Csv => {
            s.push_str("problem,estimator,rel_error_of_mean,max_abs_z,variance,variance_vs_mis\n");
            for r in rows {
                let _ = writeln!(
                    s,
                    "{},{},{:e},{},{:e},{}",
                    r.problem, r.estimator, r.rel_error, r.z, r.variance, r.vs_mis
                );
            }
        }
    }
    s
}
