//! In-process tests of the ports (one process, two ports). Multi-process
//! behaviour is in tests/ipc_processes.rs, allocation counting in
//! tests/ipc_alloc.rs.

use std::sync::atomic::{AtomicU32, Ordering};

use iceoryx2::prelude::ZeroCopySend;

use super::*;

#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("sidestep_test::UnitProbeV1")]
struct UnitProbe {
    seq: u64,
    value: f64,
}

const PROBE: ChannelSpec = ChannelSpec {
    name: "probe",
    max_publishers: 1,
    max_subscribers: 2,
    queue_depth: 1,
};

fn unique_prefix() -> String {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    format!(
        "sidestep_ut_{}_{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    )
}

#[test]
fn subscriber_sees_only_the_newest_sample() {
    let node = IpcNode::new(&unique_prefix(), "ut_latest").unwrap();
    let mut sub = node.subscriber::<UnitProbe>(&PROBE).unwrap();
    let mut publisher = node.publisher::<UnitProbe>(&PROBE).unwrap();
    let mut out = UnitProbe { seq: 0, value: 0.0 };
    assert!(!sub.receive_latest(&mut out).unwrap());

    for seq in 1..=50 {
        let reached = publisher
            .publish(&UnitProbe {
                seq,
                value: seq as f64 * 0.5,
            })
            .unwrap();
        assert_eq!(reached, 1);
    }
    assert!(sub.receive_latest(&mut out).unwrap());
    assert_eq!(
        out,
        UnitProbe {
            seq: 50,
            value: 25.0
        }
    );
    assert_eq!(sub.received(), 1, "buffer 1: only the newest was queued");
    assert!(!sub.receive_latest(&mut out).unwrap());
    assert_eq!(out.seq, 50, "no new sample leaves `out` untouched");
    assert_eq!(publisher.published(), 50);
    assert_eq!(publisher.service_hash(), sub.service_hash());
    assert!(publisher.service_name().ends_with("/probe"));
}

#[test]
fn single_publisher_channel_refuses_a_second_publisher() {
    let node = IpcNode::new(&unique_prefix(), "ut_single").unwrap();
    let _first = node.publisher::<UnitProbe>(&PROBE).unwrap();
    let second = node.publisher::<UnitProbe>(&PROBE);
    assert!(
        matches!(second, Err(IpcError::PublisherCreation { .. })),
        "{second:?}"
    );
}

#[test]
fn different_prefixes_do_not_see_each_other() {
    let a = IpcNode::new(&unique_prefix(), "ut_a").unwrap();
    let b = IpcNode::new(&unique_prefix(), "ut_b").unwrap();
    let mut pub_a = a.publisher::<UnitProbe>(&PROBE).unwrap();
    let mut sub_b = b.subscriber::<UnitProbe>(&PROBE).unwrap();
    assert_eq!(pub_a.publish(&UnitProbe { seq: 1, value: 1.0 }).unwrap(), 0);
    let mut out = UnitProbe { seq: 0, value: 0.0 };
    assert!(!sub_b.receive_latest(&mut out).unwrap());
}

#[test]
fn a_different_payload_type_is_refused() {
    #[derive(Debug, Clone, Copy, ZeroCopySend)]
    #[repr(C)]
    #[type_name("sidestep_test::UnitProbeV2")]
    struct Other {
        seq: u64,
        value: f64,
    }
    let node = IpcNode::new(&unique_prefix(), "ut_types").unwrap();
    let _sub = node.subscriber::<UnitProbe>(&PROBE).unwrap();
    let other = node.subscriber::<Other>(&PROBE);
    assert!(matches!(other, Err(IpcError::Service { .. })), "{other:?}");
}

#[test]
fn bad_prefix_is_a_setup_error() {
    assert!(matches!(
        IpcNode::new("a//b", "ut_bad"),
        Err(IpcError::InvalidPrefix { .. })
    ));
}

/// iceoryx2 claims SIGINT/SIGTERM on first use of its signal handler;
/// `IpcNode::new` and port creation must leave the dispositions alone.
#[test]
fn signal_dispositions_survive_node_and_port_creation() {
    fn disposition(signal: libc::c_int) -> usize {
        // SAFETY: query only.
        unsafe {
            let mut old: libc::sigaction = core::mem::zeroed();
            libc::sigaction(signal, core::ptr::null(), &mut old);
            old.sa_sigaction
        }
    }
    let before = [libc::SIGINT, libc::SIGTERM, libc::SIGUSR1].map(disposition);
    let node = IpcNode::new(&unique_prefix(), "ut_signals").unwrap();
    let mut publisher = node.publisher::<UnitProbe>(&PROBE).unwrap();
    let _sub = node.subscriber::<UnitProbe>(&PROBE).unwrap();
    publisher
        .publish(&UnitProbe { seq: 1, value: 0.0 })
        .unwrap();
    let after = [libc::SIGINT, libc::SIGTERM, libc::SIGUSR1].map(disposition);
    assert_eq!(before, after);
}
