//! A rigid link: mass properties and the collision shapes that may supply joint geometry.

use super::Pos;
use nalgebra::{Isometry3, Matrix3, Vector3};

/// A rigid body from a URDF `<link>`. Its frame is the frame of the tree joint that carries it.
#[derive(Debug, Clone)]
pub struct Link {
    /// The URDF name.
    pub name: String,
    /// Mass in kg; 0 for a link without `<inertial>` (a massless frame).
    pub mass: f64,
    /// Centre of mass in the link frame.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the link frame's axes (already rotated from the
    /// `<inertial><origin rpy>` frame).
    pub inertia: Matrix3<f64>,
    /// The `<collision>` shapes, which may give a joint's pin radius or reaction arm
    /// (contract §1.1).
    pub collisions: Vec<Collision>,
    /// Position of the `<link>` element.
    pub pos: Pos,
}

/// A URDF `<collision>` element of a link.
#[derive(Debug, Clone)]
pub struct Collision {
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    /// The geometric shape.
    pub shape: CollisionShape,
    /// Position of the `<collision>` element.
    pub pos: Pos,
}

/// The shape of a `<collision>` element; lengths in m, in the shape's frame.
#[derive(Debug, Clone)]
pub enum CollisionShape {
    /// Axis along the shape's local z.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length along the local z axis, m.
        length: f64,
    },
    /// A box centred on the shape's origin.
    Box {
        /// Full side lengths along the local x, y, z, m.
        size: Vector3<f64>,
    },
    /// A sphere centred on the shape's origin.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A cylinder with hemispherical caps, axis along the shape's local z.
    Capsule {
        /// Radius, m.
        radius: f64,
        /// Length of the cylindrical part, m.
        length: f64,
    },
    /// A mesh file, not read unless a derived value needs it.
    Mesh {
        /// The file name as written (may be a `package://` URI).
        filename: String,
        /// Scale factors along the local x, y, z.
        scale: Vector3<f64>,
    },
}
