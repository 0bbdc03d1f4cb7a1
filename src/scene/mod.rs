//! Scene descriptions (serde/TOML) and their builders: free scenes, the triaxial scene.
pub mod triaxial;
