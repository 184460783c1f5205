//! The bridge between chimes and the `chimes-renderer` crate: the scene TOML, DEM and mesh loaders, the
//! material library resampled to the sensor bands, and the atmosphere turned into the renderer's per-band
//! arrays (paper sections 3.1, 4.1, 5).
pub mod atmosphere;
pub mod config;
pub mod grid;
pub mod kmeans;
pub mod materials;
pub mod meshes;
pub mod setup;
pub mod sky;
pub mod source;

pub use config::SceneConfig;
pub use setup::{PreparedScene, prepare};
