//! The processor's vector width for the hot loops of simulation, training and evaluation, chosen at run time.
//!
//! A hot loop is written once, as an `#[inline(always)]` function, and compiled twice: for the baseline
//! (SSE2 on x86-64, two f64 per register) and, inside a `#[target_feature(enable = "avx2")]` function, for
//! AVX2 (four). Both compilations run the same operations in the same order: Rust neither reassociates
//! floating-point sums nor fuses a product into an addition (AVX2 does not bring FMA with it), so every
//! result has the same bits on either path, and the tests compare the two bit for bit. Without the `std`
//! feature, or on other processors, only the baseline runs.

use core::sync::atomic::{AtomicBool, Ordering};

static BASELINE_ONLY: AtomicBool = AtomicBool::new(false);

/// Keeps the hot loops on the baseline instructions (`true`) or lets them use AVX2 where the processor has
/// it (`false`, the default), for the whole process. The results are the same bits either way; this exists
/// so that a benchmark can time both paths side by side in one run.
pub fn set_baseline_only(baseline_only: bool) {
    BASELINE_ONLY.store(baseline_only, Ordering::Relaxed);
}

/// Whether the hot loops run their AVX2 compilation: the processor has AVX2 and
/// [`set_baseline_only`] has not ruled it out.
pub fn wide() -> bool {
    !BASELINE_ONLY.load(Ordering::Relaxed) && detected()
}

#[cfg(all(feature = "std", target_arch = "x86_64"))]
fn detected() -> bool {
    // The standard library caches the processor's answer after the first call.
    std::arch::is_x86_feature_detected!("avx2")
}

#[cfg(not(all(feature = "std", target_arch = "x86_64")))]
fn detected() -> bool {
    false
}

/// Defines `$name`, which runs `$body` (calls of `#[inline(always)]` functions) compiled for AVX2 when
/// [`wide`] says so, else compiled for the baseline. In `$body`, the constant `WIDE` says which of the two it
/// is (a block size to fit the registers, for example); each compilation keeps the bits of the other.
macro_rules! dispatch {
    ($(#[$attr:meta])* $vis:vis fn $name:ident ($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        $(#[$attr])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            {
                #[target_feature(enable = "avx2")]
                fn wide($($arg: $ty),*) $(-> $ret)? {
                    #[allow(dead_code)]
                    const WIDE: bool = true;
                    $body
                }
                if $crate::vector::wide() {
                    // SAFETY: `wide()` is true only where the processor has AVX2.
                    #[allow(unsafe_code)]
                    return unsafe { wide($($arg),*) };
                }
            }
            {
                #[allow(dead_code)]
                const WIDE: bool = false;
                $body
            }
        }
    };
}
pub(crate) use dispatch;
