//! Occupancy grids (the simulator's ground-truth worlds) and ray casting on them. ROS-free:
//! nodes convert to and from `nav_msgs/OccupancyGrid`.

mod grid;
pub mod raycast;

pub use grid::{Cell, Grid, GridError};
pub use raycast::{
    cast_dda, cast_dda_cell, cast_dda_dir, cast_dda_dir_cell, fan_directions, squared_edt,
    vector_available, Kernel, RayBatch, RayCastError, RayCaster, RayCasterConfig,
};
