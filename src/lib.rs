pub use mesh_fire::*;
