//! The deadline monitor's tests: attribution, stall evidence and the miss log.

use super::*;
use mannhil_sdk::usage::PauseKind;

const MS: u64 = 1_000_000;

fn tick(k: u64) -> TickTimes {
    let t0 = 10 * MS + k * MS;
    TickTimes {
        tick: k,
        tick_ns: t0,
        wake_ns: t0 + 2_000,
        state_published_ns: t0 + 2_500,
        state_received_ns: t0 + 3_500,
        control_published_ns: t0 + 4_000,
        compute_cpu_ns: 500,
        max_gap: Pause::default(),
        plant_step_ns: 0,
    }
}

#[test]
fn the_largest_segment_past_the_deadline_is_blamed() {
    let mut m = DeadlineMonitor::new(MS, 50_000);
    let mut t = tick(0);
    t.control_published_ns = t.state_received_ns + 3 * MS;
    m.missed(&t, Some(t.control_published_ns + 1_000));
    let mut woke = tick(1);
    woke.wake_ns = woke.tick_ns + 2 * MS;
    woke.state_published_ns = woke.wake_ns + 500;
    woke.state_received_ns = woke.wake_ns + 1_500;
    woke.control_published_ns = woke.wake_ns + 2_000;
    woke.max_gap = Pause::untold(2 * MS);
    m.missed(&woke, None);
    let s = m.summary(0, 1);
    assert_eq!(s.misses, 2);
    assert_eq!(s.max_streak, 2);
    assert_eq!(s.by_cause[MissCause::ComputeOverrun], 1);
    assert_eq!(s.by_cause[MissCause::PlantWokeLate], 1);
    assert_eq!(
        s.explained_by_stall, 1,
        "only the late wake-up comes with time the plant did not run"
    );
    assert_eq!(
        s.unexplained_by_cause[MissCause::ComputeOverrun],
        1,
        "a 3 ms compute is the controller's own, however long"
    );
    assert_eq!(s.worst[0].tick, 0, "the 2 ms late control is the worst");
}

#[test]
fn no_pause_excuses_a_compute_that_needs_more_cpu_than_the_deadline() {
    let mut m = DeadlineMonitor::new(MS, 50_000);
    let mut t = tick(0);
    t.control_published_ns = t.state_received_ns + 30 * MS;
    t.compute_cpu_ns = 20 * MS;
    t.max_gap = Pause::untold(40 * MS);
    m.missed(&t, None);
    t.compute_cpu_ns = 100_000;
    m.missed(&t, None);
    let s = m.summary(0, 0);
    assert_eq!(
        s.unexplained, 1,
        "20 ms of CPU misses a 1 ms deadline on any host"
    );
    assert_eq!(
        s.explained_by_stall, 1,
        "a 40 ms pause around 0.1 ms of CPU"
    );
}

#[test]
fn a_control_published_in_time_but_received_late_is_control_late() {
    let mut m = DeadlineMonitor::new(5_000, 50_000);
    let mut t = tick(3);
    m.missed(&t, Some(t.tick_ns + 10_000));
    m.missed(&t, Some(t.tick_ns + 200_000));
    t.max_gap = Pause::untold(190_000);
    m.missed(&t, Some(t.tick_ns + 200_000));
    t.max_gap = Pause::untold(200_000);
    m.missed(&t, Some(t.tick_ns + 200_000));
    let s = m.summary(0, 0);
    assert_eq!(s.by_cause[MissCause::ControlLate], 4);
    assert_eq!(
        s.unexplained, 3,
        "a late delivery alone, short or long, is no host stall, nor is a \
         190 µs pause when the control came 195 µs late"
    );
    assert_eq!(
        s.explained_by_stall, 1,
        "the plant saw a 200 µs pause in its wait, more than the 195 µs it was late"
    );
    assert_eq!(s.worst[0].late_ns, 195_000);
}

#[test]
fn over_a_network_late_deliveries_are_the_networks() {
    let mut m = DeadlineMonitor::new(MS, 50_000).over_network(true);
    let mut late_control = tick(0);
    late_control.control_published_ns = late_control.tick_ns + MS / 2;
    m.missed(&late_control, None);
    let mut late_state = tick(1);
    late_state.state_received_ns = late_state.state_published_ns + 2 * MS;
    late_state.control_published_ns = late_state.state_received_ns + 1_000;
    m.missed(&late_state, None);
    let mut slow = tick(2);
    slow.control_published_ns = slow.state_received_ns + 3 * MS;
    m.missed(&slow, None);
    let s = m.summary(0, 0);
    assert_eq!(s.by_cause[MissCause::Network], 2);
    assert_eq!(
        s.by_cause[MissCause::ComputeOverrun],
        1,
        "a slow compute is the controller's on any transport"
    );
    assert_eq!(s.unexplained_by_cause[MissCause::Network], 2);
    let local = DeadlineMonitor::new(MS, 50_000);
    assert_eq!(
        local.delivery_cause(MissCause::StateLate),
        MissCause::StateLate
    );
}

#[test]
fn a_plant_busy_with_its_own_step_is_an_overrun_never_a_stall() {
    let mut m = DeadlineMonitor::new(MS, 50_000).with_period(MS);
    let mut t = tick(0);
    t.wake_ns = t.tick_ns + 2 * MS;
    t.state_published_ns = t.wake_ns + 500;
    t.state_received_ns = t.wake_ns + 1_000;
    t.control_published_ns = t.wake_ns + 1_500;
    // A 3 ms step that blocked by itself: no pause seen in it.
    t.plant_step_ns = 3 * MS;
    m.missed(&t, None);
    m.unseen(
        1,
        2,
        m.plant_cause(3 * MS, Pause::default()),
        Pause::default(),
    );
    // The same step, 2.9 ms of it with the vCPU taken by the hypervisor.
    let host = Pause {
        ns: 2_900_000,
        kind: PauseKind::Hypervisor,
    };
    t.max_gap = host;
    m.missed(&t, None);
    let s = m.summary(0, 0);
    assert_eq!(s.by_cause[MissCause::PlantStepOverrun], 3);
    assert_eq!(s.unexplained_by_cause[MissCause::PlantStepOverrun], 3);
    assert_eq!(s.by_cause[MissCause::PlantWokeLate], 1);
    assert_eq!(s.stall_kinds[PauseKind::Hypervisor], 1, "{s:?}");
    assert_eq!(s.worst.iter().filter(|w| w.stall.is_some()).count(), 1);
}

#[test]
fn stalls_are_counted_by_kind() {
    let mut m = DeadlineMonitor::new(MS, 50_000);
    for (k, kind) in PauseKind::ALL.iter().enumerate() {
        let mut t = tick(k as u64);
        t.control_published_ns = t.tick_ns + 2 * MS;
        t.max_gap = Pause {
            ns: 3 * MS,
            kind: *kind,
        };
        m.missed(&t, None);
    }
    let s = m.summary(0, 0);
    assert!(
        PauseKind::ALL.iter().all(|k| s.stall_kinds[*k] == 1),
        "{s:?}"
    );
    assert_eq!(s.explained_by_stall, PauseKind::ALL.len() as u64);
    assert_eq!(
        s.stall_text(),
        "hypervisor 1, preempted 1, blocked 1, untold 1"
    );
}

#[test]
fn streaks_reset_on_time_and_the_worst_are_kept_by_lateness() {
    let mut m = DeadlineMonitor::new(MS, 50_000);
    for k in 0..30 {
        let mut t = tick(k);
        t.control_published_ns = t.tick_ns + 2 * MS + k * 1_000;
        m.missed(&t, Some(t.control_published_ns));
        if k % 7 == 6 {
            m.on_time();
        }
    }
    m.unseen(100, 3, MissCause::NoControl, Pause::default());
    let s = m.summary(4, 0);
    assert_eq!(s.misses, 33);
    assert_eq!(s.max_streak, 7);
    assert_eq!(s.overruns, 4);
    assert_eq!(s.worst.len(), WORST_KEPT);
    assert_eq!(s.worst[0].tick, 29);
    assert!(s.worst.windows(2).all(|w| w[0].late_ns >= w[1].late_ns));
    assert_eq!(s.by_cause[MissCause::NoControl], 3);
}

#[test]
fn the_weakly_hard_profile_counts_misses_and_lost_states_apart() {
    let mut m = DeadlineMonitor::new(MS, 50_000);
    // Ticks 0–1 met, 2–4 missed, 5 met, 6–8 lost states, then 200 missed.
    m.on_time();
    m.on_time();
    for k in 2..5 {
        let mut t = tick(k);
        t.control_published_ns = t.state_received_ns + 2 * MS;
        m.missed(&t, None);
    }
    m.on_time();
    m.states_lost(6, 3, MissCause::NoControl, Pause::default());
    let mut late = tick(200);
    late.control_published_ns = late.state_received_ns + 2 * MS;
    m.missed(&late, None);
    let wh = m.summary(0, 0).weakly_hard;
    assert_eq!(wh.misses.most_in(10), Some(6), "ticks 2–4 and 6–8: {wh:?}");
    assert_eq!(wh.misses.most_in(1000), Some(7));
    assert_eq!((wh.misses.in_run, wh.misses.longest_streak), (7, 3));
    let lost = wh
        .lost_states
        .expect("a live monitor knows its lost states");
    assert_eq!(
        (lost.most_in(10), lost.in_run, lost.longest_streak),
        (Some(3), 3, 3)
    );
}
