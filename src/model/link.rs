//! A rigid link: mass properties and the collision shapes that may supply joint geometry.

use super::Pos;
use nalgebra::{Isometry3, Matrix3, Vector3};

#[derive(Debug, Clone)]
pub struct Link {
    pub name: String,
    /// Mass in kg; 0 for a link without `<inertial>` (a massless frame).
    pub mass: f64,
    /// Centre of mass in the link frame.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the link frame's axes (already rotated from the
    /// `<inertial><origin rpy>` frame).
    pub inertia: Matrix3<f64>,
    pub collisions: Vec<Collision>,
    /// Position of the `<link>` element.
    pub pos: Pos,
}

#[derive(Debug, Clone)]
pub struct Collision {
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    pub shape: CollisionShape,
    pub pos: Pos,
}

#[derive(Debug, Clone)]
pub enum CollisionShape {
    /// Axis along the shape's local z.
    Cylinder {
        radius: f64,
        length: f64,
    },
    Box {
        size: Vector3<f64>,
    },
    Sphere {
        radius: f64,
    },
    Capsule {
        radius: f64,
        length: f64,
    },
    /// A mesh file, not read unless a derived value needs it.
    Mesh {
        filename: String,
        scale: Vector3<f64>,
    },
}
