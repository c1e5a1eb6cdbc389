"""ROS 2 nodes: thin layers over the runtime engines."""
