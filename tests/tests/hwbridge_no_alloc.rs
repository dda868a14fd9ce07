//! hwbridge's cycle allocates nothing after warm-up: against the fake Panda over loopback FCI,
//! whole cycles (franka-rs `read_once`, the state publish, the command take, the gate, the
//! mapping to the arm and base, franka-rs `write_once`) run behind the processes' allocator
//! ([`RtAllocator`], which recycles iceoryx2's small per-send block) with a counting system
//! allocator under it, counted on the bridge's thread only (the fake's threads allocate).

use pathwise_hwbridge::bridge_loop::{connect, HwbridgeSummary};
use pathwise_hwbridge::command_gate::{CommandGate, GateParams};
use pathwise_hwbridge::cycle::BridgeLoop;
use pathwise_hwbridge::obstacle_feed::ObstacleFeed;
use pathwise_shared::clock::monotonic_ns;
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::ipc;
use pathwise_shared::rt_alloc::RtAllocator;
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Command, Header, MAX_DOF};
use pathwise_tests::fake_fci::FakeFci;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCS.with(|a| a.set(a.get() + 1));
    }
}

// SAFETY: forwards to the system allocator, only counting.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: RtAllocator<Counting> = RtAllocator::new(Counting);

#[test]
fn the_hwbridge_cycle_never_reaches_the_system_allocator_after_warm_up() {
    let fake = FakeFci::start_with([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785], 250);
    let cfg = PathwiseConfig::default();
    let desc = cfg.robot_description().unwrap();
    let chain = cfg.robot_chain(&desc).unwrap();
    let n = chain.dof();
    let mut velocity_joint = [false; MAX_DOF];
    for (j, name) in chain.joint_names.iter().enumerate() {
        velocity_joint[j] = cfg.robot.velocity_joints.contains(name);
    }
    let gate = CommandGate::new(GateParams {
        n,
        velocity_joint,
        limits: chain.limits.clone(),
        timeout_ns: 5_000_000,
        hold_damping: 10.0,
        torque_rate_limit: 1.0,
    });
    let names = ServiceNames::new(&format!("pathwise-test-hwnoalloc-{}", std::process::id()));
    let node = ipc::node("hwnoalloc").unwrap();
    let cmd_pub = ipc::sole_publisher::<Command>(&node, &names.command()).unwrap();
    // with the obstacles it publishes every tenth cycle: a table and a person on a path
    let scene: pathwise_shared::config::SceneConfig = toml::from_str(
        "[[obstacle]]\nname = \"table\"\nsize = [0.8, 1.2, 0.72]\nposition = [2.0, 0.0, 0.36]\n\n\
         [[obstacle]]\nname = \"person\"\nshape = \"capsule\"\nradius = 0.15\nheight = 1.8\n\
         path = [[0.0, 1.5, -1.0, 0.9], [2.0, 1.5, 1.0, 0.9]]\n",
    )
    .unwrap();
    let feed = ObstacleFeed::open(&node, &names, &scene, None).unwrap();
    assert!(feed.is_some());
    let mut lp = BridgeLoop::open(&node, &names, gate)
        .unwrap()
        .with_obstacles(feed);
    let mut hw = connect(&cfg, &chain, &fake.address()).unwrap();
    let mut summary = HwbridgeSummary::default();
    let mut cmd = Command {
        n_dof: n as u32,
        ..Command::default()
    };
    let mut run = |cycles: u64, counting: bool| -> u64 {
        let mut counted = 0;
        for k in 0..cycles {
            // fresh commands, a small torque wave, and a stale stretch now and then (hold)
            if k % 500 < 450 {
                cmd.header = Header::new(k + 1, 7, monotonic_ns());
                cmd.effort[3] = 0.5 * (k as f64 * 0.01).sin();
                cmd_pub.send_copy(cmd).unwrap();
            }
            COUNTING.with(|c| c.set(counting));
            let before = ALLOCS.with(Cell::get);
            lp.cycle(&mut hw, &chain, &mut summary).unwrap();
            counted += ALLOCS.with(Cell::get) - before;
            COUNTING.with(|c| c.set(false));
        }
        counted
    };
    run(500, false);
    let allocations = run(3000, true);
    let arm = fake.report();
    assert_eq!(arm.reflex, None);
    assert!(summary.watchdog_stops >= 1, "the hold path ran too");
    assert!(
        lp.obstacles().unwrap().messages >= 350,
        "obstacles published"
    );
    assert_eq!(
        allocations, 0,
        "system allocations in 3000 hwbridge cycles (franka-rs read/write, iceoryx2, the gate, the obstacles)"
    );
}
