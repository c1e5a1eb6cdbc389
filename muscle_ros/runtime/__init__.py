"""The engines the nodes and the offline tools share (no ROS import): input rules, joint space, parameters."""
