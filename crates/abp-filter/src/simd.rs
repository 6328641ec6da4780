//! Run-time instruction-set dispatch of the belief kernels.
//!
//! The release build targets baseline x86-64 (SSE2), so the lane-structured
//! loops of [`crate::kernel`] would run two `f64` at a time. [`dispatch`] runs a
//! kernel inside `pulp::Arch::dispatch`, which compiles the (always inlined)
//! body once per instruction set (AVX-512, AVX2, baseline) and picks one at run
//! time, so LLVM vectorises the same loops 8 or 4 wide ([`crate::kernel`]'s
//! 32-lane sum uses pulp's vector types directly, through the same dispatch;
//! [`dispatch_widen`] does the same for kernels that also need [`Widen`]'s
//! `f32 -> f64` conversion).
//! Each kernel keeps one summation order and Rust never reassociates
//! floating-point operations nor contracts them into FMA, so every instruction
//! set gives bit-identical results (tested against the undispatched bodies in
//! `kernel_props.rs`).

/// Runs `kernel` compiled for the best instruction set of this CPU.
#[inline(always)]
pub(crate) fn dispatch<R>(kernel: impl FnOnce() -> R) -> R {
    pulp::Arch::new().dispatch(kernel)
}

/// Single-precision entries widened to a vector of `f64` lanes: pulp's
/// portable `Simd` has no `f32 -> f64` conversion, and without one LLVM
/// leaves a loop that converts, multiplies and sums in explicit vectors
/// scalar.
pub(crate) trait Widen: pulp::Simd {
    /// The first `Self::F64_LANES` entries of `l`, widened.
    fn widen(self, l: &[f32]) -> Self::f64s;
}

#[cfg(target_arch = "x86_64")]
impl Widen for pulp::x86::V4 {
    #[inline(always)]
    fn widen(self, l: &[f32]) -> pulp::f64x8 {
        let lanes: [f32; 8] = l[..8].try_into().expect("eight entries");
        self.convert_f32x8_to_f64x8(pulp::cast(lanes))
    }
}

#[cfg(target_arch = "x86_64")]
impl Widen for pulp::x86::V3 {
    #[inline(always)]
    fn widen(self, l: &[f32]) -> pulp::f64x4 {
        let lanes: [f32; 4] = l[..4].try_into().expect("four entries");
        self.convert_f32x4_to_f64x4(pulp::cast(lanes))
    }
}

impl Widen for pulp::Scalar {
    #[inline(always)]
    fn widen(self, l: &[f32]) -> f64 {
        f64::from(l[0])
    }
}

/// A kernel written once for every [`Widen`] instruction set.
pub(crate) trait WidenOp {
    type Output;
    fn run<S: Widen>(self, simd: S) -> Self::Output;
}

/// Runs `op` compiled for the best instruction set of this CPU, as
/// [`dispatch`] does (the same choice: AVX-512, AVX2, baseline).
#[inline(always)]
pub(crate) fn dispatch_widen<Op: WidenOp>(op: Op) -> Op::Output {
    match pulp::Arch::new() {
        #[cfg(target_arch = "x86_64")]
        pulp::Arch::V4(simd) => simd.vectorize(
            #[inline(always)]
            move || op.run(simd),
        ),
        #[cfg(target_arch = "x86_64")]
        pulp::Arch::V3(simd) => simd.vectorize(
            #[inline(always)]
            move || op.run(simd),
        ),
        _ => op.run(pulp::Scalar::new()),
    }
}
