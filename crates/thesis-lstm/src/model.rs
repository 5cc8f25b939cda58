//! The thesis network: `Linear(input -> hidden)` -> stacked LSTMs -> `Linear(hidden -> 4J)`.

use burn::module::Module;
use burn::nn::{Dropout, DropoutConfig, Linear, LinearConfig};
use burn::tensor::{Device, Distribution, Tensor, TensorData};

use crate::config::ModelConfig;
use crate::lstm::{KerasLstm, LstmState};

/// The music-to-motion network. Inputs are standardised audio features `[batch, time, input]`,
/// outputs are raw (not yet normalised) quaternion components `[batch, time, 4 * joints]`.
#[derive(Module, Debug)]
pub struct DanceModel {
    /// Input projection to the LSTM width (no activation, as in the thesis).
    pub input: Linear,
    /// The stacked LSTM layers.
    pub lstm: Vec<KerasLstm>,
    /// Dropout on every LSTM output while training.
    pub dropout: Dropout,
    /// Projection to four quaternion components per joint.
    pub output: Linear,
}

impl DanceModel {
    /// A freshly initialised network on `device` (seed the device first for reproducibility).
    pub fn new(config: &ModelConfig, device: &Device) -> Self {
        let input = LinearConfig::new(config.input_dim, config.hidden).init(device);
        let lstm = (0..config.lstm_layers)
            .map(|_| KerasLstm::new(config.hidden, config.hidden, device))
            .collect();
        let output = LinearConfig::new(config.hidden, config.output_dim()).init(device);
        Self {
            input,
            lstm,
            dropout: DropoutConfig::new(config.dropout).init(),
            output,
        }
    }

    /// The forward pass from zero states.
    pub fn forward(&self, features: Tensor<3>) -> Tensor<3> {
        self.forward_with_state(features, None).0
    }

    /// The forward pass continuing from `states` (one per LSTM layer; zeros when `None`), which
    /// lets long songs be processed in chunks. Returns the output and the states to continue from.
    pub fn forward_with_state(
        &self,
        features: Tensor<3>,
        states: Option<Vec<LstmState>>,
    ) -> (Tensor<3>, Vec<LstmState>) {
        let mut states = states.map(|s| s.into_iter().map(Some).collect::<Vec<_>>());
        let mut x = self.input.forward(features);
        let mut next_states = Vec::with_capacity(self.lstm.len());
        for (layer_index, layer) in self.lstm.iter().enumerate() {
            let state = states.as_mut().and_then(|s| s.get_mut(layer_index)?.take());
            let (out, state) = layer.forward(x, state);
            x = self.drop_out(out);
            next_states.push(state);
        }
        (self.output.forward(x), next_states)
    }

    /// [`Self::dropout`] applied to `x`, under the same conditions as `Dropout::forward`
    /// (training flag on, an autodiff device, a non-zero probability) and with the same
    /// distribution, but with the mask drawn on a plain buffer and scaled in the same pass:
    /// burn's Bernoulli draw (a ChaCha sample per element) and the separate scaling took about
    /// 7% of a training step at batch 16. The mask's seed comes from the device's generator,
    /// so seeding the device still fixes it.
    fn drop_out(&self, x: Tensor<3>) -> Tensor<3> {
        let prob = self.dropout.prob;
        let device = x.device();
        if !self.dropout.training.is_enabled() || !device.is_autodiff() || prob == 0.0 {
            return x;
        }
        let seed: Vec<f32> = Tensor::<1>::random([2], Distribution::Default, &device)
            .into_data()
            .convert::<f32>()
            .try_into_vec::<f32>()
            .expect("converted to f32 above");
        // 24 random bits from each uniform draw.
        let seed = seed
            .iter()
            .fold(0u64, |s, &u| (s << 24) | (u * 16_777_216.0) as u64);
        let mask = dropout_mask(x.shape().num_elements(), 1.0 - prob, seed);
        let mask = Tensor::from_data(TensorData::new(mask, x.dims()), &device);
        x * mask
    }
}

/// `len` values, each `1 / keep` with probability `keep` and 0 otherwise, from a counter-based
/// SplitMix64 stream (the value at `i` depends only on `seed` and `i`).
fn dropout_mask(len: usize, keep: f64, seed: u64) -> Vec<f32> {
    let mut mask = vec![0.0f32; len];
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx512dq") {
        // SAFETY: the CPU has the features the function is compiled for.
        unsafe { fill_dropout_mask_avx512(&mut mask, keep, seed) };
        return mask;
    }
    fill_dropout_mask(&mut mask, keep, seed);
    mask
}

/// [`fill_dropout_mask`] compiled with AVX-512's 64-bit multiplies (the same integers, eight
/// at a time; without them the multiplies are emulated).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq")]
fn fill_dropout_mask_avx512(mask: &mut [f32], keep: f64, seed: u64) {
    fill_dropout_mask(mask, keep, seed);
}

#[inline(always)]
fn fill_dropout_mask(mask: &mut [f32], keep: f64, seed: u64) {
    let scale = (1.0 / keep) as f32;
    let threshold = (keep * 4_294_967_296.0) as u64; // keep x 2^32
    for (i, m) in (0u64..).zip(mask.iter_mut()) {
        let z = random::mix(seed.wrapping_add((i + 1).wrapping_mul(random::GOLDEN_GAMMA)));
        *m = if z >> 32 < threshold { scale } else { 0.0 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dropout_masks_keep_the_right_share_scaled_and_depend_on_the_seed() {
        let keep = 0.6;
        let mask = dropout_mask(200_000, keep, 7);
        let scale = (1.0 / keep) as f32;
        assert!(mask.iter().all(|&m| m == 0.0 || m == scale));
        let kept = mask.iter().filter(|&&m| m > 0.0).count() as f64 / mask.len() as f64;
        assert!((kept - keep).abs() < 0.005, "kept {kept}");
        // Mean 1: dropout leaves the expected activation unchanged.
        let mean = mask.iter().map(|&m| f64::from(m)).sum::<f64>() / mask.len() as f64;
        assert!((mean - 1.0).abs() < 0.01, "mean {mean}");
        assert_eq!(mask, dropout_mask(200_000, keep, 7));
        assert_ne!(mask, dropout_mask(200_000, keep, 8));
        // Neighbouring elements are not correlated.
        let both = mask.windows(2).filter(|w| w[0] > 0.0 && w[1] > 0.0).count() as f64;
        assert!((both / (mask.len() - 1) as f64 - keep * keep).abs() < 0.005);
    }

    /// The AVX-512 mask is the portable one.
    #[test]
    fn dropout_masks_are_the_same_with_and_without_avx512() {
        let mut portable = vec![0.0f32; 10_007];
        fill_dropout_mask(&mut portable, 0.6, 99);
        assert_eq!(dropout_mask(10_007, 0.6, 99), portable);
    }

    #[test]
    fn dropout_is_off_without_autodiff_and_in_the_validation_model() {
        let device = crate::default_device();
        let config = ModelConfig::new()
            .with_input_dim(3)
            .with_joints(1)
            .with_hidden(4)
            .with_lstm_layers(1);
        let model = DanceModel::new(&config, &device);
        let x = Tensor::<3>::ones([1, 2, 4], &device);
        assert_eq!(model.drop_out(x.clone()).into_data(), x.clone().into_data());
        let autodiff = device.clone().autodiff();
        let trained = DanceModel::new(&config, &autodiff);
        let x = Tensor::<3>::ones([1, 50, 4], &autodiff);
        let dropped = trained.drop_out(x.clone()).into_data();
        assert_ne!(dropped, x.clone().into_data());
        let valid = trained.valid();
        let x = Tensor::<3>::ones([1, 50, 4], &device);
        assert_eq!(valid.drop_out(x.clone()).into_data(), x.into_data());
    }
}
