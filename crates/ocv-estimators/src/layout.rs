//! Deterministic mixture sampling: how many samples each component draws.
//!
//! A mixture `p_α(x) = Σ_j α_j p_j(x)` is sampled *deterministically* (DMS): component `j`
//! draws exactly `n_j` of the `N` samples. Counts are integers, so the weights asked for are
//! rounded by the largest-remainder method, with at least one sample for every component of
//! positive weight, and the estimators then use the exact fractions `α_j = n_j / N`.
//!
//! With fewer samples than components a mixture can still be sampled *at random*
//! ([`MixtureLayout::random`]): each sample's component is drawn with probability `α_j`
//! ([`MixtureLayout::pick`]). `y = f/p_α` and every control `p_j/p_α` keep their means
//! (the integral and 1), so the estimators that use plain sample means
//! ([`EstimatorInfo::random_draws`](crate::EstimatorInfo)) stay valid; counts are then
//! random and [`MixtureLayout::count`] is 0.

use crate::error::LayoutError;

/// Integer sample counts of a deterministic mixture and the exact weights they imply.
#[derive(Debug, Clone, PartialEq)]
pub struct MixtureLayout {
    counts: Vec<usize>,
    alphas: Vec<f64>,
    samples: usize,
    random: bool,
}

impl MixtureLayout {
    /// Allocates `samples` samples to components in proportion to `weights`.
    ///
    /// Weights need not sum to one (they are normalised); a zero weight means the component
    /// draws nothing and takes no part in the estimate. Every component with a positive
    /// weight gets at least one sample; the rest is shared by largest remainder, ties going
    /// to the lower index.
    ///
    /// ```
    /// use ocv_estimators::MixtureLayout;
    /// let layout = MixtureLayout::new(&[0.5, 0.25, 0.25], 18)?;
    /// assert_eq!(layout.counts(), &[9, 5, 4]);
    /// assert_eq!(layout.alpha(1), 5.0 / 18.0);
    /// # Ok::<(), ocv_estimators::LayoutError>(())
    /// ```
    pub fn new(weights: &[f64], samples: usize) -> Result<Self, LayoutError> {
        let mut counts = vec![0; weights.len()];
        Self::counts_into(weights, samples, &mut counts)?;
        Ok(Self::from_valid_counts(counts))
    }

    /// The sample counts [`new`](Self::new) gives these weights, written into `counts`
    /// (one per weight) without allocating: what a caller choosing weights per estimate
    /// looks its estimator up by. `counts` must hold at least one entry per weight.
    pub fn counts_into(
        weights: &[f64],
        samples: usize,
        counts: &mut [usize],
    ) -> Result<(), LayoutError> {
        if weights.is_empty() {
            return Err(LayoutError::NoComponents);
        }
        if let Some((index, &value)) = weights
            .iter()
            .enumerate()
            .find(|(_, w)| !w.is_finite() || **w < 0.0)
        {
            return Err(LayoutError::InvalidWeight { index, value });
        }
        let total: f64 = weights.iter().sum();
        if total <= 0.0 {
            return Err(LayoutError::AllZero);
        }
        let needed = weights.iter().filter(|w| **w > 0.0).count();
        if samples < needed {
            return Err(LayoutError::TooFewSamples { samples, needed });
        }
        let quota = |j: usize| weights[j] / total * samples as f64;
        let counts = &mut counts[..weights.len()];
        for (j, (c, w)) in counts.iter_mut().zip(weights).enumerate() {
            *c = if *w > 0.0 {
                (quota(j).floor() as usize).max(1)
            } else {
                0
            };
        }
        let mut assigned: usize = counts.iter().sum();
        // Too few: give one more to the largest remainders.
        while assigned < samples {
            let j = argbest(
                counts,
                |j| quota(j) - counts[j] as f64,
                |j| weights[j] > 0.0,
            );
            counts[j] += 1;
            assigned += 1;
        }
        // Too many (the minimum of one pushed some up): take from the most over-served.
        while assigned > samples {
            let j = argbest(counts, |j| counts[j] as f64 - quota(j), |j| counts[j] > 1);
            counts[j] -= 1;
            assigned -= 1;
        }
        Ok(())
    }

    /// `samples` samples each drawn from component `j` with probability `α_j` (the
    /// normalised `weights`), for any `samples ≥ 1`: the caller picks every sample's
    /// component with [`MixtureLayout::pick`].
    pub fn random(weights: &[f64], samples: usize) -> Result<Self, LayoutError> {
        // The weights' checks of a deterministic layout (one sample per active component).
        Self::new(weights, weights.iter().filter(|w| **w > 0.0).count().max(1))?;
        if samples == 0 {
            return Err(LayoutError::TooFewSamples { samples, needed: 1 });
        }
        let total: f64 = weights.iter().sum();
        Ok(Self {
            counts: vec![0; weights.len()],
            alphas: weights.iter().map(|w| w / total).collect(),
            samples,
            random: true,
        })
    }

    /// Whether each sample's component is drawn at random ([`MixtureLayout::random`]).
    pub fn is_random(&self) -> bool {
        self.random
    }

    /// The component a uniform `u ∈ [0, 1)` picks with probabilities `α_j` (never one of
    /// weight zero).
    pub fn pick(&self, u: f64) -> usize {
        let mut acc = 0.0;
        let mut last = 0;
        for (j, a) in self.alphas.iter().enumerate() {
            if *a > 0.0 {
                acc += a;
                last = j;
                if u < acc {
                    return j;
                }
            }
        }
        last
    }

    /// The technique of sample `i` (`0..N`): the `i`-th slot of a deterministic layout
    /// (component by component), or, for a random layout, the component `pick(u())`
    /// draws (`u` is only called then, so callers spend a random number only when needed).
    #[inline]
    pub fn technique(&self, i: usize, u: impl FnOnce() -> f64) -> usize {
        if self.random {
            self.pick(u())
        } else {
            self.technique_of(i).map_or(0, |(t, _)| t)
        }
    }

    /// A layout with exactly these counts (`α_j = n_j / N`).
    pub fn from_counts(counts: &[usize]) -> Result<Self, LayoutError> {
        if counts.is_empty() {
            return Err(LayoutError::NoComponents);
        }
        if counts.iter().all(|c| *c == 0) {
            return Err(LayoutError::AllZero);
        }
        Ok(Self::from_valid_counts(counts.to_vec()))
    }

    fn from_valid_counts(counts: Vec<usize>) -> Self {
        let samples: usize = counts.iter().sum();
        let alphas = counts.iter().map(|c| *c as f64 / samples as f64).collect();
        Self {
            counts,
            alphas,
            samples,
            random: false,
        }
    }

    /// Number of components `m` (including those with zero weight).
    pub fn components(&self) -> usize {
        self.counts.len()
    }

    /// Total number of samples `N`.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Sample count `n_j` of every component.
    pub fn counts(&self) -> &[usize] {
        &self.counts
    }

    /// Sample count `n_j` of component `j`.
    pub fn count(&self, j: usize) -> usize {
        self.counts[j]
    }

    /// Exact mixture weights `α_j = n_j / N`.
    pub fn alphas(&self) -> &[f64] {
        &self.alphas
    }

    /// Exact mixture weight `α_j = n_j / N` of component `j`.
    pub fn alpha(&self, j: usize) -> f64 {
        self.alphas[j]
    }

    /// Components that draw samples, in index order.
    pub fn active(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.counts.len()).filter(|j| self.alphas[*j] > 0.0)
    }

    /// The mixture density `p_α(x) = Σ_j α_j p_j(x)` from the densities of all components.
    #[inline]
    pub fn mixture_pdf(&self, pdfs: &[f64]) -> f64 {
        self.alphas.iter().zip(pdfs).map(|(a, p)| a * p).sum()
    }

    /// The technique that draws sample `i` when samples are taken component by component
    /// (`n_0` samples of component 0, then `n_1` of component 1, ...), with the sample's
    /// index within its component. `None` when `i >= N`.
    pub fn technique_of(&self, mut i: usize) -> Option<(usize, usize)> {
        for (j, &c) in self.counts.iter().enumerate() {
            if i < c {
                return Some((j, i));
            }
            i -= c;
        }
        None
    }

    /// Every sample slot in component order: `(technique, index within technique)` (none
    /// for a random layout: pick each sample's component instead).
    pub fn slots(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.counts
            .iter()
            .enumerate()
            .flat_map(|(j, &c)| (0..c).map(move |k| (j, k)))
    }
}

/// Index maximising `score` among those passing `eligible`, lowest index on ties.
fn argbest(
    counts: &[usize],
    score: impl Fn(usize) -> f64,
    eligible: impl Fn(usize) -> bool,
) -> usize {
    let mut best = usize::MAX;
    let mut best_score = f64::NEG_INFINITY;
    for j in 0..counts.len() {
        if eligible(j) && (best == usize::MAX || score(j) > best_score) {
            best = j;
            best_score = score(j);
        }
    }
    // Callers guarantee an eligible index exists (see `new`); fall back to 0 defensively.
    if best == usize::MAX {
        0
    } else {
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_default_allocation() -> Result<(), LayoutError> {
        // α_BSDF = 0.5, two lights sharing the rest, SPE 64.
        let l = MixtureLayout::new(&[0.5, 0.25, 0.25], 64)?;
        assert_eq!(l.counts(), &[32, 16, 16]);
        assert_eq!(l.samples(), 64);
        assert_eq!(l.alphas(), &[0.5, 0.25, 0.25]);
        Ok(())
    }

    #[test]
    fn largest_remainder_ties_go_to_lower_index() -> Result<(), LayoutError> {
        let l = MixtureLayout::new(&[1.0, 1.0, 1.0], 4)?;
        assert_eq!(l.counts(), &[2, 1, 1]);
        let l = MixtureLayout::new(&[0.5, 0.3, 0.2], 7)?;
        // quotas 3.5, 2.1, 1.4 -> floors 3,2,1, remainder 1 goes to 0.5
        assert_eq!(l.counts(), &[4, 2, 1]);
        Ok(())
    }

    #[test]
    fn every_positive_component_gets_one() -> Result<(), LayoutError> {
        let l = MixtureLayout::new(&[0.98, 0.01, 0.01], 10)?;
        assert_eq!(l.counts(), &[8, 1, 1]);
        let l = MixtureLayout::new(&[1.0, 1e-9, 0.0, 1e-9], 3)?;
        assert_eq!(l.counts(), &[1, 1, 0, 1], "{l:?}");
        Ok(())
    }

    #[test]
    fn counts_follow_weights_within_one() -> Result<(), LayoutError> {
        let mut state = 12345u64;
        for n in 5..200 {
            let m = (1 + n % 6).min(n);
            let w: Vec<f64> = (0..m)
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    0.05 + (state >> 11) as f64 / (1u64 << 53) as f64
                })
                .collect();
            let l = MixtureLayout::new(&w, n)?;
            let total: f64 = w.iter().sum();
            assert_eq!(l.counts().iter().sum::<usize>(), n);
            for j in 0..m {
                let q = w[j] / total * n as f64;
                assert!(l.count(j) >= 1);
                if q >= 1.0 {
                    assert!(
                        (l.count(j) as f64 - q).abs() < 1.0 + 1e-9,
                        "{w:?} {n} {l:?}"
                    );
                }
            }
        }
        Ok(())
    }

    #[test]
    fn errors() {
        assert_eq!(MixtureLayout::new(&[], 4), Err(LayoutError::NoComponents));
        assert!(matches!(
            MixtureLayout::new(&[0.5, f64::NAN], 4),
            Err(LayoutError::InvalidWeight { index: 1, .. })
        ));
        assert!(matches!(
            MixtureLayout::new(&[f64::INFINITY], 4),
            Err(LayoutError::InvalidWeight { index: 0, .. })
        ));
        assert_eq!(
            MixtureLayout::new(&[0.5, -1.0], 4),
            Err(LayoutError::InvalidWeight {
                index: 1,
                value: -1.0
            })
        );
        assert_eq!(
            MixtureLayout::new(&[0.0, 0.0], 4),
            Err(LayoutError::AllZero)
        );
        assert_eq!(
            MixtureLayout::new(&[1.0, 1.0, 1.0], 2),
            Err(LayoutError::TooFewSamples {
                samples: 2,
                needed: 3
            })
        );
        assert_eq!(
            MixtureLayout::from_counts(&[0, 0]),
            Err(LayoutError::AllZero)
        );
        assert_eq!(
            MixtureLayout::from_counts(&[]),
            Err(LayoutError::NoComponents)
        );
    }

    #[test]
    fn slots_and_technique_of_agree() -> Result<(), LayoutError> {
        let l = MixtureLayout::from_counts(&[3, 0, 2])?;
        let slots: Vec<_> = l.slots().collect();
        assert_eq!(slots, vec![(0, 0), (0, 1), (0, 2), (2, 0), (2, 1)]);
        for (i, s) in slots.iter().enumerate() {
            assert_eq!(l.technique_of(i), Some(*s));
        }
        assert_eq!(l.technique_of(5), None);
        assert_eq!(l.active().collect::<Vec<_>>(), vec![0, 2]);
        Ok(())
    }

    #[test]
    fn random_layouts_pick_components_by_weight() {
        let l = MixtureLayout::random(&[0.5, 0.0, 0.25, 0.25], 1).unwrap();
        assert!(l.is_random() && l.samples() == 1);
        assert_eq!(l.active().collect::<Vec<_>>(), vec![0, 2, 3]);
        assert_eq!(l.slots().count(), 0);
        assert_eq!(
            (
                l.pick(0.0),
                l.pick(0.49),
                l.pick(0.5),
                l.pick(0.8),
                l.pick(0.999_999)
            ),
            (0, 0, 2, 3, 3)
        );
        // Never the zero-weight component, even at the boundaries.
        assert!((0..1000).all(|i| l.pick(f64::from(i) / 1000.0) != 1));
        assert!(MixtureLayout::random(&[1.0], 0).is_err());
        assert!(MixtureLayout::random(&[-1.0, 1.0], 1).is_err());
    }
}
