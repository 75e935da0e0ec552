//! Errors for building and refitting from caller data.

/// What was wrong with the geometry handed to a build or refit.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum BvhError {
    /// A position (or sphere centre/radius) at this index is NaN or infinite.
    #[error("vertex or primitive {index} is not finite (NaN or infinity)")]
    NonFinite {
        /// Index into the caller's position (or sphere) slice.
        index: usize,
    },
    /// A triangle references a vertex past the end of the position slice.
    #[error("triangle {triangle} references vertex {index}, but there are only {vertex_count}")]
    IndexOutOfRange {
        /// Triangle index.
        triangle: usize,
        /// The offending vertex index.
        index: u32,
        /// Length of the position slice.
        vertex_count: usize,
    },
    /// A build over poses got no pose, or more than it takes.
    #[error("a build over poses takes 1 to {limit} poses, got {count}")]
    NoPoses {
        /// Poses handed in.
        count: usize,
        /// The most taken.
        limit: usize,
    },
    /// A refit got a different number of positions than the build did.
    #[error("expected {expected} positions, got {got}")]
    CountMismatch {
        /// Count at build time.
        expected: usize,
        /// Count handed in.
        got: usize,
    },
    /// A sphere radius is negative.
    #[error("sphere {index} has a negative radius")]
    NegativeRadius {
        /// Sphere index.
        index: usize,
    },
    /// More primitives than the node encoding can address (2^27 - 1).
    #[error("{count} primitives exceed the limit of {limit}")]
    TooManyPrimitives {
        /// Primitive count handed in.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// `refit` of a triangle BLAS with sphere data or the reverse.
    #[error("this BLAS holds {actual}, not {requested}")]
    WrongPrimitiveKind {
        /// What the call needed.
        requested: &'static str,
        /// What the BLAS holds.
        actual: &'static str,
    },
    /// A kernel path this CPU cannot run ([`crate::set_kernel_isa`], [`crate::with_kernel_isa`]).
    #[error("this CPU cannot run the {isa} kernels (it supports: {})", supported.join(", "))]
    UnsupportedIsa {
        /// The path asked for.
        isa: &'static str,
        /// The paths this CPU supports.
        supported: Vec<&'static str>,
    },
    /// A preset name that is not "fast", "balanced" or "high".
    #[error("unknown preset {0:?} (expected fast, balanced or high)")]
    UnknownPreset(String),
    /// A vertex precision name that is not "f32" or "u16".
    #[error("unknown vertex precision {0:?} (expected f32 or u16)")]
    UnknownVertexPrecision(String),
}

/// A broken invariant found by [`crate::Blas::validate`] or [`crate::Tlas::validate`]: which
/// node and slot (or primitive, or instance) and what is wrong with it. Node and slot indices
/// are into the traced 8-wide layout (slot 0..8 of a node); primitive slots are positions in
/// the leaf order (for a triangle BLAS, 4-triangle packets), not caller indices.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ValidateError {
    /// The tree has no nodes although there are primitives to hold.
    #[error("no nodes but {primitives} primitives")]
    NoNodes {
        /// Primitive slots (packets, spheres or instances) that should be in the tree.
        primitives: usize,
    },
    /// A slot without a child still has a non-empty box.
    #[error("node {node} slot {slot}: unused slot with a box")]
    UnusedSlotWithBox {
        /// Node index.
        node: usize,
        /// Slot within the node.
        slot: usize,
    },
    /// A leaf names a primitive slot that another leaf holds already, or one past the end.
    #[error("node {node} slot {slot}: primitive {primitive} twice or out of range")]
    LeafPrimitive {
        /// Node index.
        node: usize,
        /// Slot within the node.
        slot: usize,
        /// The primitive slot the leaf names.
        primitive: usize,
    },
    /// An inner child that is not after its parent, is past the end, or has a parent already.
    #[error("node {node} slot {slot}: bad or repeated child {child}")]
    BadChild {
        /// Node index.
        node: usize,
        /// Slot within the node.
        slot: usize,
        /// The child node index found there.
        child: usize,
    },
    /// A slot box that is not the union of what the slot holds.
    #[error("node {node} slot {slot}: box {found:?} is not the tight box {tight:?}")]
    LooseBox {
        /// Node index.
        node: usize,
        /// Slot within the node.
        slot: usize,
        /// The box stored in the slot.
        found: crate::Aabb,
        /// The union of the child's box or of the leaf's primitive boxes.
        tight: crate::Aabb,
    },
    /// A primitive slot that no leaf references.
    #[error("primitive slot {slot} is in no leaf")]
    UncoveredPrimitive {
        /// The primitive slot.
        slot: usize,
    },
    /// A node (other than the root) that no slot references.
    #[error("node {node} has no parent")]
    Orphan {
        /// Node index.
        node: usize,
    },
    /// The table of level starts is not increasing from 0 to the node count.
    #[error("bad level table {levels:?}")]
    LevelTable {
        /// The table found.
        levels: Vec<u32>,
    },
    /// The order map (leaf slot to caller index) holds an index twice or out of range.
    #[error("order map holds {index} twice or out of range")]
    OrderMap {
        /// The caller index found.
        index: u32,
    },
    /// A caller primitive that no leaf slot maps to.
    #[error("primitive {primitive} is stored nowhere")]
    Unstored {
        /// The caller's primitive index.
        primitive: usize,
    },
    /// A TLAS leaf whose instance index is past the end of the instance slice.
    #[error("leaf {leaf}: instance index {instance} out of range (of {count})")]
    InstanceOutOfRange {
        /// Leaf slot in the TLAS.
        leaf: usize,
        /// The instance index it holds.
        instance: u32,
        /// Length of the instance slice.
        count: usize,
    },
    /// A TLAS leaf whose instance cannot be bounded (see [`InstanceProblem`]).
    #[error("instance {instance} {problem}")]
    BadInstance {
        /// The instance index.
        instance: u32,
        /// What is wrong with it.
        problem: InstanceProblem,
    },
    /// A TLAS leaf whose instance's BLAS is empty (such instances are skipped at build).
    #[error("instance {instance}: empty instance in tree")]
    EmptyInstance {
        /// The instance index.
        instance: u32,
    },
    /// A reduced-precision packet ([`crate::VertexPrecision::Grid16`]) that does not stand for
    /// its `f32` packet, or a missing one.
    #[error("packet {packet}: the 16-bit copy differs from the f32 one")]
    QuantMismatch {
        /// Packet index (BVH order).
        packet: usize,
    },
}

/// Why an instance has no world box: skipped by [`crate::Tlas::build`] (one line in
/// [`crate::Tlas::warnings`]) and an error in [`crate::Tlas::validate`]. The messages follow
/// "instance N".
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum InstanceProblem {
    /// The instance's BLAS index is past the end of the BLAS slice.
    #[error("references BLAS {blas} of {count}")]
    MissingBlas {
        /// The BLAS index.
        blas: u32,
        /// Length of the BLAS slice.
        count: usize,
    },
    /// A transform that is not finite or not invertible (`det` of its 3x3 part is 0,
    /// subnormal, infinite or NaN), or whose stored inverse is not finite.
    #[error("has a singular or non-finite transform (det = {det})")]
    Singular {
        /// Determinant of the 3x3 part of `world_from_object`.
        det: f32,
    },
    /// The transformed box does not fit in f32.
    #[error("has a world box that overflows f32")]
    Overflow,
}
