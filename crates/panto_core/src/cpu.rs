//! What this CPU offers, detected at run time: the lane widths follow it (std only).

/// Whether the CPU has AVX-512 F (registers of eight f64).
#[cfg(target_arch = "x86_64")]
pub fn avx512() -> bool {
    std::is_x86_feature_detected!("avx512f")
}

/// Whether the CPU has AVX-512 F (never off x86-64).
#[cfg(not(target_arch = "x86_64"))]
pub fn avx512() -> bool {
    false
}
