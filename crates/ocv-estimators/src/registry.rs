//! The estimator registry: every estimator of the crate, once. A new estimator is its own
//! file (an accumulator with its [`EstimatorInfo`] and `build`), its variant of
//! [`EstimatorKind`], and one line in the `registry!` list below; the per-sample dispatch,
//! the name lookup and the list every tool shows ([`ESTIMATORS`]) follow from that line.

use crate::adaptive::{AdaptiveBalance, AdaptiveCarried};
use crate::balance::Balance;
use crate::core::{Accumulator, EstimatorInfo, EstimatorKind, Fit};
use crate::correlated::Correlated;
use crate::crossfit::CrossFit;
use crate::ocv::Ocv;
use crate::omis::OptimalMis;
use crate::pooled::{Carried, PixelPooled, PoolWithOwn, Shrunk};
use crate::power::Power;
use crate::sample::Prepared;
use crate::single::SingleTechnique;
use crate::{EstimatorError, MixtureLayout, Rgb};

macro_rules! registry {
    ($($variant:ident => $acc:ty),* $(,)?) => {
        /// The accumulator of one estimator (enum dispatch: no virtual call per sample).
        // Estimators live long and are few (one per thread); boxing the large variants
        // would only add an indirection to every sample.
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone)]
        pub(crate) enum State {
            $($variant($acc)),*
        }

        impl State {
            pub(crate) fn build(
                kind: &EstimatorKind,
                layout: &MixtureLayout,
            ) -> Result<Self, EstimatorError> {
                Ok(match kind {
                    $(EstimatorKind::$variant { .. } => {
                        Self::$variant(<$acc as Accumulator>::build(kind, layout)?)
                    })*
                })
            }

            #[inline]
            pub(crate) fn add(&mut self, s: &Prepared<'_>) {
                match self {
                    $(Self::$variant(a) => a.add(s),)*
                }
            }

            pub(crate) fn finish(&mut self, layout: &MixtureLayout) -> Rgb {
                match self {
                    $(Self::$variant(a) => a.finish(layout),)*
                }
            }

            pub(crate) fn fit(&self) -> Option<Fit<'_>> {
                match self {
                    $(Self::$variant(a) => a.fit(),)*
                }
            }

            pub(crate) fn set_control_integral(&mut self, integral: Rgb) {
                match self {
                    $(Self::$variant(a) => a.set_control_integral(integral),)*
                }
            }

            // Once per estimate of a pooled estimator in a renderer that keeps a pool per
            // pixel: the two swaps around `finish` in one dispatch.
            #[inline]
            pub(crate) fn finish_with_pool(
                &mut self,
                layout: &MixtureLayout,
                pool: &mut crate::pooled::Pool,
            ) -> Rgb {
                match self {
                    $(Self::$variant(a) => {
                        a.swap_pool(pool);
                        let v = a.finish(layout);
                        a.swap_pool(pool);
                        v
                    })*
                }
            }

            // Inlined (as a call it cost about 18 instructions a swap; a renderer made two
            // per estimate before `finish_with_pool`, a tenth of `ocv-carry`'s overhead at
            // SPE 1 then).
            #[inline(always)]
            pub(crate) fn swap_pool(&mut self, pool: &mut crate::pooled::Pool) {
                match self {
                    $(Self::$variant(a) => a.swap_pool(pool),)*
                }
            }

            pub(crate) fn reset_pool(&mut self) {
                match self {
                    $(Self::$variant(a) => a.reset_pool(),)*
                }
            }

            pub(crate) fn controls(&self) -> &[f64] {
                match self {
                    $(Self::$variant(a) => a.controls(),)*
                }
            }

            pub(crate) fn pool_slopes(&mut self) -> &[Rgb] {
                match self {
                    $(Self::$variant(a) => a.pool_slopes(),)*
                }
            }
        }

        pub(crate) fn info(kind: &EstimatorKind) -> &'static EstimatorInfo {
            match kind {
                $(EstimatorKind::$variant { .. } => &<$acc as Accumulator>::INFO,)*
            }
        }

        /// Every estimator, in the order tools list them.
        pub static ESTIMATORS: &[EstimatorInfo] = &[$(<$acc as Accumulator>::INFO),*];
    };
}

registry! {
    Single => SingleTechnique,
    Balance => Balance,
    Power => Power,
    Ocv => Ocv,
    OcvCrossFit => CrossFit,
    OcvCarried => Carried,
    OcvPooled => PoolWithOwn,
    OcvShrunk => Shrunk,
    OcvPixel => PixelPooled,
    BalanceAdaptive => AdaptiveBalance,
    OcvAdaptive => AdaptiveCarried,
    OptimalMis => OptimalMis,
    Correlated => Correlated,
}

/// The estimator called `name`.
pub fn find(name: &str) -> Option<&'static EstimatorInfo> {
    ESTIMATORS.iter().find(|e| e.name == name)
}

/// Every estimator's name, comma-separated (for help texts and error messages).
pub fn names() -> String {
    ESTIMATORS
        .iter()
        .map(|e| e.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The estimator called `name`, or a message naming every estimator.
pub fn lookup(name: &str) -> Result<&'static EstimatorInfo, String> {
    find(name).ok_or_else(|| format!("unknown estimator \"{name}\"; choose one of: {}", names()))
}
