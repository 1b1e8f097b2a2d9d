//! The plant behind the simulated bus: axel-dyn's [`Simulator`] of Axel 2 on a slope,
//! tethered to an anchor, stepped at 1 ms with each drive's own torque and the spool drive's
//! reel-rate command (axel-dyn's torque-limited rate servo: above `torque_max / r_drum` of
//! tension the drum slips and pays out).
//!
//! The model is axel-dyn's whole multiple-model system (thesis §4.2, Eq. 4.20): the rover is
//! a body on the slope plane with position `(x, y)` (thesis frame: x up-slope, y across, z
//! into the slope), heading α, body pitch β, the two wheel angles and the caster arm. Each
//! wheel drive's torque goes to its own wheel ([`Simulator::set_wheel_modes`]), so unequal
//! torques steer (differential steering). What that model assumes, in its own docs
//! (`simulator.rs`): the wheels roll without slipping while the friction cones allow (the
//! no-slip one-forms of Eq. 4.32: two longitudinal, one lateral), and slip by the power
//! dissipation principle (Coulomb friction `μ nᵢ` per wheel, lateral included) when they
//! do not; gravity's in-plane part `m g sin θ_s` acts down-slope (−x); the caster tip drags
//! on the ground with Coulomb friction; the tether is a unilateral spring–damper from the
//! caster tip along the unit vector to its anchor point. Straight down the fall line with
//! equal torques, that is the sagittal model the plant was before (same physics, same state).
//!
//! The anchor point is a₀ until the tether wraps an intermediate anchor (the plan's,
//! [`Plant::wrap_when_swept`]): when the free segment's line sweeps over the point, the
//! tether from the previous anchor point to it lies still on the ground with the strain it
//! had (no friction on it: no capstan effect), and the free segment beyond pulls the rover.
//! The tether is stiff (`EA / l`: a millimetre of length is hundreds of newtons), so a wrap
//! is taken where the line meets the point, not where the plan says the rover is; told the
//! side the tether turns to there (a plan's anchors carry their obstacle's side), a line
//! that already passes through that side of the point wraps at once. Several points may be
//! asked for as one chain ([`Plant::wrap_chain_when_reached`]: a plan's tether wrapping two
//! close corners where no waypoint lies between them): each is pending once the one before it
//! is wrapped, its side judged against the free segment from that wrap. The wraps
//! stack up (a₀, a₁, …), and the last one unwraps by itself when the tether straightens
//! there: when the arm's tip crosses the line from the previous anchor point through the
//! wrap, to the side opposite its turn, beyond the wrap (the ascent retracing the descent,
//! or a corner the tether only touches on the way) — then the lying tether and the free
//! segment are one free segment from the previous anchor point again, their unstretched
//! lengths added (the tension then follows from the new segment's one strain). A corner
//! left that way is still there: with nothing else asked, it is pending again and wraps
//! where the line sweeps back over it to its obstacle's side. An
//! anchor-slip fault is what the anchor rover reports on the bus, not a moved anchor.
//!
//! May touch: axel-dyn.

use axel_dyn::{MotorMode, Rover, Scenario, Simulator, SpoolDrive, TetherSpool};

use crate::error::Result;
pub use crate::executor::plan_input::PlantSetup;

/// Indices into q (Eq. 4.20).
const IX: usize = 0;
const IY: usize = 1;
const IALPHA: usize = 2;
const IBETA: usize = 3;
const IPHI1: usize = 4;
const IPHI2: usize = 5;
const ITHETA_C: usize = 6;

/// A wrap point this close to the tether's line is on it \[m\] (a micrometre: well below
/// what would change the tension, `EA · 1 µm² / l²`).
pub const ON_LINE_M: f64 = 1e-6;

/// What the plant gives the drives and sensors after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOutput {
    /// Tether tension \[N\].
    pub tension: f64,
    /// Wheel angles and rates \[rad, rad/s\].
    pub wheels: [(f64, f64); 2],
    /// Caster joint angle and rate \[rad, rad/s\].
    pub caster: (f64, f64),
    /// Reeled-out length \[m\] (from a₀, wraps included) and its rate \[m/s\].
    pub spool: (f64, f64),
    /// Rover (axle centre) position up the slope, thesis frame \[m\].
    pub x: f64,
    /// Rover (axle centre) position across the slope, thesis frame \[m\].
    pub y: f64,
    /// Heading α \[rad\]: the caster arm points along `(cos α, sin α)` in the slope plane
    /// (α = 0 up-slope); positive wheel rates roll the rover the other way (backwards).
    pub heading: f64,
    /// Body pitch β \[rad\].
    pub beta: f64,
}

impl PlantOutput {
    /// The rover's position in the slope plane, thesis frame (x up-slope, y across) \[m\].
    pub fn p_in_slope(&self) -> [f64; 2] {
        [self.x, self.y]
    }
}

/// A wrap the tether holds: where it turns, the anchor point before it, the unstretched
/// tether lying between the two, and the sense of the turn.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Wrap {
    /// The wrap point (thesis frame; z where the tether's line met it).
    point: [f64; 3],
    /// The anchor point before it (a₀ or the previous wrap).
    prev: [f64; 3],
    /// Unstretched tether lying from `prev` to `point` \[m\].
    lying_m: f64,
    /// Sense of the turn at `point` in the slope plane: the sign of (point − prev) × (tip −
    /// point), +1 counter-clockwise; 0 while the tip is still on the line (not yet known).
    turn: f64,
}

impl Wrap {
    /// A wrap at `point` after `prev`, its lying tether holding their distance at `strain`
    /// (`/ (1 + ε)`), its turn not yet known.
    fn new(point: [f64; 3], prev: [f64; 3], strain: f64) -> Self {
        Self {
            point,
            prev,
            lying_m: dist3(point, prev) / (1.0 + strain),
            turn: 0.0,
        }
    }
}

/// The distance between two points \[m\].
fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

/// The tethered rover.
#[derive(Debug, Clone)]
pub struct Plant {
    rover: Rover,
    sim: Simulator,
    out: PlantOutput,
    drum_radius: f64,
    /// Tether lying from a₀ to the current anchor point over the wraps \[m\] (the sum of
    /// `wraps`' lying lengths).
    wrapped_m: f64,
    /// The wraps the tether holds, a₀'s side first (the last is the current anchor point).
    wraps: Vec<Wrap>,
    /// The first anchor a₀ (thesis frame).
    anchor0: Option<[f64; 3]>,
    /// A wrap point waiting for the tether's line to sweep over it, the side of the
    /// line it was on when set ([`Plant::side_of_tether`]), and the sense the tether turns
    /// round it once wrapped, where told (+1 counter-clockwise, −1 clockwise; 0 unknown).
    pending_wrap: Option<([f64; 2], f64, f64)>,
    /// The wrap points asked for after the pending one, in the order the tether takes them,
    /// each with its turn where told ([`Plant::wrap_chain_when_reached`]).
    queued_wraps: Vec<([f64; 2], Option<bool>)>,
    /// The pending wrap is a corner the tether left ([`Plant::check_unwrap`]): it wraps again
    /// only once the line has crossed it to the obstacle's side by more than [`ON_LINE_M`]
    /// (not on the line itself, where the tether just left it: no flapping).
    pending_rewrap: bool,
}

impl Plant {
    /// Axel 2 (`Rover::axel2`) on `slope` \[rad\] hanging on `tether_length` \[m\].
    pub fn axel2(slope: f64, tether_length: f64, dt: f64) -> Result<Self> {
        let rover = Rover::axel2();
        let scenario = Scenario::tethered_slope(&rover, slope, tether_length);
        Self::new(rover, &scenario, dt)
    }

    /// The rover of `setup` at the origin of its plane, heading (arm) towards its most
    /// immediate anchor, the tether taut (its free length the distance from the arm's tip to
    /// that anchor; the part from a₀ to it, if any, lying on the ground over the anchors
    /// before it, `wrapped_before_in_slope_m`), the caster held
    /// and the wheels damped as in `Scenario::tethered_slope` (settle it before use).
    pub fn hanging(setup: &PlantSetup, dt: f64) -> Result<Self> {
        let rover = setup.rover.clone();
        let z = -rover.wheel_radius;
        let a0 = setup.anchor0_in_slope_m;
        let pull = setup.immediate_in_slope_m.unwrap_or(a0);
        if !a0
            .iter()
            .chain(&pull)
            .chain(setup.wrapped_before_in_slope_m.iter().flatten())
            .all(|v| v.is_finite())
            || pull[0].hypot(pull[1]) < 1e-3
        {
            return Err(crate::HwError::InvalidParameter {
                name: "plant setup",
                value: format!("{setup:?}"),
                reason: "finite anchors, the immediate one at least 1 mm from the rover",
            });
        }
        let mut scenario = Scenario::tethered_slope(&rover, setup.slope, 1.0);
        scenario.q0[IALPHA] = pull[1].atan2(pull[0]);
        scenario.anchor_in_slope = Some([pull[0], pull[1], z]);
        // The free length: from the tip (where the simulator puts it at q0) to the anchor.
        let probe = Simulator::new(&rover, &scenario, dt)?;
        let tip = probe.caster_tip(&probe.state().q);
        scenario.tether_length = dist3([pull[0], pull[1], z], [tip[0], tip[1], tip[2]]);
        let mut plant = Self::new(rover, &scenario, dt)?;
        plant.anchor0 = Some([a0[0], a0[1], z]);
        if setup.immediate_in_slope_m.is_some() {
            // Laid unstrained from a₀ over the anchors before the immediate one to it:
            // settling gives it the tension's strain (strain_lying).
            let mut prev = [a0[0], a0[1], z];
            for p in setup.wrapped_before_in_slope_m.iter().chain([&pull]) {
                let point = [p[0], p[1], z];
                plant.push_wrap(Wrap::new(point, prev, 0.0));
                prev = point;
            }
        }
        plant.fill(0.0);
        Ok(plant)
    }

    /// A plant from a rover (with a motorised spool) and a tethered scenario.
    pub fn new(rover: Rover, scenario: &Scenario, dt: f64) -> Result<Self> {
        let sim = Simulator::new(&rover, scenario, dt)?;
        let TetherSpool::Motorized { drum_radius, .. } = rover.spool else {
            return Err(crate::HwError::InvalidParameter {
                name: "rover.spool",
                value: "body_winch".into(),
                reason: "the hardware plant needs a motorised spool (Axel 2)",
            });
        };
        let mut p = Self {
            rover,
            sim,
            out: PlantOutput {
                tension: 0.0,
                wheels: [(0.0, 0.0); 2],
                caster: (0.0, 0.0),
                spool: (0.0, 0.0),
                x: 0.0,
                y: 0.0,
                heading: 0.0,
                beta: 0.0,
            },
            drum_radius,
            wrapped_m: 0.0,
            wraps: Vec::new(),
            anchor0: scenario.anchor_in_slope,
            pending_wrap: None,
            pending_rewrap: false,
            queued_wraps: Vec::new(),
        };
        p.fill(0.0);
        Ok(p)
    }

    fn fill(&mut self, tension: f64) {
        let s = *self.sim.state();
        let (q, qd) = (&s.q, &s.qd);
        self.out = PlantOutput {
            tension,
            wheels: [(q[IPHI1], qd[IPHI1]), (q[IPHI2], qd[IPHI2])],
            caster: (q[ITHETA_C], qd[ITHETA_C]),
            spool: (s.tether_length + self.wrapped_m, s.reel_speed),
            x: q[IX],
            y: q[IY],
            heading: q[IALPHA],
            beta: q[IBETA],
        };
    }

    /// The drum radius \[m\].
    pub fn drum_radius(&self) -> f64 {
        self.drum_radius
    }

    /// The rover model.
    pub fn rover(&self) -> &Rover {
        &self.rover
    }

    /// The latest output.
    pub fn output(&self) -> PlantOutput {
        self.out
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Settles the rover on its tether with the scenario's holds (before the bus starts),
    /// for `seconds`; the tether lying over wraps then carries the settled tension too.
    pub fn settle(&mut self, seconds: f64) -> Result<()> {
        let mut tension = 0.0;
        for _ in 0..(seconds / self.sim.dt()).round() as usize {
            tension = self.sim.step().tension;
        }
        self.fill(tension);
        self.strain_lying(tension);
        Ok(())
    }

    /// Gives the tether lying over the wraps the strain of `tension` (laid taut over
    /// frictionless wraps, the tension is one along the whole tether): each wrap's lying
    /// part holds its length / (1 + T / EA) of tether. For a set-up ([`Plant::hanging`]),
    /// which lays it unstrained before the tension is known.
    fn strain_lying(&mut self, tension: f64) {
        let strain = tension / self.rover.tether_axial_rigidity;
        for w in &mut self.wraps {
            *w = Wrap {
                turn: w.turn,
                ..Wrap::new(w.point, w.prev, strain)
            };
        }
        self.wrapped_m = self.wraps.iter().map(|w| w.lying_m).sum();
        self.fill(tension);
    }

    /// Settles as [`Plant::settle`], a second at a time, until the tension moves by less
    /// than `1e-4` of itself in a second, for at most `max_seconds`; returns the seconds
    /// taken. (Under lunar gravity the wheels' damping, sized for Earth, takes ≈ 4 s to
    /// settle Axel 2 to that; under Earth's ≈ 2 s.)
    pub fn settle_until_still(&mut self, max_seconds: f64) -> Result<f64> {
        let mut t = 0.0;
        let mut last = self.out.tension;
        while t < max_seconds {
            self.settle(1.0)?;
            t += 1.0;
            let now = self.out.tension;
            if t >= 2.0 && (now - last).abs() < 1e-4 * now.abs().max(1.0) {
                break;
            }
            last = now;
        }
        Ok(t)
    }

    /// The point the tether pulls from now (a₀ or the last wrap), thesis frame, if tethered.
    pub fn anchor_in_slope(&self) -> Option<[f64; 3]> {
        self.sim.anchor_in_slope()
    }

    /// The first anchor a₀ (thesis frame), if tethered.
    pub fn anchor0_in_slope(&self) -> Option<[f64; 3]> {
        self.anchor0
    }

    /// Where the tether leaves the rover: the caster arm's tip (Eq. 4.28), thesis frame (z
    /// into the slope) \[m\].
    pub fn arm_tip_in_slope(&self) -> [f64; 3] {
        let tip = self.sim.caster_tip(&self.sim.state().q);
        [tip[0], tip[1], tip[2]]
    }

    /// The wrap points the tether holds now, a₀'s side first (the last is the point it
    /// pulls from; empty when it pulls from a₀), thesis frame.
    pub fn wrap_points(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.wraps.iter().map(|w| w.point)
    }

    /// The tether will wrap an intermediate anchor at `point_in_slope` (thesis frame, x and
    /// y; an obstacle standing taller than the tether) once its free segment's straight
    /// line sweeps over it in the slope plane (checked after each step; at once if it lies
    /// on the line now): from then on the free segment starts there, at the height the line
    /// passed, and the tether from the previous anchor point to it lies still, keeping its
    /// strain (so the tension is continuous). Errors if untethered or not finite. A later
    /// call replaces a wrap still pending.
    pub fn wrap_when_swept(&mut self, point_in_slope: [f64; 2]) -> Result<()> {
        self.wrap_when_reached(point_in_slope, None)
    }

    /// As [`Plant::wrap_when_swept`], knowing which way the tether turns round the point
    /// once wrapped (`turn_ccw`: counter-clockwise in the thesis frame, x up-slope, y across;
    /// the side its obstacle's body lies on): a free segment whose line already passes the
    /// point on the side the turn bends to runs through the obstacle's body, so it wraps at
    /// once (where the point lies between the anchor point and the tip) instead of waiting
    /// for a sweep that will not come; and the wrap, once taken, turns that way (it unwraps
    /// only when the tip crosses to the other side: the body is on this one). (The plant's
    /// obstacle is its corner point only; a plan's tether that grazes an obstacle's edge is
    /// held by the body.)
    pub fn wrap_when_reached(
        &mut self,
        point_in_slope: [f64; 2],
        turn_ccw: Option<bool>,
    ) -> Result<()> {
        self.wrap_chain_when_reached(&[(point_in_slope, turn_ccw)])
    }

    /// As [`Plant::wrap_when_reached`] for each point of `chain` in turn (thesis frame, x
    /// and y, with its turn where told), a₀'s side first: the first is pending now; each
    /// later one once the one before it is wrapped, its side then judged against the free
    /// segment from that wrap (which is where the tether meets it). A plan's tether that
    /// wraps two close corners turns at both; asked for the second alone, the free segment
    /// from the current anchor point would run through the first one's obstacle. Errors,
    /// asking nothing, if untethered, `chain` is empty or a point is not finite. Replaces
    /// whatever was pending.
    pub fn wrap_chain_when_reached(&mut self, chain: &[([f64; 2], Option<bool>)]) -> Result<()> {
        if self.sim.anchor_in_slope().is_none()
            || chain.is_empty()
            || !chain.iter().all(|(p, _)| p.iter().all(|v| v.is_finite()))
        {
            return Err(crate::HwError::InvalidParameter {
                name: "wrap point",
                value: format!("{chain:?}"),
                reason: "a wrap needs a tethered plant and finite points",
            });
        }
        self.queued_wraps = chain[1..].to_vec();
        self.set_pending(chain[0].0, chain[0].1);
        self.check_wrap()
    }

    /// Makes `point_in_slope` the pending wrap, its side judged against the free segment now.
    fn set_pending(&mut self, point_in_slope: [f64; 2], turn_ccw: Option<bool>) {
        let side = self.side_of_tether(point_in_slope).0;
        // Wrapped, the point lies on the side opposite the turn of the line from the anchor
        // point to the tip (Wrap::turn); there already, it is held now (side 0: at once).
        let through_body = turn_ccw.is_some_and(|ccw| side * if ccw { 1.0 } else { -1.0 } < 0.0);
        let turn = turn_ccw.map_or(0.0, |ccw| if ccw { 1.0 } else { -1.0 });
        self.pending_wrap = Some((point_in_slope, if through_body { 0.0 } else { side }, turn));
        self.pending_rewrap = false;
    }

    /// Whether a wrap asked for is pending (not yet swept). A corner the tether left, kept to
    /// be taken again should the line sweep back over it ([`Plant::check_unwrap`]), is no
    /// wrap asked for.
    pub fn wrap_pending(&self) -> bool {
        self.pending_wrap.is_some() && !self.pending_rewrap
    }

    /// The point the pending wraps end at, if any (thesis frame): the last asked for (a
    /// chain's last point; the one pending now comes first, [`Plant::pending_wrap_points`]).
    pub fn pending_wrap_point(&self) -> Option<[f64; 2]> {
        self.pending_wrap_points().last()
    }

    /// The wrap points still to come, in order: the pending one, then those queued after it
    /// (thesis frame).
    pub fn pending_wrap_points(&self) -> impl Iterator<Item = [f64; 2]> + '_ {
        self.pending_wrap
            .iter()
            .map(|&(p, _, _)| p)
            .chain(self.queued_wraps.iter().map(|&(p, _)| p))
    }

    /// Drops the wraps pending, if any (the tether's line will not wrap them).
    pub fn cancel_wrap(&mut self) {
        self.pending_wrap = None;
        self.queued_wraps.clear();
        self.pending_rewrap = false;
    }

    /// Which side of the free segment's line (in the slope plane) `p` is on — its signed
    /// distance from the line anchor → tip \[m\], zero within [`ON_LINE_M`] — and where it
    /// lies along it (0 at the anchor point, 1 at the tip).
    fn side_of_tether(&self, p: [f64; 2]) -> (f64, f64) {
        let Some(a) = self.sim.anchor_in_slope() else {
            return (0.0, f64::NAN);
        };
        let tip = self.sim.caster_tip(&self.sim.state().q);
        let d = [tip[0] - a[0], tip[1] - a[1]];
        let e = [p[0] - a[0], p[1] - a[1]];
        let len = d[0].hypot(d[1]).max(1e-12);
        let along = (d[0] * e[0] + d[1] * e[1]) / (len * len);
        let side = (d[0] * e[1] - d[1] * e[0]) / len;
        (if side.abs() <= ON_LINE_M { 0.0 } else { side }, along)
    }

    /// Wraps the pending point if the line swept over it since it was set, then the next
    /// of a chain (pending from there, and wrapped at once where it already is).
    fn check_wrap(&mut self) -> Result<()> {
        while self.wrap_swept()? {
            if self.queued_wraps.is_empty() {
                break;
            }
            let (p, turn_ccw) = self.queued_wraps.remove(0);
            self.set_pending(p, turn_ccw);
        }
        Ok(())
    }

    /// Wraps the pending point if the line swept over it since it was set; whether it did.
    fn wrap_swept(&mut self) -> Result<bool> {
        let Some((p, side0, turn)) = self.pending_wrap else {
            return Ok(false);
        };
        let (side, along) = self.side_of_tether(p);
        let between = along > 0.0 && along < 1.0;
        // Wrapped, the point lies on the side opposite the turn (`set_pending`).
        let swept = if self.pending_rewrap {
            side * turn < 0.0
        } else {
            side == 0.0 || side.signum() != side0.signum() || side0 == 0.0
        };
        if !(between && swept) {
            return Ok(false);
        }
        let Some(prev) = self.sim.anchor_in_slope() else {
            return Ok(false);
        };
        // The tether meets the obstacle at the height its line passes there (the arm's tip
        // need not be at the anchor's height), so the wrap adds no length.
        let tip = self.sim.caster_tip(&self.sim.state().q);
        let point = [p[0], p[1], prev[2] + along * (tip[2] - prev[2])];
        // The lying part keeps its strain ε = T / EA: it holds lie / (1 + ε) of tether.
        // The sense of the turn: the obstacle's side where told (the tether bends round
        // its body), else from where the tip goes off the line (settle_turn). Taken from the
        // tip alone, a wrap swept with the tip on the line got the sense of the tip's first
        // micrometre off it: the arm's jitter gave the wrong one at a corner the tether
        // only grazes (2.8° on the 20° mission's block), and the rover moving on to the
        // real side then read as the tether straightening — an unwrap, the free line
        // through the obstacle's body, and the plan's next ask for the corner a wrap at
        // once with 6 mm of excess tether (≈ 130 N).
        let wrap = Wrap {
            turn,
            ..Wrap::new(
                point,
                prev,
                self.out.tension / self.rover.tether_axial_rigidity,
            )
        };
        let free = self.sim.unreeled(self.sim.state()) - wrap.lying_m;
        self.sim.set_anchor(point, free)?;
        self.push_wrap(wrap);
        self.pending_wrap = None;
        self.pending_rewrap = false;
        Ok(true)
    }

    /// Adds `wrap` to the wraps held (its lying tether counted out) and takes its turn when
    /// the tip is off its line.
    fn push_wrap(&mut self, wrap: Wrap) {
        self.wrapped_m += wrap.lying_m;
        self.wraps.push(wrap);
        self.settle_turn();
    }

    /// The arm tip's signed distance from the line through the last wrap's previous anchor
    /// point and the wrap (positive to the left, counter-clockwise) \[m\], and whether the
    /// tip lies beyond the wrap along it (the tether turns by less than 90° there).
    fn tip_off_wrap_line(&self, w: &Wrap) -> (f64, bool) {
        let tip = self.sim.caster_tip(&self.sim.state().q);
        let d = [w.point[0] - w.prev[0], w.point[1] - w.prev[1]];
        let e = [tip[0] - w.point[0], tip[1] - w.point[1]];
        let len = d[0].hypot(d[1]).max(1e-12);
        (
            (d[0] * e[1] - d[1] * e[0]) / len,
            d[0] * e[0] + d[1] * e[1] > 0.0,
        )
    }

    /// Takes the last wrap's turn from where the tip is, once it is off the line by more
    /// than [`ON_LINE_M`].
    fn settle_turn(&mut self) {
        if let Some(w) = self.wraps.last().copied()
            && w.turn == 0.0
        {
            let (off, _) = self.tip_off_wrap_line(&w);
            if off.abs() > ON_LINE_M
                && let Some(last) = self.wraps.last_mut()
            {
                last.turn = off.signum();
            }
        }
    }

    /// Unwraps the last wrap while the tether has straightened there: the tip has crossed
    /// the line from the previous anchor point through the wrap, beyond the wrap, to the side
    /// opposite the turn by more than [`ON_LINE_M`]. The lying tether joins the free
    /// segment (unstretched lengths added), which pulls from the previous anchor point.
    ///
    /// The corners it leaves stay where they are: with nothing else pending they are pending
    /// again (a₀'s side first, each with its turn), so a tether swinging back over one wraps
    /// it where its line sweeps it — as the first wrap did, with no excess tether — instead of
    /// at the plan's next ask, which comes at the next waypoint, after the sweep, with the
    /// line already through the obstacle's body (a wrap at once round a point off the line:
    /// on 30° the rover running down the a₀–corner line unwrapped and re-wrapped that way
    /// with about 1 m of free tether, and the excess took the tension to 1.4 kN).
    fn check_unwrap(&mut self) -> Result<()> {
        self.settle_turn();
        let mut left: Vec<([f64; 2], Option<bool>)> = Vec::new();
        while let Some(w) = self.wraps.last().copied() {
            let (off, beyond) = self.tip_off_wrap_line(&w);
            if w.turn == 0.0 || !beyond || off * w.turn >= -ON_LINE_M {
                break;
            }
            let free = self.sim.unreeled(self.sim.state()) + w.lying_m;
            self.sim.set_anchor(w.prev, free)?;
            self.wrapped_m -= w.lying_m;
            self.wraps.pop();
            left.push(([w.point[0], w.point[1]], Some(w.turn > 0.0)));
            self.settle_turn();
        }
        if !left.is_empty() && self.pending_wrap.is_none() && self.queued_wraps.is_empty() {
            left.reverse();
            self.queued_wraps = left[1..].to_vec();
            self.set_pending(left[0].0, left[0].1);
            self.pending_rewrap = true;
        }
        Ok(())
    }

    /// One step with each wheel's torque (left, right), the caster torque \[N·m\] and the
    /// reel-rate command \[m/s\] (positive pays out).
    pub fn step(
        &mut self,
        wheel_torques: [f64; 2],
        caster_torque: f64,
        reel_rate: f64,
    ) -> Result<PlantOutput> {
        let [left, right] = wheel_torques.map(|torque| MotorMode::Torque { torque });
        self.sim.set_wheel_modes(left, right)?;
        self.sim.set_caster(MotorMode::Torque {
            torque: caster_torque,
        })?;
        self.sim.set_spool(SpoolDrive::Rate { rate: reel_rate })?;
        // The tension at the step's start (the sensor's sample lags the state by one step).
        let tension = self.sim.step().tension;
        self.fill(tension);
        self.check_unwrap()?;
        self.check_wrap()?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use axel_dyn::{MotorMode, Rover, Scenario, SpoolDrive, simulate};

    use super::*;

    #[test]
    fn a_wrap_on_the_tethers_line_keeps_the_tension_and_the_tether_out() {
        // Hanging at rest, the tether wraps a point on its line halfway to a₀: the free
        // segment is shorter (stiffer, EA / l) but its strain is the whole tether's, so the
        // tension is unchanged (T = EA ε), and so is the tether out (lying + free).
        let mut plant = Plant::axel2(30f64.to_radians(), 3.0, 1e-3).unwrap();
        plant.settle(2.0).unwrap();
        let before = plant.output();
        let mut unwrapped = plant.clone();
        let a0 = plant.anchor_in_slope().unwrap();
        let tip = plant.sim.caster_tip(&plant.sim.state().q);
        let mid = [0.5 * (a0[0] + tip[0]), 0.5 * (a0[1] + tip[1])];
        plant.wrap_when_swept(mid).unwrap();
        assert!(!plant.wrap_pending(), "a point on the line wraps at once");
        assert_eq!(plant.anchor_in_slope().unwrap()[..2], mid);
        assert!((plant.output().spool.0 - before.spool.0).abs() < 1e-12);
        // The next step's tension (evaluated at its start, right after the wrap) is the
        // unwrapped twin's, to the strain's one-step lag: the strain is the last step's
        // tension over EA, and the settled rover's tension moves by far less than 1e-6 of
        // itself a step (checked on the twin).
        let after = plant.step([0.0; 2], 0.0, 0.0).unwrap();
        let twin = unwrapped.step([0.0; 2], 0.0, 0.0).unwrap();
        assert!((twin.tension - before.tension).abs() < 1e-6 * twin.tension);
        assert!(
            (after.tension - twin.tension).abs() < 1e-6 * twin.tension,
            "{} N wrapped vs {} N",
            after.tension,
            twin.tension
        );
        // A point off the line waits until the line sweeps over it.
        let mut plant = Plant::axel2(30f64.to_radians(), 3.0, 1e-3).unwrap();
        plant.settle(2.0).unwrap();
        plant.wrap_when_swept([mid[0], mid[1] + 0.05]).unwrap();
        assert!(plant.wrap_pending());
        assert!(plant.wrap_when_swept([f64::NAN, 0.0]).is_err());
    }

    #[test]
    fn a_wrap_told_its_side_turns_that_way_from_the_start() {
        // Hanging at rest, a point on the tether's line wraps at once, with the tip still on
        // the line: the turn's sense cannot be read off the tip (it waits for the tip to go
        // off by 1 µm) unless the plan says which side the obstacle's body is on. Told, the
        // wrap takes that sense at once, so the tip's first micrometre off the line (the
        // arm's jitter, either way) cannot give it the other one; not told, it waits.
        let mid_of = |plant: &Plant| {
            let a0 = plant.anchor_in_slope().unwrap();
            let tip = plant.arm_tip_in_slope();
            [0.5 * (a0[0] + tip[0]), 0.5 * (a0[1] + tip[1])]
        };
        for (told, want) in [(Some(true), 1.0), (Some(false), -1.0), (None, 0.0)] {
            let mut plant = Plant::axel2(30f64.to_radians(), 3.0, 1e-3).unwrap();
            plant.settle(2.0).unwrap();
            let mid = mid_of(&plant);
            plant.wrap_when_reached(mid, told).unwrap();
            assert_eq!(plant.wraps.len(), 1, "on the line: wrapped at once");
            assert_eq!(plant.wraps[0].turn, want, "told {told:?}");
        }
    }

    #[test]
    fn a_chain_of_wraps_is_taken_in_its_order() {
        // Hanging at rest, the tether straight from a₀ to the arm's tip: a chain of two
        // points on its line, a third and two thirds of the way down, wraps the first at
        // once and then the second, judged against the free segment from the first (on it
        // too): two wraps, in the chain's order, the tether out unchanged. A chain whose
        // second point lies 5 cm off the line wraps the first and leaves the second pending;
        // one whose first lies off it leaves both pending, in order. Bad chains are refused
        // and leave what was pending.
        let fresh = || {
            let mut plant = Plant::axel2(30f64.to_radians(), 3.0, 1e-3).unwrap();
            plant.settle(2.0).unwrap();
            plant
        };
        let mut plant = fresh();
        let a0 = plant.anchor_in_slope().unwrap();
        let tip = plant.arm_tip_in_slope();
        let at = |t: f64| [a0[0] + t * (tip[0] - a0[0]), a0[1] + t * (tip[1] - a0[1])];
        let off = |p: [f64; 2]| [p[0], p[1] + 0.05];
        let xy = |plant: &Plant| -> Vec<[f64; 2]> {
            plant.wrap_points().map(|p| [p[0], p[1]]).collect()
        };
        let out0 = plant.output().spool.0;
        let (p1, p2) = (at(1.0 / 3.0), at(2.0 / 3.0));
        plant
            .wrap_chain_when_reached(&[(p1, Some(true)), (p2, Some(true))])
            .unwrap();
        assert_eq!(xy(&plant), [p1, p2]);
        assert!(!plant.wrap_pending());
        assert!((plant.output().spool.0 - out0).abs() < 1e-12);
        assert_eq!(plant.anchor_in_slope().unwrap()[..2], p2);

        let mut plant = fresh();
        plant
            .wrap_chain_when_reached(&[(p1, None), (off(p2), None)])
            .unwrap();
        assert_eq!(xy(&plant), [p1]);
        assert_eq!(plant.pending_wrap_points().collect::<Vec<_>>(), [off(p2)]);

        let mut plant = fresh();
        plant
            .wrap_chain_when_reached(&[(off(p1), None), (p2, None)])
            .unwrap();
        assert!(xy(&plant).is_empty());
        assert_eq!(
            plant.pending_wrap_points().collect::<Vec<_>>(),
            [off(p1), p2]
        );
        assert_eq!(plant.pending_wrap_point(), Some(p2));
        assert!(plant.wrap_chain_when_reached(&[]).is_err());
        assert!(
            plant
                .wrap_chain_when_reached(&[(p1, None), ([f64::NAN, 0.0], None)])
                .is_err()
        );
        assert!(xy(&plant).is_empty(), "nothing wrapped by a refused chain");
        assert_eq!(
            plant.pending_wrap_points().collect::<Vec<_>>(),
            [off(p1), p2]
        );
        plant.cancel_wrap();
        assert!(!plant.wrap_pending() && plant.pending_wrap_point().is_none());
    }

    #[test]
    fn a_plant_set_up_past_two_close_corners_holds_both() {
        // The retreat test's block (tests/cli_hw_mission.rs) planned round its right side:
        // the tether turns at two corners of its tether hole. Set up at the first descent
        // waypoint whose immediate anchor is the second, the plant's tether lies from a₀ over
        // the first to the second (not from a₀ straight to the second, through the first
        // one's cell), each where the plan has it on the plane.
        let t = 20f64.to_radians().tan();
        let dem = axel_terrain::Dem::from_fn(70, 50, 1.0, 1.0, |x, y| {
            let on_block = (20.0..=50.0).contains(&x) && (20.0..=25.0).contains(&y);
            -y * t + if on_block { 2.0 } else { 0.0 }
        })
        .unwrap();
        let params = axel_plan::PlanParams::default();
        let planner = axel_plan::Planner::new(&dem, params.clone()).unwrap();
        let plan = planner.plan([35.0, 3.0], [59.0, 36.0]).unwrap();
        assert_eq!(plan.intermediate_anchors.len(), 2, "{plan:?}");
        let k = plan
            .descent
            .iter()
            .position(|w| w.anchor_index == Some(2))
            .unwrap();
        let setup =
            crate::executor::plant_setup(&plan, crate::executor::Leg::Descent, k, &params.rover)
                .unwrap();
        let plant = Plant::hanging(&setup, 1e-3).unwrap();
        let onto = crate::executor::plan_input::OntoPlane::of_slope_deg(plan.descent[k].slope_deg);
        let want: Vec<[f64; 2]> = plan
            .intermediate_anchors
            .iter()
            .map(|a| onto.offset(plan.descent[k].point, a.point))
            .collect();
        let got: Vec<[f64; 2]> = plant.wrap_points().map(|p| [p[0], p[1]]).collect();
        assert_eq!(got.len(), 2, "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g[0] - w[0]).hypot(g[1] - w[1]) < 1e-9,
                "{got:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn equal_wheel_torques_down_the_fall_line_are_axel_dyns_sagittal_run() {
        // The reference: axel-dyn's recorded run of the tethered slope with ONE motor mode
        // for both wheels (the sagittal case), paying out at 0.05 m/s under a constant wheel
        // torque. The plant, stepped with that torque on each wheel separately, must give
        // the same trajectory and tension, and stay on the fall line (y = 0, α = 0).
        let rover = Rover::axel2();
        let mut sc = Scenario::tethered_slope(&rover, 30f64.to_radians(), 3.0);
        sc.wheels = MotorMode::Torque { torque: 5.0 };
        sc.caster = MotorMode::Torque { torque: 0.0 };
        sc.spool = SpoolDrive::Rate { rate: 0.05 };
        let reference = simulate(&rover, &sc, 1.0, 1e-3).unwrap();
        let mut plant = Plant::new(rover, &sc, 1e-3).unwrap();
        let mut worst = [0.0_f64; 3];
        for k in 0..1000 {
            let o = plant.step([5.0, 5.0], 0.0, 0.05).unwrap();
            // Sample k: the state at step k's start and the tension evaluated there; the
            // plant reports the state after its step and the tension at the step's start.
            let (x_ref, t_ref) = (reference.q[k + 1][0], reference.tension[k]);
            worst[0] = worst[0].max((o.x - x_ref).abs());
            worst[1] = worst[1].max((o.tension - t_ref).abs());
            worst[2] = worst[2].max(o.y.abs().max(o.heading.abs()));
        }
        assert!(worst[0] < 1e-9, "x differs by {} m", worst[0]);
        assert!(worst[1] < 1e-6, "tension differs by {} N", worst[1]);
        assert!(worst[2] < 1e-12, "left the fall line: {}", worst[2]);
        assert!(
            plant.output().x < -0.01,
            "it drove down: {:?}",
            plant.output()
        );
    }
}
