//! Control on the master side: load-cell calibration, filtering and plausibility
//! ([`load_cell`]), the spool tension loop ([`tension_loop`]) and the safety supervisor
//! ([`supervisor`]), which shares no state with the loop; tension statistics against the
//! band ([`tension_stats`]) and nearest-rank percentiles ([`percentile`]); the pose from
//! the wheels' angles ([`odometry`]).
//!
//! May touch: nothing outside control (pure computation on numbers it is given).

pub mod load_cell;
pub mod odometry;
pub mod percentile;
pub mod supervisor;
pub mod tension_loop;
pub mod tension_stats;
