//! A plain multi-layer perceptron: linear layers with ReLU between them (none after the last).

use burn::config::Config;
use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};

/// Configuration of an [`Mlp`].
#[derive(Config, Debug)]
pub struct MlpConfig {
    /// Layer widths, input first: `[in, hidden…, out]`.
    pub widths: Vec<usize>,
}

/// Linear layers with ReLU between them.
#[derive(Module, Debug)]
pub struct Mlp {
    /// The layers, input first.
    pub layers: Vec<Linear>,
}

impl MlpConfig {
    /// Initialises the layers.
    pub fn init(&self, device: &Device) -> Mlp {
        Mlp {
            layers: self
                .widths
                .windows(2)
                .map(|w| LinearConfig::new(w[0], w[1]).init(device))
                .collect(),
        }
    }
}

impl Mlp {
    /// `[.., in] → [.., out]`.
    pub fn forward<const D: usize>(&self, mut x: Tensor<D>) -> Tensor<D> {
        let last = self.layers.len().saturating_sub(1);
        for (i, l) in self.layers.iter().enumerate() {
            x = l.forward(x);
            if i < last {
                x = relu(x);
            }
        }
        x
    }

    /// Everything after the first layer, applied to the first layer's (pre-activation) output:
    /// lets callers compute the first layer in a fused way.
    pub fn forward_after_first<const D: usize>(&self, first: Tensor<D>) -> Tensor<D> {
        let mut x = first;
        for l in self.layers.iter().skip(1) {
            x = l.forward(relu(x));
        }
        x
    }

    /// The first layer's weight `[in, out]` and bias `[out]`.
    pub fn first_layer(&self) -> (Tensor<2>, Option<Tensor<1>>) {
        let l = &self.layers[0];
        (l.weight.val(), l.bias.as_ref().map(|b| b.val()))
    }
}
