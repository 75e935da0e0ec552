//! Which instruction set the traversal and refit kernels run on.
//!
//! The best path the CPU supports is chosen once, at the first query, with
//! `is_x86_feature_detected!`. A program can pin another supported path for the whole process
//! ([`set_kernel_isa`]) or for the current thread while a closure runs ([`with_kernel_isa`]: the
//! tests run every path on the same rays that way). Every path does the same IEEE operations in
//! the same order per lane, so hits (`t, u, v, prim, inst`) and refitted boxes are bit-identical
//! whichever is taken.

use crate::BvhError;
use std::cell::Cell;
use std::sync::atomic::{AtomicU8, Ordering};

/// A kernel path, from the most portable to the widest.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum KernelIsa {
    /// Plain Rust with no intrinsics: the fallback on every architecture and the reference the
    /// other paths are tested against.
    Portable,
    /// The x86-64 baseline: each 8-wide node tested as two 4-lane SSE halves.
    Sse2,
    /// AVX2 with FMA, BMI1/2 and LZCNT: each node's eight boxes in one 8-lane register, leaves
    /// of two or more packets tested eight triangles at a time.
    Avx2,
    /// AVX-512 (F, VL, BW, DQ) on top of [`KernelIsa::Avx2`]: node tests into mask registers,
    /// and hit children compacted with one compress instead of a bit loop.
    Avx512,
}

impl KernelIsa {
    /// Every path, in order.
    pub const ALL: [KernelIsa; 4] = [KernelIsa::Portable, KernelIsa::Sse2, KernelIsa::Avx2, KernelIsa::Avx512];

    /// The name reports use (`"portable"`, `"sse2"`, `"avx2"`, `"avx512"`), also what
    /// [`KernelIsa::from_name`] reads.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            KernelIsa::Portable => "portable",
            KernelIsa::Sse2 => "sse2",
            KernelIsa::Avx2 => "avx2",
            KernelIsa::Avx512 => "avx512",
        }
    }

    /// The path called `name` (case-insensitive), `None` for an unknown name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<KernelIsa> {
        Self::ALL.into_iter().find(|k| k.name().eq_ignore_ascii_case(name.trim()))
    }

    /// True when this CPU can run the path.
    #[must_use]
    pub fn is_supported(self) -> bool {
        match self {
            KernelIsa::Portable => true,
            KernelIsa::Sse2 => cfg!(target_arch = "x86_64"),
            KernelIsa::Avx2 => avx2_supported(),
            KernelIsa::Avx512 => avx2_supported() && avx512_supported(),
        }
    }

    /// The paths this CPU can run, portable first.
    #[must_use]
    pub fn supported() -> Vec<KernelIsa> {
        Self::ALL.into_iter().filter(|k| k.is_supported()).collect()
    }

    /// The widest path this CPU can run.
    #[must_use]
    pub fn best() -> KernelIsa {
        Self::ALL.into_iter().rev().find(|k| k.is_supported()).unwrap_or(KernelIsa::Portable)
    }

    /// The path queries on this thread take now: the thread's [`with_kernel_isa`] choice, else
    /// the process's ([`set_kernel_isa`], else [`KernelIsa::best`], detected once).
    #[inline(always)]
    #[must_use]
    pub fn current() -> KernelIsa {
        let forced = FORCED.with(Cell::get);
        decode(if forced != 0 { forced } else { process_isa() })
    }

    fn code(self) -> u8 {
        self as u8 + 1
    }
}

impl std::fmt::Display for KernelIsa {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The process's path, 0 until chosen.
static ACTIVE: AtomicU8 = AtomicU8::new(0);

thread_local! {
    /// The thread's [`with_kernel_isa`] choice, 0 for none.
    static FORCED: Cell<u8> = const { Cell::new(0) };
}

#[inline(always)]
fn process_isa() -> u8 {
    match ACTIVE.load(Ordering::Relaxed) {
        0 => {
            let code = KernelIsa::best().code();
            // A racing `set_kernel_isa` wins over detection.
            let _ = ACTIVE.compare_exchange(0, code, Ordering::Relaxed, Ordering::Relaxed);
            ACTIVE.load(Ordering::Relaxed)
        }
        c => c,
    }
}

#[inline(always)]
fn decode(code: u8) -> KernelIsa {
    match code {
        2 => KernelIsa::Sse2,
        3 => KernelIsa::Avx2,
        4 => KernelIsa::Avx512,
        _ => KernelIsa::Portable,
    }
}

#[cfg(target_arch = "x86_64")]
fn avx2_supported() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
        && std::arch::is_x86_feature_detected!("fma")
        && std::arch::is_x86_feature_detected!("bmi1")
        && std::arch::is_x86_feature_detected!("bmi2")
        && std::arch::is_x86_feature_detected!("lzcnt")
}

#[cfg(target_arch = "x86_64")]
fn avx512_supported() -> bool {
    std::arch::is_x86_feature_detected!("avx512f")
        && std::arch::is_x86_feature_detected!("avx512vl")
        && std::arch::is_x86_feature_detected!("avx512bw")
        && std::arch::is_x86_feature_detected!("avx512dq")
}

#[cfg(not(target_arch = "x86_64"))]
fn avx2_supported() -> bool {
    false
}

#[cfg(not(target_arch = "x86_64"))]
fn avx512_supported() -> bool {
    false
}

/// Makes `isa` the path of every thread that has not chosen its own.
///
/// # Errors
/// [`BvhError::UnsupportedIsa`] when this CPU cannot run it (nothing changes then).
pub fn set_kernel_isa(isa: KernelIsa) -> Result<(), BvhError> {
    check(isa)?;
    ACTIVE.store(isa.code(), Ordering::Relaxed);
    Ok(())
}

/// Runs `f` with the current thread's queries on `isa`, then restores the thread's previous
/// choice (also when `f` panics). Queries `f` hands to other threads take those threads' path;
/// a refit started in `f` runs on `isa` throughout, its pool work included.
///
/// # Errors
/// [`BvhError::UnsupportedIsa`] when this CPU cannot run it (`f` is not called then).
pub fn with_kernel_isa<R>(isa: KernelIsa, f: impl FnOnce() -> R) -> Result<R, BvhError> {
    check(isa)?;
    struct Restore(u8);
    impl Drop for Restore {
        fn drop(&mut self) {
            FORCED.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(FORCED.with(|c| c.replace(isa.code())));
    Ok(f())
}

fn check(isa: KernelIsa) -> Result<(), BvhError> {
    if isa.is_supported() {
        Ok(())
    } else {
        Err(BvhError::UnsupportedIsa {
            isa: isa.name(),
            supported: KernelIsa::supported().iter().map(|k| k.name()).collect(),
        })
    }
}

/// The name of the path the calling thread's queries take ([`KernelIsa::current`]), for
/// reports (render sidecars, benchmark JSON).
#[must_use]
pub fn kernel_isa() -> &'static str {
    KernelIsa::current().name()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_portable_is_always_supported() {
        for k in KernelIsa::ALL {
            assert_eq!(KernelIsa::from_name(k.name()), Some(k));
            assert_eq!(decode(k.code()), k);
        }
        assert_eq!(KernelIsa::from_name(" AVX2 "), Some(KernelIsa::Avx2));
        assert_eq!(KernelIsa::from_name("neon"), None);
        assert!(KernelIsa::Portable.is_supported());
        assert_eq!(KernelIsa::supported()[0], KernelIsa::Portable);
        assert!(KernelIsa::best().is_supported());
        assert_eq!(KernelIsa::Sse2.is_supported(), cfg!(target_arch = "x86_64"));
    }

    #[test]
    fn with_kernel_isa_scopes_the_choice_to_the_closure() {
        let before = KernelIsa::current();
        let inside = with_kernel_isa(KernelIsa::Portable, KernelIsa::current).unwrap();
        assert_eq!(inside, KernelIsa::Portable);
        assert_eq!(KernelIsa::current(), before);
        let nested =
            with_kernel_isa(KernelIsa::Portable, || with_kernel_isa(KernelIsa::best(), KernelIsa::current).unwrap());
        assert_eq!(nested.unwrap(), KernelIsa::best());
        assert_eq!(KernelIsa::current(), before);
    }

    #[test]
    fn unsupported_paths_are_refused_by_name() {
        for k in KernelIsa::ALL.into_iter().filter(|k| !k.is_supported()) {
            let e = with_kernel_isa(k, || ()).unwrap_err();
            assert!(e.to_string().contains(k.name()), "{e}");
            assert!(set_kernel_isa(k).is_err());
        }
    }
}
