//! Collision geometry: link shapes as loaded, their compiled `f32` form, and the narrow phase.

pub(crate) mod axis;
pub mod hull;
pub(crate) mod narrow;
pub(crate) mod placed;
pub(crate) mod primitives;
pub mod shape;

pub use shape::{LinkShape, MeshMode, ShapeGeometry};
