//! Run-time instruction-set dispatch of the belief kernels.
//!
//! The release build targets baseline x86-64 (SSE2), so the lane-structured
//! loops of [`crate::kernel`] would run two `f64` at a time. [`dispatch`] runs a
//! kernel inside `pulp::Arch::dispatch`, which compiles the (always inlined)
//! body once per instruction set (AVX-512, AVX2, baseline) and picks one at run
//! time, so LLVM vectorises the same loops 8 or 4 wide ([`crate::kernel`]'s
//! 32-lane sum uses pulp's vector types directly, through the same dispatch).
//! Each kernel keeps one summation order and Rust never reassociates
//! floating-point operations nor contracts them into FMA, so every instruction
//! set gives bit-identical results (tested against the undispatched bodies in
//! `kernel_props.rs`).

/// Runs `kernel` compiled for the best instruction set of this CPU.
#[inline(always)]
pub(crate) fn dispatch<R>(kernel: impl FnOnce() -> R) -> R {
    pulp::Arch::new().dispatch(kernel)
}
