//! The in-process virtual CAN bus: any number of endpoints, every frame broadcast to all
//! other endpoints in one global order (as on a wire), with optional per-frame latency,
//! frame loss and bus-off injection. Time is either the wall clock (for real-time use and
//! benchmarks) or a simulated clock advanced by the caller (deterministic co-simulation).
//!
//! May touch: std sync primitives, fastrand (seeded latency and loss).

use std::collections::VecDeque;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use super::CanBus;
use super::frame::{BusError, BusEvent, CanFrame, Filter, passes};
use crate::error::{HwError, Result};

/// The time base of a virtual bus.
#[derive(Debug)]
enum Clock {
    Real(Instant),
    Simulated(AtomicU64),
}

impl Clock {
    fn now(&self) -> Duration {
        match self {
            Self::Real(t0) => t0.elapsed(),
            Self::Simulated(ns) => Duration::from_nanos(ns.load(Ordering::Acquire)),
        }
    }
}

/// Injected impairments of a virtual bus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impairments {
    /// Smallest delivery latency of a frame.
    pub latency_min: Duration,
    /// Largest delivery latency (uniform between min and max, seeded).
    pub latency_max: Duration,
    /// Probability that a receiver misses a frame.
    pub loss: f64,
}

impl Default for Impairments {
    fn default() -> Self {
        Self {
            latency_min: Duration::ZERO,
            latency_max: Duration::ZERO,
            loss: 0.0,
        }
    }
}

#[derive(Debug)]
struct Endpoint {
    queue: VecDeque<(Duration, BusEvent)>,
    filters: Vec<Filter>,
    open: bool,
    /// While bus-off: until when.
    bus_off_until: Option<Duration>,
}

#[derive(Debug)]
struct State {
    endpoints: Vec<Endpoint>,
    impairments: Impairments,
    rng: fastrand::Rng,
    /// Delivery time of the last frame: frames keep their order on the wire.
    last_due: Duration,
    frames: u64,
    bits: u64,
}

#[derive(Debug)]
struct Shared {
    clock: Clock,
    state: Mutex<State>,
    arrived: Condvar,
}

/// A virtual CAN bus; [`VirtualBus::endpoint`] attaches a node.
#[derive(Debug, Clone)]
pub struct VirtualBus {
    shared: Arc<Shared>,
}

impl VirtualBus {
    /// A bus on the wall clock.
    pub fn new() -> Self {
        Self::with_clock(Clock::Real(Instant::now()), 0)
    }

    /// A bus on a simulated clock starting at zero, advanced by [`VirtualBus::advance`];
    /// `seed` drives latency jitter and loss.
    pub fn simulated(seed: u64) -> Self {
        Self::with_clock(Clock::Simulated(AtomicU64::new(0)), seed)
    }

    fn with_clock(clock: Clock, seed: u64) -> Self {
        Self {
            shared: Arc::new(Shared {
                clock,
                state: Mutex::new(State {
                    endpoints: Vec::new(),
                    impairments: Impairments::default(),
                    rng: fastrand::Rng::with_seed(seed),
                    last_due: Duration::ZERO,
                    frames: 0,
                    bits: 0,
                }),
                arrived: Condvar::new(),
            }),
        }
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // A poisoned lock means a thread panicked mid-update; the queue data stays usable.
        self.shared
            .state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Attaches a new endpoint (a node's controller).
    pub fn endpoint(&self) -> VirtualEndpoint {
        let mut st = self.lock();
        st.endpoints.push(Endpoint {
            queue: VecDeque::new(),
            filters: Vec::new(),
            open: true,
            bus_off_until: None,
        });
        VirtualEndpoint {
            bus: self.clone(),
            index: st.endpoints.len() - 1,
        }
    }

    /// Sets latency and loss.
    pub fn set_impairments(&self, impairments: Impairments) {
        self.lock().impairments = impairments;
    }

    /// The bus time.
    pub fn now(&self) -> Duration {
        self.shared.clock.now()
    }

    /// Advances a simulated clock by `dt` (no effect on a wall-clock bus).
    pub fn advance(&self, dt: Duration) {
        if let Clock::Simulated(ns) = &self.shared.clock {
            let now = Duration::from_nanos(
                ns.fetch_add(dt.as_nanos() as u64, Ordering::AcqRel) + dt.as_nanos() as u64,
            );
            // Wake waiting receivers only when this advance made something due (a frame, or
            // the end of a bus-off): a simulated bus advances every 100 µs, and a gateway
            // thread woken each time for nothing would cost a context switch per tick.
            let st = self.lock();
            let due = st.endpoints.iter().any(|ep| {
                ep.open
                    && (ep.bus_off_until.is_some_and(|t| t <= now)
                        || ep.queue.front().is_some_and(|&(d, _)| d <= now))
            });
            drop(st);
            if due {
                self.shared.arrived.notify_all();
            }
        }
    }

    /// Puts `endpoint`'s controller bus-off for `duration`: it is told at once (a
    /// [`BusError::BusOff`] event), can neither send nor receive, and gets
    /// [`BusError::Restarted`] when it recovers.
    pub fn inject_bus_off(&self, endpoint: &VirtualEndpoint, duration: Duration) {
        let now = self.now();
        let mut st = self.lock();
        let ep = &mut st.endpoints[endpoint.index];
        ep.queue.clear();
        ep.queue.push_back((now, BusEvent::Error(BusError::BusOff)));
        ep.bus_off_until = Some(now + duration);
        drop(st);
        self.shared.arrived.notify_all();
    }

    /// Frames sent on the bus so far.
    pub fn frames_sent(&self) -> u64 {
        self.lock().frames
    }

    /// Bits those frames take on a classic CAN wire with worst-case stuffing (bus-load
    /// figures; the virtual bus itself does not model bandwidth).
    pub fn bits_sent(&self) -> u64 {
        self.lock().bits
    }
}

impl Default for VirtualBus {
    fn default() -> Self {
        Self::new()
    }
}

/// One node's attachment to a [`VirtualBus`].
#[derive(Debug)]
pub struct VirtualEndpoint {
    bus: VirtualBus,
    index: usize,
}

impl VirtualEndpoint {
    /// The bus this endpoint is on.
    pub fn bus(&self) -> &VirtualBus {
        &self.bus
    }

    /// A sending handle for another thread.
    pub fn sender(&self) -> VirtualSender {
        VirtualSender {
            bus: self.bus.clone(),
            index: self.index,
        }
    }

    /// Like [`CanBus::receive`], but `timeout` is wall-clock time on either clock: on a
    /// simulated clock it blocks until another thread sends a frame or advances time far
    /// enough for one to be due (the wake-up of a gateway thread serving a simulated bus).
    pub fn receive_wall(&mut self, timeout: Duration) -> Result<Option<BusEvent>> {
        Ok(self.next_event(timeout, true))
    }

    /// The next due event within `timeout` (wall clock). On a simulated clock, unless
    /// `wait_on_simulated`, it does not wait: simulated time passes only when the caller
    /// advances it.
    fn next_event(&mut self, timeout: Duration, wait_on_simulated: bool) -> Option<BusEvent> {
        let shared = &self.bus.shared;
        let simulated = matches!(shared.clock, Clock::Simulated(_));
        let deadline = Instant::now() + timeout;
        let mut st = self.bus.lock();
        loop {
            let now = shared.clock.now();
            let _ = Self::update_bus_off(&mut st, self.index, now);
            let ep = &mut st.endpoints[self.index];
            let front = ep.queue.front().map(|&(due, _)| due);
            if front.is_some_and(|due| due <= now) {
                return ep.queue.pop_front().map(|(_, e)| e);
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() || (simulated && !wait_on_simulated) {
                return None;
            }
            // On the wall clock a queued frame is due after a known wait; on a simulated
            // clock only a send or an advance (both notify) can make one due.
            let wait = match front {
                Some(due) if !simulated => due.saturating_sub(now).min(left),
                _ => left,
            };
            st = shared
                .arrived
                .wait_timeout(st, wait)
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .0;
        }
    }

    /// Handles the end of a bus-off period; true while still bus-off.
    fn update_bus_off(st: &mut State, index: usize, now: Duration) -> bool {
        let ep = &mut st.endpoints[index];
        match ep.bus_off_until {
            Some(until) if now < until => true,
            Some(until) => {
                ep.bus_off_until = None;
                ep.queue
                    .push_back((until, BusEvent::Error(BusError::Restarted)));
                false
            }
            None => false,
        }
    }
}

impl Drop for VirtualEndpoint {
    fn drop(&mut self) {
        let mut st = self.bus.lock();
        st.endpoints[self.index].open = false;
        st.endpoints[self.index].queue.clear();
    }
}

/// Puts `frame` on `bus` from endpoint `index`: every other open endpoint whose filters pass
/// it gets it at the same delivery time (latency, loss and bus-off as configured).
fn send_from(bus: &VirtualBus, index: usize, frame: &CanFrame) -> Result<()> {
    let now = bus.now();
    let mut st = bus.lock();
    if VirtualEndpoint::update_bus_off(&mut st, index, now) {
        return Err(HwError::BusOff {
            bus: format!("virtual#{index}"),
        });
    }
    let imp = st.impairments;
    let jitter = if imp.latency_max > imp.latency_min {
        let span = imp.latency_max.saturating_sub(imp.latency_min).as_nanos() as u64;
        Duration::from_nanos(st.rng.u64(0..=span))
    } else {
        Duration::ZERO
    };
    let due = (now + imp.latency_min + jitter).max(st.last_due);
    st.last_due = due;
    st.frames += 1;
    st.bits += frame.classic_bits_worst_case() as u64;
    for i in 0..st.endpoints.len() {
        if i == index {
            continue;
        }
        let lost = imp.loss > 0.0 && st.rng.f64() < imp.loss;
        let ep = &mut st.endpoints[i];
        if !ep.open || ep.bus_off_until.is_some() || lost || !passes(&ep.filters, frame) {
            continue;
        }
        ep.queue.push_back((due, BusEvent::Frame(*frame)));
    }
    drop(st);
    // On a simulated clock a frame due later can only become due by an advance, which
    // wakes the receivers then.
    if due <= now || matches!(bus.shared.clock, Clock::Real(_)) {
        bus.shared.arrived.notify_all();
    }
    Ok(())
}

/// The sending half of a [`VirtualEndpoint`] (same node: its frames are not echoed back to
/// the endpoint), for a thread that sends while another blocks in the endpoint's receive.
#[derive(Debug, Clone)]
pub struct VirtualSender {
    bus: VirtualBus,
    index: usize,
}

impl VirtualSender {
    /// Sends as the endpoint would; fails once the endpoint is dropped.
    pub fn send(&self, frame: &CanFrame) -> Result<()> {
        if !self.bus.lock().endpoints[self.index].open {
            return Err(HwError::BusOff {
                bus: format!("virtual#{} (closed)", self.index),
            });
        }
        send_from(&self.bus, self.index, frame)
    }
}

impl CanBus for VirtualEndpoint {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        send_from(&self.bus, self.index, frame)
    }

    fn receive(&mut self, timeout: Duration) -> Result<Option<BusEvent>> {
        Ok(self.next_event(timeout, false))
    }

    fn set_filters(&mut self, filters: &[Filter]) -> Result<()> {
        let mut st = self.bus.lock();
        let ep = &mut st.endpoints[self.index];
        ep.filters = filters.to_vec();
        // Frames already queued that the new filters refuse are dropped, as a socket would.
        ep.queue.retain(|(_, e)| match e {
            BusEvent::Frame(f) => passes(filters, f),
            BusEvent::Error(_) => true,
        });
        Ok(())
    }

    fn name(&self) -> String {
        format!("virtual#{}", self.index)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(id: u32) -> CanFrame {
        CanFrame::new(id, &[id as u8]).unwrap()
    }

    #[test]
    fn broadcast_reaches_every_other_endpoint_in_order() {
        let bus = VirtualBus::new();
        let mut a = bus.endpoint();
        let mut b = bus.endpoint();
        let mut c = bus.endpoint();
        a.send(&frame(1)).unwrap();
        b.send(&frame(2)).unwrap();
        for ep in [&mut b, &mut c] {
            let got = ep.receive(Duration::from_millis(10)).unwrap();
            assert_eq!(got, Some(BusEvent::Frame(frame(1))));
        }
        assert_eq!(
            c.receive(Duration::ZERO).unwrap(),
            Some(BusEvent::Frame(frame(2)))
        );
        assert_eq!(
            a.receive(Duration::ZERO).unwrap(),
            Some(BusEvent::Frame(frame(2)))
        );
        assert_eq!(
            a.receive(Duration::ZERO).unwrap(),
            None,
            "no echo of own frames"
        );
    }

    #[test]
    fn receive_times_out_on_the_wall_clock() {
        let bus = VirtualBus::new();
        let mut a = bus.endpoint();
        let t0 = Instant::now();
        assert_eq!(a.receive(Duration::from_millis(30)).unwrap(), None);
        let waited = t0.elapsed();
        assert!(waited >= Duration::from_millis(30), "{waited:?}");
    }

    #[test]
    fn latency_holds_frames_back_on_simulated_time() {
        let bus = VirtualBus::simulated(7);
        bus.set_impairments(Impairments {
            latency_min: Duration::from_micros(200),
            latency_max: Duration::from_micros(200),
            loss: 0.0,
        });
        let mut a = bus.endpoint();
        let mut b = bus.endpoint();
        a.send(&frame(5)).unwrap();
        assert_eq!(b.receive(Duration::from_secs(1)).unwrap(), None);
        bus.advance(Duration::from_micros(199));
        assert_eq!(b.receive(Duration::ZERO).unwrap(), None);
        bus.advance(Duration::from_micros(1));
        assert_eq!(
            b.receive(Duration::ZERO).unwrap(),
            Some(BusEvent::Frame(frame(5)))
        );
    }

    #[test]
    fn loss_drops_about_the_given_fraction() {
        let bus = VirtualBus::simulated(1);
        bus.set_impairments(Impairments {
            loss: 0.25,
            ..Impairments::default()
        });
        let mut a = bus.endpoint();
        let mut b = bus.endpoint();
        let n = 4000;
        for _ in 0..n {
            a.send(&frame(1)).unwrap();
        }
        let mut got = 0;
        while b.receive(Duration::ZERO).unwrap().is_some() {
            got += 1;
        }
        // Binomial(4000, 0.75): sd ≈ 27; 5 sd band.
        assert!((got as i64 - 3000).abs() < 140, "{got}");
    }

    #[test]
    fn filters_and_bus_off() {
        let bus = VirtualBus::simulated(0);
        let mut a = bus.endpoint();
        let mut b = bus.endpoint();
        b.set_filters(&[Filter::exact(0x181)]).unwrap();
        a.send(&frame(0x182)).unwrap();
        a.send(&frame(0x181)).unwrap();
        assert_eq!(
            b.receive(Duration::ZERO).unwrap(),
            Some(BusEvent::Frame(frame(0x181)))
        );
        assert_eq!(b.receive(Duration::ZERO).unwrap(), None);

        bus.inject_bus_off(&a, Duration::from_millis(5));
        assert_eq!(
            a.receive(Duration::ZERO).unwrap(),
            Some(BusEvent::Error(BusError::BusOff))
        );
        assert!(matches!(a.send(&frame(1)), Err(HwError::BusOff { .. })));
        b.set_filters(&[]).unwrap();
        b.send(&frame(9)).unwrap();
        bus.advance(Duration::from_millis(5));
        assert_eq!(
            a.receive(Duration::ZERO).unwrap(),
            Some(BusEvent::Error(BusError::Restarted))
        );
        assert_eq!(
            a.receive(Duration::ZERO).unwrap(),
            None,
            "frames during bus-off are lost"
        );
        a.send(&frame(1)).unwrap();
    }

    #[test]
    fn a_sender_sends_as_its_endpoint_and_receive_wall_wakes_on_an_advance() {
        let bus = VirtualBus::simulated(0);
        bus.set_impairments(Impairments {
            latency_min: Duration::from_millis(1),
            latency_max: Duration::from_millis(1),
            loss: 0.0,
        });
        let mut a = bus.endpoint();
        let mut b = bus.endpoint();
        let tx = a.sender();
        tx.send(&frame(3)).unwrap();
        assert_eq!(
            a.receive(Duration::ZERO).unwrap(),
            None,
            "no echo to its endpoint"
        );
        // Due 1 ms of simulated time from now: another thread advances it after 50 ms of
        // wall time; receive_wall, waiting, gets the frame then, not before.
        let clock = bus.clone();
        let t0 = Instant::now();
        let advancer = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(50));
            clock.advance(Duration::from_millis(1));
        });
        let got = b.receive_wall(Duration::from_secs(5)).unwrap();
        let waited = t0.elapsed();
        advancer.join().unwrap();
        assert_eq!(got, Some(BusEvent::Frame(frame(3))));
        assert!(
            waited >= Duration::from_millis(50) && waited < Duration::from_secs(5),
            "{waited:?}"
        );
        assert_eq!(b.receive_wall(Duration::from_millis(20)).unwrap(), None);
        drop(a);
        assert!(tx.send(&frame(4)).is_err(), "the endpoint is gone");
    }
}
