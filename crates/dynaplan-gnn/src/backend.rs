//! Which burn backend runs the network. In burn 0.22 the backend is chosen at run time by the
//! device. Compiled in: flex (the default) and ndarray. A GPU backend is one cargo feature away
//! (`--features dynaplan-gnn/cuda` or `dynaplan-gnn/wgpu`, which enable burn's); pick it with
//! [`ComputeBackend::Auto`] (`--backend auto`), which takes burn's default device and honours
//! `BURN_DEVICE` (`BURN_DEVICE=cuda`).

use burn::tensor::Device;

/// The backend the network runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ComputeBackend {
    /// burn's pure-Rust flex backend (the default; 2–3× faster than ndarray on these shapes).
    #[default]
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
            ComputeBackend::Flex => Device::flex(),
            // deprecated upstream in favour of flex; kept selectable for comparison
            #[allow(deprecated)]
            ComputeBackend::NdArray => Device::ndarray(),
            ComputeBackend::Auto => Device::default(),
        }
    }

    /// The backend's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ComputeBackend::Flex => "flex",
            ComputeBackend::NdArray => "ndarray",
            ComputeBackend::Auto => "auto",
        }
    }
}

impl std::str::FromStr for ComputeBackend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "flex" => Ok(ComputeBackend::Flex),
            "ndarray" => Ok(ComputeBackend::NdArray),
            "auto" => Ok(ComputeBackend::Auto),
            _ => Err(format!(
                "unknown backend `{s}` (known: flex, ndarray, auto; for a GPU build with --features dynaplan-gnn/cuda or dynaplan-gnn/wgpu and pass --backend auto)"
            )),
        }
    }
}
