//! The typed errors of this crate: every way user input (URDF files, meshes, configurations,
//! scene and preset files) can be unusable, each naming the element and the reason.

use std::path::PathBuf;

/// Everything that can go wrong when loading robots, building worlds or querying them.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RobotError {
    /// A file could not be read from disk.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file that could not be read.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The URDF text is not well-formed XML or does not follow the URDF schema.
    #[error("malformed URDF{}: {source}", source_suffix(.source_path))]
    UrdfSyntax {
        /// The file the text came from, if any.
        source_path: Option<PathBuf>,
        /// The parser's error (urdf-rs's), or this crate's reason in words.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A joint names a parent or child link that the URDF does not define.
    #[error("URDF joint `{joint}` names {role} link `{link}`, which is not defined")]
    MissingLink {
        /// The joint's name.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link's name.
        link: String,
    },
    /// A joint type this crate cannot model as part of a serial arm (floating, planar, spherical).
    #[error(
        "URDF joint `{joint}` has unsupported type `{kind}` (revolute, continuous, prismatic and fixed are supported)"
    )]
    UnsupportedJoint {
        /// The joint's name.
        joint: String,
        /// The joint type as written in the URDF.
        kind: String,
    },
    /// A joint whose values make no sense (zero axis, inverted limits, bad mimic, ...).
    #[error("URDF joint `{joint}`: {reason}")]
    InvalidJoint {
        /// The joint's name.
        joint: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The link/joint tree cannot be turned into a serial chain.
    #[error("URDF kinematic tree: {0}")]
    KinematicTree(String),
    /// A collision element with unusable geometry (non-positive size, NaN, degenerate mesh).
    #[error("URDF link `{link}`: collision geometry {reason}")]
    InvalidGeometry {
        /// The link that owns the collision element.
        link: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A mesh file referenced by a collision element does not exist.
    #[error("URDF link `{link}`: mesh `{uri}` not found (resolved to {})", .resolved.display())]
    MissingMesh {
        /// The link that owns the collision element.
        link: String,
        /// The filename as written in the URDF.
        uri: String,
        /// Where it was looked for.
        resolved: PathBuf,
    },
    /// A `package://NAME/...` URI whose package could not be found.
    #[error(
        "URDF link `{link}`: cannot resolve `{uri}`: package `{package}` is not in the package map, no directory of that name was found above the URDF, and ROS_PACKAGE_PATH does not name it"
    )]
    UnknownPackage {
        /// The link that owns the collision element.
        link: String,
        /// The filename as written in the URDF.
        uri: String,
        /// The package name.
        package: String,
    },
    /// A mesh file exists but could not be parsed or is unusable.
    #[error("URDF link `{link}`: cannot load mesh {}: {source}", .path.display())]
    MeshLoad {
        /// The link that owns the collision element.
        link: String,
        /// The resolved mesh path.
        path: PathBuf,
        /// The loader's error (mesh-loader's, or reading the file), or this crate's reason in
        /// words.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A joint asked to be frozen is unknown or not movable.
    #[error("cannot freeze joint `{joint}`: {reason}")]
    FreezeJoint {
        /// The requested joint name.
        joint: String,
        /// Why it cannot be frozen.
        reason: String,
    },
    /// A configuration with the wrong number of values.
    #[error("configuration has {got} values but the arm has {expected} degrees of freedom")]
    Dimension {
        /// The arm's number of degrees of freedom.
        expected: usize,
        /// The number of values given.
        got: usize,
    },
    /// A configuration value lies outside its joint's limits.
    #[error(
        "configuration value {index} ({value}) is outside the limits [{lower}, {upper}] of joint `{joint}`"
    )]
    OutOfLimits {
        /// Index of the value in the configuration.
        index: usize,
        /// The joint's name.
        joint: String,
        /// The value.
        value: f64,
        /// The joint's lower limit.
        lower: f64,
        /// The joint's upper limit.
        upper: f64,
    },
    /// A configuration holding NaN or an infinity.
    #[error("configuration value {index} is not a finite number ({value})")]
    NonFinite {
        /// Index of the offending value.
        index: usize,
        /// The value itself.
        value: f64,
    },
    /// A scene, world or environment description that cannot be used.
    #[error("{context}: {reason}")]
    Spec {
        /// Which file or element.
        context: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Inverse kinematics ended away from its target.
    #[error(
        "inverse kinematics: link `{link}` cannot reach ({}, {}, {}) within the joint limits from this seed (closest {error:.4} m away)",
        .target[0], .target[1], .target[2]
    )]
    Unreachable {
        /// The link whose origin was to reach the target.
        link: String,
        /// The target position (world frame).
        target: [f64; 3],
        /// How far the best configuration found leaves the link from it (metres).
        error: f64,
    },
    /// An environment preset name that matches no shipped or given preset.
    #[error("unknown environment `{name}` (known: {known})")]
    UnknownEnvironment {
        /// The requested name.
        name: String,
        /// Comma-separated list of the known names.
        known: String,
    },
}

fn source_suffix(path: &Option<PathBuf>) -> String {
    match path {
        Some(p) => format!(" {}", p.display()),
        None => String::new(),
    }
}

impl RobotError {
    /// Builds an [`RobotError::Io`] from a path and an I/O error.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }

    /// Builds an [`RobotError::Spec`] from a context and a reason.
    pub fn spec(context: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Spec {
            context: context.into(),
            reason: reason.into(),
        }
    }
}

/// Result alias of this crate.
pub type Result<T, E = RobotError> = std::result::Result<T, E>;
