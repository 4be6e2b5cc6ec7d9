//! What runs the network. Inference defaults to the fused CPU engine ([`crate::fused`]: the
//! same network, its weights copied out of burn, 6–10× faster than burn on these shapes); the
//! burn backends stay selectable and are what training uses. In burn 0.22 the backend is chosen
//! at run time by the device. Compiled in: flex and ndarray. A GPU backend is one cargo feature away
//! (`--features dynaplan-gnn/cuda` or `dynaplan-gnn/wgpu`, which enable burn's); pick it with
//! [`ComputeBackend::Auto`] (`--backend auto`), which takes burn's default device and honours
//! `BURN_DEVICE` (`BURN_DEVICE=cuda`).

use burn::tensor::Device;

/// The backend the network runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum ComputeBackend {
    /// The fused CPU engine for inference (the default); weights are loaded on flex first.
    #[default]
    Fused,
    /// burn's pure-Rust flex backend (2–3× faster than ndarray on these shapes).
    Flex,
    /// burn's ndarray backend (deprecated upstream, kept selectable).
    NdArray,
    /// burn's default device among the backends compiled in (GPU first), or `BURN_DEVICE`.
    Auto,
}

impl ComputeBackend {
    /// The device of this backend (without autodiff).
    pub fn device(self) -> Device {
        match self {
            ComputeBackend::Fused | ComputeBackend::Flex => Device::flex(),
            // deprecated upstream in favour of flex; kept selectable for comparison
            #[allow(deprecated)]
            ComputeBackend::NdArray => Device::ndarray(),
            ComputeBackend::Auto => Device::default(),
        }
    }

    /// The backend's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ComputeBackend::Fused => "fused",
            ComputeBackend::Flex => "flex",
            ComputeBackend::NdArray => "ndarray",
            ComputeBackend::Auto => "auto",
        }
    }
}

/// A backend name that is not one of `fused`, `flex`, `ndarray`, `auto`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown backend `{0}` (known: fused, flex, ndarray, auto; a GPU runs as `auto` in a build \
     with the `cuda` or `wgpu` feature of dynaplan-gnn)"
)]
pub struct UnknownBackend(pub String);

impl std::str::FromStr for ComputeBackend {
    type Err = UnknownBackend;
    fn from_str(s: &str) -> Result<Self, UnknownBackend> {
        match s {
            "fused" => Ok(ComputeBackend::Fused),
            "flex" => Ok(ComputeBackend::Flex),
            "ndarray" => Ok(ComputeBackend::NdArray),
            "auto" => Ok(ComputeBackend::Auto),
            _ => Err(UnknownBackend(s.to_string())),
        }
    }
}
