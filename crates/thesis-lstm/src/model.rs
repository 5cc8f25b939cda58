//! The thesis network: `Linear(input -> hidden)` -> stacked LSTMs -> `Linear(hidden -> 4J)`.

use burn::module::Module;
use burn::nn::{Dropout, DropoutConfig, Linear, LinearConfig};
use burn::tensor::{Device, Tensor};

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
            x = self.dropout.forward(out);
            next_states.push(state);
        }
        (self.output.forward(x), next_states)
    }
}
