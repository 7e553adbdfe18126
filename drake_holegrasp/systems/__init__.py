"""Drake LeafSystems: thin adapters over the topology and grasping maths."""

from .auto_grasp import AutoGrasp, AutoGraspParams, Phase
from .controller import JacobianTransposeController
from .linking_monitor import LinkingMonitor
from .loop_extractor import LoopExtractor, LoopSet, cloud_points, to_point_cloud
from .segment_selector import SegmentSelector
from .topology_coordinates import TopologyCoordinates
from .torque_switch import TorqueSwitch

__all__ = [
    "AutoGrasp",
    "AutoGraspParams",
    "JacobianTransposeController",
    "LinkingMonitor",
    "LoopExtractor",
    "LoopSet",
    "Phase",
    "SegmentSelector",
    "TopologyCoordinates",
    "TorqueSwitch",
    "cloud_points",
    "to_point_cloud",
]
