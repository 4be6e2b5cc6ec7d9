//! Collision geometry: link shapes as loaded, their compiled `f32` form, and the narrow phase.

pub mod narrow;
pub mod placed;
pub mod primitives;
pub mod shape;

pub use shape::{LinkShape, MeshMode, ShapeGeometry};
