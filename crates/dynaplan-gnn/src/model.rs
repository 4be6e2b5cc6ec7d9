//! The GNN-TE network: obstacle encoder with temporal encoding, Stage 1 global encoder, Stage 2
//! local edge scorer.
//!
//! Shapes: N vertices, K slots per vertex, T steps, C width, d DoF, o token size,
//! w window half-width.
//!
//! ```text
//! obstacles   𝒪 = g_o(O) + TE          [T, o] → [T, C]
//! vertices    x = g_x(node features)   [N, 4d] → [N, C]     then attention blocks over 𝒪
//! edges       y = g_y(edge features)   [E, 3d] → [E, C]     then attention blocks over 𝒪,
//!                                      then scattered into the padded table [N·K, C]
//! message passing, L loops, shared weights, max aggregation over the K slots:
//!     x_i  = max(x_i,  max_j f_x(x_j − x_i, x_j, x_i, y_ij))
//!     y_ij = max(y_ij, f_y(x_j − x_i, x_j, x_i))
//! local planner at (v, t): score_e = f_p(y_e, 𝒪_{t−w}, …, 𝒪_{t+w})   [K, C + (2w+1)C] → [K]
//! ```
//!
//! With [`Ablation::late_edge_attention`] the edges skip their attention blocks in Stage 1
//! (message passing reads `g_y`'s output) and Stage 2 applies them to the `K` edges it scores.
//!
//! With [`LocalInput::Raw`] (the authors' code) the window is the raw tokens plus a temporal
//! encoding of their own width instead, `O_s + TE_o(s)`, and the scorer's input is
//! `[K, C + (2w+1)o]`.
//!
//! The first layers of `f_x` and `f_y` are never applied to a concatenation: their weight is
//! split by input block, so `W·[x_j − x_i, x_j, x_i] = x_j(W_a + W_b) + x_i(W_c − W_a)` costs two
//! `[N, C] × [C, C]` products and a gather instead of an `[N·K, 3C] × [3C, C]` product.

use burn::config::Config;
use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Bool, Device, Int, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use crate::attention::{ObstacleAttention, ObstacleAttentionConfig};
use crate::input::GraphInput;
use crate::mlp::{Mlp, MlpConfig};
use crate::temporal::temporal_encoding;

/// A large negative number standing for −∞ in masks (finite, so gradients stay finite).
const NEG: f32 = -1.0e9;

/// Which parts of the network are switched on (the paper's ablations).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Ablation {
    /// Add TE(t) to the encoded obstacle tokens.
    pub temporal_encoding: bool,
    /// Stage 1 attends over the obstacle sequence (off: obstacles only in Stage 2).
    pub global_obstacles: bool,
    /// Stage 2 sees the obstacle tokens of its window (off: only TE of the window).
    pub local_obstacles: bool,
    /// What Stage 2 reads of the obstacle tokens in its window (absent from manifests written
    /// before the switch existed, which all mean [`LocalInput::Encoded`]).
    #[serde(default, skip_serializing_if = "LocalInput::is_encoded")]
    pub local_input: LocalInput,
    /// The edges attend over the obstacles only when Stage 2 scores them, after message passing
    /// (which then reads the edges' static encodings): Stage 1 attends for the vertices alone,
    /// and a step attends for the `K` edges it scores. Absent from older manifests (off).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub late_edge_attention: bool,
}

/// The form in which Stage 2 sees the obstacle tokens of its window.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LocalInput {
    /// The tokens as Stage 1 encoded them, 𝒪 = g_o(O) + TE (ours; `C` values a step).
    #[default]
    Encoded,
    /// The raw tokens plus a temporal encoding of their width, O + TE_o (the authors' code;
    /// `o` values a step).
    Raw,
}

impl LocalInput {
    /// Whether this is the default, [`LocalInput::Encoded`] (left out of manifests).
    pub fn is_encoded(&self) -> bool {
        *self == LocalInput::Encoded
    }
}

impl Default for Ablation {
    fn default() -> Self {
        Ablation {
            temporal_encoding: true,
            global_obstacles: true,
            local_obstacles: true,
            local_input: LocalInput::Encoded,
            late_edge_attention: false,
        }
    }
}

/// Names of the paper's variants of the network ([`GnnTeConfig::variant`]).
pub const VARIANTS: [&str; 5] = ["full", "no-te", "no-global", "no-local", "basic"];

/// Names of the variants beyond the paper's ([`GnnTeConfig::variant`]): `raw-local`, Stage 2 on
/// the raw tokens plus TE as in the authors' code ([`LocalInput::Raw`]), and
/// `late-edge-attention`, edges attending over the obstacles only when scored
/// ([`Ablation::late_edge_attention`]).
pub const EXTRA_VARIANTS: [&str; 2] = ["raw-local", "late-edge-attention"];

/// Configuration of [`GnnTe`].
#[derive(Config, Debug, PartialEq)]
pub struct GnnTeConfig {
    /// Ego degrees of freedom `d`.
    pub dof: usize,
    /// Obstacle token size `o`.
    pub token_size: usize,
    /// Horizon `T` the temporal-encoding table covers (times beyond are clipped to `T − 1`).
    #[config(default = 40)]
    pub horizon: usize,
    /// Embedding width `C`.
    #[config(default = 32)]
    pub width: usize,
    /// Attention blocks for vertices and for edges (each).
    #[config(default = 3)]
    pub attention_blocks: usize,
    /// Message-passing loops at inference.
    #[config(default = 5)]
    pub loops: usize,
    /// Half-width `w` of the Stage 2 time window.
    #[config(default = 2)]
    pub window: usize,
    /// Frequency base ω of the temporal encoding.
    #[config(default = 10000.0)]
    pub te_base: f64,
    /// Hidden widths of the Stage 2 scorer.
    #[config(default = "vec![64, 32, 32]")]
    pub scorer_hidden: Vec<usize>,
    /// Parts switched on.
    #[config(default = "Ablation::default()")]
    pub ablation: Ablation,
}

impl GnnTeConfig {
    /// Refuses values no network is built with (a manifest edited by hand, say): zero sizes,
    /// sizes beyond generous limits (64 joints, width 4096, a horizon of
    /// [`MAX_STEPS`](dynaplan_robot::limits::MAX_STEPS), …), a temporal-encoding base that is
    /// not a number above 1.
    pub fn check(&self) -> Result<(), String> {
        let positive = [
            ("dof", self.dof),
            ("token_size", self.token_size),
            ("horizon", self.horizon),
            ("width", self.width),
            ("attention_blocks", self.attention_blocks),
        ];
        if let Some((name, _)) = positive.iter().find(|(_, v)| *v == 0) {
            return Err(format!("`{name}` must be at least 1"));
        }
        let bounded = [
            ("dof", self.dof, 64),
            ("token_size", self.token_size, 4096),
            ("horizon", self.horizon, dynaplan_robot::limits::MAX_STEPS),
            ("width", self.width, 4096),
            ("attention_blocks", self.attention_blocks, 64),
            ("loops", self.loops, 1000),
        ];
        if let Some((name, value, max)) = bounded.iter().find(|(_, v, max)| v > max) {
            return Err(format!("`{name}` {value} is more than the limit of {max}"));
        }
        if !(self.te_base.is_finite() && self.te_base > 1.0) {
            return Err(format!(
                "`te_base` {} must be a number above 1",
                self.te_base
            ));
        }
        if self.scorer_hidden.is_empty() || self.scorer_hidden.iter().any(|w| *w == 0 || *w > 4096)
        {
            return Err(format!(
                "`scorer_hidden` {:?} needs one or more widths from 1 to 4096",
                self.scorer_hidden
            ));
        }
        if self.window > self.horizon {
            return Err(format!(
                "`window` {} is larger than the horizon {}",
                self.window, self.horizon
            ));
        }
        Ok(())
    }

    /// The default network for `problem`'s degrees of freedom, obstacle tokens and horizon.
    pub fn for_problem(
        problem: &dynaplan_core::Problem,
    ) -> Result<GnnTeConfig, crate::input::GraphInputError> {
        let observations = problem
            .observations()
            .ok_or(crate::input::GraphInputError::NoObservations)?;
        Ok(
            GnnTeConfig::new(problem.roadmap().dof(), observations.token_size())
                .with_horizon(problem.horizon()),
        )
    }

    /// "GNN-basic" of the paper: no attention, no temporal encoding, only the current step in
    /// Stage 2.
    pub fn basic(dof: usize, token_size: usize) -> GnnTeConfig {
        GnnTeConfig::new(dof, token_size)
            .with_window(0)
            .with_ablation(Ablation {
                temporal_encoding: false,
                global_obstacles: false,
                local_obstacles: true,
                local_input: LocalInput::Encoded,
                late_edge_attention: false,
            })
    }

    /// Values a step of Stage 2's window: the token size `o` for [`LocalInput::Raw`] with local
    /// obstacles on, the width `C` otherwise (encoded tokens, or TE alone).
    pub fn local_width(&self) -> usize {
        if self.ablation.local_obstacles && self.ablation.local_input == LocalInput::Raw {
            self.token_size
        } else {
            self.width
        }
    }

    /// This configuration as one of the paper's variants, by name: `full` (unchanged), `no-te`
    /// (no temporal encoding), `no-global` (no global obstacle encoding), `no-local` (no local
    /// obstacle encoding) or `basic` (GNN-basic); see [`VARIANTS`]. Also `raw-local`, Stage 2 on
    /// raw tokens, and `late-edge-attention` ([`EXTRA_VARIANTS`]). Names joined by `+` apply in
    /// turn (`late-edge-attention+no-te`: the late-attention network without temporal
    /// encoding); `basic` replaces every switch named before it.
    pub fn variant(self, name: &str) -> Result<GnnTeConfig, String> {
        name.split('+')
            .try_fold(self, |config, part| config.one_variant(part.trim()))
    }

    /// [`Self::variant`] for one name.
    fn one_variant(self, name: &str) -> Result<GnnTeConfig, String> {
        let off = |f: fn(&mut Ablation)| {
            let mut a = self.ablation;
            f(&mut a);
            self.clone().with_ablation(a)
        };
        Ok(match name {
            "full" => self,
            "no-te" => off(|a| a.temporal_encoding = false),
            "no-global" => off(|a| a.global_obstacles = false),
            "no-local" => off(|a| a.local_obstacles = false),
            "raw-local" => off(|a| a.local_input = LocalInput::Raw),
            "late-edge-attention" => off(|a| a.late_edge_attention = true),
            "basic" => {
                let basic = GnnTeConfig::basic(self.dof, self.token_size);
                self.with_window(basic.window).with_ablation(basic.ablation)
            }
            other => {
                return Err(format!(
                    "unknown GNN-TE variant `{other}` (known: {}, {}; join them with `+`)",
                    VARIANTS.join(", "),
                    EXTRA_VARIANTS.join(", ")
                ));
            }
        })
    }

    /// Initialises the network from `seed`: the same seed gives the same weights.
    ///
    /// burn draws initial weights lazily, from the device's global generator, when a weight is
    /// first read. This seeds the generator and reads every weight at once, serialised with
    /// every other seeded initialisation. A plain [`init`](Self::init) in another thread that
    /// reads its weights meanwhile still draws from the same generator.
    pub fn init_seeded(&self, device: &Device, seed: u64) -> GnnTe {
        let _guard = SEEDED_INIT.lock().unwrap_or_else(|e| e.into_inner());
        device.seed(seed);
        let model = self.init(device);
        model.visit(&mut Materialise);
        model
    }

    /// Initialises the network.
    pub fn init(&self, device: &Device) -> GnnTe {
        let c = self.width;
        let blocks = |n| {
            (0..n)
                .map(|_| ObstacleAttentionConfig::new().with_width(c).init(device))
                .collect()
        };
        let n_blocks = if self.ablation.global_obstacles {
            self.attention_blocks
        } else {
            0
        };
        let mut scorer = vec![c + (2 * self.window + 1) * self.local_width()];
        scorer.extend_from_slice(&self.scorer_hidden);
        scorer.push(1);
        GnnTe {
            obstacle_encoder: MlpConfig::new(vec![self.token_size, c, c]).init(device),
            node_encoder: MlpConfig::new(vec![4 * self.dof, c, c]).init(device),
            edge_encoder: MlpConfig::new(vec![3 * self.dof, c, c]).init(device),
            vertex_attention: blocks(n_blocks),
            edge_attention: blocks(n_blocks),
            node_message: MlpConfig::new(vec![4 * c, c, c]).init(device),
            edge_update: MlpConfig::new(vec![3 * c, c, c]).init(device),
            scorer: MlpConfig::new(scorer).init(device),
        }
    }
}

/// Serialises seeded initialisations (burn's generator is global to the device).
static SEEDED_INIT: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Reads every parameter once, which makes burn draw the lazily initialised ones.
struct Materialise;

impl ModuleVisitor for Materialise {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let _ = param.val();
    }
}

/// The GNN-TE network.
#[derive(Module, Debug)]
pub struct GnnTe {
    pub(crate) obstacle_encoder: Mlp,
    pub(crate) node_encoder: Mlp,
    pub(crate) edge_encoder: Mlp,
    pub(crate) vertex_attention: Vec<ObstacleAttention>,
    pub(crate) edge_attention: Vec<ObstacleAttention>,
    pub(crate) node_message: Mlp,
    pub(crate) edge_update: Mlp,
    pub(crate) scorer: Mlp,
}

/// A problem's tensors on a device.
#[derive(Debug, Clone)]
pub struct GraphTensors {
    /// `[N, 4d]`.
    pub nodes: Tensor<2>,
    /// `[E, 3d]` real edges.
    pub edges: Tensor<2>,
    /// `[N·K]` real edge of each slot (`E`: padding, a zero row).
    pub slot_edges: Tensor<1, Int>,
    /// `[N·K]` target vertex of each slot.
    pub neighbors: Tensor<1, Int>,
    /// `[N·K, 1]`: 0 for a real slot, a large negative number for padding.
    pub padding: Tensor<2>,
    /// `[T, o]`.
    pub tokens: Tensor<2>,
    /// `[T, C]` temporal encoding.
    pub te: Tensor<2>,
    /// `[T, o]` temporal encoding of the tokens' width (for [`LocalInput::Raw`]).
    pub token_te: Tensor<2>,
    /// N.
    pub vertices: usize,
    /// K.
    pub slots: usize,
}

impl GraphTensors {
    /// Moves `input` to `device`, with a temporal encoding of width `width` and base `base`.
    pub fn new(input: &GraphInput, width: usize, base: f64, device: &Device) -> GraphTensors {
        let (n, k, d) = (input.vertices, input.slots, input.dof);
        let f = |v: &[f32], shape: [usize; 2]| {
            Tensor::<2>::from_data(TensorData::new(v.to_vec(), shape), device)
        };
        let padding: Vec<f32> = input
            .valid
            .iter()
            .map(|&ok| if ok { 0.0 } else { NEG })
            .collect();
        GraphTensors {
            nodes: f(&input.node_features, [n, 4 * d]),
            edges: f(&input.edge_feature_rows(), [input.edges, 3 * d]),
            slot_edges: Tensor::<1, Int>::from_data(
                TensorData::new(input.slot_edges.clone(), [n * k]),
                device,
            ),
            neighbors: Tensor::<1, Int>::from_data(
                TensorData::new(input.neighbors.clone(), [n * k]),
                device,
            ),
            padding: f(&padding, [n * k, 1]),
            tokens: f(&input.tokens, [input.horizon, input.token_size]),
            te: f(
                &temporal_encoding(input.horizon, width, base),
                [input.horizon, width],
            ),
            token_te: f(
                &temporal_encoding(input.horizon, input.token_size, base),
                [input.horizon, input.token_size],
            ),
            vertices: n,
            slots: k,
        }
    }

    /// `[N, K]` mask of padding slots.
    pub fn padding_mask(&self) -> Tensor<2, Bool> {
        self.padding
            .clone()
            .reshape([self.vertices, self.slots])
            .lower_elem(-1.0)
    }
}

/// The output of Stage 1, reused by every Stage 2 step of a plan.
#[derive(Debug, Clone)]
pub struct Encoding {
    /// `[N, C]` vertex embeddings.
    pub x: Tensor<2>,
    /// `[N, K, C]` edge embeddings by slot.
    pub y: Tensor<3>,
    /// `[T, C]` encoded obstacle tokens 𝒪 (with TE when it is on).
    pub obstacles: Tensor<2>,
    /// `[T, C]` temporal encoding.
    pub te: Tensor<2>,
    /// `[T, L]` what Stage 2 reads for each step of its window, `L` =
    /// [`GnnTeConfig::local_width`]: 𝒪, TE alone, or the raw tokens plus their TE.
    pub local: Tensor<2>,
    /// `[N·K, 1]` padding offsets.
    pub padding: Tensor<2>,
}

impl GnnTe {
    /// The first layer `w` (rows `[W_a; W_b; W_c; …]`) of a message MLP on `[x_j − x_i, x_j,
    /// x_i, …]` for every slot, fused: `x_j·(W_a + W_b) + x_i·(W_c − W_a)`, `[N·K, C]`.
    fn endpoint_terms(g: &GraphTensors, x: &Tensor<2>, w: &Tensor<2>, k: usize) -> Tensor<2> {
        let c = x.dims()[1];
        let (wa, wb, wc) = (
            w.clone().slice([0..c, 0..c]),
            w.clone().slice([c..2 * c, 0..c]),
            w.clone().slice([2 * c..3 * c, 0..c]),
        );
        let from_j = x
            .clone()
            .matmul(wa.clone() + wb)
            .select(0, g.neighbors.clone());
        from_j + repeat_rows(x.clone().matmul(wc - wa), k)
    }

    /// One node update: `x_i = max(x_i, max_j f_x(x_j − x_i, x_j, x_i, y_ij))` over the slots,
    /// the first layer fused (`x` is `[N, C]`, `y` `[N·K, C]`).
    fn node_update(&self, g: &GraphTensors, x: &Tensor<2>, y: &Tensor<2>, k: usize) -> Tensor<2> {
        let (n, c) = (g.vertices, x.dims()[1]);
        let (w, b) = self.node_message.first_layer();
        let wd = w.clone().slice([3 * c..4 * c, 0..c]);
        let mut first = GnnTe::endpoint_terms(g, x, &w, k) + y.clone().matmul(wd);
        if let Some(b) = b {
            first = first + b.unsqueeze::<2>();
        }
        let messages = self.node_message.forward_after_first(first) + g.padding.clone();
        let aggregated = messages
            .reshape([n, k, c])
            .swap_dims(1, 2)
            .max_dim(2)
            .reshape([n, c]);
        x.clone().max_pair(aggregated)
    }

    /// One edge update: `y_ij = max(y_ij, f_y(x_j − x_i, x_j, x_i))`, the first layer fused.
    fn edge_update_of(&self, g: &GraphTensors, x: &Tensor<2>, y: Tensor<2>, k: usize) -> Tensor<2> {
        let (w, b) = self.edge_update.first_layer();
        let mut first = GnnTe::endpoint_terms(g, x, &w, k);
        if let Some(b) = b {
            first = first + b.unsqueeze::<2>();
        }
        y.max_pair(self.edge_update.forward_after_first(first))
    }

    /// Stage 1: encodes a problem with `loops` message-passing rounds (each a node update then
    /// an edge update; with none, the edge update alone).
    pub fn encode(&self, g: &GraphTensors, config: &GnnTeConfig, loops: usize) -> Encoding {
        let (n, k) = (g.vertices, g.slots);
        let mut obstacles = self.obstacle_encoder.forward(g.tokens.clone()); // [T, C]
        if config.ablation.temporal_encoding {
            obstacles = obstacles + g.te.clone();
        }
        let mut x = self.node_encoder.forward(g.nodes.clone()); // [N, C]
        let mut y = self.edge_encoder.forward(g.edges.clone()); // [E, C]
        for block in &self.vertex_attention {
            x = block.forward(x, obstacles.clone());
        }
        if !config.ablation.late_edge_attention {
            for block in &self.edge_attention {
                y = block.forward(y, obstacles.clone());
            }
        }
        let c = x.dims()[1];
        // real edges into the padded table: padding slots take a zero row (masked below)
        let zero = Tensor::<2>::zeros([1, c], &y.device());
        let mut y = Tensor::cat(vec![y, zero], 0).select(0, g.slot_edges.clone()); // [N·K, C]
        // every loop is a node update then an edge update; with no loops the edges still read
        // their endpoints' encodings once (the edge update alone), so that the edge embeddings
        // Stage 2 scores know where the goal is
        for l in 0..loops.max(1) {
            if l < loops {
                x = self.node_update(g, &x, &y, k);
            }
            y = self.edge_update_of(g, &x, y, k);
        }
        let local = match (config.ablation.local_obstacles, config.ablation.local_input) {
            (false, _) => g.te.clone(),
            (true, LocalInput::Encoded) => obstacles.clone(),
            (true, LocalInput::Raw) if config.ablation.temporal_encoding => {
                g.tokens.clone() + g.token_te.clone()
            }
            (true, LocalInput::Raw) => g.tokens.clone(),
        };
        Encoding {
            x,
            y: y.reshape([n, k, c]),
            obstacles,
            te: g.te.clone(),
            local,
            padding: g.padding.clone(),
        }
    }

    /// Stage 2: scores of the `K` slots of vertex `v` at step `t` → `[K]`; padding slots get a
    /// large negative score.
    pub fn score(&self, enc: &Encoding, config: &GnnTeConfig, v: usize, t: usize) -> Tensor<1> {
        let [_, k, c] = enc.y.dims();
        let [horizon, l] = enc.local.dims();
        let device = enc.y.device();
        let w = config.window as i64;
        let times: Vec<i64> = (-w..=w)
            .map(|d| (t as i64 + d).clamp(0, horizon as i64 - 1))
            .collect();
        let idx =
            Tensor::<1, Int>::from_data(TensorData::new(times.clone(), [times.len()]), &device);
        let window = enc
            .local
            .clone()
            .select(0, idx)
            .reshape([1, times.len() * l]); // [1, (2w+1)L]
        let mut y_v = enc.y.clone().slice([v..v + 1, 0..k, 0..c]).reshape([k, c]);
        if config.ablation.late_edge_attention {
            for block in &self.edge_attention {
                y_v = block.forward(y_v, enc.obstacles.clone());
            }
        }
        let (wt, b) = self.scorer.first_layer();
        let hidden = wt.dims()[1];
        let w_y = wt.clone().slice([0..c, 0..hidden]);
        let w_win = wt.slice([c..c + times.len() * l, 0..hidden]);
        let mut first = y_v.matmul(w_y) + window.matmul(w_win);
        if let Some(b) = b {
            first = first + b.unsqueeze::<2>();
        }
        let pad = enc.padding.clone().slice([v * k..(v + 1) * k, 0..1]);
        (self.scorer.forward_after_first(first) + pad).reshape([k])
    }
}

/// `[N, C] → [N·K, C]`, each row repeated `k` times in place.
fn repeat_rows(x: Tensor<2>, k: usize) -> Tensor<2> {
    let [n, c] = x.dims();
    x.unsqueeze_dim::<3>(1)
        .expand([n, k, c])
        .reshape([n * k, c])
}
