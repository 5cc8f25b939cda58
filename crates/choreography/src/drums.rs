//! A synthetic drum pattern: kick on beats 1 and 3, snare on 2 and 4, hi-hat on every eighth,
//! a tone on every downbeat. A song of no training style with a known beat, for the tests and
//! the tempo checks of `choreo eval --report`.

/// The pattern for `seconds` at `sample_rate`, `beat_at(t)` giving the beat period at time
/// `t` (so that the tempo may change).
pub fn drum_pattern(seconds: f64, sample_rate: u32, beat_at: impl Fn(f64) -> f64) -> Vec<f32> {
    let mut signal = vec![0.0f32; (seconds * f64::from(sample_rate)) as usize];
    let mut t = 0.0;
    let mut eighth = 0usize;
    while t < seconds - 0.3 {
        hit(&mut signal, sample_rate, t, 0.02, None, 0.15); // hi-hat
        match eighth % 8 {
            0 => hit(&mut signal, sample_rate, t, 0.12, Some(55.0), 0.9), // kick on 1
            4 => hit(&mut signal, sample_rate, t, 0.10, Some(70.0), 0.6), // kick on 3
            2 | 6 => hit(&mut signal, sample_rate, t, 0.08, None, 0.5),   // snare on 2 and 4
            _ => {}
        }
        if eighth.is_multiple_of(8) {
            hit(&mut signal, sample_rate, t, 0.5, Some(440.0), 0.3); // a chord tone
        }
        t += beat_at(t) / 2.0;
        eighth += 1;
    }
    signal
}

/// A decaying tone at `hz`, or noise, added at `at` seconds.
fn hit(signal: &mut [f32], sample_rate: u32, at: f64, decay: f32, hz: Option<f32>, gain: f32) {
    let start = (at * f64::from(sample_rate)) as usize;
    let mut state = 12_345u32;
    let length = sample_rate as usize / 4;
    for (n, sample) in signal.iter_mut().skip(start).take(length).enumerate() {
        let t = n as f32 / sample_rate as f32;
        state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
        let source = match hz {
            Some(hz) => (2.0 * std::f32::consts::PI * hz * t).sin(),
            None => (state >> 16) as f32 / 32_768.0 - 1.0,
        };
        *sample += gain * source * (-t / decay).exp();
    }
}
