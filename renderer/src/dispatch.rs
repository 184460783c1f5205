//! Run-time CPU dispatch: compile a hot function once more with extra x86-64 features (AVX2, POPCNT, …) and
//! call that version when the CPU has them. The generic body is the same source, so results only differ
//! where the features change arithmetic (none of the callers enables FMA, which would).

/// `dispatch!(name, generic, ["avx2", …], (arg: Ty, …) -> Ret)`: define `pub fn name` that calls
/// `generic` compiled with the listed target features when all are detected, else the plain build.
macro_rules! dispatch {
    ($name:ident, $generic:ident, [$($feat:tt),+], ($($arg:ident : $ty:ty),*) $(-> $ret:ty)?) => {
        #[inline]
        pub fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                $(#[target_feature(enable = $feat)])+
                unsafe fn fast($($arg: $ty),*) $(-> $ret)? {
                    $generic($($arg),*)
                }
                if $(std::arch::is_x86_feature_detected!($feat))&&+ {
                    // SAFETY: the CPU supports every enabled feature (checked just above).
                    return unsafe { fast($($arg),*) };
                }
            }
            $generic($($arg),*)
        }
    };
}
pub(crate) use dispatch;
