//! Mesh files (STL, OBJ, COLLADA through mesh-loader) turned into parry collision shapes.

use std::path::Path;

use nalgebra::Vector3;
use parry3d::math::Vector;
use parry3d::shape::SharedShape;

use crate::error::{Result, RobotError};
use crate::geometry::{MeshMode, ShapeGeometry};

/// Loads the mesh at `path`, scales it and builds its collision shape.
pub fn load_mesh_geometry(
    path: &Path,
    scale: [f64; 3],
    mode: MeshMode,
    link: &str,
) -> Result<ShapeGeometry> {
    let err = |source: Box<dyn std::error::Error + Send + Sync>| RobotError::MeshLoad {
        link: link.to_string(),
        path: path.to_path_buf(),
        source,
    };
    let said = |reason: String| err(reason.into());
    if scale.iter().any(|s| !s.is_finite() || *s == 0.0) {
        return Err(said(format!("scale {scale:?} must be finite and non-zero")));
    }
    let scene = mesh_loader::Loader::default()
        .load_with_reader(path, |p| {
            crate::limits::read_bounded(p, crate::limits::MAX_MESH_BYTES)
        })
        .map_err(|e| err(Box::new(e)))?;
    let mut vertices: Vec<Vector> = Vec::new();
    let mut indices: Vec<[u32; 3]> = Vec::new();
    for mesh in &scene.meshes {
        let offset = u32::try_from(vertices.len()).map_err(|_| said("too many vertices".into()))?;
        for v in &mesh.vertices {
            let p = [
                v[0] as f64 * scale[0],
                v[1] as f64 * scale[1],
                v[2] as f64 * scale[2],
            ];
            if p.iter().any(|c| !c.is_finite()) {
                return Err(err("a vertex is not a finite number".into()));
            }
            if !p.iter().all(|c| crate::limits::within_extent(*c)) {
                return Err(said(format!(
                    "a vertex lies {:.3e} m from the link origin (scaled), beyond the limit of {} m",
                    p.iter().fold(0.0f64, |m, c| m.max(c.abs())),
                    crate::limits::MAX_EXTENT
                )));
            }
            vertices.push(Vector::new(p[0] as f32, p[1] as f32, p[2] as f32));
        }
        for f in &mesh.faces {
            if f.iter().any(|&i| i as usize >= mesh.vertices.len()) {
                return Err(err("a face refers to a vertex that does not exist".into()));
            }
            indices.push([f[0] + offset, f[1] + offset, f[2] + offset]);
        }
    }
    if vertices.len() < 4 {
        return Err(said(format!(
            "the mesh has {} vertices; a collision mesh needs at least 4",
            vertices.len()
        )));
    }
    let (min, max) = vertices.iter().fold(
        (
            Vector::splat(f32::INFINITY),
            Vector::splat(f32::NEG_INFINITY),
        ),
        |(lo, hi), v| (lo.min(*v), hi.max(*v)),
    );
    let centre = (min + max) * 0.5;
    let radius = vertices
        .iter()
        .map(|v| (*v - centre).length())
        .fold(0.0f32, f32::max);
    let (shape, vertex_count) = match mode {
        MeshMode::ConvexHull => {
            let shape = SharedShape::convex_hull(&vertices).ok_or_else(|| {
                err("the convex hull is degenerate (a flat or empty mesh)".into())
            })?;
            let n = shape
                .as_convex_polyhedron()
                .map(|c| c.points().len())
                .unwrap_or(vertices.len());
            (shape, n)
        }
        MeshMode::TriMesh => {
            if indices.is_empty() {
                return Err(err("the mesh has no triangles".into()));
            }
            let n = vertices.len();
            let shape = SharedShape::trimesh(vertices, indices)
                .map_err(|e| said(format!("invalid triangle mesh: {e}")))?;
            (shape, n)
        }
    };
    Ok(ShapeGeometry::Mesh {
        shape,
        mode,
        bounding_center: Vector3::new(centre.x as f64, centre.y as f64, centre.z as f64),
        // a little slack so that f32 rounding never puts a vertex outside
        bounding_radius: radius as f64 * (1.0 + 1e-5) + 1e-6,
        vertex_count,
    })
}

impl ShapeGeometry {
    /// Loads a mesh file (STL, OBJ, COLLADA) as a collision shape outside any URDF (a scene's
    /// static or moving obstacle), its vertices scaled by `scale`: a convex hull or an exact
    /// triangle mesh as `mode` says.
    pub fn load_mesh(path: impl AsRef<Path>, scale: [f64; 3], mode: MeshMode) -> Result<Self> {
        let path = path.as_ref();
        if !path.is_file() {
            return Err(RobotError::io(
                path,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no such mesh file"),
            ));
        }
        load_mesh_geometry(path, scale, mode, "").map_err(|e| match e {
            RobotError::MeshLoad { path, source, .. } => RobotError::spec(
                format!("mesh {}", path.display()),
                format!("cannot load it: {source}"),
            ),
            other => other,
        })
    }
}
