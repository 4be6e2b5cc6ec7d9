//! One instruction-set dispatch for the whole engine: work written once over [`Kernels`] is
//! compiled for AVX-512, for AVX2 + FMA and for the baseline instruction set, and run with the
//! best the CPU has.

#[cfg(target_arch = "x86_64")]
use super::kernels::Avx512Kernels;
use super::kernels::{Kernels, Portable};

/// Which instruction set the engine runs with on this CPU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Isa {
    Avx512,
    Avx2,
    Baseline,
}

fn isa() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("fma")
        {
            return Isa::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return Isa::Avx2;
        }
    }
    Isa::Baseline
}

/// Work the engine runs with one set of kernels.
pub(super) trait WithKernels {
    /// What the work gives.
    type Output;
    /// Runs the work with kernels `K` (inlined into each instruction set's copy).
    fn run<K: Kernels>(self) -> Self::Output;
}

/// Runs `work` with the best kernels this CPU has.
pub(super) fn dispatch<W: WithKernels>(work: W) -> W::Output {
    match isa() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa()` checked that the CPU has AVX-512F and FMA.
        Isa::Avx512 => unsafe { with_avx512(work) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa()` checked that the CPU has AVX2 and FMA.
        Isa::Avx2 => unsafe { with_avx2(work) },
        _ => work.run::<Portable<false>>(),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn with_avx512<W: WithKernels>(work: W) -> W::Output {
    work.run::<Avx512Kernels>()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn with_avx2<W: WithKernels>(work: W) -> W::Output {
    work.run::<Portable<true>>()
}
