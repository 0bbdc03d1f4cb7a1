//! The DEM engine: particles, contacts, contact laws, bonds, walls, integration, timestep.
