//! A crowd's world update allocates only its report, the per-BLAS records' vector: refits of
//! 64 BLASes in parallel, placing 64 members, refitting the TLAS and posing the lights allocate
//! nothing else (a TLAS rebuild, past its SAH limit, does; so does rayon's job queue, rarely).

use kinema_anim::{CrowdClip, CrowdSpec};
use kinema_trace::{Animator, UpdatePolicy, World, WorldConfig};
use std::sync::Arc;

#[path = "../../../tests/support/counting_alloc.rs"]
mod counting;
use counting::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

// One test only, so no other test thread allocates while counting.
#[test]
fn a_crowd_update_allocates_only_its_records() {
    let spec = CrowdSpec { count: 64, clip: CrowdClip::One(0), phases: None, seed: 2 };
    let mut a = Animator::with_crowd(Arc::new(kinema_scene::procedural::default_scene()), spec).unwrap();
    let mut w = World::new(a.scene(), a.plan(), &WorldConfig::default()).unwrap();
    rayon::broadcast(|_| drop(std::thread::current()));
    for f in 0..40 {
        a.pose_at(f as f32 * 0.05);
        w.update(a.deformed_groups(), a.poses(), &UpdatePolicy::Refit, Some(5.0));
    }
    let (mut refitted, mut total) = (0, 0);
    for f in 0..20 {
        a.pose_at(2.0 + f as f32 * 0.05);
        let before = allocations();
        let stats = w.update(a.deformed_groups(), a.poses(), &UpdatePolicy::Refit, Some(5.0));
        let n = allocations() - before;
        assert_eq!(stats.refits, 64);
        // A TLAS rebuild (past its SAH limit) builds a new tree; every other frame allocates
        // the records alone.
        if !stats.tlas_rebuilt {
            assert!(n >= 1, "frame {f}: the records");
            (refitted, total) = (refitted + 1, total + n);
        }
        drop(stats);
    }
    assert!(refitted >= 10, "{refitted} frames refitted the TLAS");
    // Besides the records, only rayon's injector queue allocates: a block of 63 job slots now
    // and then, for jobs sent from outside its pool (this thread, as the viewer's render
    // thread), which is rayon's, not a per-frame cost.
    assert!(total <= refitted + 2, "{total} allocations over {refitted} frames");
}
