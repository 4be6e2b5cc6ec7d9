//! Link collision shapes as loaded from URDF `<collision>` elements, in the link's frame.

use nalgebra::{Isometry3, Vector3};
use parry3d::shape::SharedShape;

/// How mesh collision elements are turned into collision shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MeshMode {
    /// The convex hull of the mesh's vertices (what pybullet does for URDF meshes).
    #[default]
    ConvexHull,
    /// The exact triangle mesh (surfaces only: a shape fully inside a closed mesh is not
    /// reported as colliding).
    TriMesh,
}

/// The geometry of one collision shape, in the shape's own frame.
///
/// Capsules and cylinders lie along their frame's z axis, as in URDF.
#[derive(Clone)]
#[non_exhaustive]
pub enum ShapeGeometry {
    /// A ball.
    Sphere {
        /// Radius in metres.
        radius: f64,
    },
    /// A capsule: the segment `z ∈ [−half_length, half_length]` swept by a ball.
    Capsule {
        /// Radius in metres.
        radius: f64,
        /// Half the distance between the two hemisphere centres.
        half_length: f64,
    },
    /// A cylinder about the z axis with flat caps.
    Cylinder {
        /// Radius in metres.
        radius: f64,
        /// Half the cylinder's length.
        half_length: f64,
    },
    /// An axis-aligned box (in the shape frame).
    Box {
        /// Half the box's size along x, y and z.
        half_extents: Vector3<f64>,
    },
    /// A mesh turned into a convex polyhedron or an exact triangle mesh.
    Mesh {
        /// The parry shape (a `ConvexPolyhedron` or a `TriMesh`).
        shape: SharedShape,
        /// Which kind of shape `shape` is.
        mode: MeshMode,
        /// Centre of a sphere enclosing every vertex, in the shape frame.
        bounding_center: Vector3<f64>,
        /// Radius of that sphere.
        bounding_radius: f64,
        /// Number of vertices of the collision shape (after hull computation).
        vertex_count: usize,
    },
}

impl std::fmt::Debug for ShapeGeometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Sphere { radius } => write!(f, "Sphere(r={radius})"),
            Self::Capsule {
                radius,
                half_length,
            } => write!(f, "Capsule(r={radius}, h={half_length})"),
            Self::Cylinder {
                radius,
                half_length,
            } => write!(f, "Cylinder(r={radius}, h={half_length})"),
            Self::Box { half_extents } => write!(f, "Box(half={:?})", half_extents.as_slice()),
            Self::Mesh {
                mode, vertex_count, ..
            } => write!(f, "Mesh({mode:?}, {vertex_count} vertices)"),
        }
    }
}

impl ShapeGeometry {
    /// A short name of the shape kind (`sphere`, `capsule`, `cylinder`, `box`, `convex-hull`,
    /// `trimesh`).
    pub fn kind_name(&self) -> &'static str {
        match self {
            Self::Sphere { .. } => "sphere",
            Self::Capsule { .. } => "capsule",
            Self::Cylinder { .. } => "cylinder",
            Self::Box { .. } => "box",
            Self::Mesh {
                mode: MeshMode::ConvexHull,
                ..
            } => "convex-hull",
            Self::Mesh {
                mode: MeshMode::TriMesh,
                ..
            } => "trimesh",
        }
    }

    /// A box containing the shape, in its frame: `(centre, half extents)` (a mesh's is the box
    /// around its bounding sphere).
    pub fn bounding_box(&self) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Self::Box { half_extents } => (Vector3::zeros(), *half_extents),
            Self::Sphere { radius } => (Vector3::zeros(), Vector3::repeat(*radius)),
            Self::Capsule {
                radius,
                half_length,
            } => (
                Vector3::zeros(),
                Vector3::new(*radius, *radius, half_length + radius),
            ),
            Self::Cylinder {
                radius,
                half_length,
            } => (
                Vector3::zeros(),
                Vector3::new(*radius, *radius, *half_length),
            ),
            Self::Mesh {
                bounding_center,
                bounding_radius,
                ..
            } => (*bounding_center, Vector3::repeat(*bounding_radius)),
        }
    }
}

/// One collision shape of a link: a geometry placed at an origin in the link frame.
#[derive(Debug, Clone)]
pub struct LinkShape {
    /// Pose of the shape frame in the link frame (`<collision><origin>`).
    pub origin: Isometry3<f64>,
    /// The shape itself.
    pub geometry: ShapeGeometry,
}
