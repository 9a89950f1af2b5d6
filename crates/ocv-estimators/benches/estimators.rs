//! Cost of one RGB estimate for every estimator, N = 18, 64, 256 and m = 2, 3, 5, with
//! balance MIS as the baseline measured in the same run (interleaved rounds, minimum of
//! each). Samples are generated beforehand, so only the estimator is timed.
//!
//! `cargo bench -p ocv-estimators` prints a Markdown table; `-- --quick` runs fewer rounds.

use std::hint::black_box;
use std::time::Instant;

use ocv_estimators::testbed::Rng;
use ocv_estimators::{
    Estimator, EstimatorKind, EstimatorOptions, MixtureLayout, Sample, ESTIMATORS,
};

struct Batch {
    layout: MixtureLayout,
    techniques: Vec<usize>,
    f: Vec<[f64; 3]>,
    g: Vec<[f64; 3]>,
    pdfs: Vec<f64>,
    estimates: usize,
}

fn batch(n: usize, m: usize, estimates: usize) -> Result<Batch, Box<dyn std::error::Error>> {
    // The paper's default: α_BSDF = 0.5, the rest split equally among the lights.
    let mut weights = vec![0.5 / (m - 1) as f64; m];
    weights[0] = 0.5;
    let layout = MixtureLayout::new(&weights, n)?;
    let mut rng = Rng::new(42, (n * 16 + m) as u64);
    let slots: Vec<usize> = layout.slots().map(|(t, _)| t).collect();
    let mut b = Batch {
        techniques: Vec::new(),
        f: Vec::new(),
        g: Vec::new(),
        pdfs: Vec::new(),
        layout,
        estimates,
    };
    for _ in 0..estimates {
        for &t in &slots {
            b.techniques.push(t);
            // A quarter of the samples occluded (f = 0), as in real scenes.
            let lit = rng.uniform() > 0.25;
            let f = [0, 1, 2].map(|_| if lit { rng.uniform() * 4.0 } else { 0.0 });
            b.f.push(f);
            b.g.push(f.map(|v| v * 0.9 + 0.1));
            for j in 0..m {
                let p = 0.05 + rng.uniform() * 3.0;
                b.pdfs.push(if j == t {
                    p + 0.5
                } else {
                    p * f64::from(rng.uniform() > 0.3)
                });
            }
        }
    }
    Ok(b)
}

/// Nanoseconds per estimate for one pass over the batch.
fn time(b: &Batch, e: &mut Estimator) -> Result<f64, Box<dyn std::error::Error>> {
    let m = b.layout.components();
    let n = b.layout.samples();
    let start = Instant::now();
    let mut acc = 0.0;
    for k in 0..b.estimates {
        for i in k * n..(k + 1) * n {
            let s = Sample::new(b.f[i], b.techniques[i], &b.pdfs[i * m..(i + 1) * m])
                .with_control(b.g[i]);
            e.add(black_box(&s));
        }
        acc += e.finish()?.value[0];
    }
    black_box(acc);
    Ok(start.elapsed().as_nanos() as f64 / b.estimates as f64)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let quick = std::env::args().any(|a| a == "--quick");
    let rounds = if quick { 3 } else { 9 };
    // Every registered estimator, balance MIS first (the time reference).
    let mis = ESTIMATORS.iter().filter(|e| e.name == "mis");
    let kinds: Vec<EstimatorKind> = mis
        .chain(ESTIMATORS.iter().filter(|e| e.name != "mis"))
        .map(|e| e.make(&EstimatorOptions::default()))
        .collect();
    println!(
        "| N | m | {} |",
        kinds
            .iter()
            .map(|k| k.name())
            .collect::<Vec<_>>()
            .join(" | ")
    );
    println!("|---|---|{}", "---|".repeat(kinds.len()));
    for n in [18, 64, 256] {
        for m in [2, 3, 5] {
            let estimates = (400_000 / n).max(1000);
            let b = batch(n, m, estimates)?;
            let mut est: Vec<Estimator> = kinds
                .iter()
                .map(|k| Estimator::new(*k, &b.layout))
                .collect::<Result<_, _>>()?;
            let mut best = vec![f64::INFINITY; kinds.len()];
            for _ in 0..rounds {
                for (e, t) in est.iter_mut().zip(best.iter_mut()) {
                    *t = t.min(time(&b, e)?);
                }
            }
            let base = best[0];
            let cells: Vec<String> = best
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    if i == 0 {
                        format!("{:.3} µs", t / 1000.0)
                    } else {
                        format!("{:+.3} µs ({:.2}×)", (t - base) / 1000.0, t / base)
                    }
                })
                .collect();
            println!("| {n} | {m} | {} |", cells.join(" | "));
        }
    }
    println!();
    println!("First column: time per RGB estimate of balance MIS; the others: time added to it (ratio to it).");
    Ok(())
}
