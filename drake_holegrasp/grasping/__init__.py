"""grasping package."""
