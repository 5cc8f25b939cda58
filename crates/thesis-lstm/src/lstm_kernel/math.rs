//! The activation functions of the gate passes, in plain arithmetic that vectorises.

/// `e^x` to about 2 ulp for `x` in `[-87, 88]` (clamped outside), in plain arithmetic that
/// the compiler vectorises, where `f32::exp` is a call per element: 2^n times a degree-6
/// polynomial on `[-ln 2 / 2, ln 2 / 2]` (Cephes' `expf`).
#[inline(always)]
pub(super) fn exp(x: f32) -> f32 {
    const LOG2_E: f32 = std::f32::consts::LOG2_E;
    // ln 2 in two parts, so that n * LN2_HI is exact.
    const LN2_HI: f32 = 0.693_359_4;
    const LN2_LO: f32 = -2.121_944_4e-4;
    let x = x.clamp(-87.0, 88.0);
    let n = (x * LOG2_E + 0.5).floor();
    let r = x - n * LN2_HI - n * LN2_LO;
    let mut p = 1.987_569_1e-4;
    p = p * r + 1.398_199_9e-3;
    p = p * r + 8.333_452e-3;
    p = p * r + 4.166_579_6e-2;
    p = p * r + 1.666_666_5e-1;
    p = p * r + 0.5;
    let e_r = p * r * r + r + 1.0;
    // 2^n: adding 1.5 * 2^23 leaves the integer n + 127 (2..=254 after the clamp) in the low
    // bits of the sum, which the shift moves into the exponent field. The same bits as
    // `((n as i32 + 127) as u32) << 23`, without the saturating float-to-int conversion, which
    // the compiler does not vectorise (it took most of the gate pass's time).
    let biased = (n + (127.0 + 12_582_912.0)).to_bits() << 23;
    e_r * f32::from_bits(biased)
}

/// Values below this magnitude are written as zero. Saturated gates (a sigmoid of -90 is
/// 8e-40) otherwise fill the activations, states and gradients with subnormal numbers, on
/// which x86 CPUs take a slow path: after a few unclipped Adam steps on random targets,
/// training steps went from 0.6 s to 2.7 s. Nothing this small matters next to the O(1)
/// values it is summed with, or to Adam's epsilon (1e-7) in the updates it would feed.
const TINY: f32 = 1e-30;

#[inline(always)]
pub(super) fn flush(x: f32) -> f32 {
    if x.abs() < TINY { 0.0 } else { x }
}

#[inline(always)]
pub(super) fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + exp(-x))
}

/// `tanh(x) = 1 - 2 / (1 + e^{2x})`: absolute error about 1e-7, which is what the LSTM's
/// sums see.
#[inline(always)]
pub(super) fn tanh(x: f32) -> f32 {
    1.0 - 2.0 / (1.0 + exp(2.0 * x))
}
