//! friction
