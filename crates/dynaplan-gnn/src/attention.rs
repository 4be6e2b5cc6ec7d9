//! Attention of a set of embeddings over the obstacle sequence (Stage 1 of GNN-TE).
//!
//! Every query (a vertex or an edge embedding) attends over `[itself, 𝒪_0, …, 𝒪_{T−1}]` with one
//! head, scaled by `1/√C`; then a residual and LayerNorm, a feed-forward `C → C → C`, and a
//! second residual and LayerNorm. The self key is handled apart from the obstacle keys so that
//! no `[M, T + 1, C]` tensor is ever built: the scores are one `[M, C] × [C, T]` product plus a
//! row-wise dot product.

use burn::config::Config;
use burn::module::Module;
use burn::nn::{LayerNorm, LayerNormConfig, Linear, LinearConfig};
use burn::tensor::activation::softmax;
use burn::tensor::{Device, Tensor};

use crate::mlp::{Mlp, MlpConfig};

/// The ε of both LayerNorms (burn's default, named so that the fused engine uses the same).
pub const LAYER_NORM_EPSILON: f64 = 1e-5;

/// Configuration of an [`ObstacleAttention`] block.
#[derive(Config, Debug)]
pub struct ObstacleAttentionConfig {
    /// Embedding width `C`.
    #[config(default = 32)]
    pub width: usize,
}

/// One attention block over the obstacle sequence.
#[derive(Module, Debug)]
pub struct ObstacleAttention {
    pub(crate) query: Linear,
    pub(crate) key: Linear,
    pub(crate) value: Linear,
    pub(crate) norm_attention: LayerNorm,
    pub(crate) feed_forward: Mlp,
    pub(crate) norm_output: LayerNorm,
}

impl ObstacleAttentionConfig {
    /// Initialises the block.
    pub fn init(&self, device: &Device) -> ObstacleAttention {
        let c = self.width;
        ObstacleAttention {
            query: LinearConfig::new(c, c).init(device),
            key: LinearConfig::new(c, c).init(device),
            value: LinearConfig::new(c, c).init(device),
            norm_attention: LayerNormConfig::new(c)
                .with_epsilon(LAYER_NORM_EPSILON)
                .init(device),
            feed_forward: MlpConfig::new(vec![c, c, c]).init(device),
            norm_output: LayerNormConfig::new(c)
                .with_epsilon(LAYER_NORM_EPSILON)
                .init(device),
        }
    }
}

impl ObstacleAttention {
    /// `x: [M, C]` attends over `obstacles: [T, C]` → `[M, C]`.
    pub fn forward(&self, x: Tensor<2>, obstacles: Tensor<2>) -> Tensor<2> {
        let [m, c] = x.dims();
        let t = obstacles.dims()[0];
        let scale = 1.0 / (c as f64).sqrt();
        let q = self.query.forward(x.clone());
        let k_self = self.key.forward(x.clone());
        let v_self = self.value.forward(x.clone());
        let k_obs = self.key.forward(obstacles.clone());
        let v_obs = self.value.forward(obstacles);
        let s_obs = q.clone().matmul(k_obs.transpose()).mul_scalar(scale); // [M, T]
        let s_self = (q * k_self).sum_dim(1).mul_scalar(scale); // [M, 1]
        let a = softmax(Tensor::cat(vec![s_self, s_obs], 1), 1); // [M, T + 1]
        let a_self = a.clone().slice([0..m, 0..1]);
        let a_obs = a.slice([0..m, 1..t + 1]);
        let attended = a_self * v_self + a_obs.matmul(v_obs); // [M, C]
        let h = self.norm_attention.forward(x + attended);
        self.norm_output
            .forward(h.clone() + self.feed_forward.forward(h))
    }
}
