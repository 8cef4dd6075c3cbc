//! One multiply-add rule for the right-hand side, over f64 or lanes of f64.

use nalgebra::SimdRealField;

/// a b + c [units of a b]. Fused (one rounding) in f64, one value or lanes: the loops are
/// compiled with FMA where the CPU has it (multiversion; libm's correctly rounded `fma`
/// elsewhere gives the same bits), so `simulate`, every lane width and the no_std build agree
/// bit for bit, and the command's chain through a stage is shorter. Left as a multiply and an
/// add in f32 (the firmware's precision on a microcontroller), which then needs no FMA unit.
/// (An x86-64 CPU without FMA, from before 2013, and an f64 firmware on a microcontroller pay
/// for that with a call to libm's `fma` per multiply-add: the same bits, several times
/// slower.)
#[inline(always)]
pub fn mul_add<T: SimdRealField + Copy>(a: T, b: T, c: T) -> T {
    if T::LANES > 1 || core::mem::size_of::<T>() == core::mem::size_of::<f64>() {
        a.simd_mul_add(b, c)
    } else {
        a * b + c
    }
}
