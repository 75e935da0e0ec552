//! The docs state the traced node layout the code has (they once said 4-wide, 128 bytes).

use kinema_bvh::layout::{MAX_LEAF, NODE_BYTES, WIDTH};

fn doc(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs").join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn architecture_states_the_node_layout() {
    let text = doc("architecture.md");
    for fact in [format!("{WIDTH}-wide nodes of {NODE_BYTES} bytes"), format!("leaves of up to {MAX_LEAF} primitives")]
    {
        assert!(text.contains(&fact), "docs/architecture.md should say \"{fact}\"");
    }
}

#[test]
fn bench_schema_states_the_node_width() {
    let fact = format!("{WIDTH}-wide BVH nodes");
    assert!(doc("bench-schema.md").contains(&fact), "docs/bench-schema.md should say \"{fact}\"");
}

#[test]
fn no_doc_names_another_width() {
    for name in ["architecture.md", "bench-schema.md", "benchmarks.md"] {
        let text = doc(name);
        for w in [2, 4, 16].into_iter().filter(|&w| w != WIDTH) {
            assert!(!text.contains(&format!("{w}-wide node")), "docs/{name} speaks of {w}-wide nodes");
            assert!(!text.contains(&format!("{w}-wide BVH")), "docs/{name} speaks of a {w}-wide BVH");
        }
    }
}
