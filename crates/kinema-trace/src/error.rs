//! Errors of world construction and scene preparation.

use thiserror::Error;

/// Why a [`crate::World`] could not be made.
#[derive(Debug, Error)]
pub enum TraceError {
    /// A mesh's BVH could not be built (the message names the mesh).
    #[error("cannot build the BVH of {what}")]
    Bvh {
        /// The mesh or sphere set, for the message.
        what: String,
        /// The BVH crate's reason.
        #[source]
        source: kinema_bvh::BvhError,
    },
    /// The scene's animation clips could not be converted.
    #[error("cannot prepare the animation clips")]
    Anim(#[from] kinema_anim::AnimError),
    /// The motion plan and the scene disagree (plan made for another scene).
    #[error("the motion plan does not fit the scene: {0}")]
    PlanMismatch(String),
    /// A panic while building the world, caught at [`crate::World::new`]: a bug, reported with
    /// the panic's message instead of a crash.
    #[error("internal error while building the world (a bug, please report it): {0}")]
    Internal(String),
}
