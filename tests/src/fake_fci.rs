//! A fake Panda behind the Franka Control Interface (FCI v5), on loopback, for hwbridge's
//! tests. Written from libfranka's published wire layout, not from the client under test: TCP
//! commands with a 12-byte header (u32 command, u32 command id, u32 size including the
//! header), `Connect` (u16 version, u16 UDP port), `Move` (56 bytes), `StopMove`; a 2373-byte
//! robot state sent by UDP every millisecond and a 370-byte robot command expected back,
//! echoing the state's `message_id`. Every size is asserted, so the fake checks the client
//! independently.
//!
//! The arm is seven independent joints under gravity compensation, `m qdd = tau - b qd`, and
//! enforces what the real robot does with a reflex: torque and velocity limits, position
//! limits, the torque rate (1000 Nm/s) and missing commands (20 cycles).

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// FCI version the fake speaks.
pub const FCI_VERSION: u16 = 5;
/// Size of the robot state datagram (FCI v5).
pub const STATE_SIZE: usize = 2373;
/// Size of the robot command datagram (FCI v5).
pub const COMMAND_SIZE: usize = 370;
/// Size of a `Move` request payload (FCI v5).
pub const MOVE_SIZE: usize = 56;
const HEADER: usize = 12;

/// The Panda's joint limits (Franka's datasheet).
pub const TORQUE_LIMIT: [f64; 7] = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0];
/// Velocity limits (rad/s).
pub const VELOCITY_LIMIT: [f64; 7] = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61];
/// Position limits (rad).
pub const POSITION_LIMIT: [(f64, f64); 7] = [
    (-2.8973, 2.8973),
    (-1.7628, 1.7628),
    (-2.8973, 2.8973),
    (-3.0718, -0.0698),
    (-2.8973, 2.8973),
    (-0.0175, 3.7525),
    (-2.8973, 2.8973),
];
/// Largest torque change per 1 ms cycle (Nm): FCI's 1000 Nm/s.
pub const TORQUE_STEP_LIMIT: f64 = 1.0;
/// Cycles in motion without a command before the communication reflex, by default.
pub const MISSED_COMMANDS_REFLEX: u32 = 20;
/// Inertia (kg m^2) and viscous friction (Nm s/rad) of each fake joint.
const INERTIA: [f64; 7] = [1.0, 1.0, 0.8, 0.8, 0.3, 0.2, 0.1];
const FRICTION: [f64; 7] = [0.5, 0.5, 0.4, 0.4, 0.15, 0.1, 0.05];

// byte offsets in the FCI v5 robot state (all fields packed, little endian)
const OFF_TAU_J: usize = 1016;
const OFF_Q: usize = 1184;
const OFF_DQ: usize = 1296;
const OFF_MOTION_MODE: usize = 2280;
const OFF_CONTROLLER_MODE: usize = 2281;
const OFF_ROBOT_MODE: usize = 2364;
const OFF_SUCCESS_RATE: usize = 2365;
// and in the robot command
const OFF_CMD_FINISHED: usize = 313;
const OFF_CMD_TAU: usize = 314;

/// What the fake saw and did.
#[derive(Debug, Clone, Default)]
pub struct FakeArmReport {
    /// States sent.
    pub states: u64,
    /// Commands received with a valid size and a recent `message_id`.
    pub commands: u64,
    /// Protocol faults of the client: wrong sizes, unknown commands.
    pub protocol_errors: Vec<String>,
    /// The reflex the robot took, if any.
    pub reflex: Option<String>,
    /// Connect requests, with the version asked for.
    pub connects: Vec<u16>,
    /// Motions started (`Move`) and stopped (`StopMove`).
    pub moves: u32,
    /// See `moves`.
    pub stop_moves: u32,
    /// Largest |dq| / limit and |tau| / limit over the run.
    pub max_velocity_ratio: f64,
    /// See `max_velocity_ratio`.
    pub max_torque_ratio: f64,
    /// Largest torque change between two commands per cycle between them (Nm).
    pub max_torque_step: f64,
    /// Latest the fake's own 1 kHz woke up (us): its stalls, not the client's.
    pub max_tick_late_us: f64,
    /// Longest run of cycles in motion without a command, and the cycle of the reflex.
    pub max_missed: u32,
    /// See `max_missed`.
    pub reflex_at_state: Option<u64>,
    /// Joint velocities every millisecond while in motion (rad/s).
    pub dq_history: Vec<[f64; 7]>,
}

impl FakeArmReport {
    /// Panics unless the client kept to the protocol and the robot never had to take a
    /// reflex: no protocol error, no reflex, velocities and torques within the limits, torque
    /// steps within 1000 Nm/s. `context` goes into the message (e.g. hwbridge's statistics).
    pub fn assert_clean(&self, context: &dyn std::fmt::Display) {
        assert!(
            self.protocol_errors.is_empty(),
            "{:?}",
            self.protocol_errors
        );
        assert_eq!(
            self.reflex, None,
            "reflex at state {:?}; {context}",
            self.reflex_at_state
        );
        assert!(
            self.max_velocity_ratio <= 1.0,
            "{}",
            self.max_velocity_ratio
        );
        assert!(self.max_torque_ratio <= 1.0, "{}", self.max_torque_ratio);
        assert!(
            self.max_torque_step <= TORQUE_STEP_LIMIT + 1e-9,
            "{}",
            self.max_torque_step
        );
    }
}

struct Arm {
    missed_reflex: u32,
    last_command_id: u64,
    q: [f64; 7],
    dq: [f64; 7],
    tau: [f64; 7],
    moving: bool,
    move_command_id: Option<u32>,
    missed: u32,
    message_id: u64,
    client: Option<SocketAddr>,
    stream: Option<TcpStream>,
    report: FakeArmReport,
}

/// A running fake; stops when dropped.
pub struct FakeFci {
    addr: SocketAddr,
    arm: Arc<Mutex<Arm>>,
    stop: Arc<AtomicBool>,
    unplugged: Arc<AtomicBool>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

impl FakeFci {
    /// Listens on a free loopback port with the arm at `q0`.
    pub fn start(q0: [f64; 7]) -> Self {
        Self::start_with(q0, MISSED_COMMANDS_REFLEX)
    }

    /// [`Self::start`] with the communication reflex after `missed_reflex` cycles without a
    /// command (a machine that stalls processes for tens of milliseconds needs more than the
    /// real robot's strictness to test anything else).
    pub fn start_with(q0: [f64; 7], missed_reflex: u32) -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind the FCI port");
        let addr = listener.local_addr().unwrap();
        let udp = UdpSocket::bind("127.0.0.1:0").expect("bind the state socket");
        udp.set_nonblocking(true).unwrap();
        let arm = Arc::new(Mutex::new(Arm {
            missed_reflex,
            last_command_id: 0,
            q: q0,
            dq: [0.0; 7],
            tau: [0.0; 7],
            moving: false,
            move_command_id: None,
            missed: 0,
            message_id: 0,
            client: None,
            stream: None,
            report: FakeArmReport::default(),
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let unplugged = Arc::new(AtomicBool::new(false));
        listener.set_nonblocking(true).unwrap();
        let tcp = {
            let (arm, stop, unplugged) = (arm.clone(), stop.clone(), unplugged.clone());
            std::thread::spawn(move || serve_commands(listener, &arm, &stop, &unplugged))
        };
        let cyclic = {
            let (arm, stop, unplugged) = (arm.clone(), stop.clone(), unplugged.clone());
            std::thread::spawn(move || serve_states(udp, &arm, &stop, &unplugged))
        };
        Self {
            addr,
            arm,
            stop,
            unplugged,
            threads: vec![tcp, cyclic],
        }
    }

    /// `host:port` of the command socket, as hwbridge's `--arm-address` takes it.
    pub fn address(&self) -> String {
        self.addr.to_string()
    }

    /// Pulls the network cable: no more states, nothing received.
    pub fn pull_plug(&self) {
        self.unplugged.store(true, Ordering::Relaxed);
    }

    /// What happened so far.
    pub fn report(&self) -> FakeArmReport {
        self.arm.lock().unwrap().report.clone()
    }
}

impl Drop for FakeFci {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

fn header(command: u32, command_id: u32, payload: usize) -> Vec<u8> {
    let mut h = Vec::with_capacity(HEADER + payload);
    h.extend_from_slice(&command.to_le_bytes());
    h.extend_from_slice(&command_id.to_le_bytes());
    h.extend_from_slice(&((HEADER + payload) as u32).to_le_bytes());
    h
}

fn respond(stream: &mut TcpStream, command: u32, command_id: u32, payload: &[u8]) {
    let mut m = header(command, command_id, payload.len());
    m.extend_from_slice(payload);
    let _ = stream.write_all(&m);
}

/// Reads one message; `None` when the peer closed or the fake stops.
fn read_message(s: &mut TcpStream, stop: &AtomicBool) -> Option<(u32, u32, Vec<u8>)> {
    let mut h = [0u8; HEADER];
    read_exact_or_stop(s, &mut h, stop)?;
    let word = |i: usize| u32::from_le_bytes([h[i], h[i + 1], h[i + 2], h[i + 3]]);
    let (command, id, size) = (word(0), word(4), word(8) as usize);
    let mut payload = vec![0u8; size.saturating_sub(HEADER)];
    read_exact_or_stop(s, &mut payload, stop)?;
    Some((command, id, payload))
}

fn read_exact_or_stop(s: &mut TcpStream, buf: &mut [u8], stop: &AtomicBool) -> Option<()> {
    let mut got = 0;
    while got < buf.len() {
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        match s.read(&mut buf[got..]) {
            Ok(0) => return None,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
            Err(_) => return None,
        }
    }
    Some(())
}

fn serve_commands(
    listener: TcpListener,
    arm: &Mutex<Arm>,
    stop: &AtomicBool,
    unplugged: &AtomicBool,
) {
    while !stop.load(Ordering::Relaxed) {
        let mut stream = match listener.accept() {
            Ok((s, _)) => s,
            Err(_) => {
                std::thread::sleep(Duration::from_millis(2));
                continue;
            }
        };
        stream.set_nonblocking(false).unwrap();
        stream
            .set_read_timeout(Some(Duration::from_millis(20)))
            .unwrap();
        while let Some((command, id, payload)) = read_message(&mut stream, stop) {
            if unplugged.load(Ordering::Relaxed) {
                continue;
            }
            let mut a = arm.lock().unwrap();
            match command {
                0 => {
                    // Connect: u16 version, u16 UDP port
                    if payload.len() != 4 {
                        let e = format!("Connect payload {} bytes, expected 4", payload.len());
                        a.report.protocol_errors.push(e);
                    }
                    let version = u16::from_le_bytes([payload[0], payload[1]]);
                    let port = u16::from_le_bytes([payload[2], payload[3]]);
                    a.report.connects.push(version);
                    let status = u8::from(version != FCI_VERSION); // 1: incompatible version
                    let mut p = vec![status];
                    p.extend_from_slice(&FCI_VERSION.to_le_bytes());
                    respond(&mut stream, 0, id, &p);
                    if status == 0 {
                        a.client = Some(SocketAddr::from(([127, 0, 0, 1], port)));
                        a.stream = stream.try_clone().ok();
                    }
                }
                1 => {
                    // Move: controller mode, motion generator mode, two deviations
                    if payload.len() != MOVE_SIZE {
                        let e =
                            format!("Move payload {} bytes, expected {MOVE_SIZE}", payload.len());
                        a.report.protocol_errors.push(e);
                    }
                    let word = |i: usize| {
                        u32::from_le_bytes([
                            payload[i],
                            payload[i + 1],
                            payload[i + 2],
                            payload[i + 3],
                        ])
                    };
                    // external controller (2) with the joint-velocity generator (1): FCI v5's
                    // torque control
                    if word(0) != 2 || word(4) != 1 {
                        let e = format!("Move modes {} / {}, expected 2 / 1", word(0), word(4));
                        a.report.protocol_errors.push(e);
                    }
                    a.report.moves += 1;
                    if a.report.reflex.is_some() {
                        respond(&mut stream, 1, id, &[3]); // command not possible
                    } else {
                        a.moving = true;
                        a.missed = 0;
                        a.move_command_id = Some(id);
                        respond(&mut stream, 1, id, &[1]); // motion started
                    }
                }
                2 => {
                    // StopMove
                    a.report.stop_moves += 1;
                    a.moving = false;
                    a.dq = [0.0; 7];
                    respond(&mut stream, 2, id, &[0]);
                    if let Some(m) = a.move_command_id.take() {
                        respond(&mut stream, 1, m, &[2]); // the motion was preempted
                    }
                }
                3..=13 => respond(&mut stream, command, id, &[0]),
                other => a
                    .report
                    .protocol_errors
                    .push(format!("unknown command {other}")),
            }
        }
        arm.lock().unwrap().stream = None;
    }
}

fn serve_states(udp: UdpSocket, arm: &Mutex<Arm>, stop: &AtomicBool, unplugged: &AtomicBool) {
    // the real robot's 1 kHz never stalls; where permitted, keep this machine's load from
    // stalling the fake's (SCHED_FIFO, below hwbridge's 99 and above the tracker's 80)
    let param = libc::sched_param { sched_priority: 90 };
    // SAFETY: plain libc call on the current thread with a valid parameter
    let _ = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    let start = Instant::now();
    let mut tick = 0u64;
    let mut buf = [0u8; 1024];
    while !stop.load(Ordering::Relaxed) {
        tick += 1;
        let deadline = start + Duration::from_micros(1000 * tick);
        let late_us = match deadline.checked_duration_since(Instant::now()) {
            Some(wait) => {
                std::thread::sleep(wait);
                Instant::now()
                    .saturating_duration_since(deadline)
                    .as_secs_f64()
                    * 1e6
            }
            // late (this machine is shared): skip the missed slots rather than burst states
            // the client has no time to answer; the real robot never sends two at once
            None => {
                tick = start.elapsed().as_micros() as u64 / 1000;
                Instant::now()
                    .saturating_duration_since(deadline)
                    .as_secs_f64()
                    * 1e6
            }
        };
        if unplugged.load(Ordering::Relaxed) {
            while udp.recv_from(&mut buf).is_ok() {}
            continue;
        }
        let mut a = arm.lock().unwrap();
        let Some(client) = a.client else { continue };
        if a.moving {
            a.report.max_tick_late_us = a.report.max_tick_late_us.max(late_us);
        }
        // the commands that came since the last state
        let mut fresh = false;
        while let Ok((n, _)) = udp.recv_from(&mut buf) {
            if n != COMMAND_SIZE {
                let e = format!("robot command {n} bytes, expected {COMMAND_SIZE}");
                a.report.protocol_errors.push(e);
                continue;
            }
            let id = u64::from_le_bytes(buf[..8].try_into().unwrap());
            if id + 20 < a.message_id || id > a.message_id {
                continue; // an old or unknown state's command
            }
            if !a.moving {
                continue;
            }
            let mut tau = [0.0; 7];
            for (j, t) in tau.iter_mut().enumerate() {
                let o = OFF_CMD_TAU + 8 * j;
                *t = f64::from_le_bytes(buf[o..o + 8].try_into().unwrap());
            }
            // the rate limit is per millisecond: a command for a state some cycles later may
            // have moved that many steps (a lost datagram, a late client)
            let cycles = id.saturating_sub(a.last_command_id).clamp(1, 1000) as f64;
            a.last_command_id = id;
            let step = tau
                .iter()
                .zip(&a.tau)
                .map(|(t, l)| (t - l).abs() / cycles)
                .fold(0.0, f64::max);
            a.report.max_torque_step = a.report.max_torque_step.max(step);
            a.report.commands += 1;
            fresh = true;
            if buf[OFF_CMD_FINISHED] != 0 {
                a.moving = false;
            }
            if step > TORQUE_STEP_LIMIT + 1e-9 {
                reflex(&mut a, "controller_torque_discontinuity");
            }
            for j in 0..7 {
                let r = tau[j].abs() / TORQUE_LIMIT[j];
                a.report.max_torque_ratio = a.report.max_torque_ratio.max(r);
                if r > 1.0 + 1e-9 {
                    reflex(&mut a, "joint_torque_limit_violation");
                }
            }
            if a.moving {
                a.tau = tau;
            }
        }
        if a.moving {
            a.missed = if fresh { 0 } else { a.missed + 1 };
            a.report.max_missed = a.report.max_missed.max(a.missed);
            if a.missed >= a.missed_reflex {
                reflex(&mut a, "communication_constraints_violation");
            }
        }
        // one millisecond of the arm
        if a.moving {
            for j in 0..7 {
                let qdd = (a.tau[j] - FRICTION[j] * a.dq[j]) / INERTIA[j];
                a.dq[j] += qdd * 1e-3;
                a.q[j] += a.dq[j] * 1e-3;
            }
            let dq = a.dq;
            a.report.dq_history.push(dq);
            for j in 0..7 {
                let r = a.dq[j].abs() / VELOCITY_LIMIT[j];
                a.report.max_velocity_ratio = a.report.max_velocity_ratio.max(r);
                if r > 1.0 {
                    reflex(&mut a, "joint_velocity_violation");
                }
                let (lo, hi) = POSITION_LIMIT[j];
                if a.q[j] < lo || a.q[j] > hi {
                    reflex(&mut a, "joint_position_limits_violation");
                }
            }
        }
        a.message_id += 1;
        let state = encode_state(&a);
        if udp.send_to(&state, client).is_ok() {
            a.report.states += 1;
        }
    }
}

/// The robot stops (brakes) and ends the motion with `ReflexAborted`.
fn reflex(a: &mut Arm, reason: &str) {
    if a.report.reflex.is_none() {
        a.report.reflex = Some(reason.to_string());
        a.report.reflex_at_state = Some(a.message_id);
    }
    a.moving = false;
    a.dq = [0.0; 7];
    a.tau = [0.0; 7];
    if let (Some(id), Some(s)) = (a.move_command_id.take(), a.stream.as_mut()) {
        respond(s, 1, id, &[6]); // reflex aborted
    }
}

fn encode_state(a: &Arm) -> Vec<u8> {
    let mut s = vec![0u8; STATE_SIZE];
    s[..8].copy_from_slice(&a.message_id.to_le_bytes());
    let put = |s: &mut [u8], off: usize, v: &[f64; 7]| {
        for (j, x) in v.iter().enumerate() {
            s[off + 8 * j..off + 8 * j + 8].copy_from_slice(&x.to_le_bytes());
        }
    };
    put(&mut s, OFF_Q, &a.q);
    put(&mut s, OFF_DQ, &a.dq);
    put(&mut s, OFF_TAU_J, &a.tau);
    let (motion, controller, mode) = match (a.moving, a.report.reflex.is_some()) {
        (true, _) => (2u8, 2u8, 2u8), // joint velocity generator, external controller, Move
        (false, true) => (0, 0, 4),   // idle, joint impedance, Reflex
        (false, false) => (0, 0, 1),  // idle, joint impedance, Idle
    };
    s[OFF_MOTION_MODE] = motion;
    s[OFF_CONTROLLER_MODE] = controller;
    s[OFF_ROBOT_MODE] = mode;
    s[OFF_SUCCESS_RATE..].copy_from_slice(&1.0f64.to_le_bytes());
    s
}
