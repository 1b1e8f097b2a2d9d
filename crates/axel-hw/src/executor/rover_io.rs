//! [`RoverIo`]: what the executor needs of a rover — drive and steer commands, the tension
//! set-point, the pose, the measured tension, the supervisor's state, the anchor point its
//! tether pulls from, and one control step at a time. The simulated rover
//! ([`crate::sim::rover::SimRover`], in simulated time, its pose the plant's truth) and the
//! master on a real bus ([`crate::realtime::BusRover`], in wall-clock time, its pose from
//! wheel odometry) both implement it, so a plan is followed by the same code on both.
//!
//! Frame: the thesis frame (x up-slope, y across), metres, the heading α counted
//! from +x (0: the caster arm points up-slope), in whatever origin the rover keeps (the
//! executor works relative to where the rover stands when it starts).
//!
//! May touch: nothing (a trait and its plain types).

use crate::error::Result;

/// Where the rover stands: thesis frame (x up-slope, y across) \[m\], heading α \[rad\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Axle centre \[m\].
    pub p_in_slope_m: [f64; 2],
    /// Heading α (0: caster arm up-slope, counter-clockwise positive) \[rad\].
    pub heading_rad: f64,
}

/// Where the rover's tether stands against a waypoint's anchor, for the report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnchorReport {
    /// The anchor point the tether pulls from, thesis frame relative to a₀ \[m\].
    pub anchor_in_slope_m: [f64; 2],
    /// A wrap asked for whose point the tether's line has not yet swept over.
    pub wrap_pending: bool,
    /// An unwrap asked for that has not happened yet.
    pub unwrap_pending: bool,
    /// Whether the three are measured (a simulated plant's truth) or only the plan's word
    /// (a real rover does not sense where its tether wraps: it pulls from the anchor the
    /// plan names, nothing is known to be pending).
    pub measured: bool,
}

/// What the executor drives.
pub trait RoverIo {
    /// The rover's clock \[s\].
    fn now_s(&self) -> f64;

    /// The pose as the rover knows it.
    fn pose(&self) -> Pose;

    /// Half the wheel base \[m\] (differential steering: α̇ = −steer / w_b).
    fn half_wheel_base_m(&self) -> f64;

    /// The caster arm's length \[m\] (the tether leaves at its tip).
    fn caster_length_m(&self) -> f64;

    /// Commands the down-slope-positive speed `v` \[m/s\] and the half difference `steer`
    /// of the wheels' rim speeds (left `v + steer`, right `v − steer`) \[m/s\].
    fn set_drive(&mut self, v: f64, steer: f64);

    /// Sets the tension loop's set-point \[N\].
    fn set_setpoint(&mut self, tension_n: f64);

    /// Tells the master the tether's bearing from the arm (tip → anchor point, CCW from the
    /// heading) \[rad\], for the spool's feed-forward.
    fn set_tether_bearing(&mut self, bearing_rad: f64);

    /// The measured (filtered) tension \[N\].
    fn tension_n(&self) -> f64;

    /// Whether the supervisor has tripped.
    fn tripped(&self) -> bool;

    /// Whether every drive has acknowledged the quick stop.
    fn all_stopped(&self) -> bool;

    /// Runs one control step; returns its length \[s\].
    fn step(&mut self) -> Result<f64>;

    /// The anchor point the tether pulls from now, in the pose's frame \[m\], if known.
    fn anchor_in_slope(&self) -> Option<[f64; 2]>;

    /// Asks for what a waypoint's anchor `want` (`None`: a₀; thesis frame relative to a₀)
    /// needs, `turn_ccw` the side its tether turns (if known), `before` the plan's anchors
    /// its tether wraps before `want` (a₀'s side first, [`crate::executor::Waypoint`]'s
    /// `anchors_before`); `start`: where the rover stood when following began (pose frame).
    fn expect_anchor(
        &mut self,
        want: Option<[f64; 2]>,
        turn_ccw: Option<bool>,
        before: &[crate::executor::ChainAnchor],
        start: [f64; 2],
    ) -> Result<()>;

    /// How the tether stands against the waypoint's anchor `want` (as
    /// [`RoverIo::expect_anchor`]).
    fn anchor_report(&self, want: Option<[f64; 2]>) -> AnchorReport;
}
