# The experiments' named Procedure 1 scenarios, read with
#   drake_holegrasp.config.load_config(path, Procedure1Config, scenario_name=NAME, defaults=...)
# as the manipulation course reads its scenarios. Each lists only what it changes from the
# defaults it is given (the experiment's own: hypotheses per object, cage test, sampling).

# -- the baselines' methods (holegrasp experiment baselines) ----------------------------------
# Procedure 1 as it runs by default: the controller's grasp, then approach-and-close where it
# does not hold the full escape load, ranked by the escape load.
ours: {}
# The controller's grasp alone (the paper's Procedure 1 with our controller and ranking).
topological:
  finish: controller
# The paper's controller: plain J^T (all task weights one).
paper:
  finish: controller
  controller:
    weights: [1.0, 1.0, 1.0, 1.0, 1.0]
# No controller: the open flat hand straight along its palm normal from the paper's start
# pose, then the same auto-grasp (config.straight_finish).
approach-and-close:
  finish: controller
  controller:
    max_iterations: 0
    preshape_fingers: 0.0
  auto_grasp:
    max_travel: 0.6
# Approach-and-close from sampled power-grasp starts (grasping.sampled_grasps).
sampled-power:
  finish: controller
  start_mode: sampled
  controller:
    max_iterations: 0
    preshape_fingers: 0.0
  auto_grasp:
    max_travel: 0.6

# -- the controller ablation's rows (holegrasp experiment controller-ablation) ----------------
# Each row is the controller's grasp alone, so that the rows differ in the controller only.
ablation-paper:
  finish: controller
  controller:
    weights: [1.0, 1.0, 1.0, 1.0, 1.0]
ablation-paper-eq5:
  finish: controller
  controller:
    weights: [1.0, 1.0, 1.0, 1.0, 1.0]
    goal: current
ablation-ours:
  finish: controller
ablation-ours-with-band:
  finish: controller
  controller:
    tracking_band: [0.02, 0.15]
ablation-ours-no-clamp:
  finish: controller
  controller:
    clamp: false
