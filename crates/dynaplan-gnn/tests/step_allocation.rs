//! Stage 2 of the fused engine allocates nothing per step once warm but the scores it returns:
//! its buffers live per thread between steps (issue 18). A counting allocator, this thread only.

mod common;

use common::{config_for, problem};
use dynaplan_gnn::{ComputeBackend, FusedGnnTe, GraphInput};
use dynaplan_testkit::{CountingAllocator, allocations_of};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn a_warm_stage_2_step_allocates_only_its_scores() {
    let p = problem("2arms", 60, 8, 21);
    let input = GraphInput::from_problem(&p).unwrap();
    for variant in ["full", "late-edge-attention"] {
        let config = config_for(&p).variant(variant).unwrap();
        let model = config.init(&ComputeBackend::Flex.device());
        let fused = FusedGnnTe::new(&model, &config);
        let enc = fused.encode(&input, 2);
        let warm = fused.score(&enc, 0, 0);
        let mut scores = Vec::new();
        let n = allocations_of(|| {
            for t in 0..20 {
                scores.push(fused.score(&enc, t % input.vertices, t));
            }
        });
        // 20 returned score vectors (and the growth of the list holding them)
        assert!(n <= 20 + 6, "{variant}: {n} allocations in 20 steps");
        assert_eq!(scores[0], warm, "{variant}: the same step scores the same");
    }
}
